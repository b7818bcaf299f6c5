"""Constant against variance-aware gains on both experiments (issue 14, §2).

:func:`run_variance_comparison` runs :func:`sim.insertion.variance.run_insertion_variance`
(LWR-4, round peg, the LWR-generalized reference with the library-spread standard deviation;
Kramberger et al. 2016, eqs. 14-15) and :func:`sim.pushing.variance.run_pushing_variance`
(planar pushing, HMM-GMR with its predicted standard deviation; Girgin and Ugur, eq. 5) and
writes ``variance_runs.csv/.md`` (one row per execution), ``variance_summary.csv/.md`` (per
experiment, condition and variant: the mean over seeds and a 95 % Student-t interval of the
per-seed means, counts of successes, slips and stops) and ``variance_comparison.png``.

Run: ``python -c "from sim.variance_study import run_variance_comparison as r;
r(seeds=5, n_jobs=2, out='variance_out')"`` (215 s wall on 2 loaded cores, 60 s on 2 free
ones; a second run reproduced every number exactly).

Results (2026-12-17, seeds 0-4; insertion: LWR-4 round peg, library 16/12/8 cm, held-out
13 and 9 cm, ``sigma_ref`` = the mean predicted sigma per channel, dead-band k = 1;
pushing: planar, calibrated K1 = 3.94 per seed's skill; mean [95 % t interval] over seeds):

=========================  ======================  ======================  =================
variant                    insertion RMSE (N)      insertion dur./ideal    successes, stops
=========================  ======================  ======================  =================
constant (the experiment)  0.435 [0.346, 0.523]    1.007 [0.999, 1.015]    10/10, 0
inverse                    0.767 [0.366, 1.168]    1.022 [1.001, 1.043]    10/10, 0
dead-band                  0.895 [0.631, 1.158]    1.034 [0.995, 1.073]    10/10, 0
=========================  ======================  ======================  =================

=========  ======================  ======================  ===============
variant    push default (cm)       push misplaced (cm)     slips / stops
=========  ======================  ======================  ===============
none       0.31 [0.01, 0.61]       4.79 [2.87, 6.72]       0 / 0
constant   0.25 [-0.10, 0.60]      0.34 [0.00, 0.68]       0 / 0
inverse    0.31 [-0.03, 0.65]      3.31 [0.50, 6.12]       0 / 0
dead-band  0.28 [-0.10, 0.67]      0.39 [-0.09, 0.86]      0 / 0
Mahal.     0.27 [-0.11, 0.66]      0.46 [-0.10, 1.03]      0 / 0
=========  ======================  ======================  ===============

("Mahal.": the dead-band with the HMM-GMR's full conditional covariance, k = 1.)

Neither option helps here. On the insertion both raise the force-tracking error (paired
difference to constant gains: inverse +0.33 N [-0.02, 0.69], dead-band +0.46 N [0.28,
0.64]) and lengthen the execution slightly: the admittance law sets the contact force
across the bore, and weakening it where the library's demonstrations disagree (the
spread is largest at the start and in the last 30 % of the movement, 0.3-0.6 N) lets the
force drift from the reference there. On the pushing task the dead-band is
indistinguishable from constant gains (misplaced +0.05 cm [-0.11, 0.20]; Mahalanobis
+0.12 cm [-0.13, 0.37]); the inverse
scaling loses most of the coupling's benefit in the misplaced condition (+2.97 cm [0.40,
5.54]): the HMM-GMR's predicted sigma is largest (up to 4.2 N on Fx) exactly at the contact
onset, where the missing expected force is the coupling's signal.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["mean_interval", "run_variance_comparison", "save_seed_figure", "summarize_variance"]

_METRICS = {
    "insertion": ("force_rmse_N", "relative_duration"),
    "pushing": ("final_pos_error_cm", "final_yaw_error_deg"),
}


def mean_interval(values: Sequence[float], level: float = 0.95) -> tuple[float, float, float]:
    """Mean and two-sided Student-t confidence interval of the mean.

    Parameters
    ----------
    values : sequence of float
        Independent samples (e.g. one per seed).
    level : float, default=0.95

    Returns
    -------
    mean, low, high : float
        ``low = high = mean`` for a single value.

    Examples
    --------
    >>> mean_interval([1.0, 3.0])[0]
    2.0
    """
    from scipy import stats

    a = np.asarray(values, dtype=np.float64)
    if a.size == 0:
        raise ValueError("values: expected at least one value")
    m = float(a.mean())
    if a.size == 1:
        return m, m, m
    half = float(stats.t.ppf(0.5 + level / 2, a.size - 1) * a.std(ddof=1) / math.sqrt(a.size))
    return m, m - half, m + half


def save_seed_figure(fig: Any, title: str, summary: list[dict[str, Any]], path: Path | None) -> Any:
    """Title a figure of per-seed statistics and save it (120 dpi) at ``path`` unless None.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    title : str
        Its title; ``{seeds}`` stands for the number of seeds with its noun ("1 seed",
        "5 seeds"; ``summary[0]["n_seeds"]``, 0 for an empty summary), ``{n}`` for the number.
    summary : list of dict
        The rows the figure draws.
    path : path or None

    Returns
    -------
    matplotlib.figure.Figure
        ``fig``.
    """
    n = int(summary[0]["n_seeds"]) if summary else 0
    fig.suptitle(title.format(n=n, seeds=f"{n} seed" + ("" if n == 1 else "s")))
    if path is not None:
        from asm.atomic import save_figure

        save_figure(fig, path, dpi=120)
    return fig


def summarize_variance(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per experiment, condition and variant: the mean over seeds with a 95 % interval.

    Each seed's runs are averaged first (insertion: over the held-out depths), so the
    interval is over independent libraries/skills.

    Returns
    -------
    list of dict
        ``experiment``, ``condition`` (pushing: default/misplaced; insertion: held-out),
        ``variant``, ``n_seeds``, ``n_runs``, per metric ``<metric>_mean``, ``_lo``, ``_hi``,
        and the counts ``successes`` (insertion), ``slips`` (pushing), ``stops``.
    """
    out = []
    keys = list(
        dict.fromkeys((r["experiment"], r.get("condition", "held-out"), r["variant"]) for r in rows)
    )
    for exp, cond, var in keys:
        sel = [
            r
            for r in rows
            if (r["experiment"], r.get("condition", "held-out"), r["variant"]) == (exp, cond, var)
        ]
        seeds = sorted({r["seed"] for r in sel})
        row: dict[str, Any] = {
            "experiment": exp,
            "condition": cond,
            "variant": var,
            "n_seeds": len(seeds),
            "n_runs": len(sel),
        }
        for m in _METRICS[exp]:
            per_seed = [np.mean([r[m] for r in sel if r["seed"] == s]) for s in seeds]
            row[f"{m}_mean"], row[f"{m}_lo"], row[f"{m}_hi"] = mean_interval(per_seed)
        if exp == "insertion":
            row["successes"] = int(sum(r["success"] for r in sel))
        else:
            row["slips"] = int(sum(r["slipped"] for r in sel))
        row["stops"] = int(sum(r["stopped"] for r in sel))
        out.append(row)
    return out


def plot_variance(summary: list[dict[str, Any]], path: Path | None = None) -> Any:
    """Bar chart of the summary: insertion RMSE and duration, pushing final error.

    One panel per (experiment, metric, condition) of interest, one bar per variant with its
    95 % interval. Returns the figure (written to ``path`` when given).
    """
    from matplotlib.figure import Figure

    panels = [
        ("insertion", "held-out", "force_rmse_N", "insertion: force RMSE (N)"),
        ("insertion", "held-out", "relative_duration", "insertion: duration / ideal"),
        ("pushing", "default", "final_pos_error_cm", "pushing default: final error (cm)"),
        ("pushing", "misplaced", "final_pos_error_cm", "pushing misplaced: final error (cm)"),
    ]
    panels = [p for p in panels if any((r["experiment"], r["condition"]) == p[:2] for r in summary)]
    fig = Figure(figsize=(3.2 * max(len(panels), 1), 3.4), layout="constrained")
    axes = fig.subplots(1, max(len(panels), 1), squeeze=False)[0]
    for ax, (exp, cond, metric, title) in zip(axes, panels, strict=False):
        sel = [r for r in summary if (r["experiment"], r["condition"]) == (exp, cond)]
        x = np.arange(len(sel))
        m = np.array([r[f"{metric}_mean"] for r in sel])
        lo = np.array([r[f"{metric}_lo"] for r in sel])
        hi = np.array([r[f"{metric}_hi"] for r in sel])
        ax.bar(x, m, yerr=np.vstack([m - lo, hi - m]), capsize=4, color="C0", alpha=0.8)
        ax.set_xticks(x, [r["variant"] for r in sel], rotation=30)
        ax.set_xlabel("gains")
        ax.set_ylabel(title.split(": ", 1)[1])
        ax.set_title(title, fontsize=9)
        ax.grid(axis="y", alpha=0.3)
    title = "constant vs variance-aware gains, mean and 95 % interval over {seeds}"
    return save_seed_figure(fig, title, summary, path)


def run_variance_comparison(
    seeds: int | Sequence[int] = 5,
    n_jobs: int = 1,
    out: str | Path | None = None,
    *,
    insertion_depths: Sequence[float] = (0.13, 0.09),
    library_depths: Sequence[float] = (0.16, 0.12, 0.08),
    pushing_env: str = "planar",
    experiments: Sequence[str] = ("insertion", "pushing"),
) -> dict[str, Any]:
    """Compare constant and variance-aware gains on the insertion and pushing experiments.

    Parameters
    ----------
    seeds : int or sequence of int, default=5
        Seeds (libraries / skills), see the two run functions.
    n_jobs : int, default=1
        joblib workers.
    out : path or None, default=None
        Folder of the tables and the figure (nothing written when None).
    insertion_depths, library_depths : sequence of float
        Held-out and library depths of the insertion (m).
    pushing_env : {"planar", "baxter"}, default="planar"
    experiments : sequence of {"insertion", "pushing"}

    Returns
    -------
    dict
        ``rows`` (one per execution) and ``summary`` (:func:`summarize_variance`).
    """
    bad = [e for e in experiments if e not in _METRICS]
    if bad or not experiments:
        raise ValueError(
            f"experiments: expected values from {tuple(_METRICS)}, got {experiments!r}"
        )
    rows: list[dict[str, Any]] = []
    if "insertion" in experiments:
        from sim.insertion.variance import run_insertion_variance

        rows += run_insertion_variance(
            seeds, library_depths=library_depths, eval_depths=insertion_depths, n_jobs=n_jobs
        )
    if "pushing" in experiments:
        from sim.pushing.variance import run_pushing_variance

        rows += run_pushing_variance(seeds, env=pushing_env, n_jobs=n_jobs)
    summary = summarize_variance(rows)
    if out is not None:
        from sim.study import write_study

        tables = {"variance_runs": rows, "variance_summary": summary}
        write_study(out, tables, "variance_comparison.png", partial(plot_variance, summary))
    return {"rows": rows, "summary": summary}
