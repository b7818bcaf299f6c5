"""A library that grows with its executions (issue 14, §3), on the peg-in-hole task.

Kramberger et al. 2016 generalize from a fixed library of demonstrations. Here every
successful execution at a new depth is recorded as a demonstration (the measured wrench, the
actual tool pose, the depth: :attr:`ExecutionResult.recording`) and added to the library
(:meth:`asm.data.DemonstrationLibrary.add`); the skill is then refitted
(:meth:`asm.Skill.refit`: movement generalization and LWR sensory model).

Guards keep the library from learning its own mistakes (:func:`accept_execution`): an
execution is added only if it succeeded (the movement finished and the peg reached the
depth), ended without any stop (protective, fault or timeout) and tracked its own reference
with a force RMSE below :data:`GUARD_RMSE_N` (1.0 N: about twice the mean tracking error of
the generalized skill on the LWR-4 with the round peg, 0.56 N in
:mod:`sim.insertion.experiment`).

:func:`run_growth` measures the learning curve: a library of 3 depths, then executions at
new depths one at a time; after each one (added or not) the held-out prediction error of the
LWR profile at fixed test depths (against demonstrations of the same teacher,
:func:`sim.insertion.runs.heldout_demo`, measured by
:func:`sim.insertion.summary.prediction_rmse`) and the execution metrics at those depths.

Run: ``python -c "from sim.insertion.growth import run_growth; run_growth(seeds=5,
n_jobs=2, out='growth_out')"`` (213 s wall on 2 loaded cores). Results (2026-12-17, seeds
0-4, LWR-4 round peg, library 16/10/4 cm, offered 13, 7, 15, 5 cm in that order, test
depths 12 and 8 cm; mean [95 % t interval] over seeds):

====  =======  ======================  ======================  ======================
step  library  held-out prediction (N) execution RMSE (N)      duration / ideal
====  =======  ======================  ======================  ======================
0     3        1.108 [0.785, 1.432]    0.534 [0.412, 0.657]    1.010 [1.001, 1.018]
1     4        1.145 [0.793, 1.498]    0.530 [0.393, 0.666]    1.009 [1.002, 1.017]
2     5        1.107 [0.770, 1.445]    0.443 [0.343, 0.542]    1.005 [1.002, 1.008]
3     6        1.109 [0.773, 1.446]    0.446 [0.347, 0.546]    1.005 [1.002, 1.008]
4     7        1.104 [0.768, 1.439]    0.455 [0.349, 0.561]    1.006 [1.002, 1.009]
====  =======  ======================  ======================  ======================

Every offered execution passed the guard (own-reference RMSE 0.32-0.88 N, no stop, all
successful; 10/10 test executions successful at every step). The held-out prediction
error of the teacher's forces stays flat (step 4 - step 0, paired: -0.005 N [-0.033,
0.023]), while the execution's tracking error falls by 0.080 N [0.047, 0.112] (15 %),
mostly after the 7 cm execution joined. The library does not learn more about the
teacher: it learns the forces the robot itself produces under its admittance law, so
the reference moves towards what the controller can track (self-consistency, not
better prediction). No drift over four additions; a longer chain, or executions at the
library's edge, were not measured.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from asm.phase import ALPHA_S_DEFAULT

__all__ = [
    "CURVE_FIELDS",
    "GUARD_RMSE_N",
    "accept_execution",
    "growth_curve",
    "run_growth",
    "summarize_growth",
]

#: Largest force-tracking RMSE (N, against the execution's own reference) of an execution
#: that may become a demonstration.
GUARD_RMSE_N = 1.0

#: The fields of one point of the learning curve (:func:`growth_curve`).
CURVE_FIELDS = (
    "seed",
    "step",
    "offered_depth_cm",
    "accepted",
    "reason",
    "candidate_rmse_N",
    "n_demos",
    "prediction_rmse_N",
    "force_rmse_N",
    "relative_duration",
    "successes",
    "stops",
)


def accept_execution(res: Any, rmse_threshold: float = GUARD_RMSE_N) -> tuple[bool, str]:
    """Decide whether an execution may become a demonstration.

    Parameters
    ----------
    res : ExecutionResult
        The execution (:func:`sim.insertion.execution.execute`).
    rmse_threshold : float, default=GUARD_RMSE_N
        Largest force RMSE against its own reference (N).

    Returns
    -------
    accepted : bool
    reason : str
        ``"accepted"``, or why not: ``"stopped: <reason>"`` (any early end: protective
        stop, simulation fault, timeout), ``"failed"`` (no success), ``"force RMSE x.xx N >
        threshold"``, ``"no recording"``.

    Examples
    --------
    A run that was protectively stopped is rejected whatever its forces.
    """
    if not (np.isfinite(rmse_threshold) and rmse_threshold > 0):
        raise ValueError(f"rmse_threshold: expected a positive force (N), got {rmse_threshold!r}")
    if res.stop_reason or res.protective_stop:
        return False, f"stopped: {res.stop_reason or 'protective stop'}"
    if not res.success:
        return False, "failed"
    rmse = res.force_rmse()
    if not rmse < rmse_threshold:
        return False, f"force RMSE {rmse:.2f} N > {rmse_threshold:g} N"
    if res.recording is None:
        return False, "no recording"
    return True, "accepted"


def _execute(robot: str, peg: str, skill: Any, depth: float, seed: int, record: bool) -> Any:
    from asm.skill import Skill
    from sim.insertion.execution import execute
    from sim.insertion.plates import make_env
    from sim.insertion.runs import default_adapter
    from sim.insertion.schemes import CartesianAdmittance

    sk = Skill(skill.movement, skill.sensory_model, [depth])
    env = make_env(robot, peg, depth, seed)
    scheme = CartesianAdmittance(adapter=default_adapter(robot))
    return execute(env, sk, scheme=scheme, alpha_s=ALPHA_S_DEFAULT, record=record)


def _evaluate(robot, peg, skill, test_depths, heldout, seed) -> dict[str, Any]:
    """Held-out prediction error and execution metrics at the test depths (means)."""
    from sim.insertion.summary import prediction_rmse

    pred = [
        prediction_rmse(skill.sensory_model.profile([h]), d)
        for h, d in zip(test_depths, heldout, strict=True)
    ]
    runs = [_execute(robot, peg, skill, h, seed, False) for h in test_depths]
    done = [r for r in runs if not r.stop_reason]
    return {
        "prediction_rmse_N": float(np.mean(pred)),
        "force_rmse_N": float(np.mean([r.force_rmse() for r in runs])),
        "relative_duration": (
            float(np.mean([r.relative_duration for r in done])) if done else float("nan")
        ),
        "successes": int(sum(bool(r.success) for r in runs)),
        "stops": int(sum(bool(r.stop_reason) for r in runs)),
    }


def growth_curve(
    seed: int,
    *,
    robot: str = "lwr4",
    peg: str = "round",
    start_depths: Sequence[float] = (0.16, 0.10, 0.04),
    new_depths: Sequence[float] = (0.13, 0.07, 0.15, 0.05),
    test_depths: Sequence[float] = (0.12, 0.08),
    rmse_threshold: float = GUARD_RMSE_N,
    recording: str | None = None,
) -> list[dict[str, Any]]:
    """One learning curve: start from a library, execute at new depths, grow, re-measure.

    Parameters
    ----------
    seed : int
        The teacher's variability and habits (library and held-out demonstrations) and the
        environment's seed of the executions.
    robot, peg : str, default="lwr4", "round"
    start_depths : sequence of float, default=(0.16, 0.10, 0.04)
        Depths of the initial library (m).
    new_depths : sequence of float, default=(0.13, 0.07, 0.15, 0.05)
        Depths executed one at a time (m); each successful execution may be added.
    test_depths : sequence of float, default=(0.12, 0.08)
        Fixed evaluation depths (m), outside both lists.
    rmse_threshold : float, default=GUARD_RMSE_N
        The guard's force-tracking threshold (N), :func:`accept_execution`.
    recording : {"replayed", "guided"} or None, default=None
        How the initial library's and the held-out demonstrations' wrench is recorded
        (:func:`sim.insertion.demonstrator.demonstrate`; ``None`` the paper's per robot).

    Returns
    -------
    list of dict
        ``1 + len(new_depths)`` points with :data:`CURVE_FIELDS`: ``step`` 0 is the initial
        library (``offered_depth_cm`` None); ``accepted`` / ``reason`` say what the guard
        decided, ``candidate_rmse_N`` the offered execution's own tracking RMSE,
        ``n_demos`` the library size after the step, and the means over ``test_depths`` of
        the held-out ``prediction_rmse_N`` (N), the execution ``force_rmse_N`` (N, against
        its own reference), ``relative_duration`` (finished runs) and the counts
        ``successes`` and ``stops``.
    """
    from asm.skill import Skill
    from sim.insertion.demonstrator import record_library
    from sim.insertion.runs import heldout_demo
    from sim.insertion.variance import fit_skill_models

    seed = int(seed)
    lib = record_library(robot, peg, list(start_depths), seed=seed, recording=recording)
    movement, model = fit_skill_models(lib)
    skill = Skill(movement, model, [test_depths[0]])
    heldout = [
        heldout_demo(robot, peg, h, seed, k, recording=recording) for k, h in enumerate(test_depths)
    ]
    point = {"seed": seed, "step": 0, "offered_depth_cm": None, "accepted": None}
    point.update({"reason": "", "candidate_rmse_N": float("nan"), "n_demos": len(lib)})
    point.update(_evaluate(robot, peg, skill, test_depths, heldout, seed))
    curve = [point]
    for step, h in enumerate(new_depths, start=1):
        res = _execute(robot, peg, skill, h, seed, True)
        ok, reason = accept_execution(res, rmse_threshold)
        point = {"seed": seed, "step": step, "offered_depth_cm": round(100 * h, 2)}
        point.update({"accepted": ok, "reason": reason, "candidate_rmse_N": res.force_rmse()})
        if ok:
            lib = lib.add(res.recording)
            skill = skill.refit(lib)
            point["n_demos"] = len(lib)
            point.update(_evaluate(robot, peg, skill, test_depths, heldout, seed))
        else:  # the skill is unchanged: so are its measurements
            point["n_demos"] = len(lib)
            point.update({k: curve[-1][k] for k in CURVE_FIELDS[7:]})
        curve.append(point)
    return curve


def summarize_growth(curve: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per step: mean and 95 % interval over seeds of the curve's errors and the counts.

    Returns
    -------
    list of dict
        ``step``, ``n_seeds``, ``accepted`` (count), ``n_demos_mean``, and
        ``<metric>_mean``, ``_lo``, ``_hi`` for ``prediction_rmse_N``, ``force_rmse_N`` and
        ``relative_duration``; ``successes`` and ``stops`` summed.
    """
    from sim.variance_study import mean_interval

    out = []
    for step in sorted({p["step"] for p in curve}):
        sel = [p for p in curve if p["step"] == step]
        row: dict[str, Any] = {"step": step, "n_seeds": len(sel)}
        row["accepted"] = int(sum(bool(p["accepted"]) for p in sel))
        row["n_demos_mean"] = float(np.mean([p["n_demos"] for p in sel]))
        for m in ("prediction_rmse_N", "force_rmse_N", "relative_duration"):
            vals = [p[m] for p in sel if np.isfinite(p[m])]
            mean, lo, hi = mean_interval(vals) if vals else (np.nan,) * 3
            row[f"{m}_mean"], row[f"{m}_lo"], row[f"{m}_hi"] = mean, lo, hi
        row["successes"] = int(sum(p["successes"] for p in sel))
        row["stops"] = int(sum(p["stops"] for p in sel))
        out.append(row)
    return out


def plot_growth(summary: list[dict[str, Any]], path: Path | None = None) -> Any:
    """Learning curve: held-out prediction RMSE and execution RMSE against the step.

    One point per step (the mean over seeds), its 95 % interval shaded when there are two
    seeds or more; the steps are whole numbers. Returns the figure (written to ``path``
    when given).
    """
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    from sim.variance_study import save_seed_figure

    fig = Figure(figsize=(9.6, 3.4), layout="constrained")
    axes = fig.subplots(1, 3)
    x = np.array([r["step"] for r in summary])
    spread = bool(summary) and int(summary[0]["n_seeds"]) > 1
    for ax, m, title in zip(
        axes,
        ("prediction_rmse_N", "force_rmse_N", "relative_duration"),
        ("held-out prediction RMSE (N)", "execution force RMSE (N)", "duration / ideal"),
        strict=True,
    ):
        mean = np.array([r[f"{m}_mean"] for r in summary])
        ax.plot(x, mean, "o-", color="C0", label="mean over seeds" if spread else "one seed")
        if spread:
            lo = np.array([r[f"{m}_lo"] for r in summary])
            hi = np.array([r[f"{m}_hi"] for r in summary])
            ax.fill_between(x, lo, hi, color="C0", alpha=0.2, label="95 % interval")
        lo_y, hi_y = ax.get_ylim()
        mid, half = (lo_y + hi_y) / 2, max((hi_y - lo_y) / 2, 0.02 * abs(np.nanmean(mean)))
        ax.set_ylim(mid - half, mid + half)  # a change of a few per mille stays small
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.set_xlabel("executions offered (step)")
        ax.set_ylabel(title)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    title = "library growing with its executions, LWR-4 round peg, {seeds}"
    return save_seed_figure(fig, title, summary, path)


def run_growth(
    seeds: int | Sequence[int] = 5,
    n_jobs: int = 1,
    out: str | Path | None = None,
    **kwargs: Any,
) -> dict[str, Any]:
    """Measure the learning curve over seeds; write the tables and the figure.

    Parameters
    ----------
    seeds : int or sequence of int, default=5
        Number of seeds (0, 1, ...) or the seeds (one curve each, :func:`growth_curve`).
    n_jobs : int, default=1
        joblib workers (one task per seed).
    out : path or None, default=None
        Folder of ``growth_curve.csv/.md`` (every point), ``growth_summary.csv/.md`` (per
        step, :func:`summarize_growth`) and ``growth.png``; nothing written when None.
    **kwargs
        Passed to :func:`growth_curve` (``start_depths``, ``new_depths``, ``test_depths``,
        ``rmse_threshold``, ``robot``, ``peg``, ``recording``).

    Returns
    -------
    dict
        ``curve`` (every point) and ``summary``.
    """
    from sim.insertion.runs import run_parallel, seed_list

    th = kwargs.get("rmse_threshold", GUARD_RMSE_N)
    if not (np.isfinite(th) and th > 0):
        raise ValueError(f"rmse_threshold: expected a positive force (N), got {th!r}")
    fn = partial(growth_curve, **kwargs)
    curves = run_parallel(fn, [(s,) for s in seed_list(seeds)], n_jobs, True, "growth")
    curve = [p for c in curves for p in c]
    summary = summarize_growth(curve)
    if out is not None:
        from sim.insertion.summary import write_study

        tables = {"growth_curve": curve, "growth_summary": summary}
        write_study(out, tables, "growth.png", partial(plot_growth, summary))
    return {"curve": curve, "summary": summary}
