"""``asm cv --score execution``: closed-loop cross-validation, its rows and its summary.

Each (model, split) pair is one task, run over ``--jobs`` processes with progress on stderr
(:func:`sim.insertion.runs.run_parallel`); the rows come back in the sequential order. Every
row names why an execution did not succeed (``stop_reason``), and the summary keeps the
successful executions apart from the failed ones: ``rmse_N_mean`` is the mean over the
successes, ``failed`` counts the others. At the end depths of a library held out one at a
time, the model and the movement must extrapolate beyond the depths they were fitted on, and
those executions are the ones that fail (a timeout at the shallowest depth, short of the
bottom at the deepest).
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

__all__ = [
    "OneSplit",
    "cv_text",
    "execution_row",
    "execution_summary",
    "insertion_execution_rows",
    "pushing_execution_rows",
]


class OneSplit:
    """A splitter yielding one given ``(train, test)`` pair (scores one fold at a time)."""

    def __init__(self, train: np.ndarray, test: np.ndarray) -> None:
        self.train, self.test = train, test

    def split(self, X: Any = None, y: Any = None, groups: Any = None):
        """Yield the one ``(train, test)`` pair."""
        yield self.train, self.test


def _tasks(args: argparse.Namespace, models: list[Any], scorer: Any, X, y, groups, cv) -> list:
    """One task per model and split, in the order the sequential loop runs them."""
    return [
        ([name], [model], scorer, X, y, groups, OneSplit(train, test))
        for name, model in zip(args.model, models, strict=True)
        for train, test in cv.split(X, y, groups)
    ]


def insertion_execution_rows(
    args: argparse.Namespace, models: list[Any], X, y, groups, cv, library: Any
) -> list[dict]:
    """Execute the skill at each held-out depth of each split; one row per execution.

    Parameters
    ----------
    args : argparse.Namespace
        ``model`` (names), ``robot``, ``peg``, ``scheme``, ``seed``, ``jobs``, ``quiet``,
        ``json``.
    models : list of estimator
        Unfitted sensory models, one per name.
    X, y, groups : ndarray
        The library's table and its depths (m).
    cv : splitter
        ``LeaveOneGroupOut()`` or ``HeldOutConditions()``.
    library : asm.data.DemonstrationLibrary
        The recorded library the movement is generalized from.

    Returns
    -------
    list of dict
        The rows of :func:`execution_row`.
    """
    from sim.cli.run import log_mujoco_into
    from sim.insertion.runs import run_parallel
    from sim.insertion.scoring import InsertionScorer, execution_cv_rows

    log_mujoco_into(None)  # no output folder: MuJoCo's warnings to the console only
    from sim.cli.robot_options import resolve_robots

    robot = resolve_robots([args.robot], args)[0]
    physics = getattr(args, "physics", "bore")
    scorer = InsertionScorer(
        robot=robot,
        peg=args.peg,
        scheme=args.scheme,
        library=library,
        seed=args.seed,
        physics=None if physics == "bore" else physics,
    )
    tasks = _tasks(args, models, scorer, X, y, groups, cv)
    quiet = bool(args.quiet or args.json)
    done = run_parallel(execution_cv_rows, tasks, args.jobs, quiet, "executions")
    return [execution_row(r) for rows in done for r in rows]


def pushing_execution_rows(
    args: argparse.Namespace, models: list[Any], scorer: Any, X, y, groups
) -> list[dict]:
    """Execute the push at each held-out wrist angle (leave one out), over ``--jobs``.

    Returns the rows of :func:`sim.pushing.model_selection.pushing_cv_rows`, in its order.
    """
    from sklearn.model_selection import LeaveOneGroupOut

    from sim.insertion.runs import run_parallel
    from sim.pushing.model_selection import pushing_cv_rows

    tasks = _tasks(args, models, scorer, X, y, groups, LeaveOneGroupOut())
    quiet = bool(args.quiet or args.json)
    done = run_parallel(pushing_cv_rows, tasks, args.jobs, quiet, "pushes")
    return [r for part in done for r in part]


def _finite(value: Any) -> float | None:
    """Return a finite number as float, anything else (None, NaN) as None."""
    if value is None:
        return None
    v = float(value)
    return v if np.isfinite(v) else None


def execution_row(r: dict[str, Any]) -> dict[str, Any]:
    """Word one closed-loop execution of :func:`sim.insertion.scoring.execution_cv_rows`.

    Parameters
    ----------
    r : dict
        ``model``, ``held_out_cm``, ``force_rmse_N``, ``relative_duration``,
        ``peak_force_N``, ``success``, ``stop_reason``, ``error``.

    Returns
    -------
    dict
        ``model``, ``held_out_cm``, ``rmse_N`` (force-tracking RMSE, N; None if not
        measured), ``relative_duration``, ``peak_force_N``, ``success`` (1, 0 or None when
        the split failed), ``stopped`` (1 for a protective stop, fault or timeout),
        ``stop_reason`` (why the execution did not succeed: the environment's reason, e.g.
        ``"timeout"``, ``"short of the target depth"`` when the movement finished above it,
        None for a success or a failed split) and ``error`` (why the split failed).
    """
    reason = r.get("stop_reason") or None
    if reason is None and r.get("success") is not None and not r["success"]:
        reason = "short of the target depth"
    return {
        "model": r["model"],
        "held_out_cm": r["held_out_cm"],
        "rmse_N": _finite(r.get("force_rmse_N")),
        # the torque-tracking RMSE, once execution_cv_rows reports it (never mixed in)
        **({"rmse_torque_Nm": _finite(r["torque_rmse_Nm"])} if "torque_rmse_Nm" in r else {}),
        "relative_duration": _finite(r.get("relative_duration")),
        "peak_force_N": _finite(r.get("peak_force_N")),
        "success": None if r.get("success") is None else int(bool(r["success"])),
        "stopped": int(bool(r.get("stop_reason"))),  # a protective stop, fault or timeout
        "stop_reason": reason,
        "error": r.get("error"),
    }


def execution_summary(rows: list[dict]) -> list[dict]:
    """Per model: successful and failed closed-loop executions apart.

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`execution_row`.

    Returns
    -------
    list of dict
        ``{"model", "rmse_N_mean", "rmse_torque_Nm_mean", "rmse_mixed_units_mean", "n",
        "failed", "succeeded", "rmse_N_mean_failed"}``: ``rmse_N_mean`` the mean
        force-tracking RMSE over the *successful* executions only (N; None if none
        succeeded), ``succeeded`` their count, ``failed`` the count of the others (the
        split failed, the execution stopped or ended short of the target depth) and
        ``rmse_N_mean_failed`` their mean RMSE where one was measured (N), so a timeout at
        an end depth never hides in the mean of the successes.
    """
    out = []
    for name in dict.fromkeys(r["model"] for r in rows):
        rs = [r for r in rows if r["model"] == name]
        good = [r for r in rs if r.get("success") == 1 and r.get("error") is None]
        bad = [r for r in rs if r not in good]
        out.append(
            {
                "model": name,
                "rmse_N_mean": _mean_of(good, "rmse_N"),
                "rmse_torque_Nm_mean": _mean_of(good, "rmse_torque_Nm"),
                "rmse_mixed_units_mean": None,
                "n": len(rs),
                "failed": len(bad),
                "succeeded": len(good),
                "rmse_N_mean_failed": _mean_of(bad, "rmse_N"),
            }
        )
    return out


def cv_text(rows: list[dict], summary: list[dict], execution: bool = False) -> list[dict]:
    """Return the printed table: each model's rows, then a row with its mean.

    Offline the mean row names the conditions the model failed on; with ``execution``
    its RMSE is the mean over the successful executions and it counts the failed ones
    (their stop reasons are in their own rows).
    """
    key = next((k for k in (rows[0] if rows else {}) if k.startswith("held_out")), "held_out_cm")
    out = []
    for r in summary:
        out.extend(x for x in rows if x["model"] == r["model"])
        mean: dict[str, Any] = {"model": r["model"], key: "mean", "rmse_N": r["rmse_N_mean"]}
        if execution:
            mean["stop_reason"] = (
                f"mean of {r['succeeded']} successful of {r['n']}; {r['failed']} failed"
            )
        elif r["failed"]:
            mean["error"] = f"failed on {r['failed']} of {r['n']} conditions"
        out.append(mean)
    return out


def _mean_of(rows: list[dict], key: str) -> float | None:
    """Return the mean of ``key`` over the rows with a value there (None if none has one)."""
    scored = [r[key] for r in rows if r.get(key) is not None]
    return float(np.mean(scored)) if scored else None
