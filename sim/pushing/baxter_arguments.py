"""The Baxter pushing env's constructor arguments: bounds, checks, and the clock.

Bounds (:func:`check_baxter_args`): ``control_dt`` is a whole multiple of the 1 ms physics
step, at most :data:`sim.pushing.bounds.MAX_CONTROL_DT` (:func:`check_clock`); the scalar
arguments lie in :data:`ARG_RANGES`, the names are str (``TypeError`` otherwise),
``with_box`` a bool, ``safety`` a :class:`~sim.faults.SafetyLimits` or None, ``seed`` a
non-negative int or None; each error names the argument.

The clock: ``model.opt.timestep`` must be the scene's physics step, positive and finite, at
construction (:func:`check_clock`, a ``ValueError`` naming ``model``) and stay it before
every tick (:class:`sim.pushing.baxter_env.BaxterPushingEnv`, a latched
:class:`~sim.faults.SimulationFault`), and every tick must advance ``data.time``.
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

from sim.faults import SimulationFault
from sim.pushing.bounds import check_choice, check_real, check_timestep

__all__ = ["ARG_RANGES", "check_baxter_args", "check_clock"]

#: Ranges of the constructor's scalar arguments: name -> (low, high, unit), inclusive.
#: ``misplacement`` up to 0.2 m (4 x the paper's 5 cm; the bound the env always had);
#: ``box_yaw`` a half turn; noises up to 10 N, 5 cm and 0.5 rad (25-50 x the defaults);
#: ``sensor_tau`` up to 1 s (and 0 or above ``control_dt / pi``, :mod:`sim.pushing.
#: baxter_wrench`).
ARG_RANGES: dict[str, tuple[float, float, str]] = {
    "misplacement": (-0.2, 0.2, "m"),
    "box_yaw": (-math.pi, math.pi, "rad"),
    "wrench_noise": (0.0, 10.0, "N"),
    "sensor_tau": (0.0, 1.0, "s"),
    "placement_noise": (0.0, 0.05, "m"),
    "yaw_noise": (0.0, 0.5, "rad"),
}


def check_baxter_args(
    misplacement: Any,
    box_yaw: Any,
    wrench_source: Any,
    compensation: Any,
    wrench_noise: Any,
    sensor_tau: Any,
    placement_noise: Any,
    yaw_noise: Any,
) -> tuple[float, float, float, float, float, float]:
    """Check the constructor's scalar and name arguments (ranges: :data:`ARG_RANGES`).

    Returns
    -------
    misplacement, box_yaw, wrench_noise, sensor_tau, placement_noise, yaw_noise : float

    Raises
    ------
    TypeError, ValueError
        Naming the first invalid argument and what was expected.
    """
    out = tuple(
        check_real(v, name, *ARG_RANGES[name][:2], unit=ARG_RANGES[name][2])
        for name, v in (
            ("misplacement", misplacement),
            ("box_yaw", box_yaw),
            ("wrench_noise", wrench_noise),
            ("sensor_tau", sensor_tau),
            ("placement_noise", placement_noise),
            ("yaw_noise", yaw_noise),
        )
    )
    check_choice("wrench_source", wrench_source, ("joint_torque", "wrist_sensor"))
    check_choice("compensation", compensation, ("gravity", "dynamics"))
    if compensation == "dynamics" and wrench_source != "joint_torque":
        raise ValueError(
            "compensation: 'dynamics' applies to wrench_source='joint_torque'; the wrist "
            "sensor removes the tool's static weight only"
        )
    return out  # type: ignore[return-value]


def check_clock(model: mujoco.MjModel, control_dt: float) -> tuple[float, int]:
    """Return the scene's physics step (s) and the physics steps per control tick.

    Parameters
    ----------
    model : mujoco.MjModel
        The scene, as loaded.
    control_dt : float
        The control period (s), already checked positive and at most ``MAX_CONTROL_DT``.

    Returns
    -------
    timestep : float
        ``model.opt.timestep`` (s).
    n_sub : int
        Physics steps per control tick.

    Raises
    ------
    ValueError
        Naming ``model`` (a timestep that is not positive and finite) or ``control_dt`` (not
        a whole multiple of the physics step).

    Examples
    --------
    >>> from sim.pushing.baxter_arguments import check_clock
    >>> from sim.pushing.series_elastic import load_scene
    >>> check_clock(load_scene(None), 0.001)
    (0.001, 1)
    """
    try:
        timestep = check_timestep(model)
    except SimulationFault as exc:
        raise ValueError(f"model: {exc.reason}") from None
    n_sub = control_dt / timestep
    if not (np.isfinite(n_sub) and n_sub >= 1 - 1e-9 and abs(n_sub - round(n_sub)) < 1e-6):
        raise ValueError(
            f"control_dt: expected a positive multiple of the physics step "
            f"{model.opt.timestep} s, got {control_dt}"
        )
    return timestep, round(n_sub)
