"""Closed-loop model selection for the box push: offline against executed rankings (issue 14).

The pushing counterpart of :func:`sim.insertion.scoring.closed_loop_model_selection`. Per
seed, :func:`pushing_model_selection` teaches a push at each of several final wrist angles
(:class:`sim.pushing.scoring.PushingScorer`) and cross-validates each registry model over
the angles with ``LeaveOneGroupOut``; fitted on the other angles' demonstrations, it is scored

- *offline*: force RMSE (Fx, Fy; N) of its prediction against the held-out angle's
  demonstrations (:func:`offline_force_rmse`), and
- *in closed loop*: the push taught at the held-out angle executed with ``F_des`` the model's
  profile there, box misplaced by 5 cm (Girgin and Ugur, eqs. 5-6 and Table I), scored by a
  :data:`~sim.pushing.scoring.PUSHING_METRICS` metric (default ``final_pos_error``).

The models are ranked both ways and the rankings compared by Spearman's rho per seed
(:func:`ranking_agreement`); the mean, standard deviation and a 95 % Student-t interval over
seeds are returned, and a figure (offline error against closed-loop score per model and
seed; offline against closed-loop rank) is written with ``out``.

Measured (2026-12-17, ``pushing_model_selection(seeds=10, out=DIR)``: planar arm, wrist
angles 0.7, 0.825, 0.95, 1.075, 1.2 rad, 3 demonstrations each, K1 calibrated per seed
(3.0-4.5), closed loop = the misplaced push's final box error; 40-220 s per seed, one process
on 2 loaded cores). Mean over seeds [95 % Student-t interval]; mean rank of 4:

==========  ===================  =====  ======================  =====  ================
model       offline RMSE (N)     rank   closed final err (cm)   rank   closed F RMSE (N)
==========  ===================  =====  ======================  =====  ================
lwr         1.28 [1.18, 1.38]    1.0    0.870 [0.697, 1.043]    2.8    4.45
interp-gmr  1.33 [1.25, 1.41]    2.0    0.843 [0.675, 1.012]    1.7    4.41
nearest     1.83 [1.67, 1.98]    3.0    0.843 [0.685, 1.002]    1.5    4.64
hmm-gmr     2.23 [2.18, 2.29]    4.0    0.936 [0.778, 1.095]    4.0    4.79
==========  ===================  =====  ======================  =====  ================

Spearman's rho, offline against closed-loop ranking, per seed 0.2, 0.2, 0.8, 0.2, 0.2, 0.4,
0.8, 0.2, 0.2, 0.2: mean 0.34 ± 0.25 (sd) [0.16, 0.52]; of the seed-averaged scores 0.4.
All 200 pushes succeed (no slip, no stop). The offline ranking is the same at every seed;
the closed loop agrees at both ends (the wrist-blind HMM-GMR last, +0.067 cm [0.047, 0.086]
against LWR, paired) and reorders the three wrist-aware models, whose final errors lie
within 0.03 cm of each other (interp-gmr - lwr -0.026 cm [-0.033, -0.020], nearest - lwr
-0.026 [-0.053, 0.000]) against a seed-to-seed spread of 0.25 cm: once the expected contact
force is there, the box ends where the taught push puts it. Ranked by the same executions'
force tracking (``F_des`` against the measured wrench) rho is 0.8 at every seed
(:func:`rho_by_metric`; yaw error 0.72 ± 0.14, path deviation 0.42 ± 0.29).

Baxter (MuJoCo; angles 0.2, 0.45, 0.7 rad; the damped pseudo-inverse on Fx alone, K1 = 1.84,
the closest to Table I of :mod:`sim.pushing.experiment`: ``pushing_model_selection(seeds=10,
env="baxter", K1=1.84, coupling={"K2": (1, 0, 0), "mapping": "damped_pinv"})``, 40-100 s
per seed). Offline RMSE (N) / closed-loop final error (cm), mean [95 %] / mean ranks: lwr
2.27 [2.05, 2.49] / 4.94 [3.64, 6.23], ranks 1.0 / 1.7; interp-gmr 2.60 / 5.01, 2.5 / 2.5;
hmm-gmr 2.76 / 5.02, 3.0 / 2.2; nearest 2.91 / 5.27, 3.5 / 3.6 (no stops, no slips; the
misplaced box ends 4-5 cm off with any model). Rho per seed 0, 0.8, -0.2, 0.8, 0.8, 1, 0.4,
0.8, 0.4, -0.4: mean 0.44 ± 0.49 [0.09, 0.79]; of the seed-averaged scores 1.0. Paired
against LWR: nearest +0.33 cm [0.06, 0.61], interp-gmr +0.08 [-0.03, 0.18], hmm-gmr +0.09
[-0.06, 0.23]. By force tracking rho is 0.02 ± 0.53 here.

One seed's folds from the command line: ``asm cv --task pushing --score execution --model
interp-gmr,hmm-gmr,lwr,nearest --seed 0`` (:mod:`sim.cli.cv`); the ranking over seeds:
``python -c "from sim.pushing.model_selection import pushing_model_selection as p;
p(seeds=5, out='pushing_selection')"``.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Mapping, Sequence
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from sim.pushing._selection_report import selection_figure
from sim.pushing.scoring import PUSHING_METRICS, PushingScorer
from sim.scoring_report import rank

__all__ = [
    "DEFAULT_MODELS",
    "SELECTION_WRISTS",
    "offline_force_rmse",
    "pushing_cv_rows",
    "pushing_model_selection",
    "ranking_agreement",
    "rho_by_metric",
    "selection_figure",
    "selection_model",
    "selection_scorer",
]

#: registry names compared by default
DEFAULT_MODELS = ("interp-gmr", "hmm-gmr", "lwr", "nearest")

#: final wrist angles (rad) of the taught pushes per environment: the generalization
#: experiment's range (:data:`sim.pushing.generalization.GENERALIZATION_WRISTS`), planar in
#: five steps
SELECTION_WRISTS = {
    "planar": (0.7, 0.825, 0.95, 1.075, 1.2),
    "baxter": (0.2, 0.45, 0.7),
    "mujoco": (0.2, 0.45, 0.7),  # an arm of your own: Baxter's units (sim.pushing.mujoco_env)
}

_CLOSED_FIELDS = (
    ("final_pos_error", "final_pos_error_cm", 100.0),
    ("final_yaw_error", "final_yaw_error_deg", 180.0 / math.pi),
    ("path_deviation", "path_deviation_cm", 100.0),
    ("force_rmse", "closed_force_rmse_N", 1.0),
)


def selection_model(name: str) -> Any:
    """Build a force model by registry name with the experiments' settings.

    The model's preset (:func:`asm.registry.make_preset`), as in the insertion experiment:
    Girgin and Ugur's 10 states for the mixtures (seeded), a query at an end angle (outside
    the training angles) answered by the nearest (``"lwr"``) or clamped (``"interp-gmr"``)
    angle.

    Parameters
    ----------
    name : str
        A registry name (:mod:`asm.registry`) or a preset name.

    Returns
    -------
    estimator
        Unfitted.
    """
    from asm.registry import make_preset

    return make_preset(name)


def offline_force_rmse(
    estimator: Any, X: ArrayLike, y: ArrayLike, force_cols: Sequence[int] = (0, 1)
) -> float:
    """RMS force error of a prediction: ``sqrt(mean_t ||F_pred - F||^2)`` over ``force_cols``.

    The offline counterpart of the closed-loop ``force_rmse`` of
    :func:`sim.pushing.scoring.push_figures` (the same channels and norm).

    Parameters
    ----------
    estimator : estimator
        Fitted force model.
    X : array-like of shape (n_samples, 2)
        ``[wrist (rad), s]``.
    y : array-like of shape (n_samples, n_channels)
        Compensated wrench of the held-out demonstrations (N, N m).
    force_cols : sequence of int, default=(0, 1)
        Columns of the force channels (Fx, Fy).

    Returns
    -------
    float
        RMSE (N), lower better.
    """
    cols = list(force_cols)
    d = np.asarray(estimator.predict(X))[:, cols] - np.asarray(y)[:, cols]
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


def ranking_agreement(offline_error: Sequence[float], closed_score: Sequence[float]) -> float:
    """Spearman's rho between the offline ranking (lower error better) and the closed-loop one.

    Parameters
    ----------
    offline_error : sequence of float
        Per model, lower better (e.g. force RMSE, N).
    closed_score : sequence of float
        Per model, higher better (a :class:`PushingScorer` score).

    Returns
    -------
    float
        1 when the rankings agree, -1 when reversed; NaN when either is constant (ties are
        given their average rank).

    Examples
    --------
    >>> ranking_agreement([0.5, 1.0, 2.0], [-0.1, -0.2, -0.3])
    1.0
    """
    from scipy.stats import spearmanr

    a, b = -np.asarray(offline_error, float), np.asarray(closed_score, float)
    if a.shape != b.shape or a.size < 2:
        raise ValueError(
            f"closed_score: expected as many scores as offline_error (>= 2), got {a.size}, {b.size}"
        )
    if np.ptp(a) == 0 or np.ptp(b) == 0 or not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        return math.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return float(spearmanr(a, b).statistic)


def pushing_cv_rows(
    names: Sequence[str],
    models: Sequence[Any],
    scorer: PushingScorer,
    X: ArrayLike,
    y: ArrayLike,
    groups: ArrayLike,
    cv: Any,
    metric: str = "final_pos_error",
) -> list[dict[str, Any]]:
    """Offline and closed-loop cross-validation of pushing force models, one row per fold.

    For each split the model is fitted once on the training rows; its offline force RMSE is
    measured on the test rows and the push is executed at each held-out wrist angle
    (:meth:`PushingScorer.execute_all`). A model that fails to fit or execute fills the
    split's rows with the reason.

    Parameters
    ----------
    names : sequence of str
        Labels (the ``model`` column).
    models : sequence of estimator
        Unfitted force models.
    scorer : PushingScorer
        Holds the taught pushes.
    X, y, groups : array-like
        :meth:`PushingScorer.table`.
    cv : splitter
        E.g. ``LeaveOneGroupOut()``.
    metric : str, default="final_pos_error"
        The :data:`PUSHING_METRICS` name of the ``closed_loop_<metric>`` column (the
        scorer's score of that push, higher better).

    Returns
    -------
    list of dict
        ``model``, ``held_out_wrist`` (rad), ``rmse_N`` (offline, held-out demonstrations),
        ``final_pos_error_cm``, ``final_yaw_error_deg``, ``path_deviation_cm``,
        ``closed_force_rmse_N``, ``closed_loop_<metric>``, ``success``, ``slipped``,
        ``stopped`` (0/1), ``error`` (None, or why the split failed; then only ``model``,
        ``held_out_wrist``, ``rmse_N`` = None and ``error``).
    """
    from sklearn.base import clone

    from asm.model_selection import held_out_conditions

    Xa, ya, g = np.asarray(X, float), np.asarray(y, float), np.asarray(groups).reshape(-1)
    score_key, sign = PUSHING_METRICS[metric]
    rows = []
    for name, model in zip(names, models, strict=True):
        for train, test in cv.split(Xa, ya, g):
            conds = held_out_conditions(Xa[test])
            try:
                est = clone(model).fit(Xa[train], ya[train])
                offline = [offline_force_rmse(est, *_at(Xa[test], ya[test], p)) for p in conds]
                done = [(r, None) for _, r in scorer.execute_all(est, Xa[test])]
            except (ValueError, RuntimeError, np.linalg.LinAlgError) as exc:
                offline, done = [None] * len(conds), [({}, str(exc))] * len(conds)
            for p, rmse, (r, err) in zip(conds, offline, done, strict=True):
                row: dict[str, Any] = {"model": name, "held_out_wrist": float(p[0]), "rmse_N": rmse}
                if err is None:
                    for key, col, unit in _CLOSED_FIELDS:
                        row[col] = unit * float(r[key])
                    row[f"closed_loop_{metric}"] = sign * float(r[score_key])
                    row.update(
                        success=int(bool(r["success"])),
                        slipped=int(bool(r["slipped"])),
                        stopped=int(bool(r["stop_reason"])),
                    )
                row["error"] = err
                rows.append(row)
    return rows


def _at(X: np.ndarray, y: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return the rows of ``X``, ``y`` at the task parameters ``p``."""
    sel = np.all(X[:, : len(p)] == p, axis=1)
    return X[sel], y[sel]


def _closed_score(rows: list[dict[str, Any]], metric: str) -> float:
    """Return the mean score (higher better) over held-out angles; NaN if one failed."""
    key = f"closed_loop_{metric}"
    if not rows or any(r["error"] is not None for r in rows):
        return math.nan
    return float(np.mean([r[key] for r in rows]))


def selection_scorer(
    env: str = "planar",
    wrists: Sequence[float] = SELECTION_WRISTS["planar"],
    seed: int = 0,
    K1: float | None = None,
    misplacement: float = 0.05,
    n_demos: int = 3,
    coupling: Mapping[str, Any] | None = None,
    robot: Any = None,
) -> tuple[PushingScorer, np.ndarray, np.ndarray, np.ndarray]:
    """Return the scorer of one seed and its table ``X = [wrist, s]``, ``y``, ``groups``.

    Parameters
    ----------
    env : {"planar", "baxter", "mujoco"}
    wrists : sequence of float
        Final wrist angles (rad) of the taught pushes.
    seed : int
        See :class:`PushingScorer`.
    K1 : float, optional
        Coupling gain; default :func:`sim.pushing.experiment.calibrated_gain` of the middle
        angle's push (the gain at which a missing expected force moves the gripper 5 cm).
    misplacement : float
        Box misplacement (m) of the scored pushes.
    n_demos : int
        Demonstrations per wrist angle.
    coupling : mapping, optional
        ``K2`` and ``mapping`` of the :class:`PushingScorer` (K1 calibrated with that mapping).
    robot : RobotDescription, optional
        The arm of ``env="mujoco"``.

    Returns
    -------
    scorer : PushingScorer
    X : ndarray of shape (n_samples, 2)
    y : ndarray of shape (n_samples, n_channels)
    groups : ndarray of shape (n_samples,)
    """
    from sim.pushing.experiment import calibrated_gain

    wrists = tuple(float(w) for w in wrists)
    base = PushingScorer(env, wrists, seed=seed, n_demos=n_demos, robot=robot)
    X, y, g = base.table()
    kw = dict(coupling or {})
    if K1 is None:
        mid = base.skills()[wrists[len(wrists) // 2]]
        arm = None if robot is None else {"robot": robot}
        K1 = calibrated_gain(mid, env, mapping=kw.get("mapping", "transpose"), env_kwargs=arm)
    scorer = PushingScorer(
        env,
        wrists,
        K1=K1,
        misplacement=misplacement,
        seed=seed,
        n_demos=n_demos,
        robot=robot,
        **kw,
    )
    return scorer, X, y, g


def _seed_rows(seed: int, names: tuple, settings: tuple) -> tuple[list[dict], list[dict]]:
    """Fold rows and model rows of :func:`pushing_model_selection` for one seed."""
    from sklearn.model_selection import LeaveOneGroupOut

    env, wrists, metric, K1, misplacement, n_demos, coupling = settings
    scorer, X, y, g = selection_scorer(env, wrists, seed, K1, misplacement, n_demos, coupling)
    K1 = scorer.K1
    models = [selection_model(n) for n in names]
    folds = pushing_cv_rows(names, models, scorer, X, y, g, LeaveOneGroupOut(), metric)
    for r in folds:
        r["seed"] = seed
    model_rows = []
    for name in names:
        rs = [r for r in folds if r["model"] == name]
        off = [r["rmse_N"] for r in rs]
        model_rows.append(
            {
                "seed": seed,
                "model": name,
                "K1": float(K1),
                "offline_logo_rmse_N": float(np.mean(off)) if None not in off else math.nan,
                f"closed_loop_{metric}": _closed_score(rs, metric),
                "final_pos_error_cm": float(
                    np.mean([r.get("final_pos_error_cm", np.nan) for r in rs])
                ),
                "successes": int(sum(r.get("success") or 0 for r in rs)),
                "failed": int(sum(r["error"] is not None for r in rs)),
            }
        )
    off_rank = rank([-r["offline_logo_rmse_N"] for r in model_rows])
    closed_rank = rank([r[f"closed_loop_{metric}"] for r in model_rows])
    for r, a, b in zip(model_rows, off_rank, closed_rank, strict=True):
        r["rank_offline"], r["rank_closed_loop"] = a, b
    return folds, model_rows


def pushing_model_selection(
    models: Sequence[str] = DEFAULT_MODELS,
    seeds: int | Sequence[int] = 5,
    metric: str = "final_pos_error",
    *,
    env: str = "planar",
    wrists: Sequence[float] | None = None,
    K1: float | None = None,
    misplacement: float = 0.05,
    n_demos: int = 3,
    n_jobs: int = 1,
    out: str | Path | None = None,
    coupling: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Rank pushing force models offline and in closed loop over held-out wrist angles.

    Parameters
    ----------
    models : sequence of str, default=DEFAULT_MODELS
        Registry names (:func:`selection_model`), at least two.
    seeds : int or sequence of int, default=5
        Number of seeds (0, 1, ...) or the seeds (demonstrations, executions).
    metric : str, default="final_pos_error"
        Closed-loop metric, a name of :data:`PUSHING_METRICS`.
    env : {"planar", "baxter"}, default="planar"
    wrists : sequence of float, optional
        Final wrist angles (rad), at least three; default :data:`SELECTION_WRISTS` of ``env``.
    K1 : float, optional
        Coupling gain; default :func:`sim.pushing.experiment.calibrated_gain` of each seed's
        middle-angle push.
    misplacement : float, default=0.05
        Box misplacement (m) of the scored pushes.
    n_demos : int, default=3
        Demonstrations per wrist angle.
    n_jobs : int, default=1
        joblib workers, one task per seed.
    out : path, optional
        Folder for ``pushing_model_selection_folds.csv/.md`` (per seed, model, held-out
        angle), ``pushing_model_selection_models.csv/.md`` (per seed and model) and
        ``pushing_model_selection.png``.
    coupling : mapping, optional
        ``K2`` and ``mapping`` of the scored pushes, e.g. ``{"K2": (1, 0, 0), "mapping":
        "damped_pinv"}`` on Baxter (:class:`PushingScorer`).

    Returns
    -------
    dict
        ``folds``, ``models`` (offline RMSE in N, closed-loop score, ranks), ``rho`` (seed ->
        Spearman's rho), ``rho_mean``, ``rho_std`` (ddof 1), ``rho_interval`` (95 %
        Student-t), ``summary`` (per model: means over seeds and mean ranks), ``figure``
        (path or None), ``wall_s``.
    """
    from sim.study import run_parallel
    from sim.variance_study import mean_interval

    names, w, seed_list = _checked(models, seeds, metric, env, wrists)
    t0 = time.perf_counter()
    K1 = None if K1 is None else float(K1)
    PushingScorer(env, w, K1=K1 or 1.0, **(coupling or {}))  # a bad K2 or mapping fails here
    settings = (env, w, metric, K1, float(misplacement), n_demos, dict(coupling or {}))
    tasks = [(s, names, settings) for s in seed_list]
    done = run_parallel(_seed_rows, tasks, n_jobs, True, "pushing model selection")
    folds = [r for f, _ in done for r in f]
    model_rows = [r for _, m in done for r in m]
    closed = f"closed_loop_{metric}"
    rho = {}
    for s, (_, m) in zip(seed_list, done, strict=True):
        rho[s] = ranking_agreement([r["offline_logo_rmse_N"] for r in m], [r[closed] for r in m])
    finite = [v for v in rho.values() if np.isfinite(v)]
    mean, lo, hi = mean_interval(finite) if finite else (math.nan,) * 3
    summary = _summary(model_rows, names, metric)
    result = {
        "folds": folds,
        "models": model_rows,
        "rho": rho,
        "rho_mean": mean,
        "rho_std": float(np.std(finite, ddof=1)) if len(finite) > 1 else math.nan,
        "rho_interval": (lo, hi),
        "rho_of_means": ranking_agreement(
            [r["offline_logo_rmse_N"] for r in summary], [r[closed] for r in summary]
        ),
        "rho_by_metric": rho_by_metric(folds),
        "summary": summary,
        "figure": None,
        "wall_s": time.perf_counter() - t0,
    }
    if out is not None:
        from sim.study import write_study

        tables = {
            "pushing_model_selection_folds": folds,
            "pushing_model_selection_models": model_rows,
            "pushing_model_selection_summary": summary,
        }
        plot = partial(selection_figure, model_rows, rho, metric)
        o = write_study(out, tables, "pushing_model_selection.png", plot)
        result["figure"] = str(o / "pushing_model_selection.png")
    return result


def rho_by_metric(folds: list[dict[str, Any]]) -> dict[str, dict[int, float]]:
    """Spearman's rho of the offline ranking against each closed-loop figure's, per seed.

    Parameters
    ----------
    folds : list of dict
        The ``folds`` rows of :func:`pushing_model_selection` (``seed``, ``model``,
        ``rmse_N`` and the closed-loop figures, each lower better).

    Returns
    -------
    dict
        ``final_pos_error_cm``, ``final_yaw_error_deg``, ``path_deviation_cm``,
        ``closed_force_rmse_N`` -> seed -> rho (NaN where a model failed on a fold).
    """
    out: dict[str, dict[int, float]] = {}
    for _, col, _unit in _CLOSED_FIELDS:
        out[col] = {}
        for seed in dict.fromkeys(r["seed"] for r in folds):
            rs = [r for r in folds if r["seed"] == seed]
            names = list(dict.fromkeys(r["model"] for r in rs))
            if any(r["error"] is not None for r in rs):
                out[col][seed] = math.nan
                continue
            off = [np.mean([r["rmse_N"] for r in rs if r["model"] == n]) for n in names]
            cl = [-np.mean([r[col] for r in rs if r["model"] == n]) for n in names]
            out[col][seed] = ranking_agreement(off, cl)
    return out


def _checked(
    models: Sequence[str], seeds: Any, metric: str, env: str, wrists: Any
) -> tuple[tuple[str, ...], tuple[float, ...], list[int]]:
    """Validate the arguments of :func:`pushing_model_selection` before any push."""
    names = tuple(models)
    if len(names) < 2:
        raise ValueError(f"models: expected at least two models to rank, got {names!r}")
    for n in names:
        selection_model(n)  # an unknown name fails here
    if metric not in PUSHING_METRICS:
        raise ValueError(f"metric: expected one of {', '.join(PUSHING_METRICS)}, got {metric!r}")
    if env not in SELECTION_WRISTS:
        raise ValueError(f"env: expected 'planar' or 'baxter', got {env!r}")
    w = tuple(float(v) for v in (SELECTION_WRISTS[env] if wrists is None else wrists))
    if len(set(w)) < 3:
        raise ValueError(f"wrists: expected at least three distinct angles (rad), got {w!r}")
    seed_list = list(range(int(seeds))) if np.ndim(seeds) == 0 else [int(s) for s in seeds]
    if not seed_list:
        raise ValueError("seeds: expected at least one seed")
    return names, w, seed_list


def _summary(model_rows: list[dict], names: Sequence[str], metric: str) -> list[dict]:
    """Per model: offline RMSE and closed-loop score averaged over seeds, mean ranks."""
    closed = f"closed_loop_{metric}"
    out = []
    for name in names:
        rs = [r for r in model_rows if r["model"] == name]
        out.append(
            {
                "model": name,
                "n_seeds": len(rs),
                "offline_logo_rmse_N": float(np.mean([r["offline_logo_rmse_N"] for r in rs])),
                "offline_logo_rmse_N_std": float(np.std([r["offline_logo_rmse_N"] for r in rs])),
                closed: float(np.mean([r[closed] for r in rs])),
                f"{closed}_std": float(np.std([r[closed] for r in rs])),
                "mean_rank_offline": float(np.mean([r["rank_offline"] for r in rs])),
                "mean_rank_closed_loop": float(np.mean([r["rank_closed_loop"] for r in rs])),
            }
        )
    return out
