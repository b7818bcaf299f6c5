"""The tables of the insertion experiment: one row per execution, the per-condition summary.

:func:`result_row` turns an :class:`sim.insertion.execution.ExecutionResult` into a row,
:func:`summarize` compares the methods per condition and scheme as in Kramberger et al.
2016, §IV (the generalized against the nearest demonstration's forces), one wide row per
condition; :func:`method_summary` says the same in long form, one row per method (the table
``asm insertion`` prints, with numbers only, for ``--json``),
:func:`prediction_rmse` measures a reference against a held-out demonstration,
:func:`write_table` writes rows as CSV and Markdown and :func:`write_study` writes a study's
tables and figure into one folder (these two and :func:`markdown_table` live in
:mod:`sim.study`, shared by every experiment, and are re-exported here).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from sim.insertion.execution import ExecutionResult
from sim.insertion.landing import split_measures
from sim.insertion.methods import NEAREST_TIES
from sim.study import markdown_table, write_study, write_table  # shared, re-exported

__all__ = [
    "markdown_table",
    "method_summary",
    "prediction_rmse",
    "result_row",
    "summarize",
    "write_study",
    "write_table",
]


def result_row(
    res: ExecutionResult, generalized_profile: Callable, nearest_profile: Callable | None = None
) -> dict[str, Any]:
    """Return one row of the results table for an execution of the experiment.

    Parameters
    ----------
    res : ExecutionResult
        An execution with ``info`` holding ``robot``, ``peg``, ``method`` and ``depth`` (m).
    generalized_profile : callable
        The LWR-generalized reference ``p(s) -> (n, 6)`` at the execution's depth, the
        yardstick of ``force_rmse_vs_lwr_N`` and ``reference_gap_N`` (N).
    nearest_profile : callable, optional
        The nearest demonstration's profile at that depth: with it the row holds K1's
        denominator on this execution's own samples (``k1_den_N``,
        :mod:`sim.insertion.landing`).

    Returns
    -------
    dict
        Forces in N, torques in N·m, depths in cm, durations in s; the measures of
        :func:`sim.insertion.landing.split_measures` (whole, insertion, landing).
    """
    s = res.summary()
    ref = np.asarray(generalized_profile(res.progress))
    row = {
        "robot": res.info["robot"],
        "peg": res.info["peg"],
        "scheme": res.scheme,
        "method": res.info["method"],
        "depth_cm": round(100 * res.info["depth"], 2),
        "force_rmse_N": s["force_rmse_N"],
        "force_rmse_vs_lwr_N": res.force_rmse(ref),
        "reference_gap_N": float(
            np.sqrt(np.mean(np.sum((res.expected_wrench[:, :3] - ref[:, :3]) ** 2, axis=1)))
        ),
        "torque_rmse_Nm": s["torque_rmse_Nm"],
        "peak_force_N": s["peak_force_N"],
        "relative_duration": s["relative_duration"],
        "duration_s": s["duration_s"],
        "ideal_duration_s": s["ideal_duration_s"],
        "depth_reached_cm": 100 * s["depth_reached_m"],
        "success": s["success"],
        "protective_stop": s["protective_stop"],
        "stop_reason": s["stop_reason"],
    }
    row.update(split_measures(res, generalized_profile, nearest_profile))
    return row


def prediction_rmse(profile, demo) -> float:
    """Offline force prediction error ``sqrt(mean_s ||p(s) - F_demo(s)||^2)`` (N).

    ``profile`` is a method's reference ``p(s)``; ``demo`` a held-out demonstration, compared
    at its own progress values ``s = t / T``.

    Examples
    --------
    >>> from asm import NearestDemoRegressor
    >>> from asm.synthetic import make_insertion_like_demonstrations
    >>> from sim.insertion.summary import prediction_rmse
    >>> library = make_insertion_like_demonstrations([0.04, 0.08], n_samples=50)
    >>> model = NearestDemoRegressor().fit(*library.to_table()[:2])
    >>> round(prediction_rmse(model.profile([0.08]), library[1]), 6)
    0.0
    """
    pred = np.asarray(profile(np.asarray(demo.progress)))
    d = pred[:, :3] - np.asarray(demo.wrench)[:, :3]
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


def summarize(rows: list[dict], ilc_rows: list[dict] | None = None) -> list[dict]:
    """Per condition and scheme: the paper's comparison of the generalized and nearest forces.

    ``rmse_ratio_lwr_over_nearest`` is mean RMSE (lwr) / mean RMSE (nearest), each measured
    against its own reference (force tracking); ``rmse_vs_lwr_*`` measures every method
    against the LWR-generalized forces (Kramberger et al. 2016, Fig. 7's comparison);
    ``reference_gap_*`` is the RMS difference between a method's reference and the
    LWR-generalized forces along the executed progress (how different the two references
    are in the first place);
    ``rel_duration_*`` is the mean execution time relative to the ideal duration over the
    runs that finished (a protectively stopped run has no duration; see ``stops_*``).
    """
    out = []
    keys = sorted({(r["robot"], r["peg"], r["scheme"]) for r in rows})
    for robot, peg, scheme in keys:
        sel = [r for r in rows if (r["robot"], r["peg"], r["scheme"]) == (robot, peg, scheme)]
        methods = sorted({r["method"] for r in sel}, key=lambda m: (m != "lwr", m))
        row: dict[str, Any] = {"robot": robot, "peg": peg, "scheme": scheme}
        for m in methods:
            rs = [r for r in sel if r["method"] == m]
            done = [r for r in rs if not r["protective_stop"] and not r["stop_reason"]]
            row[f"rmse_{m}_N"] = float(np.mean([r["force_rmse_N"] for r in rs]))
            row[f"rmse_vs_lwr_{m}_N"] = float(np.mean([r["force_rmse_vs_lwr_N"] for r in rs]))
            if m != "lwr":
                row[f"reference_gap_{m}_N"] = float(np.mean([r["reference_gap_N"] for r in rs]))
            if all("prediction_rmse_N" in r for r in rs):
                row[f"prediction_rmse_{m}_N"] = float(np.mean([r["prediction_rmse_N"] for r in rs]))
            row[f"rel_duration_{m}"] = (
                float(np.mean([r["relative_duration"] for r in done])) if done else float("nan")
            )
            row[f"peak_{m}_N"] = float(np.max([r["peak_force_N"] for r in rs]))
            row[f"success_{m}"] = f"{sum(bool(r['success']) for r in rs)}/{len(rs)}"
            row[f"stops_{m}"] = int(sum(bool(r["protective_stop"]) for r in rs))
        for m in (m for m in NEAREST_TIES if m in methods):
            row[f"rmse_ratio_lwr_over_{m}"] = row["rmse_lwr_N"] / max(row[f"rmse_{m}_N"], 1e-12)
            if "prediction_rmse_lwr_N" in row and f"prediction_rmse_{m}_N" in row:
                row[f"prediction_ratio_lwr_over_{m}"] = row["prediction_rmse_lwr_N"] / max(
                    row[f"prediction_rmse_{m}_N"], 1e-12
                )
        if ilc_rows:
            il = sorted(
                (r for r in ilc_rows if (r["robot"], r["peg"]) == (robot, peg)),
                key=lambda r: r["repetition"],
            )
            if il and scheme == "cartesian_admittance":
                row["ilc_rmse_first_last_N"] = (
                    f"{il[0]['force_rmse_N']:.2f} -> {il[-1]['force_rmse_N']:.2f}"
                )
                row["ilc_rel_duration_first_last"] = (
                    f"{il[0]['relative_duration']:.3f} -> {il[-1]['relative_duration']:.3f}"
                )
        out.append(row)
    return out


def method_summary(rows: list[dict]) -> list[dict]:
    """One row per condition, scheme and method: the numbers of :func:`summarize`, long form.

    Parameters
    ----------
    rows : list of dict
        The execution rows of :func:`result_row` (``prediction_rmse_N`` optional).

    Returns
    -------
    list of dict
        ``robot``, ``peg``, ``scheme``, ``method``, ``n`` executions, ``force_rmse_N_mean``
        and ``_std`` (N, each against its own reference), ``force_rmse_vs_lwr_N_mean`` (N),
        ``rmse_ratio_lwr_over_method`` (the LWR method's mean RMSE over this method's, the
        direction of :func:`summarize`'s ``rmse_ratio_lwr_over_<method>`` and of the README:
        below 1 where the generalized forces are tracked better; 1 for ``lwr``),
        ``prediction_rmse_N_mean`` (N, when measured), ``relative_duration_mean`` (over the
        finished runs; None if none finished), ``peak_force_N_max`` (N), ``successes`` and
        ``protective_stops`` (counts).
    """
    out = []
    keys = sorted({(r["robot"], r["peg"], r["scheme"]) for r in rows})
    for robot, peg, scheme in keys:
        sel = [r for r in rows if (r["robot"], r["peg"], r["scheme"]) == (robot, peg, scheme)]
        methods = sorted({r["method"] for r in sel}, key=lambda m: (m != "lwr", m))
        lwr_rmse = float(
            np.mean([r["force_rmse_N"] for r in sel if r["method"] == "lwr"] or [np.nan])
        )
        for m in methods:
            rs = [r for r in sel if r["method"] == m]
            done = [r for r in rs if not r["protective_stop"] and not r["stop_reason"]]
            rmse = np.array([r["force_rmse_N"] for r in rs], dtype=float)
            row: dict[str, Any] = {
                "robot": robot,
                "peg": peg,
                "scheme": scheme,
                "method": m,
                "n": len(rs),
                "force_rmse_N_mean": float(rmse.mean()),
                "force_rmse_N_std": float(rmse.std()),
                "force_rmse_vs_lwr_N_mean": float(np.mean([r["force_rmse_vs_lwr_N"] for r in rs])),
                "rmse_ratio_lwr_over_method": float(lwr_rmse / max(rmse.mean(), 1e-12)),
            }
            if all("prediction_rmse_N" in r for r in rs):
                row["prediction_rmse_N_mean"] = float(np.mean([r["prediction_rmse_N"] for r in rs]))
            row["relative_duration_mean"] = (
                float(np.mean([r["relative_duration"] for r in done])) if done else None
            )
            row["peak_force_N_max"] = float(np.max([r["peak_force_N"] for r in rs]))
            row["successes"] = int(sum(bool(r["success"]) for r in rs))
            row["protective_stops"] = int(sum(bool(r["protective_stop"]) for r in rs))
            out.append(row)
    return out
