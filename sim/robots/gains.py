"""Gains that follow from the robot, not from its name.

**The admittance law** (:class:`asm.admittance.AdmittanceAdapter`, the Cartesian coupling of
Kramberger et al. 2016) is a spring ``K`` and a damper ``D`` per axis, run at the robot's
control period ``T``. One rule gives every robot its gains:

- ``K`` = :data:`STIFFNESS` N/m and :data:`ROT_STIFFNESS` N·m/rad, the compliance the
  LWR-4's insertion was built with: soft enough that the offset slides the peg through the
  clearance, stiff in rotation because a tilt of clearance / engagement (1.5 mrad) wedges it.
- ``D = max(K τ₀, m T k_c / 2)``: a time constant of at least ``τ₀`` = :data:`TIME_CONSTANT`,
  and a damper above the sampled loop's stability bound. Against a contact of stiffness
  ``k_c`` the discrete admittance ``x⁺ = x + (T / D)(F − K x)`` with ``F = −k_c x`` is stable
  only for ``T (k_c + K) / D < 2``, the bound Colgate and Schenkel (1997, *J. Robotic
  Systems* 14(1):37–47) give for the passivity of a sampled virtual spring, ``b > K T / 2``.
  ``k_c`` = :data:`CONTACT_STIFFNESS` (the peg against the bore, an assumption), ``m`` =
  :data:`MARGIN`. The contact stiffness alone is used, not its series with the servo's
  Cartesian stiffness (reported by :func:`cartesian_report`): the series is softer, so the
  bound errs on the stable side.
- The rotational damper has the translational time constant: ``D_rot = K_rot D / K``.

At 1 kHz the time constant decides (LWR-4: D = 600 N·s/m); at the UR5's 50 Hz the bound
does (D = 1500 N·s/m). Both are the gains the experiments used. The UR5's rotational damper
is an override (40 instead of the rule's 50), kept with its reason in the description.

**The phase-stopping scale** ``α_s`` (:data:`asm.phase.ALPHA_S_DEFAULT`) is the same for
every robot: the phase rate ``1 / (1 + α_s |e|²)`` lies in (0, 1] for every ``α_s ≥ 0``, so
no value destabilises the loop at any rate; it sets only how strongly a force error slows
the phase.

:func:`cartesian_report` computes, at the pre-insertion pose over the hole, the Cartesian
stiffness the joint servo gives at the tool, ``K_x = (J K_q⁻¹ Jᵀ)⁻¹``, and the effective
mass ``Λ = (J M⁻¹ Jᵀ)⁻¹`` (Khatib 1987, *IEEE J. Robotics and Automation* 3(1):43–53).
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from asm.phase import ALPHA_S_DEFAULT
from sim.robots.arms import RobotDescription, get_robot, preinsertion_configuration

__all__ = [
    "CONTACT_STIFFNESS",
    "LATERAL_INTEGRAL_GAIN",
    "MARGIN",
    "ROT_STIFFNESS",
    "STIFFNESS",
    "TIME_CONSTANT",
    "admittance_gains",
    "cartesian_report",
]

#: admittance spring (N/m)
STIFFNESS = 3000.0
#: admittance rotational spring (N·m/rad)
ROT_STIFFNESS = 100.0
#: the shortest admittance time constant D / K (s)
TIME_CONSTANT = 0.2
#: stiffness of the peg against the bore (N/m), an assumption
CONTACT_STIFFNESS = 1.0e5
#: factor over the sampled loop's stability bound
MARGIN = 1.5
#: integral gain across the bore (world x, y), m/(N·s) (see sim.insertion.runs)
LATERAL_INTEGRAL_GAIN = 1e-3

_KEYS = ("stiffness", "damping", "rot_stiffness", "rot_damping")


def admittance_gains(robot: str | RobotDescription) -> dict[str, Any]:
    """Return the admittance gains of a robot by the rule, with the description's overrides.

    Parameters
    ----------
    robot : str or RobotDescription

    Returns
    -------
    dict
        ``stiffness`` (N/m), ``damping`` (N·s/m), ``rot_stiffness`` (N·m/rad),
        ``rot_damping`` (N·m·s/rad), ``integral_gain`` (m/(N·s), x y z), ``alpha_s``
        (1/N²), ``rule`` (the gains the rule gives) and ``overrides`` (the description's,
        with their ``reason``).

    Examples
    --------
    >>> from sim.robots.gains import admittance_gains
    >>> lwr, ur5 = admittance_gains("lwr4"), admittance_gains("ur5")
    >>> print(lwr["damping"], lwr["rot_damping"], ur5["damping"], ur5["rot_damping"])
    600.0 20.0 1500.0 40.0
    >>> ur5["rule"]["rot_damping"], ur5["overrides"]["rot_damping"]
    (50.0, 40.0)
    """
    desc = get_robot(robot)
    period = 1.0 / float(desc.control_rate)
    damping = max(STIFFNESS * TIME_CONSTANT, MARGIN * period * CONTACT_STIFFNESS / 2.0)
    rule = {
        "stiffness": STIFFNESS,
        "damping": float(damping),
        "rot_stiffness": ROT_STIFFNESS,
        "rot_damping": float(ROT_STIFFNESS * damping / STIFFNESS),
    }
    over = dict(desc.admittance or {})
    bad = sorted(set(over) - set(_KEYS) - {"reason"})
    if bad:
        raise ValueError(f"admittance: unknown gain {bad[0]!r}; expected keys of {_KEYS}")
    gains = {k: float(over.get(k, rule[k])) for k in _KEYS}
    for k, v in gains.items():
        if not np.isfinite(v) or v <= 0:
            raise ValueError(f"admittance: {k} must be positive and finite, got {v!r}")
    return {
        **gains,
        "integral_gain": (LATERAL_INTEGRAL_GAIN, LATERAL_INTEGRAL_GAIN, 0.0),
        "alpha_s": ALPHA_S_DEFAULT,
        "rule": rule,
        "overrides": over,
    }


def cartesian_report(robot: str | RobotDescription) -> dict[str, Any]:
    """Compute the servo's Cartesian stiffness and the effective mass at the tool over the hole.

    Parameters
    ----------
    robot : str or RobotDescription

    Returns
    -------
    dict
        ``stiffness_N_per_m`` (x, y, z of ``K_x``), ``rot_stiffness_Nm_per_rad``,
        ``effective_mass_kg`` (x, y, z of ``Λ``), ``effective_inertia_kgm2``, the
        ``series_stiffness_N_per_m`` of servo and contact along z, and the loop's stability
        bound on the damper with that series stiffness, ``damping_bound_series_Nsm``.

    Examples
    --------
    >>> from sim.robots.gains import cartesian_report
    >>> rep = cartesian_report("lwr4")
    >>> print(rep["stiffness_N_per_m"][2] > 1e4, 1.0 < rep["effective_mass_kg"][2] < 20.0)
    True True
    """
    from sim.robots.arms import _kin_model

    desc = get_robot(robot)
    m = _kin_model(desc)
    n = desc.n_joints
    d = mujoco.MjData(m)
    d.qpos[:n] = preinsertion_configuration(desc)
    mujoco.mj_forward(m, d)
    jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, jp, jr, m.site("tcp").id)
    jac = np.vstack([jp, jr])[:, :n]
    kq = desc.joint_servo()[0]
    compliance = jac @ np.diag(1.0 / kq) @ jac.T
    axis = 1.0 / np.diag(compliance)  # force along one axis, the others free
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    lam = np.linalg.inv(jac @ np.linalg.inv(full[:n, :n]) @ jac.T)
    kz = float(axis[2])
    series = 1.0 / (1.0 / CONTACT_STIFFNESS + 1.0 / kz)
    return {
        "stiffness_N_per_m": [float(v) for v in axis[:3]],
        "rot_stiffness_Nm_per_rad": [float(v) for v in axis[3:]],
        "effective_mass_kg": [float(v) for v in np.diag(lam)[:3]],
        "effective_inertia_kgm2": [float(v) for v in np.diag(lam)[3:]],
        "series_stiffness_N_per_m": series,
        "damping_bound_series_Nsm": MARGIN * series / (2.0 * float(desc.control_rate)),
    }
