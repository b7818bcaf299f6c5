"""Variance-aware force coupling on the pushing task (Girgin and Ugur, eq. 5).

``zeta = K1 J^T K2 (F - F_des)`` with gains that follow the HMM-GMR's predicted standard
deviation (:class:`asm.coupling.ForceCoupling`, options ``variance_scaling`` and
``deadband_k``). :func:`sim.pushing.demonstrator.execute_push` calls ``profile(s)`` and then
``coupling(J, F, F_des)`` in each tick; :class:`SigmaTap` sits between them, remembers the
progress of the last ``profile`` call and hands ``sigma(s)`` to the coupling, so the loop
needs no change.

:func:`run_pushing_variance` builds one skill per seed (:func:`build_pushing_skill`, seed
``seed``), calibrates K1 unless given (:func:`sim.pushing.experiment.calibrated_gain`), pushes the
default and the misplaced box with each variant of :data:`VARIANTS` (plus ``"none"``, no
coupling) in an environment seeded ``100 + seed``; ``"mahalanobis"`` passes the
GMR's conditional covariance (``profile.cov(s)``) instead of the standard deviations.
``sigma_ref`` is, per channel, the mean predicted standard deviation over the push (as in
:mod:`sim.insertion.variance`). ``K1``, ``K2`` and ``mapping`` select the coupling every variant
shares (default: Girgin and Ugur's ``J^T``, K2 = 1, K1 calibrated); on Baxter also the
documented departure of :mod:`sim.pushing.experiment`, the damped pseudo-inverse on Fx
alone (``K1=1.84, K2=(1, 0, 0), mapping="damped_pinv"``).

Measured on Baxter (MuJoCo), seeds 0-9, one push per seed, condition and variant; final box
position error (cm), mean [95 % Student-t interval over seeds]; slips / stops of 10
(``run_pushing_variance(10, env="baxter", n_jobs=1)``, about 20-90 s per seed on 2 loaded
cores; ``sim.variance_study.summarize_variance`` for the intervals):

Girgin and Ugur's ``J^T``, K1 calibrated per seed (0.65-0.76), K2 = 1:

===========  ===================  ======================  =====
variant      default (cm)         misplaced (cm)          stops
===========  ===================  ======================  =====
none         0.31 [0.20, 0.42]    6.52 [5.46, 7.57]       0
constant     0.57 [0.37, 0.78]    10.27 [9.64, 10.89]     10
inverse      0.44 [0.29, 0.60]    9.15 [8.37, 9.93]       10
dead-band    0.39 [0.24, 0.55]    10.72 [10.15, 11.28]    10
Mahalanobis  0.42 [0.26, 0.58]    10.46 [9.84, 11.07]     10
===========  ===================  ======================  =====

The damped pseudo-inverse on Fx alone, K1 = 1.84 (``K1=1.84, K2=(1, 0, 0),
mapping="damped_pinv"``; "none" is the same runs as above):

===========  ===================  ======================  =====
variant      default (cm)         misplaced (cm)          stops
===========  ===================  ======================  =====
constant     0.60 [0.11, 1.10]    3.76 [2.61, 4.92]       0
inverse      0.31 [0.21, 0.40]    6.15 [5.10, 7.20]       0
dead-band    0.31 [0.19, 0.43]    4.62 [3.33, 5.91]       0
Mahalanobis  0.30 [0.21, 0.39]    3.89 [2.58, 5.20]       0
===========  ===================  ======================  =====

No slips anywhere. With Girgin and Ugur's ``J^T`` every coupled variant ends the misplaced
push in a protective stop (10/10) and worse than no coupling (the 7-DoF arm's ``J J^T`` of a
table-plane error lifts or tilts the gripper, :mod:`sim.pushing.experiment`); the inverse
scaling is the least bad (paired misplaced difference to constant gains -1.12 cm [-1.38,
-0.86]) because it weakens the gain where sigma is large, at the contact onset. With the
damped pseudo-inverse on Fx constant gains cut the misplaced error by 42 % (no stops); the
Mahalanobis dead-band matches them (+0.13 cm [-0.14, 0.40]) and the per-channel dead-band
and the inverse scaling lose part or most of the benefit (+0.86 cm [0.54, 1.18], +2.39 cm
[2.10, 2.67]); in the default condition the three variance-aware variants keep the
uncoupled 0.3 cm where constant gains reach 0.60 cm on average (two of ten pushes end 1.8-2.0
cm off; paired -0.30 cm [-0.74, 0.14], not resolved).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["DEADBAND_K", "VARIANTS", "SigmaTap", "run_pushing_variance"]

#: Coupling variants: none, constant gains (eq. 5), inverse-variance scaling, k-sigma dead-band
#: per channel, and the Mahalanobis dead-band with the HMM-GMR's full covariance.
VARIANTS = ("none", "constant", "inverse", "deadband", "mahalanobis")

#: Width of the dead-band in standard deviations.
DEADBAND_K = 1.0

#: Misplacement of the box in the misplaced condition (m), as in Table I.
MISPLACEMENT = 0.05


class SigmaTap:
    """A profile and a coupling for :func:`execute_push` that pass ``sigma(s)`` along.

    Parameters
    ----------
    profile : callable
        ``F_des(s)`` (the sensory model's profile).
    std : callable
        ``sigma(s)``: its predicted standard deviation, shape (m,) (N, N·m).
    coupling : ForceCoupling
        With ``variance_scaling`` and/or ``deadband_k``.
    """

    def __init__(self, profile: Callable, std: Callable, coupling: Any) -> None:
        self._profile = profile
        self._std = std
        self._coupling = coupling
        self.s = 0.0

    def profile(self, s: float) -> NDArray[np.float64]:
        """Return ``F_des(s)`` and remember ``s``."""
        self.s = s
        return self._profile(s)

    def coupling(self, J: Any, F: Any, F_des: Any) -> NDArray[np.float64]:
        """Return the coupling term with ``sigma`` at the last profile's progress."""
        return self._coupling(J, F, F_des, sigma=self._std(self.s))


def _one_push(
    skill: Any,
    env: str,
    K1: float,
    variant: str,
    misplaced: bool,
    seed: int,
    coupling: tuple = (1.0, "transpose"),
) -> dict:
    from asm.coupling import ForceCoupling
    from sim.pushing.demonstrator import execute_push, make_env
    from sim.pushing.tables import run_metrics

    prof = skill.profile()
    n_rows = 3 if env == "planar" else 6
    ch = None if len(skill.channel_index) == n_rows else skill.channel_index
    e = make_env(env, misplacement=MISPLACEMENT if misplaced else 0.0, seed=100 + seed)
    kw: dict[str, Any] = {}
    if variant == "none":
        res = execute_push(e, skill.dmp)
    else:
        std = prof.std
        ref = np.maximum(np.asarray(std(np.linspace(0.0, 1.0, 201))).mean(axis=0), 1e-6)
        if variant == "inverse":
            kw = {"variance_scaling": "inverse", "sigma_ref": ref}
        elif variant in ("deadband", "mahalanobis"):
            kw = {"deadband_k": DEADBAND_K}
        K2, mapping = coupling
        cp = ForceCoupling(K1=K1, K2=K2, channels=ch, mapping=mapping, **kw)
        if kw:
            tap = SigmaTap(prof, prof.cov if variant == "mahalanobis" else std, cp)
            p_fn, c_fn = tap.profile, tap.coupling
        else:
            p_fn, c_fn = prof, cp
        res = execute_push(
            e, skill.dmp, profile=p_fn, coupling=c_fn, self_motion=skill.self_motion()
        )
    m = run_metrics(res, skill)
    return {
        "experiment": "pushing",
        "seed": int(seed),
        "variant": variant,
        "condition": "misplaced" if misplaced else "default",
        "K1": float(K1),
        "mapping": coupling[1],
        "final_pos_error_cm": 100 * m["final_pos_error_m"],
        "final_yaw_error_deg": float(np.degrees(m["final_yaw_error_rad"])),
        "slipped": bool(m["slipped"]),
        "stopped": bool(m["stop_reason"]),
    }


def _seed_pushes(
    env: str,
    seed: int,
    variants: Sequence[str],
    K1: Any = None,
    coupling: tuple = (1.0, "transpose"),
) -> list[dict]:
    from sim.pushing.demonstrator import build_pushing_skill
    from sim.pushing.experiment import calibrated_gain

    skill = build_pushing_skill(env, seed=int(seed))
    K1 = calibrated_gain(skill, env, mapping=coupling[1]) if K1 is None else K1
    return [
        _one_push(skill, env, K1, v, mis, int(seed), coupling)
        for mis in (False, True)
        for v in variants
    ]


def run_pushing_variance(
    seeds: int | Sequence[int] = 5,
    *,
    env: str = "planar",
    variants: Sequence[str] = VARIANTS,
    n_jobs: int = 1,
    K1: float | None = None,
    K2: float | Sequence[float] = 1.0,
    mapping: str = "transpose",
) -> list[dict[str, Any]]:
    """Push the default and the misplaced box with each coupling variant, one skill per seed.

    Parameters
    ----------
    seeds : int or sequence of int, default=5
        Number of seeds (0, 1, ...) or the seeds.
    env : {"planar", "baxter"}, default="planar"
    variants : sequence of str, default=VARIANTS
    n_jobs : int, default=1
        joblib workers (one task per seed).
    K1 : float, optional
        Coupling gain; default :func:`sim.pushing.experiment.calibrated_gain` of each seed's
        skill with ``mapping``.
    K2 : float or sequence of float, default=1.0
        Per kept channel (Fx, Fy, Mz), e.g. ``(1, 0, 0)`` for Fx alone.
    mapping : {"transpose", "damped_pinv"}, default="transpose"
        Girgin and Ugur's ``J^T`` or the damped pseudo-inverse (:class:`asm.coupling.
        ForceCoupling`; on Baxter the departure of :mod:`sim.pushing.experiment`).

    Returns
    -------
    list of dict
        One row per (seed, condition, variant): ``final_pos_error_cm``,
        ``final_yaw_error_deg``, ``slipped``, ``stopped``, ``K1`` (calibrated or given),
        ``mapping``.
    """
    seed_list = list(range(int(seeds))) if np.ndim(seeds) == 0 else [int(s) for s in seeds]
    if not seed_list:
        raise ValueError("seeds: expected at least one seed")
    if env not in ("planar", "baxter"):
        raise ValueError(f"env: expected 'planar' or 'baxter', got {env!r}")
    for v in variants:
        if v not in VARIANTS:
            raise ValueError(f"variants: expected values from {VARIANTS}, got {v!r}")
    from asm.coupling import ForceCoupling
    from sim.study import run_parallel

    K2v = float(K2) if np.ndim(K2) == 0 else tuple(float(v) for v in K2)
    ForceCoupling(K1=1.0 if K1 is None else K1, K2=K2v, mapping=mapping)  # names a bad one
    tasks = [(env, s, tuple(variants), K1, (K2v, mapping)) for s in seed_list]
    out = run_parallel(_seed_pushes, tasks, n_jobs, True, "pushing variance")
    return [row for rows in out for row in rows]
