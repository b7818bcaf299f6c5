"""Measures of the pushing observations (Girgin and Ugur, Figs. 3, 5, 6) on executions.

- :func:`slip_time`: when the box leaves the gripper ("the object slips away from the
  gripper", Girgin and Ugur, §III-F);
- :func:`onset_time`: when the measured force leaves the prediction (Fig. 3: "the actual
  force ... starts deviating from the predicted force");
- :func:`pushing_seed`: one seed of the default (planar) pushing experiment -- the skill,
  Table I's four conditions at the calibrated gain, the generalization of §III-G -- reduced
  to the numbers the table needs.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "ONSET_MIN_DURATION_S",
    "ONSET_N_STD",
    "SLIP_CONTACT_GAP_S",
    "SLIP_LATERAL_M",
    "onset_time",
    "pushing_seed",
    "slip_time",
]

#: contact absent for longer than this (s), after the first contact, is a slip
SLIP_CONTACT_GAP_S = 0.2
#: box centre farther than this (m) from the gripper's push line is a slip: half the box's
#: 8 cm side, i.e. the pushing face's centre has passed the box's edge and the gripper only
#: pushes a corner
SLIP_LATERAL_M = 0.04
#: the onset: |F - F_des| above this many predicted standard deviations ...
ONSET_N_STD = 2.0
#: ... for at least this long (s)
ONSET_MIN_DURATION_S = 0.1


def _first_run(flags: NDArray[np.bool_], n_min: int, start: int = 0) -> int | None:
    """Index of the first ``n_min`` consecutive True flags at or after ``start`` (or None)."""
    f = np.asarray(flags, bool)[start:]
    if n_min < 1 or f.size < n_min:
        return None
    c = np.concatenate([[0], np.cumsum(f)])
    full = np.flatnonzero(c[n_min:] - c[:-n_min] == n_min)
    return None if full.size == 0 else int(full[0]) + start


def slip_time(
    t: ArrayLike,
    box_path: ArrayLike,
    gripper_path: ArrayLike,
    contact: ArrayLike,
    *,
    push_end: float,
    gap_s: float = SLIP_CONTACT_GAP_S,
    lateral_m: float = SLIP_LATERAL_M,
) -> float | None:
    """Return when the box slips away from the gripper (s), or None.

    The box has slipped away at the earliest of

    (a) the start of a loss of contact lasting longer than ``gap_s`` (s), after the first
        contact and before ``push_end`` (the gripper is still pushing);
    (b) the first time the box centre lies farther than ``lateral_m`` (m) from the
        gripper's push line, the line through the pushing face's centre along its normal
        (``lateral = -sin(phi) dx + cos(phi) dy``, ``(dx, dy)`` box centre minus face
        centre, ``phi`` the face heading), after the first contact.

    A box never touched before ``push_end`` has slipped away at time 0 (the gripper misses
    it from the start).

    Parameters
    ----------
    t : array-like of shape (T,)
        Time of each sample (s), from the start of the push.
    box_path : array-like of shape (T, 3) or (T + 1, 3)
        Box ``(x, y, yaw)`` (m, rad); with one more row, the first (the reset) is dropped.
    gripper_path : array-like, same shape as ``box_path``
        Pushing-face centre and heading ``(x, y, phi)`` (m, rad).
    contact : array-like of bool, shape (T,) or (T + 1,)
        Gripper-box contact per sample (the reset row dropped likewise).
    push_end : float
        End of the push (s), the DMP's duration ``tau``.
    gap_s, lateral_m : float
        Thresholds of (a) and (b).

    Examples
    --------
    >>> import numpy as np
    >>> from sim.reproduce.pushing_measures import slip_time
    >>> t = np.linspace(0.0, 2.0, 201)
    >>> gripper = np.zeros((201, 3))  # the face at the origin, heading along x
    >>> box = np.column_stack([np.full(201, 0.05), np.where(t > 1.0, 0.06, 0.0), np.zeros(201)])
    >>> round(slip_time(t, box, gripper, np.ones(201, bool), push_end=2.0), 2)  # 6 cm off at 1 s
    1.01
    """
    t = np.asarray(t, float)
    n = t.size
    box = np.asarray(box_path, float)[-n:]
    grip = np.asarray(gripper_path, float)[-n:]
    c = np.asarray(contact, bool)[-n:]
    if box.shape != (n, 3) or grip.shape != (n, 3) or c.shape != (n,):
        raise ValueError(
            f"box_path, gripper_path, contact: expected {n} rows (of 3) like t, got "
            f"{box.shape}, {grip.shape}, {c.shape}"
        )
    if not (np.isfinite(push_end) and push_end > 0):
        raise ValueError(f"push_end: expected a positive time (s), got {push_end!r}")
    pushing = t <= push_end
    touched = np.flatnonzero(c & pushing)
    if touched.size == 0:
        return 0.0
    k0 = int(touched[0])
    times = []
    dt = float(np.median(np.diff(t))) if n > 1 else 1.0
    n_gap = int(np.floor(gap_s / dt)) + 1
    k = _first_run(~c & pushing, n_gap, start=k0)
    if k is not None:
        times.append(t[k])
    dx, dy = box[:, 0] - grip[:, 0], box[:, 1] - grip[:, 1]
    lateral = -np.sin(grip[:, 2]) * dx + np.cos(grip[:, 2]) * dy
    off = np.flatnonzero(np.abs(lateral[k0:]) > lateral_m)
    if off.size:
        times.append(t[k0 + int(off[0])])
    return float(min(times)) if times else None


def onset_time(
    t: ArrayLike,
    force: ArrayLike,
    predicted: ArrayLike,
    predicted_std: ArrayLike,
    *,
    start: float = 0.0,
    n_std: float = ONSET_N_STD,
    min_duration: float = ONSET_MIN_DURATION_S,
) -> float | None:
    """Return when the measured force leaves the prediction (s), or None.

    The onset is the first time ``t >= start`` from which, for at least ``min_duration``
    (s) without a break, some channel ``c`` has ``|F_c - F_des,c| > n_std sigma_c``
    (``sigma`` the predicted standard deviation of the sensory model, e.g. HMM-GMR's).

    Parameters
    ----------
    t : array-like of shape (T,)
        Time (s).
    force, predicted, predicted_std : array-like of shape (T, c)
        Measured force ``F``, prediction ``F_des`` and its standard deviation (N).
    start : float, default=0
        Earliest onset (s), e.g. the first contact.
    n_std, min_duration : float
        Band width in standard deviations and the minimum duration (s).

    Examples
    --------
    >>> import numpy as np
    >>> from sim.reproduce.pushing_measures import onset_time
    >>> t = np.linspace(0.0, 2.0, 201)
    >>> force = np.where(t > 1.0, 5.0, 0.0)  # leaves the prediction (0 +- 1 N) at t = 1 s
    >>> round(onset_time(t, force, np.zeros(201), np.ones(201)), 2)
    1.01
    """
    t = np.asarray(t, float)
    F, P, S = (np.atleast_2d(np.asarray(a, float).T).T for a in (force, predicted, predicted_std))
    if not (F.shape == P.shape == S.shape and F.shape[0] == t.size):
        raise ValueError(
            f"force, predicted, predicted_std: expected equal shapes with {t.size} rows, got "
            f"{F.shape}, {P.shape}, {S.shape}"
        )
    out = np.any(np.abs(F - P) > n_std * S, axis=1)
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    n_min = max(1, round(min_duration / dt))
    k0 = int(np.searchsorted(t, start))
    k = _first_run(out, n_min, start=k0)
    return None if k is None else float(t[k])


def _force_band(skill: Any, res: Any) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """``t``, compensated force, ``F_des`` and its std (force channels) of an execution.

    The force is the measured wrench minus the free-motion wrench at the same progress
    (the compensation the model was fitted on, :meth:`PushingSkill.self_motion`); ``F_des``
    is what the controller was given, the std the model's (HMM-GMR) at that progress.
    """
    tau = float(skill.dmp.tau_)
    n = min(res.t.size, len(res.f_des))
    dt = float(res.t[1] - res.t[0])
    s = np.minimum(np.arange(n) * dt / tau, 1.0)  # the progress F_des was taken at
    sm = skill.self_motion()
    comp = np.asarray(res.wrench)[:n] - np.array([sm(v) for v in s])
    _, std = skill.model.profile(None, return_std=True)(s)
    ch = [j for j, c in enumerate(skill.channels) if c in ("Fx", "Fy", "Fz")]
    idx = [skill.channel_index[j] for j in ch]
    return res.t[:n], comp[:, idx], np.asarray(res.f_des)[:n][:, ch], np.asarray(std)[:, ch]


def _run_measures(skill: Any, name: str, res: Any) -> dict[str, Any]:
    """Measure final error, slip, stop, contact and onset of one Table I run (times in s)."""
    from sim.pushing.tables import run_metrics

    tau = float(skill.dmp.tau_)
    m = run_metrics(res, skill)
    touched = np.flatnonzero(np.asarray(res.contact, bool)[-res.t.size :])
    t_contact = float(res.t[touched[0]]) if touched.size else None
    slip = slip_time(res.t, res.box_path, res.ee_path, res.contact, push_end=tau)
    onset = None
    if res.f_des is not None and t_contact is not None:
        t, F, P, S = _force_band(skill, res)
        onset = onset_time(t, F, P, S, start=t_contact)
    return {
        "condition": name,
        "final_error_m": m["final_pos_error_m"],
        "stopped": bool(m["stop_reason"]),
        "slip_s": slip,
        "slip_fraction": None if slip is None else slip / tau,
        "contact_s": t_contact,
        "onset_s": onset,
        "onset_fraction": None if onset is None else onset / tau,
        "tau_s": tau,
    }


def pushing_seed(index: int, *, runs: int = 3, n_demos: int = 3) -> dict[str, Any]:
    """Run one seed of the default pushing experiment (planar env) and measure it.

    Seeds (``i = index``): the skill's demonstrations ``build_pushing_skill(seed=1000 i)``,
    Table I's runs ``run_conditions(seed=100 + 1000 i)`` (run ``r`` in an environment
    seeded ``100 + 1000 i + r``), the generalization ``run_generalization(seed=1000 i)``;
    ``i = 0`` is the default experiment (:func:`sim.pushing.experiment.run_pushing_experiment`
    with ``seed=0``). K1 is the calibrated gain, K2 = 1, J^T (Girgin and Ugur, eq. 5), as
    in that experiment's default.

    Parameters
    ----------
    index : int
        Seed index (>= 0).
    runs : int, default=3
        Runs per condition.
    n_demos : int, default=3
        Demonstrations per force model of the generalization at B and C.

    Returns
    -------
    dict
        ``runs`` (one dict per run, :func:`_run_measures`), ``generalization`` (model label
        -> force RMSE at C, N), ``paths`` (condition -> list of box paths (T', 2), m, every
        10th sample), ``target`` (2,) m, ``K1``, and ``band`` (the first misplaced run
        with coupling: t, force, prediction, std) for the figures.
    """
    from sim.pushing.demonstrator import build_pushing_skill
    from sim.pushing.experiment import calibrated_gain, run_conditions, run_generalization

    i = int(index)
    skill = build_pushing_skill("planar", seed=1000 * i)
    K1 = calibrated_gain(skill, "planar")
    _, results = run_conditions(skill, "planar", runs=runs, K1=K1, seed=100 + 1000 * i)
    out_runs = [_run_measures(skill, n, r) for n, rs in results.items() for r in rs]
    gen_rows, _ = run_generalization("planar", skill_a=skill, seed=1000 * i, n_demos=n_demos)
    band = None
    if results.get("Misplaced-With-Force"):
        t, F, P, S = _force_band(skill, results["Misplaced-With-Force"][0])
        band = {"t": t[::10], "force": F[::10], "predicted": P[::10], "std": S[::10]}
    return {
        "runs": out_runs,
        "generalization": {r["model"]: float(r["rmse_force_N"]) for r in gen_rows},
        "paths": {n: [np.asarray(r.box_path)[::10, :2] for r in rs] for n, rs in results.items()},
        "target": np.asarray(skill.target)[:2],
        "K1": float(K1),
        "band": band,
    }
