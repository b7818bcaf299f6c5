"""Cross-validation of pushing force models scored by executing the push (Girgin and Ugur).

:class:`PushingScorer` is an :class:`asm.model_selection.ExecutionScorer` for the box push:
the task parameter is the final wrist angle (rad), as in the generalization experiment of
Girgin and Ugur, §III-G (:func:`sim.pushing.generalization.run_generalization`). Per wrist
angle the scorer holds a taught push (:func:`sim.pushing.demonstrator.build_pushing_skill`:
its DMP, free-motion reference and compensated demonstrations, built once and cached); the
estimator table is the compensated demonstrations over ``[wrist, s]``
(:meth:`PushingScorer.table`). At a held-out wrist angle the push taught there is executed
with the force coupling (Girgin and Ugur, eqs. 5-6) whose expected wrench ``F_des`` is the
estimator's profile at that angle -- the model fitted on the training folds, i.e. on the
*other* wrist angles -- with the box misplaced by ``misplacement`` (5 cm: the condition in
which the coupling matters, Table I)::

    scorer = PushingScorer(wrists=(0.7, 0.95, 1.2), metric="final_pos_error")
    X, y, wrist = scorer.table()
    cross_val_score(InterpolatedGMRRegressor(n_states=10, out_of_range="clamp"), X, y,
                    groups=wrist, cv=LeaveOneGroupOut(), scoring=scorer)

Metrics (:data:`PUSHING_METRICS`; each negated but ``success``): ``final_pos_error`` (m) and
``final_yaw_error`` (rad) of the box against the demonstrations' mean final pose,
``path_deviation`` (m), ``force_rmse`` (N, ``F_des`` against the self-motion-compensated
measured wrench over the push), ``success`` (no slip, no stop, box within 2 cm).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from asm.model_selection import ExecutionScorer
from sim.lru_cache import LRUCache

__all__ = [
    "PUSHING_METRICS",
    "SKILL_CACHE_SIZE",
    "PushingExecutor",
    "PushingScorer",
    "push_figures",
]

#: metric name -> (key of :func:`push_figures`, sign): score = sign * mean over conditions
PUSHING_METRICS: dict[str, tuple[str, float]] = {
    "final_pos_error": ("final_pos_error", -1.0),
    "final_yaw_error": ("final_yaw_error", -1.0),
    "path_deviation": ("path_deviation", -1.0),
    "force_rmse": ("force_rmse", -1.0),
    "success": ("success", 1.0),
}
#: Taught pushes kept per process (least recently used dropped first): the three wrist
#: angles of a scorer on both environments. A planar skill (3 demonstrations of a 4 s push
#: at 1 kHz, the free-motion run, its DMP and force model) pickles to 2.8 MB: at most ~17 MB.
SKILL_CACHE_SIZE = 6


_SKILLS = LRUCache(SKILL_CACHE_SIZE)  # (env, wrist, n_demos, seed) -> PushingSkill


class _Metric:
    """A named, picklable metric ``result -> sign * result[key]``."""

    def __init__(self, name: str) -> None:
        self.__name__ = name
        self.key, self.sign = PUSHING_METRICS[name]

    def __call__(self, result: dict[str, Any]) -> float:
        return self.sign * float(result[self.key])


def push_figures(res: Any, skill: Any) -> dict[str, Any]:
    """Return the figures of one push as the mapping a :class:`PushingScorer` reads.

    Parameters
    ----------
    res : sim.pushing.demonstrator.ExecutionResult
        The execution (with ``f_des``).
    skill : sim.pushing.demonstrator.PushingSkill
        The push taught at that wrist angle (target, reference path, self-motion).

    Returns
    -------
    dict
        ``final_pos_error`` (m), ``final_yaw_error`` (rad), ``path_deviation`` (m),
        ``force_rmse`` (N; NaN without ``F_des``), ``success`` (bool), ``slipped`` (bool),
        ``stop_reason`` (str).
    """
    from sim.pushing.tables import run_metrics

    m = run_metrics(res, skill)
    rmse = float("nan")
    if res.f_des is not None and len(res.f_des):
        n = len(res.f_des)
        sm = skill.self_motion()
        s = np.minimum(np.arange(1, n + 1) / n, 1.0)
        comp = res.wrench[:n] - np.array([sm(v) for v in s])
        idx = list(skill.channel_index)
        d = np.asarray(res.f_des)[:, :2] - comp[:, idx][:, :2]  # the force channels
        rmse = float(np.sqrt(np.mean(np.sum(d * d, axis=1))))
    ok = not m["slipped"] and not m["stop_reason"] and m["final_pos_error_m"] < 0.02
    return {
        "final_pos_error": m["final_pos_error_m"],
        "final_yaw_error": m["final_yaw_error_rad"],
        "path_deviation": m["path_deviation_m"],
        "force_rmse": rmse,
        "success": bool(ok),
        "slipped": m["slipped"],
        "stop_reason": m["stop_reason"],
    }


class PushingExecutor:
    """Execute the push taught at a wrist angle with a fitted force model (picklable).

    Parameters
    ----------
    env : {"planar", "baxter", "mujoco"}
    skills : dict of float to PushingSkill
        The taught push per wrist angle (rad).
    K1 : float
        Coupling gain (Girgin and Ugur, eq. 5).
    K2 : float or tuple of float
        Per kept channel (Fx, Fy, Mz), or one for all.
    misplacement : float
        Box misplacement along the push (m).
    seed : int
        Seed of the execution's environment.
    mapping : {"transpose", "damped_pinv"}, default="transpose"
        Girgin and Ugur's ``J^T`` or the damped pseudo-inverse (:class:`asm.coupling.
        ForceCoupling`).
    robot : RobotDescription, optional
        The arm of ``env="mujoco"`` (taken by value, pickled to the workers).
    """

    def __init__(
        self,
        env: str,
        skills: dict,
        K1: float,
        K2: Any,
        misplacement: float,
        seed: int,
        mapping: str = "transpose",
        robot: Any = None,
    ):
        self.env, self.skills = env, skills
        self.K1, self.K2, self.misplacement, self.seed = K1, K2, misplacement, seed
        self.mapping, self.robot = mapping, robot

    def __call__(self, estimator: Any, params: NDArray[np.float64]) -> dict[str, Any]:
        """Push at wrist angle ``params[0]`` (rad) with ``F_des = estimator.profile(params)``."""
        from sim.pushing.demonstrator import execute_push, make_env
        from sim.pushing.experiment import _coupling

        w = float(params[0])
        key = min(self.skills, key=lambda k: abs(k - w))
        if abs(key - w) > 1e-9:
            raise ValueError(
                f"params: no taught push at wrist {w!r} rad; have {sorted(self.skills)}"
            )
        skill = self.skills[key]
        arm = {} if self.robot is None else {"robot": self.robot}
        e = make_env(self.env, misplacement=self.misplacement, seed=self.seed, **arm)
        n_rows = 3 if self.env == "planar" else 6
        res = execute_push(
            e,
            skill.dmp,
            profile=estimator.profile([w]),
            coupling=_coupling(skill, self.K1, self.K2, n_rows, self.mapping),
            self_motion=skill.self_motion(),
        )
        return {**push_figures(res, skill), "wrist": w}


class PushingScorer(ExecutionScorer):
    """Score a force model by executing the push at each held-out wrist angle (higher better).

    Parameters
    ----------
    env : {"planar", "baxter", "mujoco"}, default="planar"
        ``"mujoco"``: an arm of your own, given as ``robot``.
    wrists : sequence of float, default=(0.7, 0.95, 1.2)
        Final wrist angles (rad) with a taught push (the planar generalization angles A, C,
        B of :data:`sim.pushing.generalization.GENERALIZATION_WRISTS`).
    metric : str, callable or sequence of str, default="final_pos_error"
        Names of :data:`PUSHING_METRICS`, or a callable ``result -> float``.
    K1, K2 : float, default=3.94, 1.0
        Coupling gains (3.94: the planar arm's calibrated K1, :mod:`sim.pushing.experiment`);
        ``K2`` may be one gain per kept channel (Fx, Fy, Mz).
    misplacement : float, default=0.05
        Box misplacement (m) of the scored executions.
    n_demos : int, default=3
        Demonstrations per wrist angle.
    seed : int, default=0
        Demonstrations at wrist ``k`` use ``seed + 10 k``; executions use ``seed + 100``.
    n_jobs : int, default=1
        Executions of one fold in parallel.
    mapping : {"transpose", "damped_pinv"}, default="transpose"
        Girgin and Ugur's ``J^T``, or the damped pseudo-inverse (on Baxter the departure of
        :mod:`sim.pushing.experiment`).
    robot : RobotDescription, optional
        The arm of ``env="mujoco"`` (:meth:`sim.robots.arms.RobotDescription.from_mjcf`).
    """

    def __init__(
        self,
        env: str = "planar",
        wrists: Sequence[float] = (0.7, 0.95, 1.2),
        metric: Any = "final_pos_error",
        K1: float = 3.94,
        K2: float = 1.0,
        misplacement: float = 0.05,
        n_demos: int = 3,
        seed: int = 0,
        n_jobs: int = 1,
        mapping: str = "transpose",
        robot: Any = None,
    ) -> None:
        from asm.coupling import ForceCoupling

        if (env == "mujoco") != (robot is not None):
            raise ValueError(
                f"robot: expected a RobotDescription with env='mujoco' and none otherwise, got "
                f"env={env!r}, robot={robot!r}"
            )
        self.robot = robot

        self.env, self.wrists = env, tuple(float(w) for w in wrists)
        K2 = float(K2) if np.ndim(K2) == 0 else tuple(float(v) for v in K2)
        ForceCoupling(K1=K1, K2=K2, mapping=mapping)  # a bad gain or mapping fails here
        self.K1, self.K2, self.misplacement = float(K1), K2, float(misplacement)
        self.mapping = mapping
        self.n_demos, self.seed = int(n_demos), int(seed)
        names = [metric] if isinstance(metric, str) else metric
        if isinstance(names, Sequence) and not isinstance(names, str):
            for m in names:
                if isinstance(m, str) and m not in PUSHING_METRICS:
                    raise ValueError(
                        f"metric: unknown metric {m!r}; expected a callable or one of "
                        f"{', '.join(PUSHING_METRICS)}"
                    )
            conv = [_Metric(m) if isinstance(m, str) else m for m in names]
            metric = conv[0] if isinstance(metric, str) else conv
        self._executor: PushingExecutor | None = None
        super().__init__(self._execute_one, metric, n_jobs=n_jobs)

    def skills(self) -> dict[float, Any]:
        """Return the taught push per wrist angle (built on first use, cached per process).

        The process-wide cache (:data:`SKILL_CACHE_SIZE` skills, least recently used dropped)
        hands out copies: each call returns skills of its own, so changing one does not
        change what the next call gets.
        """
        from sim.pushing.demonstrator import build_pushing_skill

        out = {}
        for k, w in enumerate(self.wrists):
            arm = None if self.robot is None else self.robot.key
            key = (self.env, arm, w, self.n_demos, self.seed + 10 * k)
            if key in _SKILLS:
                out[w] = _SKILLS.get(key)
            else:
                out[w] = _SKILLS.put(
                    key,
                    build_pushing_skill(
                        self.env,
                        final_wrist_angle=w,
                        n_demos=self.n_demos,
                        seed=key[4],
                        env_kwargs=None if self.robot is None else {"robot": self.robot},
                    ),
                )
        return out

    def table(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Return the compensated demonstrations as ``X = [wrist, s]``, ``y``, ``groups``.

        Returns
        -------
        X : ndarray of shape (n_samples, 2)
            Final wrist angle (rad), progress ``s``.
        y : ndarray of shape (n_samples, n_channels)
            Compensated wrench of the kept channels (N, N m).
        groups : ndarray of shape (n_samples,)
            The wrist angle of each row.
        """
        from asm.table import stack_table

        demos = [d for sk in self.skills().values() for d in sk.demos]
        X, y = stack_table(
            [d.param_vector(["wrist"]) for d in demos],
            [d.progress for d in demos],
            [d.wrench for d in demos],
        )
        return X, y, X[:, 0].copy()

    def _execute_one(self, estimator: Any, params: NDArray[np.float64]) -> dict[str, Any]:
        if self._executor is None:
            self._executor = PushingExecutor(
                self.env,
                self.skills(),
                self.K1,
                self.K2,
                self.misplacement,
                self.seed + 100,
                self.mapping,
                self.robot,
            )
        return self._executor(estimator, params)

    def __repr__(self) -> str:
        """Return ``PushingScorer(env, wrists, metric)``."""
        return f"PushingScorer(env={self.env!r}, wrists={self.wrists!r}, metric={self.metric!r})"
