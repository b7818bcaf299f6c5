"""Sensitivity of the pushing observations G1, G2, G4 to the as-built Baxter's parameters.

:func:`run_pushing_sensitivity` sweeps, one at a time around :class:`AsBuilt` (the values
of :mod:`sim.pushing.series_elastic`, each within its documented range), the joint
compliance (``rated_deflection``), the finger-tip clearance (``finger_clearance``), the
box's mass distribution (``shift_x``, ``cell_mass``, :mod:`sim.pushing.box`) and the table
friction (``mu_table``). At every point it teaches the push (3 demonstrations and a
free-motion run, seed 0, final wrist 0.7 rad as Table I), takes the calibrated K1
(:func:`sim.pushing.experiment.calibrated_gain`, Girgin and Ugur's J^T unless ``mapping``
says otherwise, K2 = I) and runs the misplaced box (5 cm frontal) without and with the
coupling for ``seeds`` seeds (run ``r`` seeded ``100 + r``: placement and sensor noise).

Observations and their fixed criteria (:mod:`sim.reproduce.criteria`, never adjusted here)
--------------------------------------------------------------------------------------------
- G1 (misplaced, no coupling: "the object slips away from the beginning"): a slip at a
  progress ``t / tau <= 0.5`` in at least 2/3 of the runs.
- G2 (misplaced, J^T coupling): no run slips, none stops, and the mean final box error is
  below the no-coupling runs'.
- G4 (Fig. 3: the force leaves the prediction when the misplaced box is met): an onset in
  every coupled misplaced run, each at ``t / tau <= 0.6``, and no onset in at least 2/3 of
  the coupled default-box runs (run at every point for this half of the criterion; the
  reproduction table pools its default-box runs with and without coupling).

Slip (defined before any run, :func:`sim.reproduce.pushing_measures.slip_time`): after the
first gripper-box contact, either contact (distance < 1 mm) is lost for more than 0.2 s
while the push runs, or the box centre lies more than 4 cm (half the box's side) off the
push line through the pushing face's centre along its normal. A box never touched during
the push slipped at t = 0. The onset (:func:`~sim.reproduce.pushing_measures.onset_time`):
some force channel outside 2 predicted standard deviations (HMM-GMR) for 0.1 s without a
break, after the first contact.

Outputs in ``out``: ``sensitivity_runs.csv/.md`` (one row per run), ``sensitivity_table
.csv/.md`` (one row per point), ``sensitivity_G1.png``, ``sensitivity_G2.png``,
``sensitivity_G4.png`` (one panel per swept parameter, mean ± std over seeds, the criterion
drawn and labelled). The measured run time is in ``models/README_baxter.md``.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim.pushing.baxter_scene import FACE_OFFSET
from sim.pushing.series_elastic import AS_BUILT_RANGES, AsBuilt

__all__ = [
    "DEFAULT_SWEEP",
    "RUN_FIELDS",
    "SUMMARY_FIELDS",
    "face_path",
    "plot_sensitivity",
    "run_pushing_sensitivity",
]

#: The default one-at-a-time sweep: each parameter's documented range ends and midpoint.
DEFAULT_SWEEP: dict[str, tuple[float, ...]] = {
    "rated_deflection": (0.05, 0.1, 0.2),
    "finger_clearance": (0.005, 0.02, 0.035),
    "shift_x": (-1.0, 0.0, 1.0),
    "cell_mass": (0.023, 0.25),
    "mu_table": (0.25, 0.375, 0.5),
}
#: Fields of a run row.
RUN_FIELDS = (
    "param",
    "value",
    "seed",
    "condition",
    "K1",
    "final_error_m",
    "slip_s",
    "slip_fraction",
    "stopped",
    "stop_reason",
    "contact_s",
    "onset_s",
    "onset_fraction",
    "tau_s",
)
#: Fields of a point (summary) row.
SUMMARY_FIELDS = (
    "param",
    "value",
    "n_seeds",
    "K1",
    "g1_early_share",
    "G1",
    "error_without_mean_m",
    "error_without_std_m",
    "error_with_mean_m",
    "error_with_std_m",
    "slips_with",
    "stops_with",
    "G2",
    "onset_fraction_mean",
    "onset_fraction_std",
    "onsets_found",
    "onsets_in_default_runs",
    "G4",
    "wall_s",
)
_CONDITIONS = ("Misplaced-No-Force", "Misplaced-With-Force", "Default-With-Force")


def face_path(ee_path: NDArray[np.float64]) -> NDArray[np.float64]:
    """Pushing-face centre and heading ``(x, y, phi)`` (T, 3) from end-effector poses.

    Parameters
    ----------
    ee_path : ndarray of shape (T, 7)
        ``[x, y, z, qw, qx, qy, qz]`` of the ``right_ee`` site (m, unit quaternion).

    Returns
    -------
    ndarray of shape (T, 3)
        The face centre ``FACE_OFFSET`` along the hand's +y axis from the site (m) and the
        heading of that axis in the table plane (rad).
    """
    p = np.asarray(ee_path, float)
    w, x, y, z = p[:, 3], p[:, 4], p[:, 5], p[:, 6]
    # second column of the rotation matrix: the hand's +y axis in the world
    yx = 2.0 * (x * y - w * z)
    yy = 1.0 - 2.0 * (x * x + z * z)
    phi = np.arctan2(yy, yx)
    return np.column_stack(
        [p[:, 0] + FACE_OFFSET * np.cos(phi), p[:, 1] + FACE_OFFSET * np.sin(phi), phi]
    )


def _onset(skill: Any, res: Any, t_contact: float | None) -> float | None:
    """Onset (s) of the force leaving the prediction band in a coupled run, or None."""
    from sim.reproduce.pushing_measures import onset_time

    if res.f_des is None or t_contact is None:
        return None
    tau = float(skill.dmp.tau_)
    n = min(res.t.size, len(res.f_des))
    if n < 2:
        return None
    dt = float(res.t[1] - res.t[0])
    s = np.minimum(np.arange(n) * dt / tau, 1.0)
    sm = skill.self_motion()
    comp = np.asarray(res.wrench)[:n] - np.array([sm(v) for v in s])
    _, std = skill.model.profile(None, return_std=True)(s)
    ch = [j for j, c in enumerate(skill.channels) if c in ("Fx", "Fy", "Fz")]
    idx = [skill.channel_index[j] for j in ch]
    F, P, S = comp[:, idx], np.asarray(res.f_des)[:n][:, ch], np.asarray(std)[:, ch]
    return onset_time(res.t[:n], F, P, S, start=t_contact)


def _measure(skill: Any, res: Any, name: str) -> dict[str, Any]:
    """Return final error, slip, stop, contact and onset of one run (times in s)."""
    from sim.pushing.tables import run_metrics
    from sim.reproduce.pushing_measures import slip_time

    tau = float(skill.dmp.tau_)
    m = run_metrics(res, skill)
    n = res.t.size
    contact = np.asarray(res.contact, bool)[-n:]
    touched = np.flatnonzero(contact)
    t_contact = float(res.t[touched[0]]) if touched.size else None
    slip = None
    if n >= 2:
        grip = face_path(np.asarray(res.ee_path))
        slip = slip_time(res.t, res.box_path, grip, res.contact, push_end=tau)
    onset = _onset(skill, res, t_contact) if name.endswith("With-Force") else None
    return {
        "condition": name,
        "final_error_m": m["final_pos_error_m"],
        "slip_s": slip,
        "slip_fraction": None if slip is None else slip / tau,
        "stopped": bool(m["stop_reason"]),
        "stop_reason": m["stop_reason"],
        "contact_s": t_contact,
        "onset_s": onset,
        "onset_fraction": None if onset is None else onset / tau,
        "tau_s": tau,
    }


def _point(
    param: str, value: float, base: AsBuilt, seeds: int, K1: float | None, mapping: str
) -> tuple[list[dict[str, Any]], float]:
    """Teach the push and run the misplaced conditions at one sweep point."""
    from sim.pushing.demonstrator import build_pushing_skill
    from sim.pushing.experiment import calibrated_gain, run_conditions

    t0 = time.perf_counter()
    phys = base.with_values(**{param: value})
    kw = {"physics": phys}
    skill = build_pushing_skill("baxter", seed=0, env_kwargs=kw)
    k1 = K1 if K1 is not None else calibrated_gain(skill, "baxter", mapping=mapping, env_kwargs=kw)
    _, results = run_conditions(
        skill, "baxter", runs=seeds, K1=k1, env_kwargs=kw, conditions=_CONDITIONS, mapping=mapping
    )
    rows = []
    for name, rs in results.items():
        for r, res in enumerate(rs):
            row = {"param": param, "value": float(value), "seed": 100 + r, "K1": float(k1)}
            rows.append({**row, **_measure(skill, res, name)})
    return rows, time.perf_counter() - t0


def _mean_std(v: Sequence[float]) -> tuple[float, float]:
    a = np.asarray([x for x in v if x is not None and math.isfinite(x)], float)
    return (float(a.mean()), float(a.std())) if a.size else (math.nan, math.nan)


def _summary(param: str, value: float, rows: list[dict[str, Any]], wall: float) -> dict:
    """Return one point's row: G1, G2, G4 measures and verdicts (:mod:`sim.reproduce.criteria`)."""
    from sim.reproduce.criteria import (
        G1_EARLY_FRACTION,
        g1_reproduced,
        g2_reproduced,
        g4_reproduced,
    )

    no = [r for r in rows if r["condition"] == _CONDITIONS[0]]
    wi = [r for r in rows if r["condition"] == _CONDITIONS[1]]
    sf = [r["slip_fraction"] for r in no]
    early = sum(1 for f in sf if f is not None and f <= G1_EARLY_FRACTION)
    e_no, s_no = _mean_std([r["final_error_m"] for r in no])
    e_wi, s_wi = _mean_std([r["final_error_m"] for r in wi])
    slips = [r["slip_s"] is not None for r in wi]
    stops = [r["stopped"] for r in wi]
    onsets = [r["onset_fraction"] for r in wi]
    default_onsets = [r["onset_s"] is not None for r in rows if r["condition"] == _CONDITIONS[2]]
    o_m, o_s = _mean_std(onsets)
    return {
        "param": param,
        "value": float(value),
        "n_seeds": len(no),
        "K1": float(rows[0]["K1"]) if rows else math.nan,
        "g1_early_share": early / len(no) if no else math.nan,
        "G1": g1_reproduced(sf),
        "error_without_mean_m": e_no,
        "error_without_std_m": s_no,
        "error_with_mean_m": e_wi,
        "error_with_std_m": s_wi,
        "slips_with": int(sum(slips)),
        "stops_with": int(sum(stops)),
        "G2": g2_reproduced(slips, stops, e_wi, e_no),
        "onset_fraction_mean": o_m,
        "onset_fraction_std": o_s,
        "onsets_found": int(sum(o is not None for o in onsets)),
        "onsets_in_default_runs": int(sum(default_onsets)),
        "G4": g4_reproduced(onsets, default_onsets),
        "wall_s": float(wall),
    }


def _check_sweep(params: Mapping[str, Sequence[float]], seeds: int, n_jobs: int) -> None:
    """Raise ValueError naming the first invalid argument of :func:`run_pushing_sensitivity`."""
    if not params:
        raise ValueError("params: expected at least one parameter to sweep")
    for name, values in params.items():
        if name not in AS_BUILT_RANGES:
            raise ValueError(
                f"params: unknown parameter {name!r}; expected {list(AS_BUILT_RANGES)}"
            )
        lo, hi = AS_BUILT_RANGES[name]
        vals = list(values)
        if not vals or not all(np.isfinite(v) and lo <= v <= hi for v in vals):
            raise ValueError(f"params: {name} values must lie in [{lo}, {hi}], got {vals}")
    if int(seeds) != seeds or seeds < 1:
        raise ValueError(f"seeds: expected a positive integer, got {seeds!r}")
    if int(n_jobs) != n_jobs or n_jobs < 1:
        raise ValueError(f"n_jobs: expected a positive integer, got {n_jobs!r}")


def run_pushing_sensitivity(
    params: Mapping[str, Sequence[float]] | None = None,
    seeds: int = 5,
    n_jobs: int = 1,
    out: str | os.PathLike | None = None,
    *,
    base: AsBuilt | None = None,
    K1: float | None = None,
    mapping: str = "transpose",
) -> dict[str, Any]:
    """Sweep the as-built parameters one at a time and measure G1, G2, G4 at each point.

    Parameters
    ----------
    params : mapping of str to sequence of float, optional
        Parameter name (``rated_deflection`` rad, ``finger_clearance`` m, ``shift_x``
        fraction, ``cell_mass`` kg, ``mu_table``) to its values, each within
        :data:`~sim.pushing.series_elastic.AS_BUILT_RANGES`; default :data:`DEFAULT_SWEEP`.
    seeds : int, default=5
        Runs per condition and point (seeds 100, 101, ...).
    n_jobs : int, default=1
        Points computed in parallel processes (joblib).
    out : path, optional
        Folder for the tables and figures (see the module notes).
    base : AsBuilt, optional
        The point the sweep varies around (default ``AsBuilt()``).
    K1 : float, optional
        Coupling gain; default the calibrated gain at each point.
    mapping : {"transpose", "damped_pinv"}, default="transpose"
        Girgin and Ugur's ``J^T`` (eq. 5) or the documented damped pseudo-inverse.

    Returns
    -------
    dict
        ``runs`` (rows with :data:`RUN_FIELDS`), ``summary`` (rows with
        :data:`SUMMARY_FIELDS`), ``elapsed_s`` (wall time, s).
    """
    sweep = dict(DEFAULT_SWEEP if params is None else params)
    _check_sweep(sweep, seeds, n_jobs)
    base = AsBuilt() if base is None else base
    points = [(p, float(v)) for p, vals in sweep.items() for v in vals]
    t0 = time.perf_counter()
    if n_jobs == 1:
        outs = [_point(p, v, base, int(seeds), K1, mapping) for p, v in points]
    else:
        from joblib import Parallel, delayed

        outs = Parallel(n_jobs=int(n_jobs))(
            delayed(_point)(p, v, base, int(seeds), K1, mapping) for p, v in points
        )
    runs, summary = [], []
    for (p, v), (rows, wall) in zip(points, outs, strict=True):
        runs.extend(rows)
        summary.append(_summary(p, v, rows, wall))
    elapsed = time.perf_counter() - t0
    if out is not None:
        from sim.pushing.tables import write_table

        o = Path(out)
        o.mkdir(parents=True, exist_ok=True)
        write_table(runs, o / "sensitivity_runs")
        write_table(summary, o / "sensitivity_table")
        plot_sensitivity(summary, runs, o)
    return {"runs": runs, "summary": summary, "elapsed_s": elapsed}


def _per_seed(runs: list[dict[str, Any]], param: str, value: float, cond: str, key: str):
    return [
        r[key]
        for r in runs
        if r["param"] == param and r["value"] == value and r["condition"] == cond
    ]


def plot_sensitivity(
    summary: list[dict[str, Any]], runs: list[dict[str, Any]], out: str | os.PathLike
) -> list[Path]:
    """Write ``sensitivity_G1.png``, ``_G2.png``, ``_G4.png`` (one panel per parameter).

    Parameters
    ----------
    summary, runs : list of dict
        The rows of :func:`run_pushing_sensitivity`.
    out : path
        Output folder.

    Returns
    -------
    list of Path
        The three files. Markers are green where the point meets the criterion, red where
        it does not; error bars are ± one standard deviation over the seeds.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sim.reproduce.criteria import G1_EARLY_FRACTION, G1_MIN_SHARE, G4_MAX_FRACTION

    names = list(dict.fromkeys(r["param"] for r in summary))
    files = []
    for obs in ("G1", "G2", "G4"):
        fig, axes = plt.subplots(1, len(names), figsize=(3.2 * len(names), 3.0), squeeze=False)
        for ax, name in zip(axes[0], names, strict=True):
            pts = [r for r in summary if r["param"] == name]
            x = np.array([r["value"] for r in pts])
            colors = ["tab:green" if r[obs] else "tab:red" for r in pts]
            if obs == "G1":
                ys = [
                    [
                        f is not None and f <= G1_EARLY_FRACTION
                        for f in _per_seed(runs, name, r["value"], _CONDITIONS[0], "slip_fraction")
                    ]
                    for r in pts
                ]
                m = np.array([np.mean(y) for y in ys])
                sd = np.array([np.std(y) for y in ys])
                ax.errorbar(x, m, sd, color="0.4", capsize=3)
                ax.scatter(x, m, c=colors, zorder=3)
                ax.axhline(G1_MIN_SHARE, ls="--", color="k", label="G1: share >= 2/3")
                ax.set_ylabel("early slip (no coupling)")
                ax.set_ylim(-0.05, 1.05)
            elif obs == "G2":
                for key, lab, c in (
                    ("without", "no coupling", "tab:blue"),
                    ("with", "J^T coupling", "tab:orange"),
                ):
                    ax.errorbar(
                        x,
                        [100 * r[f"error_{key}_mean_m"] for r in pts],
                        [100 * r[f"error_{key}_std_m"] for r in pts],
                        color=c,
                        capsize=3,
                        label=lab,
                    )
                ax.scatter(x, [100 * r["error_with_mean_m"] for r in pts], c=colors, zorder=3)
                for r in pts:
                    if r["stops_with"] or r["slips_with"]:
                        ax.annotate(
                            f"{r['stops_with']} stop, {r['slips_with']} slip",
                            (r["value"], 100 * r["error_with_mean_m"]),
                            fontsize=6,
                        )
                ax.set_ylabel("final box error (cm)")
                ax.set_title("G2: with < without, no slip/stop", fontsize=7, loc="right")
            else:
                ax.errorbar(
                    x,
                    [r["onset_fraction_mean"] for r in pts],
                    [r["onset_fraction_std"] for r in pts],
                    color="0.4",
                    capsize=3,
                )
                ax.scatter(x, [r["onset_fraction_mean"] for r in pts], c=colors, zorder=3)
                ax.axhline(G4_MAX_FRACTION, ls="--", color="k", label="G4: mean onset <= 0.6")
                ax.set_ylabel("onset t / tau (coupled)")
                ax.set_ylim(0, 1.05)
            ax.set_xlabel(name)
            ax.legend(fontsize=6)
        fig.suptitle(f"{obs} sensitivity (as-built Baxter, misplaced box)", fontsize=9)
        fig.tight_layout()
        f = Path(out) / f"sensitivity_{obs}.png"
        from asm.atomic import save_figure

        save_figure(fig, f, dpi=110)
        plt.close(fig)
        files.append(f)
    return files
