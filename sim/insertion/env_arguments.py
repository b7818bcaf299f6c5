"""The bounds of :class:`sim.insertion.env.InsertionEnv`'s arguments, and their checks.

Bounds (``ValueError`` naming the argument otherwise): ``control_rate`` a divisor of 1000
Hz, at least 1 Hz (``control_dt <= MAX_CONTROL_DT`` = 1 s; physics at 1 ms,
:func:`check_control_rate`); ``depth`` up to ``MAX_DEPTH``; ``peg_diameter`` up to
``MAX_PEG``; ``clearance`` up to the peg diameter; ``friction`` up to ``MAX_FRICTION``
(:func:`check_task_geometry`); ``hole_offset`` two finite numbers, each up to
``MAX_HOLE_OFFSET`` (1 cm, :func:`check_hole_offset`); ``command_latency_s`` a multiple of
the 1 ms step up to ``MAX_COMMAND_LATENCY`` (0.5 s, :mod:`sim.insertion.command_latency`);
``start_height`` in ``[-depth, MAX_START_HEIGHT]``; ``init_offset_std``, ``init_tilt_std``
up to ``MAX_OFFSET_STD``, ``MAX_TILT_STD``; ``max_force``, ``max_torque`` up to
``MAX_FORCE`` (10 kN), ``MAX_TORQUE`` (1 kN·m, :func:`insertion_safety_limits`);
``fixture_stiffness`` up to ``MAX_FIXTURE_STIFFNESS`` (1e6 N/m, what the 1 ms step
integrates stably); ``ft_cutoff`` below the 500 Hz Nyquist rate of the 1 ms physics step;
pose targets finite with ``|x|, |y|, |z| <= MAX_POSITION`` (10 m). A name argument
(``robot``, ``peg``, ``material``, ``ft_filter``) that is not a str, or a flag
(``contact_culling``, ``compiled``) that is not a bool, is a ``TypeError`` naming it. The
bounds of the scene (``MAX_DEPTH``, ``MAX_PEG``, ``MAX_FRICTION``,
``MAX_FIXTURE_STIFFNESS``) and the generic checks (``bounded``, ``check_choice``,
``check_flag``) are those of :mod:`sim.insertion.scene`.

The clock: the control period is a whole number of 1 ms physics steps
(:func:`check_control_rate`); ``model.opt.timestep`` changed after construction, or a step
that does not advance ``data.time``, is a latched :class:`sim.faults.SimulationFault`
naming it (:mod:`sim.insertion.physics`, :func:`sim.insertion.scene.check_timestep`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm.checks import check_seed
from sim.faults import SafetyLimits
from sim.insertion.holes import MATERIALS
from sim.insertion.kernels import MAX_POSITION
from sim.insertion.scene import (
    MAX_DEPTH,
    MAX_FRICTION,
    MAX_PEG,
    PHYSICS_DT,
    bounded,
    check_positive,
)
from sim.robots.arms import RobotDescription

__all__ = [
    "MAX_CONTROL_DT",
    "MAX_FORCE",
    "MAX_HOLE_OFFSET",
    "MAX_OFFSET_STD",
    "MAX_START_HEIGHT",
    "MAX_TILT_STD",
    "MAX_TORQUE",
    "check_control_rate",
    "check_hole_offset",
    "check_seed",
    "check_task_geometry",
    "insertion_safety_limits",
]

#: longest control period (s): control_rate >= 1 Hz
MAX_CONTROL_DT = 1.0
#: largest start height of the peg tip above the entry plane (m)
MAX_START_HEIGHT = 0.3
#: largest standard deviations of the reset pose's offset (m) and tilt (rad)
MAX_OFFSET_STD = 0.05
MAX_TILT_STD = 0.5
#: largest lateral displacement of the hole from its demonstrated pose (m): 1 cm, five times
#: the 2 mm entry chamfer beyond which a peg aimed at the demonstrated pose misses the entry
MAX_HOLE_OFFSET = 0.01
#: largest protective-stop thresholds on the filtered wrench (N, N·m): 10 kN and 1 kN·m,
#: beyond what either arm can exert (LWR-4 joint torques <= 176 N·m, UR5 <= 150 N·m); a
#: larger value only disables the stop, and 1e300 overflowed the limits' squared screens
MAX_FORCE = 1.0e4
MAX_TORQUE = 1.0e3


def check_task_geometry(
    desc: RobotDescription,
    depth: float,
    clearance: float | None,
    peg_diameter: float,
    material: str | None,
    friction: float | None,
    hole_entry: ArrayLike | None,
) -> tuple[float, str, float, float, float, NDArray[np.float64]]:
    """Validate the hole and peg parameters (bounded, see the module).

    Parameters
    ----------
    desc : sim.robots.arms.RobotDescription
        The robot: its default material and hole entry.
    depth, clearance, peg_diameter, material, friction, hole_entry
        As :class:`sim.insertion.env.InsertionEnv`'s arguments.

    Returns
    -------
    depth, material, peg_diameter, clearance, friction, hole_entry (3,)
    """
    depth = bounded("depth", depth, 0.0, MAX_DEPTH, low_open=True)
    material = desc.material if material is None else material
    if not isinstance(material, str):
        raise TypeError(f"material: expected one of {sorted(MATERIALS)} (a str), got {material!r}")
    if material not in MATERIALS:
        raise ValueError(f"material: expected one of {sorted(MATERIALS)}, got {material!r}")
    if clearance is None:
        clearance = MATERIALS[material]["clearance"]
    peg_diameter = bounded("peg_diameter", peg_diameter, 0.0, MAX_PEG, low_open=True)
    clearance = bounded("clearance", clearance, 0.0, peg_diameter)
    friction = (
        MATERIALS[material]["friction"]
        if friction is None
        else bounded("friction", friction, 0.0, MAX_FRICTION, low_open=True)
    )
    try:
        entry = desc.hole_entry if hole_entry is None else np.asarray(hole_entry, float)
    except (TypeError, ValueError, OverflowError):
        entry = np.empty(0)
    if entry.shape != (3,) or not np.all(np.abs(entry) <= MAX_POSITION):
        raise ValueError(
            f"hole_entry: expected 3 finite coordinates within {MAX_POSITION:g} m, "
            f"got {hole_entry!r}"
        )
    return depth, material, peg_diameter, clearance, friction, entry


def check_hole_offset(hole_offset: ArrayLike) -> tuple[float, float]:
    """Return the lateral hole offset ``(dx, dy)`` (m), each finite and ``<= MAX_HOLE_OFFSET``.

    Raises
    ------
    ValueError
        Naming ``hole_offset``: not two finite numbers, or a component beyond the bound.

    Examples
    --------
    >>> from sim.insertion.env_arguments import check_hole_offset
    >>> check_hole_offset([0.001, 0.0])
    (0.001, 0.0)
    """
    try:
        v = np.asarray(hole_offset, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        v = np.empty(0)
    if v.shape != (2,) or not np.all(np.isfinite(v)):
        raise ValueError(
            f"hole_offset: expected 2 finite numbers (dx, dy) in m, got {hole_offset!r}"
        )
    if np.any(np.abs(v) > MAX_HOLE_OFFSET):
        raise ValueError(
            f"hole_offset: expected |dx|, |dy| <= {MAX_HOLE_OFFSET:g} m, got {v.tolist()}"
        )
    return float(v[0]), float(v[1])


def check_control_rate(default: float, control_rate: float | None) -> tuple[float, int]:
    """Validate the control rate (a divisor of 1000 Hz, period at most MAX_CONTROL_DT).

    Parameters
    ----------
    default : float
        The robot's control rate (Hz), used when ``control_rate`` is None.
    control_rate : float or None
        The argument (Hz).

    Returns
    -------
    rate : float
        Hz.
    n_sub : int
        Physics steps per control period.

    Examples
    --------
    >>> from sim.insertion.env_arguments import check_control_rate
    >>> check_control_rate(1000.0, None), check_control_rate(1000.0, 50.0)
    ((1000.0, 1), (50.0, 20))
    >>> check_control_rate(1000.0, 300.0)
    Traceback (most recent call last):
        ...
    ValueError: control_rate: expected a divisor of 1000 Hz ...
    """
    rate = default if control_rate is None else check_positive("control_rate", control_rate)
    if not (1.0 / MAX_CONTROL_DT <= rate <= 1.0 / PHYSICS_DT):
        raise ValueError(
            f"control_rate: expected {1.0 / MAX_CONTROL_DT:g} to {1.0 / PHYSICS_DT:g} Hz "
            f"(control period at most {MAX_CONTROL_DT:g} s), got {control_rate!r}"
        )
    n_sub = round(1.0 / (rate * PHYSICS_DT))
    if n_sub < 1 or abs(n_sub * rate * PHYSICS_DT - 1.0) > 1e-9:
        raise ValueError(
            f"control_rate: expected a divisor of 1000 Hz (physics at 1 ms), got {rate!r}"
        )
    return float(rate), int(n_sub)


def insertion_safety_limits(
    desc: RobotDescription,
    entry: NDArray[np.float64],
    depth: float,
    workspace_margin: float,
    max_force: float,
    max_torque: float,
) -> SafetyLimits:
    """Return the protective-stop limits of an insertion (bounds checked, see the module).

    Parameters
    ----------
    desc : sim.robots.arms.RobotDescription
        The robot: joint limits, speed limits and names.
    entry : ndarray of shape (3,)
        The hole's entry-plane centre (m), where the robot believes it is.
    depth : float
        Hole depth (m).
    workspace_margin : float
        Half width of the workspace box around the hole (m), in (0, 1]; it reaches from
        5 mm below the hole's bottom to 0.35 m above the entry.
    max_force, max_torque : float
        Thresholds on the filtered wrench magnitude (N, N·m), up to ``MAX_FORCE``,
        ``MAX_TORQUE``.

    Returns
    -------
    sim.faults.SafetyLimits
    """
    margin = bounded("workspace_margin", workspace_margin, 0.0, 1.0, low_open=True)
    bottom_z = entry[2] - depth
    return SafetyLimits(
        max_force=bounded("max_force", max_force, 0.0, MAX_FORCE, low_open=True),
        max_torque=bounded("max_torque", max_torque, 0.0, MAX_TORQUE, low_open=True),
        joint_lower=desc.lower.copy(),
        joint_upper=desc.upper.copy(),
        max_joint_speed=desc.max_speed.copy(),
        workspace_lower=np.array([entry[0] - margin, entry[1] - margin, bottom_z - 0.005]),
        workspace_upper=np.array([entry[0] + margin, entry[1] + margin, entry[2] + 0.35]),
        joint_names=list(desc.joint_names),
    )
