"""The pushing scene of any arm: the arm, a pushing block at its tool frame, the table and box.

:func:`push_scene` builds, with :class:`mujoco.MjSpec` and in memory (the arm's file is never
edited), the scene of Girgin and Ugur's push (§III-A) for a
:class:`~sim.robots.arms.RobotDescription`:

- **the arm** as asm builds it for the insertion (:func:`sim.robots.mjcf_arm.build_arm_spec`:
  its position servos or asm's joint servo, the 1 ms step), with gravity compensation routed
  through the actuators (``actgravcomp``), as on Baxter, so that the joint torques measure
  the external force (:mod:`sim.pushing.baxter_wrench`), and turned about the vertical
  through the world origin so that its tool at the home pose lies along world +x from its
  base: the push goes forward (+x, the "frontal" direction) as on Baxter;
- **the pushing block** at the tool frame instead of the peg: Baxter's closed gripper
  (``baxter_arm.xml``: a 5 x 9 x 2.5 cm base, a 4 x 2 x 11 cm finger block, friction 1.0),
  the wrist force/torque sensor site ``push_ft_sensor`` at the frame and the end-effector
  site ``push_ee`` on the tool axis 9.5 cm out of the flange (4 cm above the finger tips);
  the block pushes with its side, the face whose outward normal is the tool's +y axis;
- **the table** below the home pose: its top :data:`~sim.pushing.baxter_scene.EE_HEIGHT`
  (5 cm) below the end-effector site at the home pose (with the tool pointing straight down:
  :data:`EE_DEPTH` below the tool frame), so the finger tips pass 1 cm above it (Baxter's
  documented push height), and **the 5 kg box** and the target marker of
  ``baxter_push_scene.xml`` (the same sizes, masses, friction and contact parameters);
- **the taught push** starts :data:`START_BEHIND` behind and :data:`START_RIGHT` to the right
  of the home pose's end effector, so that the 25 cm arc curving left stays around it.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from sim.faults import SafetyLimits
from sim.pushing.baxter_scene import BOX_HALF_EXTENTS, BOX_MASS, EE_HEIGHT, MU_BOX_TABLE
from sim.robots.mjcf_arm import refuse_names

__all__ = [
    "PUSH_TOOL_NAMES",
    "SCENE_NAMES",
    "START_BEHIND",
    "START_RIGHT",
    "PushScene",
    "attach_pusher",
    "push_safety_limits",
    "push_scene",
]

#: the names the pushing block adds; a file that already uses one is refused
PUSH_TOOL_NAMES = {
    "body": ("push_tool",),
    "site": ("push_ft_sensor", "push_ee"),
    "geom": ("push_gripper_base", "push_fingers"),
    "sensor": ("push_ft_force", "push_ft_torque"),
}
#: the push starts this far behind the home pose's end effector, along -x (m)
START_BEHIND = 0.11
#: ... and this far to its right, along -y (m): the arc curves left by 9.5 cm
START_RIGHT = 0.045
#: flange to end-effector site along the tool axis (m), Baxter's ``right_ee``
EE_DEPTH = 0.095
_CONTACT = {"condim": 3, "solref": [0.005, 1.0], "solimp": [0.95, 0.99, 0.0005, 0.5, 2.0]}


def attach_pusher(spec: mujoco.MjSpec, parent, pos: list, quat: list) -> None:
    """Attach the pushing block (Baxter's closed gripper), its sensor and its sites.

    The ``attach_tool`` callback of :func:`sim.robots.mjcf_arm.build_arm_spec`: ``parent``
    holds the tool frame at ``pos`` (m), ``quat`` (w, x, y, z).

    Raises
    ------
    ValueError
        If the file already uses one of :data:`PUSH_TOOL_NAMES`.
    """
    refuse_names(spec, PUSH_TOOL_NAMES, "a name asm gives to its pushing tool")
    body = parent.add_body(name="push_tool", pos=pos, quat=quat)
    body.gravcomp = 1.0  # as Baxter's hand: its weight is carried through the joints' servos
    body.add_site(name="push_ft_sensor", size=[0.01, 0.0, 0.0])
    box = mujoco.mjtGeom.mjGEOM_BOX
    for name, size, z, mass in (
        ("push_gripper_base", [0.025, 0.045, 0.0125], 0.0125, 0.2),
        ("push_fingers", [0.02, 0.01, 0.055], 0.08, 0.1),
    ):
        body.add_geom(
            name=name,
            type=box,
            size=size,
            pos=[0.0, 0.0, z],
            mass=mass,
            contype=1,
            conaffinity=1,
            group=3,
            friction=[1.0, 0.005, 0.0001],
            rgba=[0.25, 0.25, 0.28, 1.0],
            **_CONTACT,
        )
    body.add_site(name="push_ee", pos=[0.0, 0.0, EE_DEPTH], size=[0.006, 0.0, 0.0])
    for stype, sname in (
        (mujoco.mjtSensor.mjSENS_FORCE, "push_ft_force"),
        (mujoco.mjtSensor.mjSENS_TORQUE, "push_ft_torque"),
    ):
        spec.add_sensor(
            name=sname, type=stype, objtype=mujoco.mjtObj.mjOBJ_SITE, objname="push_ft_sensor"
        )


@dataclass(frozen=True)
class PushScene:
    """Where the scene of one arm put the table, the push and the arm.

    Attributes
    ----------
    table_top : float
        Height of the table top (m).
    ee_home : ndarray of shape (3,)
        The end-effector site at the home pose (m, world frame, after turning the arm).
    ee_start : ndarray of shape (2,)
        Where the taught push starts in the table plane (m).
    arm_yaw : float
        The rotation of the arm about the vertical through the world origin (rad).
    tool_mass : float
        Mass of the pushing block below the wrist sensor (kg).
    """

    table_top: float
    ee_home: NDArray[np.float64]
    ee_start: NDArray[np.float64]
    arm_yaw: float
    tool_mass: float


def _turn_arm(spec: mujoco.MjSpec, yaw: float) -> None:
    """Turn every body and geom of the world body about the vertical through the origin."""
    c, s = math.cos(yaw), math.sin(yaw)
    qz = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
    for el in list(spec.worldbody.bodies) + list(spec.worldbody.geoms):
        x, y, z = el.pos
        el.pos = [c * x - s * y, s * x + c * y, z]
        q = np.empty(4)
        mujoco.mju_mulQuat(q, qz, np.asarray(el.quat, dtype=np.float64))
        el.quat = q.tolist()


def _home_ee(spec: mujoco.MjSpec, desc) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the end effector at the home pose, the tool pointing down, and the base (m).

    The end effector: :data:`EE_DEPTH` below the tool frame (where the site is when the
    tool points straight down, whatever the home pose's tilt); the base: the first joint's
    anchor.
    """
    m = spec.compile()
    d = mujoco.MjData(m)
    d.qpos[: desc.n_joints] = desc.home
    mujoco.mj_kinematics(m, d)
    ee = d.xpos[m.body("push_tool").id] - np.array([0.0, 0.0, EE_DEPTH])
    return ee, d.xanchor[m.joint(desc.joint_names[0]).id].copy()


#: the names the table, box and target add (the box's are those the env looks up)
SCENE_NAMES = {
    "body": ("push_table", "box", "target"),
    "geom": ("push_floor", "push_table_top", "box_geom", "push_target_marker"),
    "joint": ("box_free",),
    "light": ("push_light",),
}


def _check_scene_names(spec: mujoco.MjSpec) -> None:
    refuse_names(spec, SCENE_NAMES, "a name of asm's pushing scene")


def _add_table_and_box(spec: mujoco.MjSpec, centre: NDArray[np.float64], top: float) -> None:
    wb = spec.worldbody
    wb.add_light(name="push_light", pos=[centre[0], centre[1], top + 1.8], dir=[0, 0, -1])
    wb.add_geom(
        name="push_floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[3, 3, 0.1],
        contype=0,
        conaffinity=0,
        rgba=[0.85, 0.85, 0.85, 1],
    )
    table = wb.add_body(name="push_table", pos=[centre[0], centre[1], 0.0])
    table.add_geom(
        name="push_table_top",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.4, 0.4, 0.02],
        pos=[0, 0, top - 0.02],
        friction=[MU_BOX_TABLE, 0.005, 0.0001],
        contype=1,
        conaffinity=1,
        rgba=[0.75, 0.6, 0.4, 1],
        **_CONTACT,
    )
    box = wb.add_body(name="box", pos=[centre[0], centre[1], top + BOX_HALF_EXTENTS[2]])
    box.add_freejoint(name="box_free")
    box.add_geom(
        name="box_geom",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=BOX_HALF_EXTENTS.tolist(),
        mass=BOX_MASS,
        friction=[MU_BOX_TABLE, 0.005, 0.0001],
        contype=1,
        conaffinity=1,
        rgba=[0.2, 0.45, 0.8, 1],
        **_CONTACT,
    )
    target = wb.add_body(name="target", mocap=True, pos=[centre[0], centre[1], top + 5e-4])
    target.add_geom(
        name="push_target_marker",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.04, 0.04, 0.0005],
        contype=0,
        conaffinity=0,
        rgba=[0.1, 0.8, 0.1, 0.4],
    )


def _build(desc) -> tuple[mujoco.MjModel, PushScene]:
    from sim.robots.mjcf_arm import build_arm_spec

    spec = build_arm_spec(desc, attach_tool=attach_pusher)
    for key in list(spec.keys):
        spec.delete(key)
    for name in desc.joint_names:
        spec.joint(name).actgravcomp = True
    ee, base = _home_ee(spec, desc)
    yaw = -math.atan2(ee[1] - base[1], ee[0] - base[0])
    _turn_arm(spec, yaw)
    ee, _ = _home_ee(spec, desc)
    _check_scene_names(spec)
    top = float(ee[2] - EE_HEIGHT)
    if top < 0.05:
        raise ValueError(
            f"home: the end effector is {ee[2]:.3f} m above the floor at the home pose; the "
            f"table would stand {top:.3f} m high (at least 0.05 m): pass a home pose with the "
            "tool higher"
        )
    start = ee[:2] - np.array([START_BEHIND, START_RIGHT])
    _add_table_and_box(spec, ee[:2] + np.array([0.05, 0.0]), top)
    model = spec.compile()
    tool = model.body("push_tool").id
    mass = float(model.body_subtreemass[tool])
    return model, PushScene(top, ee, start, yaw, mass)


_SCENES: dict[tuple, tuple[mujoco.MjModel, PushScene]] = {}


def scene_key(desc) -> tuple:
    """Return a hashable identity of a description's pushing scene (its model and home)."""
    return (*desc.key, tuple(np.round(desc.home, 12).tolist()))


def push_scene(desc) -> tuple[mujoco.MjModel, PushScene]:
    """Return the pushing scene of an arm: a fresh model (a copy) and where things are.

    Built once per process and description (:func:`scene_key`), then copied: an
    environment changes its model (the box taken out of the physics).

    Parameters
    ----------
    desc : sim.robots.arms.RobotDescription
        An arm file's description (:meth:`~sim.robots.arms.RobotDescription.from_mjcf`).

    Returns
    -------
    model : mujoco.MjModel
    scene : PushScene

    Raises
    ------
    ValueError
        If the description has no tool frame of a file (a shipped insertion arm), the file
        already uses a name of :data:`PUSH_TOOL_NAMES`, or the home pose is too low for a
        table below it.
    """
    if getattr(desc, "tool", None) is None:
        raise ValueError(
            f"robot: {getattr(desc, 'name', desc)!r} carries its own insertion tool; the push "
            "needs an arm file's description (RobotDescription.from_mjcf(path, tool=...))"
        )
    key = scene_key(desc)
    if key not in _SCENES:
        _SCENES[key] = _build(desc)
    model, scene = _SCENES[key]
    return copy.deepcopy(model), scene


def push_safety_limits(desc, scene: PushScene) -> SafetyLimits:
    """Return the default protective-stop limits of an arm's pushing scene (a new object).

    150 N and 30 N·m at the end effector, as on Baxter; the joint limits widened by 0.02
    rad and the description's joint speed limits; a workspace box above the table, 0.45 m
    around the home pose's end effector and from 2 cm to 0.8 m above the table top.
    """
    margin = 0.02
    c = scene.ee_home
    return SafetyLimits(
        max_force=150.0,
        max_torque=30.0,
        joint_lower=np.asarray(desc.lower) - margin,
        joint_upper=np.asarray(desc.upper) + margin,
        max_joint_speed=np.array(desc.max_speed, dtype=np.float64),
        workspace_lower=np.array([c[0] - 0.45, c[1] - 0.45, scene.table_top + 0.02]),
        workspace_upper=np.array([c[0] + 0.45, c[1] + 0.45, scene.table_top + 0.8]),
        joint_names=list(desc.joint_names),
    )
