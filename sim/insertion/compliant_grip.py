"""The compliant grip: a peg that can tilt in the gripper, on two hinges with a rotational spring.

The peg geom moves into a body ``peg_link`` hinged to the tool at the grip centre (1.5 cm
below the peg's upper end) about the tool's x and y axes, with a rotational spring
``grip_stiffness`` (N·m/rad) and damping ratio ``grip_damping_ratio`` (0.7) about that
pivot (:func:`add_compliant_grip`), so a tilted peg can touch the bore at two points and
wedge. No datasheet gives the rotational stiffness of a peg held in a parallel gripper: it is
*swept* (:data:`GRIP_STIFFNESS_SWEEP`, 50-1000 N·m/rad; at 200 N·m/rad a 2 N side force at
the tip, 0.2 m below the pivot, tilts the peg 2 mrad, about the 1.5-mrad wedging angle
clearance / engagement of a 0.3 mm fit 10 cm in). The robot's ``tcp`` stays on the tool
(where the gripper believes the tip is); the wrench sensor still reads everything below it.
The option that switches it on: ``grip_stiffness`` of
:class:`sim.insertion.plates.PhysicsOptions` (default None, the rigid tool of
``models/lwr4.xml`` / ``models/ur5.xml``).
"""

from __future__ import annotations

import math

import mujoco

__all__ = ["GRIP_STIFFNESS_SWEEP", "MAX_GRIP_STIFFNESS", "add_compliant_grip"]

#: the swept rotational stiffness of the grip (N·m/rad; no source: an assumption)
GRIP_STIFFNESS_SWEEP = (50.0, 200.0, 1000.0)
#: stiffest compliant grip (N·m/rad): 100 x the sweep's stiffest, a rigid grip for the peg
#: (measured: the LWR-4 peg 2 cm into the bore steps stably at 1e5, peak force 0.9 N)
MAX_GRIP_STIFFNESS = 1.0e5


def add_compliant_grip(spec: mujoco.MjSpec, stiffness: float, damping_ratio: float = 0.7) -> None:
    """Let the peg tilt in the gripper: two hinges (tool x, y) with a rotational spring.

    Parameters
    ----------
    spec : mujoco.MjSpec
        A robot model with a body ``tool`` holding a geom ``peg`` (edited in place).
    stiffness : float
        Rotational stiffness about each hinge, N·m/rad.
    damping_ratio : float, default=0.7
        Damping ratio of each hinge with the peg's inertia about the pivot.

    Examples
    --------
    >>> import mujoco
    >>> from sim.insertion.compliant_grip import add_compliant_grip
    >>> from sim.models import model_path
    >>> spec = mujoco.MjSpec.from_file(str(model_path("lwr4.xml")))
    >>> add_compliant_grip(spec, stiffness=200.0)
    >>> model = spec.compile()
    >>> print(model.njnt)  # 7 arm joints + the grip's two hinges
    9
    """
    if not (math.isfinite(stiffness) and stiffness > 0):
        raise ValueError(f"grip_stiffness: expected a positive number (N m/rad), got {stiffness!r}")
    if not (math.isfinite(damping_ratio) and damping_ratio >= 0):
        raise ValueError(f"grip_damping_ratio: expected >= 0, got {damping_ratio!r}")
    g = spec.geom("peg")
    tool = spec.body("tool")
    if g.type == mujoco.mjtGeom.mjGEOM_BOX:
        z_top = float(g.pos[2] - g.size[2])
        length = 2.0 * float(g.size[2])
    else:
        z_top = float(min(g.fromto[2], g.fromto[5]) - g.size[0])
        length = float(abs(g.fromto[5] - g.fromto[2]) + 2 * g.size[0])
    pivot = z_top + 0.015
    link = tool.add_body(name="peg_link", pos=[0.0, 0.0, pivot])
    mass = float(g.mass)
    # inertia of a slender rod about a transverse axis at the pivot (m)
    inertia = mass * (length**2 / 12.0 + (0.5 * length - 0.015) ** 2)
    damping = 2.0 * damping_ratio * math.sqrt(stiffness * inertia)
    for axis, jn in (([1.0, 0.0, 0.0], "grip_x"), ([0.0, 1.0, 0.0], "grip_y")):
        link.add_joint(
            name=jn,
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=axis,
            stiffness=float(stiffness),
            damping=float(damping),
        )
    new = link.add_geom(name="peg_c")
    for attr in ("type", "size", "mass", "friction", "contype", "conaffinity", "condim"):
        setattr(new, attr, getattr(g, attr))
    new.solref, new.solimp, new.rgba = g.solref, g.solimp, g.rgba
    if g.type == mujoco.mjtGeom.mjGEOM_BOX:
        new.pos = [g.pos[0], g.pos[1], g.pos[2] - pivot]
    else:
        new.fromto = [
            g.fromto[0],
            g.fromto[1],
            g.fromto[2] - pivot,
            g.fromto[3],
            g.fromto[4],
            g.fromto[5] - pivot,
        ]
    spec.delete(g)
    new.name = "peg"
