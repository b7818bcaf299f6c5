"""The planar pushing env's constructor arguments: bounds, checks, sources, and the fixed clock.

Bounds (:func:`check_planar_args`): ``control_dt`` is at most
:data:`sim.pushing.bounds.MAX_CONTROL_DT`, ``substeps`` at most
:data:`~sim.pushing.bounds.MAX_SUBSTEPS`, the physics step ``control_dt / substeps`` at most
:data:`~sim.pushing.bounds.MAX_PHYSICS_DT`; the other scalars lie in :data:`ARG_RANGES`
(``wrist_stiffness`` up to :data:`MAX_WRIST_STIFFNESS` and integrable by the physics step,
:data:`MAX_WRIST_OMEGA_H`), ``seed`` is a non-negative int, ``arm`` a
:class:`~sim.pushing.planar_arm.PlanarArm`, ``q_home`` within its joint limits
(:func:`check_home_and_limits`); each error (``TypeError`` or ``ValueError``) names the argument.

The clock (:class:`PlanarClock`, a base class of
:class:`sim.pushing.planar_env.PlanarPushingEnv`): ``control_dt`` and ``substeps`` (the
physics timestep ``control_dt / substeps``) are read-only after construction (an assignment
is an ``AttributeError`` naming them).

Where each physical value comes from (issue 19, item 3)
-------------------------------------------------------
:data:`VALUE_SOURCES` lists every friction, spring and noise value of the defaults with its
source, or "assumption"; :data:`SWEEP_RANGES` gives, for each assumption, the range a
sensitivity study should vary it over (``PlanarPushingEnv(**{name: value})``):

======================  ==================  ==================================================
value                   default             source / sweep
======================  ==================  ==================================================
``box_mass``            5 kg                Girgin and Ugur, §III-A
``box_side``            0.08 m              Girgin and Ugur, §III-A (8 x 8 cm footprint)
``mu_table``            0.3                 handbook range of wood or cardboard on wood,
                                            0.25-0.5 (Engineering ToolBox, as
                                            :mod:`sim.pushing.series_elastic`); the table and
                                            box materials are not stated: sweep 0.25-0.5
``mu_contact``          0.5                 assumption (gripper on box, materials not
                                            stated): sweep 0.3-0.8
``wrist_stiffness``     3 kN/m, 30 N·m/rad  assumption standing for Baxter's series-elastic
                                            compliance (no published joint stiffness, see
                                            ``models/README_baxter.md``): sweep 1e3-1e4 N/m
                                            and 10-100 N·m/rad together (x 1/3 ... x 3.3)
wrist damping ratio     0.7                 assumption (a well-damped spring)
``gripper_mass``        0.5 kg              assumption: sweep 0.25-1.0 kg
``gripper_inertia``     2e-3 kg·m²          assumption: sweep 1e-3 to 4e-3 kg·m²
``placement_noise``     2 mm                assumption (Girgin and Ugur only call the
                                            default box's initial position "slightly
                                            different"): sweep 0-5 mm
``yaw_noise``           0.01 rad            assumption: sweep 0-0.03 rad
``wrench_noise``        0.2 N               assumption (the paper notes "noise in force
                                            readings" without a size): sweep 0-1 N
``sensor_tau``          5 ms                assumption: sweep 0-20 ms
``servo_gain``          200 1/s             assumption (a stiff position-controlled arm):
                                            sweep 50-400 1/s
======================  ==================  ==================================================
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm.checks import check_int
from sim.faults import SafetyLimits
from sim.pushing.bounds import (
    MAX_CONTROL_DT,
    MAX_JOINT_TARGET,
    MAX_PHYSICS_DT,
    MAX_SUBSTEPS,
    check_choice,
    check_period,
    check_real,
    joint_targets3,
)
from sim.pushing.planar_arm import PlanarArm
from sim.pushing.planar_path import default_push_path

__all__ = [
    "ARG_RANGES",
    "MAX_WRIST_OMEGA_H",
    "MAX_WRIST_STIFFNESS",
    "SWEEP_RANGES",
    "VALUE_SOURCES",
    "PlanarClock",
    "check_home_and_limits",
    "check_planar_args",
]

#: Each friction, spring, noise and body value of the defaults: where it comes from.
VALUE_SOURCES: dict[str, str] = {
    "box_mass": "Girgin and Ugur, §III-A: a 5 kg box",
    "box_side": "Girgin and Ugur, §III-A: 8 x 8 cm footprint",
    "mu_table": "handbook range wood/cardboard on wood 0.25-0.5 (Engineering ToolBox)",
    "mu_contact": "assumption",
    "wrist_stiffness": "assumption (Baxter's series-elastic stiffness is not published)",
    "gripper_mass": "assumption",
    "gripper_inertia": "assumption",
    "placement_noise": "assumption",
    "yaw_noise": "assumption",
    "wrench_noise": "assumption",
    "sensor_tau": "assumption",
    "servo_gain": "assumption",
}
#: The range to sweep each value over that has no single source: name -> (low, high), in the
#: argument's units (``wrist_stiffness``: pairs (N/m, N·m/rad), swept together).
SWEEP_RANGES: dict[str, tuple] = {
    "mu_table": (0.25, 0.5),
    "mu_contact": (0.3, 0.8),
    "wrist_stiffness": ((1.0e3, 10.0), (1.0e4, 100.0)),
    "gripper_mass": (0.25, 1.0),
    "gripper_inertia": (1.0e-3, 4.0e-3),
    "placement_noise": (0.0, 0.005),
    "yaw_noise": (0.0, 0.03),
    "wrench_noise": (0.0, 1.0),
    "sensor_tau": (0.0, 0.02),
    "servo_gain": (50.0, 400.0),
}
#: Ranges of the planar env's scalar arguments: name -> (low, high, low_open, unit); the
#: high end is inclusive. Physical limits of a table-top push, 6 to 50 x the defaults:
#: ``misplacement`` up to 0.2 m (4 x the paper's 5 cm), noises up to 10 N, 5 cm, 0.5 rad;
#: a box of 10 g to 100 kg and 1 to 50 cm; friction up to 10; the gripper 5 mm to 0.3 m,
#: 1 g to 100 kg, 1e-7 to 10 kg·m² (pymunk refuses a body without mass or moment: a box of
#: 1e-300 m failed with an AssertionError); a servo gain up to 1e4 1/s; protective-stop
#: thresholds up to 10 kN, a full turn, 0.1 m and 100 m/s.
ARG_RANGES: dict[str, tuple[float, float, bool, str]] = {
    "misplacement": (-0.2, 0.2, False, "m"),
    "box_yaw": (-math.pi, math.pi, False, "rad"),
    "placement_noise": (0.0, 0.05, False, "m"),
    "yaw_noise": (0.0, 0.5, False, "rad"),
    "wrench_noise": (0.0, 10.0, False, "N"),
    "sensor_tau": (0.0, 1.0, False, "s"),
    "box_mass": (0.01, 100.0, False, "kg"),
    "box_side": (0.01, 0.5, False, "m"),
    "mu_table": (0.0, 10.0, False, ""),
    "mu_contact": (0.0, 10.0, False, ""),
    "gripper_width": (0.005, 0.3, False, "m"),
    "gripper_depth": (0.005, 0.3, False, "m"),
    "servo_gain": (0.0, 1.0e4, True, "1/s"),
    "max_force": (0.0, 1.0e4, True, "N"),
    "max_tracking_error": (0.0, 2.0 * math.pi, True, "rad"),
    "max_penetration": (0.0, 0.1, True, "m"),
    "max_box_speed": (0.0, 100.0, True, "m/s"),
    "gripper_mass": (1e-3, 100.0, False, "kg"),
    "gripper_inertia": (1e-7, 10.0, False, "kg m^2"),
}
#: Largest wrist stiffness: translational (N/m) and rotational (N·m/rad), 300 x the defaults.
MAX_WRIST_STIFFNESS = (1.0e6, 1.0e4)
#: Largest ``omega h`` of the wrist spring, ``omega = sqrt(k / m)`` (``sqrt(k_rot / I)``) and
#: ``h = control_dt / substeps``: pymunk integrates the damped spring (damping ratio 0.7)
#: explicitly, and measured on the taught push it was stable up to 1.0 and blew up at 1.41
#: (k = 1e6 N/m, 0.5 kg, 1 ms) and 1.73 (I = 1e-5 kg·m²); the defaults are at 0.08 and 0.12.
MAX_WRIST_OMEGA_H = 1.0


def check_planar_args(**kw: Any) -> dict[str, Any]:
    """Check the planar env's constructor arguments (ranges: :data:`ARG_RANGES`).

    Returns
    -------
    dict
        The scalars as floats, ``substeps`` and ``iterations`` as ints, ``wrist_stiffness``
        as a tuple of two floats or None.

    Raises
    ------
    TypeError, ValueError
        Naming the first invalid argument and what was expected.
    """
    out: dict[str, Any] = {
        name: check_real(kw[name], name, lo, hi, low_open=lo_open, unit=unit)
        for name, (lo, hi, lo_open, unit) in ARG_RANGES.items()
    }
    wrist_stiffness = kw["wrist_stiffness"]
    if wrist_stiffness is not None:
        what = (
            "wrist_stiffness: expected (N/m, N·m/rad), two positive finite numbers up to "
            f"{MAX_WRIST_STIFFNESS}, or None for a rigid gripper, got {wrist_stiffness!r}"
        )
        if isinstance(wrist_stiffness, str | bytes) or np.ndim(wrist_stiffness) != 1:
            raise ValueError(what)
        if len(wrist_stiffness) != 2:
            raise ValueError(what)
        try:
            ws = tuple(
                check_real(v, "wrist_stiffness", 0.0, hi, low_open=True)
                for v, hi in zip(wrist_stiffness, MAX_WRIST_STIFFNESS, strict=True)
            )
        except ValueError:
            raise ValueError(what) from None
        wrist_stiffness = ws
    out["wrist_stiffness"] = wrist_stiffness
    out["support"] = check_choice("support", kw["support"], ("points", "center"))
    out["substeps"] = check_int(kw["substeps"], "substeps", low=1, high=MAX_SUBSTEPS)
    out["iterations"] = check_int(kw["iterations"], "iterations", low=1, high=1000)
    out["control_dt"] = check_period("control_dt", kw["control_dt"], MAX_CONTROL_DT)
    check_period("sensor_tau", kw["sensor_tau"], 1.0, allow_zero=True)
    h = out["control_dt"] / out["substeps"]
    if h > MAX_PHYSICS_DT:
        raise ValueError(
            f"substeps: control_dt / substeps = {h:g} s exceeds the longest physics step "
            f"{MAX_PHYSICS_DT:g} s; use at least {math.ceil(kw['control_dt'] / MAX_PHYSICS_DT)}"
        )
    if wrist_stiffness is not None:
        for k, inertia, what in (
            (wrist_stiffness[0], out["gripper_mass"], "gripper_mass"),
            (wrist_stiffness[1], out["gripper_inertia"], "gripper_inertia"),
        ):
            wh = math.sqrt(k / inertia) * h
            if wh > MAX_WRIST_OMEGA_H:
                raise ValueError(
                    f"wrist_stiffness: the wrist spring {k:g} on {what} {inertia:g} has omega h "
                    f"= {wh:.3g} at the physics step {h:g} s, above {MAX_WRIST_OMEGA_H:g} (the "
                    "step cannot integrate it stably); lower the stiffness, raise the mass or "
                    "the substeps"
                )
    return out


def check_home_and_limits(
    arm: PlanarArm, q_home: ArrayLike | None, max_force: float, joint_names: tuple[str, ...]
) -> tuple[NDArray[np.float64], SafetyLimits]:
    """Return the start joints ``q_home`` (3,) and the protective-stop limits of the arm.

    Parameters
    ----------
    arm : PlanarArm
        The arm (joint limits); ``q_home=None`` is the first sample of its taught push
        (:func:`sim.pushing.planar_path.default_push_path`).
    q_home : array-like of shape (3,) or None
        Joint angles (rad), finite and within the joint limits.
    max_force : float
        Protective-stop threshold on the contact force (N), checked.
    joint_names : tuple of str
        The joints' names (for the limits' messages).

    Returns
    -------
    q_home : ndarray of shape (3,)
    safety : sim.faults.SafetyLimits

    Raises
    ------
    ValueError
        Naming ``q_home``.
    """
    if q_home is None:
        q_home = default_push_path(arm=arm).q[0]
    q_home = np.array(joint_targets3(q_home, "q_home", MAX_JOINT_TARGET, "joint angles (rad)"))
    safety = SafetyLimits(
        max_force=max_force,
        joint_lower=np.array(arm.joint_lower),
        joint_upper=np.array(arm.joint_upper),
        joint_names=list(joint_names),
    )
    reason = safety.violation(q=q_home)
    if reason is not None:
        raise ValueError(f"q_home: {reason}")
    return q_home, safety


class PlanarClock:
    """The planar env's clock, fixed at construction: ``control_dt`` and ``substeps`` read-only.

    The environment sets ``_dt`` (s) and ``_substeps`` in its constructor; an assignment to
    either property is an ``AttributeError`` naming it (the sensor filter, the taught paths
    and the limits are computed for them).
    """

    _dt: float
    _substeps: int

    @property
    def control_dt(self) -> float:
        """Control period (s), fixed at construction (the physics timestep is ``/ substeps``)."""
        return self._dt

    @control_dt.setter
    def control_dt(self, value: Any) -> None:
        raise AttributeError(
            f"control_dt: the control period and physics timestep are fixed at construction "
            f"({self._dt:g} s; the sensor filter, the taught paths and the limits are computed "
            f"for it), got an assignment of {value!r}; build PlanarPushingEnv(control_dt=...)"
        )

    @property
    def substeps(self) -> int:
        """Physics steps per control tick, fixed at construction."""
        return self._substeps

    @substeps.setter
    def substeps(self, value: Any) -> None:
        raise AttributeError(
            f"substeps: fixed at construction ({self._substeps}; the physics timestep is "
            f"control_dt / substeps), got an assignment of {value!r}; build "
            "PlanarPushingEnv(substeps=...)"
        )
