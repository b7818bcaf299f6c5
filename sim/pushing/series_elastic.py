"""Baxter as built: series-elastic joints, the closed gripper's side, the battery box.

``BaxterPushingEnv(physics="as_built")`` (or an :class:`AsBuilt` instance) replaces the
default stiff servos, finger block, uniform box and table friction of
``models/baxter_push_scene.xml`` by the variant below, built with ``mujoco.MjSpec`` from
the same file; ``physics=None`` (the default) leaves the scene exactly as it was.

Joints (series-elastic actuators)
---------------------------------
Each Baxter joint is driven through a torsional spring between the geared motor and the
link; the spring's deflection is the torque measurement (Rethink Robotics SDK wiki,
"Arms": "we introduce a spring between the motor/gearing elements and the output of the
actuator"). In joint position mode the motor is position-controlled behind the spring and
the robot adds its gravity model's torques (SDK wiki, "Arm Control Modes"). With a motor
loop much stiffer than the spring, the link sees ``tau = k (q_cmd - q) - d qd + g(q)``: a
MuJoCo position actuator whose ``kp`` is the spring stiffness ``k``, with the scene's
gravity compensation. No published value of Baxter's spring stiffness was found
(searched: Rethink's SDK wiki, baxter_common, papers): ``k`` is set from a documented
range of the spring's deflection at the joint's rated torque (its URDF effort limit),
``rated_deflection`` in [0.05, 0.2] rad (3-11 degrees; SEA springs are sized to deflect
by several degrees at full torque so that the deflection encoder resolves small torques),
``k_i = effort_i / rated_deflection``: 1000 / 500 / 150 N·m/rad for s1 / s0, e0, e1 / the
wrist at the 0.1 rad midpoint. The damping ``d`` keeps the damping ratio of the default
model's servo at the same joint inertia: ``d = kv_default sqrt(k / kp_default)``.

Gripper
-------
Rethink's electric gripper (``baxter_common``, ``rethink_electric_gripper.xacro`` and
``fingers/standard_narrow.xacro``): the fingers start 0.025 + 0.02 m below the gripper
base and their collision boxes end 0.0975 m below the electric base; with the model's
0.025 m gripper-base block the finger tips are 0.1475 m below the hand frame (the default
model: 0.135 m). The closed fingers are the 4 cm-wide block of the default model
(Girgin and Ugur, §III-A: closed, 4 cm wide, pushing with its side). The tips'
clearance above the table while pushing, ``finger_clearance``, is not given in the paper:
a documented range [0.005, 0.035] m (from just above the table to the box's lower third),
0.02 m as built.

Box and table
-------------
The box holds 20 AA cells (:mod:`sim.pushing.box`); table friction ``mu_table`` in the
handbook range of wood / cardboard on wood, 0.25-0.5 (Engineering ToolBox, "Friction and
friction coefficients": wood on wood, clean and dry, 0.25-0.5), 0.375 (the midpoint) as
built. Gripper-box friction stays the scene's 1.0 (rubber finger pads).

The wrench is the default joint-torque estimate (:mod:`sim.pushing.baxter_wrench`): the
springs' torque ``qfrc_actuator`` minus the gravity model, mapped by the least-squares
``pinv(J^T)``; the demonstrations' free-motion run is subtracted after a 30 ms moving
average (:func:`sim.pushing.demonstrator.compensate`, :mod:`asm.preprocessing`), as Girgin
and Ugur, §III-B.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from sim.models import model_path
from sim.pushing.box import BatteryLayout, add_batteries
from sim.robots.baxter import EFFORT_LIMITS, JOINT_NAMES

__all__ = [
    "AS_BUILT_RANGES",
    "DEFAULT_TIP_DEPTH",
    "TIP_DEPTH",
    "AsBuilt",
    "as_built_model",
    "joint_stiffness",
    "load_scene",
    "resolve_physics",
]

#: Depth of the finger tips below the hand frame (m): the default model, and as built
#: (Rethink's electric gripper with standard narrow fingers, see the module notes).
DEFAULT_TIP_DEPTH = 0.135
TIP_DEPTH = 0.1475
#: Depth of the ``right_ee`` site below the hand frame (m), both models.
EE_DEPTH = 0.095
#: Documented ranges of the as-built parameters that have no single source.
AS_BUILT_RANGES: dict[str, tuple[float, float]] = {
    "rated_deflection": (0.05, 0.2),
    "finger_clearance": (0.005, 0.035),
    "mu_table": (0.25, 0.5),
    "cell_mass": (0.023, 0.25),
    "shift_x": (-1.0, 1.0),
}


@dataclass(frozen=True)
class AsBuilt:
    """Parameters of the as-built Baxter pushing scene (see the module notes).

    Parameters
    ----------
    rated_deflection : float, default=0.1
        Spring deflection at the joint's rated torque (rad); ``k = effort / deflection``.
    finger_clearance : float, default=0.02
        Height of the finger tips above the table while pushing (m).
    mu_table : float, default=0.375
        Box-table Coulomb friction.
    box : BatteryLayout, default=BatteryLayout()
        The 20 cells in the box (centred AA cells).

    Examples
    --------
    >>> from sim.pushing.series_elastic import AsBuilt, joint_stiffness, resolve_physics
    >>> params = AsBuilt()
    >>> print(params.rated_deflection, resolve_physics("as_built") == params, resolve_physics(None))
    0.1 True None
    """

    rated_deflection: float = 0.1
    finger_clearance: float = 0.02
    mu_table: float = 0.375
    box: BatteryLayout = field(default_factory=BatteryLayout)

    def __post_init__(self) -> None:
        """Check the values against :data:`AS_BUILT_RANGES`."""
        from sim.pushing.bounds import check_real

        for name in ("rated_deflection", "finger_clearance", "mu_table"):
            lo, hi = AS_BUILT_RANGES[name]
            check_real(getattr(self, name), name, lo - 1e-12, hi + 1e-12)
        if not isinstance(self.box, BatteryLayout):
            raise ValueError(f"box: expected a BatteryLayout, got {type(self.box).__name__}")

    @property
    def ee_height(self) -> float:
        """Height of the ``right_ee`` site above the table while pushing (m)."""
        return self.finger_clearance + TIP_DEPTH - EE_DEPTH

    def with_values(self, **values: float) -> AsBuilt:
        """Return a copy with some values replaced (``shift_x``, ``cell_mass`` go to the box)."""
        box = self.box
        if "shift_x" in values:
            box = replace(box, shift=(float(values.pop("shift_x")), box.shift[1]))
        if "cell_mass" in values:
            box = replace(box, cell_mass=float(values.pop("cell_mass")))
        return replace(self, box=box, **values)

    def as_dict(self) -> dict[str, float]:
        """Return the swept values as a flat dict (JSON-friendly)."""
        return {
            "rated_deflection": self.rated_deflection,
            "finger_clearance": self.finger_clearance,
            "mu_table": self.mu_table,
            "cell_mass": self.box.cell_mass,
            "shift_x": self.box.shift[0],
        }


def resolve_physics(physics: Any) -> AsBuilt | None:
    """Return the :class:`AsBuilt` parameters of a ``physics`` argument, or None.

    Parameters
    ----------
    physics : None, "default", "as_built" or AsBuilt

    Examples
    --------
    >>> from sim.pushing.series_elastic import AsBuilt, resolve_physics
    >>> resolve_physics(AsBuilt(rated_deflection=0.05)).rated_deflection
    0.05
    """
    if physics is None or (isinstance(physics, str) and physics == "default"):
        return None
    if isinstance(physics, str) and physics == "as_built":
        return AsBuilt()
    if isinstance(physics, AsBuilt):
        return physics
    raise ValueError(
        f"physics: expected None, 'default', 'as_built' or an AsBuilt, got {physics!r}"
    )


def joint_stiffness(params: AsBuilt) -> NDArray[np.float64]:
    """Spring stiffness of the seven joints (N·m/rad): ``effort limit / rated_deflection``.

    Examples
    --------
    >>> from sim.pushing.series_elastic import AsBuilt, joint_stiffness
    >>> joint_stiffness(AsBuilt()).shape
    (7,)
    """
    return EFFORT_LIMITS / params.rated_deflection


def load_scene(params: AsBuilt | None, scene: str = "baxter_push_scene.xml") -> mujoco.MjModel:
    """Return the pushing scene: as shipped (``params`` None) or :func:`as_built_model`.

    Examples
    --------
    >>> from sim.pushing.series_elastic import AsBuilt, load_scene
    >>> stiff, elastic = load_scene(None), load_scene(AsBuilt())
    >>> print(stiff.ngeom, elastic.ngeom)  # the as-built box holds its 20 battery cells
    22 42
    """
    if params is None:
        return mujoco.MjModel.from_xml_path(str(model_path(scene)))
    return as_built_model(params, scene)


def as_built_model(params: AsBuilt, scene: str = "baxter_push_scene.xml") -> mujoco.MjModel:
    """Compile the as-built pushing scene.

    Parameters
    ----------
    params : AsBuilt
    scene : str, default="baxter_push_scene.xml"
        The scene file in ``models/``.

    Returns
    -------
    mujoco.MjModel
        Servo ``kp`` = the spring stiffness, ``kv`` scaled to keep the damping ratio; the
        finger block reaching :data:`TIP_DEPTH`; the battery box; the table friction.

    Examples
    --------
    >>> from sim.pushing.series_elastic import AsBuilt, as_built_model
    >>> model = as_built_model(AsBuilt(rated_deflection=0.05))
    >>> print(type(model).__name__, model.opt.timestep)
    MjModel 0.001
    """
    spec = mujoco.MjSpec.from_file(str(model_path(scene)))
    k = joint_stiffness(params)
    for i, name in enumerate(JOINT_NAMES):
        act = spec.actuator(f"{name}_servo")
        kp0, kv0 = float(act.gainprm[0]), float(-act.biasprm[2])
        kv = kv0 * math.sqrt(k[i] / kp0)
        act.gainprm[0] = k[i]
        act.biasprm[1] = -k[i]
        act.biasprm[2] = -kv
    fingers = spec.geom("right_gripper_fingers")
    top = float(fingers.pos[2] - fingers.size[2])  # the block's upper end stays
    half = 0.5 * (TIP_DEPTH - top)
    fingers.size = [fingers.size[0], fingers.size[1], half]
    fingers.pos = [fingers.pos[0], fingers.pos[1], top + half]
    add_batteries(spec, params.box)
    for g in ("table_top", "box_geom"):
        geom = spec.geom(g)
        geom.friction = [params.mu_table, geom.friction[1], geom.friction[2]]
    return spec.compile()
