"""Cross-validation of sensory models scored by executing the peg-in-hole skill in simulation.

:class:`InsertionScorer` is an :class:`asm.model_selection.ExecutionScorer` whose executions
are the insertions of Kramberger et al. 2016, §IV: at each held-out depth of a test fold the
movement generalized at that depth (LWR over the library's DMP parameters, eq. 6) and the
sensory model fitted on the training folds (the reference forces, eqs. 4-13) make a skill,
executed with the on-line adaptation of §III-C (:func:`sim.insertion.runs.run_one`, as in
:mod:`sim.insertion.experiment`). It works as ``scoring=`` in ``cross_validate``,
``cross_val_score`` and ``GridSearchCV`` with ``groups=depth``::

    scorer = InsertionScorer(metric="force_rmse")
    X, y, depth = scorer.table()  # the library, recorded once and cached
    cross_validate(make_model("lwr", out_of_range="nearest"), X, y, groups=depth,
                   cv=LeaveOneGroupOut(), scoring=scorer)

The movement generalizer needs the recorded library (poses), which the estimator table does
not hold, so the scorer holds it; the movement used at a held-out depth is fitted on the
library *without* the test fold's depths (for the paper's evaluation depths, which are not
library depths, that is the whole library, as in the experiment). The estimator's training
rows come from ``X``/``y`` as usual. ``table(held_out=EVAL_DEPTHS)`` appends one held-out
demonstration per evaluation depth (:func:`sim.insertion.runs.heldout_demo`), so that
``cv=HeldOutConditions()`` scores the paper's split -- in closed loop with this scorer, and
offline (``"neg_root_mean_squared_error"``) against the held-out demonstrations.

:func:`execution_cv_rows` is the per-depth table of a closed-loop cross-validation (what
``asm cv LIBRARY --score execution`` prints); :func:`closed_loop_model_selection` ranks models
offline and in closed loop, compares the rankings (Spearman's rho) and runs a bandwidth search
both ways, writing a figure and tables. One execution (:class:`InsertionExecutor`,
:func:`execution_figures`) is :mod:`sim.insertion.scoring_executor`'s, the caches of the
recorded library and the held-out demonstrations :mod:`sim.insertion.scoring_cache`'s (both
re-exported here).

Measured (``closed_loop_model_selection(seeds=(s,), bandwidths=(0.015, 0.03, 0.045, 0.06,
0.09))`` for s = 0, 1, 2; LWR-4 round peg; force RMSE in N, lower better). Offline: leave
one library depth out / held-out demonstrations; closed loop: tracking of the model's own
reference at the six evaluation depths (seed 0: LWR 0.561, nearest 0.647 N, the
experiment's rows). Ranks per seed (offline LOO, closed loop): seed 0 lwr 1/2, nearest 3/3,
interp-gmr 2/1 (rho 0.5); seed 1 1/1, 3/3, 2/2 (rho 1.0); seed 2 2/2, 3/1, 1/3 (rho -1.0);
mean rho 0.17. Means over seeds: lwr 1.42 / 1.14 / 0.50, nearest 1.65 / 1.31 / 0.58,
interp-gmr 1.47 / 1.16 / 0.52. Offline, lwr < interp-gmr < nearest at every seed but one
(leave-one-out at seed 2: interp-gmr 1.026 < lwr 1.037); the closed loop reorders the close
models (within 0.03 N) and, at seed 2, ranks nearest first: tracking one's *own* reference rewards a
reference that is easy to track, not one that is right. LWR bandwidth 1.5 / 3 / 4.5 / 6 / 9
cm: offline LOO 1.45 / 1.45 / 1.69 / 1.66 / 1.52, held-out 1.14 / 1.14 / 1.13 / 1.13 /
1.13, closed loop 0.502 / 0.502 / 0.498 / 0.511 / 0.533 -- the closed loop and the held-out
search both pick 4.5 cm, leave-one-out picks 1.5-3 cm; the differences are <= 0.04 N.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm.model_selection import ExecutionScorer, held_out_conditions
from asm.phase import ALPHA_S_DEFAULT
from sim.insertion.experiment import EVAL_DEPTHS, LIBRARY_DEPTHS, ExperimentConfig
from sim.insertion.schemes import SCHEMES
from sim.insertion.scoring_cache import HELD_OUT_CACHE_SIZE, LIBRARY_CACHE_SIZE
from sim.insertion.scoring_cache import LRUCache as _LRUCache
from sim.insertion.scoring_executor import InsertionExecutor, execution_figures
from sim.scoring_report import figure, rank

__all__ = [
    "HELD_OUT_CACHE_SIZE",
    "LIBRARY_CACHE_SIZE",
    "InsertionExecutor",
    "InsertionScorer",
    "closed_loop_model_selection",
    "execution_cv_rows",
    "execution_figures",
    "force_rmse_score",
    "method_model",
]

_LIBRARIES = _LRUCache(LIBRARY_CACHE_SIZE)  # (robot, peg, depths, seed) -> recorded library
_HELD_OUT = _LRUCache(HELD_OUT_CACHE_SIZE)  # (robot, peg, depth, seed, k) -> demonstration


def _robot_key(robot) -> Any:
    """Return a shipped arm's name, or a description's model key (its :attr:`key`)."""
    return robot if isinstance(robot, str) else robot.key


def method_model(name: str) -> Any:
    """Build a sensory model by registry name with the experiments' settings.

    The model's preset (:func:`asm.registry.make_preset`, :data:`asm.registry.PRESETS`), the
    same the methods of :mod:`sim.insertion.methods` are built with: queries outside the
    library handled, as cross-validation over the library's end depths needs; the mixtures
    seeded.

    Parameters
    ----------
    name : str
        A registry name (:mod:`asm.registry`) or a preset name.

    Returns
    -------
    estimator
        Unfitted.

    Examples
    --------
    >>> method_model("lwr")
    LWRRBFRegressor(out_of_range='nearest')
    """
    from asm.registry import make_preset

    return make_preset(name)


class InsertionScorer(ExecutionScorer):
    """Score a sensory model by executing the insertion at each held-out depth (higher better).

    Parameters
    ----------
    robot : {"lwr4", "ur5"} or RobotDescription, default="lwr4"
    peg : {"round", "square"}, default="round"
    scheme : {"cartesian_admittance", "joint_coupling"}, default="cartesian_admittance"
    metric : str, callable or sequence of str, default="force_rmse"
        See :class:`asm.model_selection.ExecutionScorer`: ``"force_rmse"`` (N, negated),
        ``"relative_duration"``, ``"peak_force"`` (N), ``"torque_rmse"`` (negated),
        ``"success"`` (fraction).
    library : asm.data.DemonstrationLibrary, optional
        The recorded library; default: recorded by :func:`sim.insertion.demonstrator.
        record_library` at ``library_depths`` with ``seed`` (once per process and settings).
    seed : int, default=0
        The teacher's seed (library and held-out demonstrations).
    library_depths : sequence of float, default=LIBRARY_DEPTHS
        Depths of the recorded library (m), 16 + [0, -2, ..., -12] cm.
    alpha_s : float, default=0.03
        Phase-stopping gain (1/N²), the experiment's.
    n_jobs : int, default=1
        Executions of one fold in parallel (joblib processes).
    physics : {"lab", "lab_aluminium", "bore"}, PhysicsOptions, dict or None, default=None
        The physics of the recorded library, the held-out demonstrations and the executions
        (:data:`sim.insertion.plates.PRESETS`); ``None``: the plain bore, the building
        blocks' default (``"lab"`` is the insertion experiment's).

    Examples
    --------
    >>> from sklearn.model_selection import cross_val_score
    >>> from asm.model_selection import HeldOutConditions
    >>> scorer = InsertionScorer(library_depths=(0.16, 0.12, 0.08))  # doctest: +SKIP
    >>> X, y, depth = scorer.table(held_out=(0.13,))  # doctest: +SKIP
    >>> cv = HeldOutConditions((0.16, 0.12, 0.08), (0.13,))
    >>> cross_val_score(method_model("lwr"), X, y, cv=cv, scoring=scorer)  # doctest: +SKIP
    array([-0.6...])
    """

    def __init__(
        self,
        robot: str = "lwr4",
        peg: str = "round",
        scheme: str = "cartesian_admittance",
        metric: Any = "force_rmse",
        library: Any = None,
        seed: int = 0,
        library_depths: Sequence[float] = LIBRARY_DEPTHS,
        alpha_s: float = ALPHA_S_DEFAULT,
        n_jobs: int = 1,
        physics: Any = None,
    ) -> None:
        if scheme not in SCHEMES:
            raise ValueError(f"scheme: expected one of {SCHEMES}, got {scheme!r}")
        from sim.insertion.plates import PhysicsOptions

        opts = PhysicsOptions.coerce(physics)
        self.physics = physics
        self._physics = None if opts.is_default else opts
        self.robot, self.peg, self.scheme = robot, peg, scheme
        self.library, self.seed = library, int(seed)
        self.library_depths = tuple(float(d) for d in library_depths)
        self.alpha_s = float(alpha_s)
        self._executor: InsertionExecutor | None = None
        super().__init__(self._execute_one, metric, n_jobs=n_jobs)

    # ------------------------------------------------------------------ data
    def recorded_library(self) -> Any:
        """Return the library (recorded on first use, cached per robot, peg, depths, seed).

        The process-wide cache (:data:`LIBRARY_CACHE_SIZE` libraries, least recently used
        dropped) gives every scorer its own copy: changing one scorer's library does not
        change what the next scorer gets.
        """
        if self.library is None:
            key = (_robot_key(self.robot), self.peg, self.library_depths, self.seed)
            key += (repr(self._physics),)
            if key in _LIBRARIES:
                self.library = _LIBRARIES.get(key)
            else:
                from sim.insertion.demonstrator import record_library

                self.library = _LIBRARIES.put(
                    key,
                    record_library(
                        self.robot,
                        self.peg,
                        list(self.library_depths),
                        seed=self.seed,
                        n_jobs=max(1, self.n_jobs),
                        physics=self._physics,
                    ),
                )
        return self.library

    def table(
        self, held_out: Sequence[float] = ()
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Return the library's table, optionally with held-out demonstrations appended.

        Parameters
        ----------
        held_out : sequence of float, default=()
            Depths (m) at which one more demonstration by the library's teacher is recorded
            (e.g. :data:`EVAL_DEPTHS`): the test rows of ``HeldOutConditions``.

        Returns
        -------
        X : ndarray of shape (n_samples, 2)
            ``[depth (m), s]``.
        y : ndarray of shape (n_samples, 6)
            Wrench (N, N m).
        groups : ndarray of shape (n_samples,)
            The depth of each row (``groups=`` of a group splitter).
        """
        X, y, _ = self.recorded_library().to_table()
        parts = [(X, y)]
        for k, h in enumerate(held_out):
            key = (_robot_key(self.robot), self.peg, float(h), self.seed, k, repr(self._physics))
            if key in _HELD_OUT:
                demo = _HELD_OUT.get(key)
            else:
                from sim.insertion.runs import heldout_demo

                demo = _HELD_OUT.put(
                    key, heldout_demo(self.robot, self.peg, float(h), self.seed, k, self._physics)
                )
            parts.append(demo.to_table(["depth"]))
        X = np.vstack([p[0] for p in parts])
        y = np.vstack([p[1] for p in parts])
        return X, y, X[:, 0].copy()

    def executor(self) -> InsertionExecutor:
        """Return the picklable executor (holds the library and the movement generalizers)."""
        if self._executor is None:
            cfg = ExperimentConfig(alpha_s=self.alpha_s, seed=self.seed, physics=self._physics)
            self._executor = InsertionExecutor(
                self.robot, self.peg, self.scheme, self.recorded_library(), cfg
            )
        return self._executor

    # ------------------------------------------------------------------ executions
    def _execute_one(self, estimator: Any, params: NDArray[np.float64]) -> dict[str, Any]:
        return self.executor()(estimator, params)

    def execute_all(self, estimator: Any, X: ArrayLike) -> list[tuple[NDArray, dict]]:
        """Execute at every held-out depth of ``X``, the movement fitted without them all.

        Parameters
        ----------
        estimator : estimator
            Fitted on the training folds.
        X : array-like of shape (n_samples, 2)
            The test fold.

        Returns
        -------
        list of (ndarray of shape (1,), dict)
            Each depth and its :func:`execution_figures`.
        """
        conds = held_out_conditions(X)
        ex = self.executor()
        movement = ex.movement(conds[:, 0].tolist())
        from sim.study import run_parallel

        tasks = [(estimator, float(p[0]), movement) for p in conds]
        results = run_parallel(ex.run, tasks, self.n_jobs, True, "scoring")
        return list(zip(conds, results, strict=True))

    def __getstate__(self) -> dict[str, Any]:
        """Pickle without the movement cache (rebuilt where needed)."""
        state = self.__dict__.copy()
        state["_executor"] = None
        return state

    def __repr__(self) -> str:
        """Return ``InsertionScorer(robot, peg, scheme, metric)``."""
        return (
            f"InsertionScorer(robot={self.robot!r}, peg={self.peg!r}, scheme={self.scheme!r}, "
            f"metric={self.metric!r})"
        )


# ------------------------------------------------------------------ tables and the report
def force_rmse_score(estimator: Any, X: ArrayLike, y: ArrayLike) -> float:
    """Offline scorer in the units of the closed-loop one: ``-sqrt(mean_t ||F_pred - F||^2)``.

    The force channels (first three columns of ``y``, N) of the predicted against the
    recorded wrench, as :func:`sim.insertion.summary.prediction_rmse` measures a reference
    against a held-out demonstration; negated (higher is better).

    Parameters
    ----------
    estimator : estimator
        Fitted sensory model.
    X : array-like of shape (n_samples, 2)
        Test rows ``[depth, s]``.
    y : array-like of shape (n_samples, 6)
        Recorded wrench (N, N m).

    Returns
    -------
    float
        Negated RMS force error (N).

    Examples
    --------
    >>> from asm import NearestDemoRegressor
    >>> from asm.synthetic import make_insertion_like_library
    >>> from sim.insertion.scoring import force_rmse_score
    >>> X, y, _ = make_insertion_like_library([0.04, 0.08], n_samples=30, random_state=0)
    >>> model = NearestDemoRegressor().fit(X, y)
    >>> round(force_rmse_score(model, X, y), 6) + 0.0  # perfect on its own data
    0.0
    """
    d = np.asarray(estimator.predict(X))[:, :3] - np.asarray(y)[:, :3]
    return -float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


def execution_cv_rows(
    names: Sequence[str],
    models: Sequence[Any],
    scorer: InsertionScorer,
    X: ArrayLike,
    y: ArrayLike,
    groups: ArrayLike,
    cv: Any,
) -> list[dict[str, Any]]:
    """Closed-loop cross-validation, one row per model and held-out depth.

    For each split the model is fitted on the training rows and the skill executed at every
    held-out depth of the test rows (:meth:`InsertionScorer.execute_all`). A model that fails
    to fit or execute on a split fills that split's rows with the reason.

    Parameters
    ----------
    names : sequence of str
        Labels of the models (the ``model`` column).
    models : sequence of estimator
        Unfitted sensory models.
    scorer : InsertionScorer
        Holds the library the movement is generalized from.
    X, y, groups : array-like
        The table and its depths (e.g. :meth:`InsertionScorer.table`).
    cv : splitter
        ``LeaveOneGroupOut()`` or ``HeldOutConditions(...)``.

    Returns
    -------
    list of dict
        ``model``, ``held_out_cm``, ``force_rmse_N``, ``relative_duration``, ``peak_force_N``,
        ``success``, ``stop_reason``, ``error`` (None, or why the split failed).
    """
    from sklearn.base import clone

    Xa, ya, g = np.asarray(X, float), np.asarray(y, float), np.asarray(groups).reshape(-1)
    rows = []
    for name, model in zip(names, models, strict=True):
        for train, test in cv.split(Xa, ya, g):
            try:
                est = clone(model).fit(Xa[train], ya[train])
                done = [(p, r, None) for p, r in scorer.execute_all(est, Xa[test])]
            except (ValueError, RuntimeError, np.linalg.LinAlgError) as exc:
                done = [(p, {}, str(exc)) for p in held_out_conditions(Xa[test])]
            for p, r, err in done:
                rows.append(
                    {
                        "model": name,
                        "held_out_cm": round(100 * float(p[0]), 4),
                        "force_rmse_N": r.get("force_rmse"),
                        "relative_duration": r.get("relative_duration"),
                        "peak_force_N": r.get("peak_force"),
                        "success": r.get("success"),
                        "stop_reason": r.get("stop_reason"),
                        "error": err,
                    }
                )
    return rows


def _one_seed(seed, models, bandwidths, settings, n_jobs) -> tuple[list[dict], list[dict]]:
    """Model rows and bandwidth rows of :func:`closed_loop_model_selection` for one seed."""
    from sklearn.model_selection import GridSearchCV, LeaveOneGroupOut, cross_val_score

    from asm.model_selection import HeldOutConditions

    robot, peg, scheme, metric, lib_depths, eval_depths = settings
    scorer = InsertionScorer(
        robot, peg, scheme, metric, seed=seed, library_depths=lib_depths, n_jobs=n_jobs
    )
    X, y, g = scorer.table(held_out=eval_depths)
    lib = np.any(np.isclose(g[:, None], np.asarray(lib_depths)[None, :]), axis=1)
    paper = HeldOutConditions(lib_depths, eval_depths)
    logo = LeaveOneGroupOut()

    def offline(est) -> tuple[float, float]:
        a = cross_val_score(est, X[lib], y[lib], groups=g[lib], cv=logo, scoring=force_rmse_score)
        return -float(np.mean(a)), -float(
            cross_val_score(est, X, y, cv=paper, scoring=force_rmse_score)[0]
        )

    model_rows = []
    for name in models:
        est = method_model(name)
        off_logo, off_held = offline(est)
        closed = float(cross_val_score(est, X, y, cv=paper, scoring=scorer)[0])
        model_rows.append(
            {
                "seed": seed,
                "model": name,
                "offline_logo_rmse_N": off_logo,
                "offline_heldout_rmse_N": off_held,
                f"closed_loop_{metric}": closed,
            }
        )
    for key, rank_key in (
        ("offline_logo_rmse_N", "rank_offline_logo"),
        ("offline_heldout_rmse_N", "rank_offline_heldout"),
        (f"closed_loop_{metric}", "rank_closed_loop"),
    ):
        sign = 1.0 if key.startswith("closed") else -1.0
        for r, k in zip(model_rows, rank([sign * r[key] for r in model_rows]), strict=True):
            r[rank_key] = k
    grid = {"bandwidth": [float(b) for b in bandwidths]}
    lwr = method_model("lwr")
    searches = {
        "offline_logo_rmse_N": GridSearchCV(lwr, grid, cv=logo, scoring=force_rmse_score),
        "offline_heldout_rmse_N": GridSearchCV(lwr, grid, cv=paper, scoring=force_rmse_score),
        f"closed_loop_{metric}": GridSearchCV(lwr, grid, cv=paper, scoring=scorer),
    }
    bw_rows = [{"seed": seed, "bandwidth_cm": 100 * b} for b in grid["bandwidth"]]
    for key, search in searches.items():
        on_lib = key == "offline_logo_rmse_N"
        search.set_params(refit=False).fit(
            X[lib] if on_lib else X, y[lib] if on_lib else y, groups=g[lib] if on_lib else None
        )
        sign = 1.0 if key.startswith("closed") else -1.0
        for r, v in zip(bw_rows, search.cv_results_["mean_test_score"], strict=True):
            r[key] = sign * float(v)
    return model_rows, bw_rows


def closed_loop_model_selection(
    models: Sequence[str] = ("lwr", "nearest", "interp-gmr"),
    robot: str = "lwr4",
    peg: str = "round",
    scheme: str = "cartesian_admittance",
    metric: str = "force_rmse",
    seeds: Sequence[int] = (0, 1, 2),
    library_depths: Sequence[float] = LIBRARY_DEPTHS,
    eval_depths: Sequence[float] = EVAL_DEPTHS,
    bandwidths: Sequence[float] = (0.015, 0.02, 0.03, 0.045, 0.06, 0.09),
    n_jobs: int = 1,
    out: Any = None,
) -> dict[str, Any]:
    """Rank sensory models offline and in closed loop; search the LWR bandwidth both ways.

    Per seed (the teacher's: library and held-out demonstrations): each model's offline force
    RMSE (:func:`force_rmse_score`) leaving one library depth out (``LeaveOneGroupOut``) and
    against held-out demonstrations at ``eval_depths`` (``HeldOutConditions``), and its
    closed-loop score (:class:`InsertionScorer`, fitted on the library, executed at
    ``eval_depths``); Spearman's rho between the offline (leave one out) and closed-loop
    rankings. Then ``GridSearchCV`` over the LWR bandwidth scored each of the three ways.

    Parameters
    ----------
    models : sequence of str
        Registry names (:func:`method_model`).
    robot, peg, scheme, metric : str
        See :class:`InsertionScorer`.
    seeds : sequence of int
        Teacher seeds.
    library_depths, eval_depths : sequence of float
        Depths (m) of the library and of the closed-loop evaluation.
    bandwidths : sequence of float
        LWR bandwidths (m) searched.
    n_jobs : int, default=1
        Executions in parallel.
    out : path, optional
        Folder for ``closed_loop_models.csv/.md``, ``closed_loop_bandwidth.csv/.md`` and
        ``closed_loop_model_selection.png``.

    Returns
    -------
    dict
        ``models`` (rows per seed and model: offline RMSEs in N, closed-loop score, ranks),
        ``bandwidth`` (rows per seed and bandwidth), ``rho`` (per seed), ``rho_mean``,
        ``best_bandwidth_cm`` (per way of scoring, on the seed-averaged curves),
        ``wall_s``.
    """
    import time

    from scipy.stats import spearmanr

    t0 = time.perf_counter()
    settings = (robot, peg, scheme, metric, tuple(library_depths), tuple(eval_depths))
    model_rows, bw_rows, rho = [], [], {}
    for seed in seeds:
        m_rows, b_rows = _one_seed(int(seed), list(models), bandwidths, settings, n_jobs)
        model_rows += m_rows
        bw_rows += b_rows
        res = spearmanr(
            [r["rank_offline_logo"] for r in m_rows], [r["rank_closed_loop"] for r in m_rows]
        )
        rho[int(seed)] = float(res.statistic)
    closed = f"closed_loop_{metric}"
    best = {}
    for key in ("offline_logo_rmse_N", "offline_heldout_rmse_N", closed):
        bws = sorted({r["bandwidth_cm"] for r in bw_rows})
        vals = [np.mean([r[key] for r in bw_rows if r["bandwidth_cm"] == b]) for b in bws]
        best[key] = bws[int(np.argmax(vals) if key == closed else np.argmin(vals))]
    result = {
        "models": model_rows,
        "bandwidth": bw_rows,
        "rho": rho,
        "rho_mean": float(np.nanmean(list(rho.values()))),
        "best_bandwidth_cm": best,
        "wall_s": time.perf_counter() - t0,
    }
    if out is not None:
        from sim.study import write_study

        tables = {"closed_loop_models": model_rows, "closed_loop_bandwidth": bw_rows}
        plot = partial(figure, model_rows, bw_rows, metric)
        write_study(out, tables, "closed_loop_model_selection.png", plot)
    return result
