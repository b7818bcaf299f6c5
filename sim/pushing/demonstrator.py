"""Demonstrations and the learned force model of the pushing task (Girgin and Ugur, §III-B, §III-C).

Pipeline, as in the paper:

1. the curved push is taught once (scripted kinesthetic teaching: the environment's
   ``default_push_path``) and encoded as a joint-space DMP;
2. the DMP is re-executed ``n_demos`` times (3) without perturbation and the wrench is
   recorded; runs differ by the environment's seeded box placement and sensor noise;
3. the same DMP is executed once without the box (free motion);
4. self-motion compensation: both wrenches are smoothed by a 30 ms moving average and the
   free-motion run is subtracted (:func:`asm.preprocessing.subtract_reference`);
5. the channels orthogonal to the table (Fz, Mx, My) are dropped (configurable; the planar
   environment has none of them);
6. an :class:`asm.hmm_gmr.HMMGMRRegressor` (10 states, full covariance) is fitted with the
   progress ``s = t / tau`` as input: its profile is ``F_des`` of the coupling term.

Recordings used for the model span the DMP's duration ``tau`` (``s`` from 0 to 1, the
progress the DMP reports while it runs); executions continue ``settle`` seconds longer so the
arm comes to rest, and the box path covers the whole run.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim.pushing.bounds import MAX_DURATION, check_period

__all__ = [
    "ExecutionResult",
    "PushingSkill",
    "build_pushing_skill",
    "execute_push",
    "make_env",
    "teach_dmp",
]

#: channels dropped as in Girgin and Ugur, §III-C (forces orthogonal to the table and their torques)
DEFAULT_DROP = ("Fz", "Mx", "My")


def _get(obs: Any, key: str) -> Any:
    return obs[key] if isinstance(obs, dict) else getattr(obs, key)


def make_env(env: str = "planar", **kwargs: Any) -> Any:
    """Create a pushing environment by name.

    Parameters
    ----------
    env : {"planar", "baxter", "mujoco"}
        ``"planar"``: :class:`sim.pushing.planar_env.PlanarPushingEnv` (pymunk);
        ``"baxter"``: :class:`sim.pushing.baxter_env.BaxterPushingEnv` (MuJoCo);
        ``"mujoco"``: :class:`sim.pushing.mujoco_env.MujocoPushingEnv`, an arm of your own
        (MuJoCo; ``robot=`` its :class:`~sim.robots.arms.RobotDescription`).
    **kwargs
        Passed to the environment (``misplacement``, ``seed``, ``robot``, ...).

    Examples
    --------
    >>> from sim.pushing.demonstrator import make_env
    >>> env = make_env("planar", misplacement=0.02)
    >>> print(type(env).__name__, env.control_dt)
    PlanarPushingEnv 0.001
    """
    if not isinstance(env, str):
        raise TypeError(f"env: expected 'planar', 'baxter' or 'mujoco' (a str), got {env!r}")
    if env == "planar":
        from sim.pushing.planar_env import PlanarPushingEnv

        return PlanarPushingEnv(**kwargs)
    if env == "baxter":
        from sim.pushing.baxter_env import BaxterPushingEnv

        return BaxterPushingEnv(**kwargs)
    if env == "mujoco":
        from sim.pushing.mujoco_env import MujocoPushingEnv

        if "robot" not in kwargs:
            raise ValueError(
                "env: expected 'mujoco' with robot= (a RobotDescription of the arm), got "
                "env='mujoco' without a robot"
            )
        return MujocoPushingEnv(**kwargs)
    raise ValueError(f"env: expected 'planar', 'baxter' or 'mujoco', got {env!r}")


def _push_path(env: Any, final_wrist_angle: float, duration: float | None):
    """``(t, q)`` of the environment's taught push at its control period."""
    if duration is None:
        return env.default_push_path(final_wrist_angle)
    return env.default_push_path(final_wrist_angle, duration=duration)


def teach_dmp(
    env: Any,
    final_wrist_angle: float = 0.7,
    *,
    duration: float | None = None,
    n_basis: int = 50,
) -> Any:
    """Encode the taught push of ``env`` as a joint-space :class:`asm.dmp.DMP`.

    Parameters
    ----------
    env : environment
        Provides ``default_push_path(final_wrist_angle)`` -> ``(t, q)``.
    final_wrist_angle : float, default=0.7
        Wrist angle at the end of the push (rad), Girgin and Ugur, §III-G.
    duration : float, optional
        Push duration (s); the environment's default when omitted.
    n_basis : int, default=50
        Basis functions per joint.

    Examples
    --------
    >>> from sim.pushing.demonstrator import make_env, teach_dmp
    >>> dmp = teach_dmp(make_env("planar"), n_basis=20)
    >>> print(type(dmp).__name__, dmp.n_basis)
    DMP 20
    """
    from asm.dmp import DMP

    t, q = _push_path(env, final_wrist_angle, duration)
    return DMP(n_basis=n_basis).fit(t, q)


@dataclass
class ExecutionResult:
    """One execution of the push.

    Attributes
    ----------
    recording : asm.data.Demonstration or None
        Joint angles and wrench over the DMP's duration ``tau`` (``s`` from 0 to 1); None
        when the initial state already violated a limit (no tick was run).
    t, wrench, f_des : ndarray
        Time (T,), measured wrench (T, c) and expected wrench (T, m) or None over the
        whole run including settling.
    box_path : ndarray of shape (T, 3)
        Box poses ``(x, y, yaw)`` over the whole run.
    ee_path : ndarray of shape (T, p)
        End-effector poses.
    box_final : ndarray of shape (3,)
        Final box pose.
    contact : ndarray of shape (T,)
        Contact flag per tick.
    stop_reason : str or None
        Why the run stopped early (protective stop or simulation fault), else None.
    """

    recording: Any
    t: NDArray[np.float64]
    wrench: NDArray[np.float64]
    f_des: NDArray[np.float64] | None
    box_path: NDArray[np.float64]
    ee_path: NDArray[np.float64]
    box_final: NDArray[np.float64]
    contact: NDArray[np.bool_]
    stop_reason: str | None = None


def execute_push(
    env: Any,
    dmp: Any,
    *,
    profile: Callable[[float], NDArray[np.float64]] | None = None,
    coupling: Any = None,
    settle: float = 0.5,
    remove_box: bool = False,
    goal: NDArray[np.float64] | None = None,
    params: dict[str, float] | None = None,
    catch_stops: bool = True,
    self_motion: Callable[[float], NDArray[np.float64]] | None = None,
    couple_settle: bool = False,
) -> ExecutionResult:
    """Run the DMP on the environment, optionally with the force coupling term.

    Every control tick: ``F_des = profile(s)`` at the DMP's progress ``s``; ``zeta =
    coupling(J, F, F_des)`` (Girgin and Ugur, eq. 5) is added to the DMP's acceleration (eq. 6); the
    DMP's position and velocity are the joint servo's target.

    Parameters
    ----------
    env : environment
        A pushing environment (planar or Baxter).
    dmp : asm.dmp.DMP
        Joint-space DMP; its start is the environment's start joints.
    profile : callable, optional
        ``p(s)`` -> expected wrench (the sensory model's ``profile``), required with
        ``coupling``.
    coupling : asm.coupling.ForceCoupling, optional
        Coupling term; None runs without force feedback.
    settle : float, default=0.5
        Seconds to keep running after the DMP's duration, in [0, 600].
    remove_box : bool, default=False
        Take the box away first (free-motion reference run).
    goal : array-like, optional
        DMP goal (joints); default: the demonstrated goal.
    params : dict, optional
        Task parameters stored in the recording.
    catch_stops : bool, default=True
        Report a protective stop or simulation fault in ``stop_reason`` instead of raising
        (also an initial state that violates a limit: then nothing is executed).
    self_motion : callable, optional
        ``r(s)`` -> the free-motion wrench (all of the environment's channels) at progress
        ``s``, subtracted from the measured wrench before the coupling term, so that ``F``
        and the compensated ``F_des`` are compared like with like (see
        :meth:`PushingSkill.self_motion`). The recorded wrench stays raw.
    couple_settle : bool, default=False
        Keep the coupling term during the ``settle`` seconds after the DMP's duration (with
        ``F_des`` held at its final value). By default the coupling acts while the movement
        runs (progress ``s < 1``), as in Girgin and Ugur, and the arm then settles at the
        DMP's goal: a final expected contact force that is missing would otherwise keep
        driving the gripper past the end of the taught path.

    References
    ----------
    Girgin and Ugur, §II-B, eq. 5 (``zeta = K1 J^T K2 (F - F_des)``) and eq. 6 (added to
    the DMP's transformation system); ``F_des`` is the GMR prediction of §II-D and §III-C.
    """
    from sim.faults import SafetyStop, SimulationFault

    if coupling is not None and profile is None:
        raise ValueError("profile: required when a coupling term is given")
    check_period("settle", settle, MAX_DURATION, allow_zero=True)
    obs = env.reset(dmp.start_)
    if remove_box:
        env.remove_box()
    dmp.reset(goal=goal)
    dt = env.control_dt
    check_period("dmp.tau_", dmp.tau_, MAX_DURATION)
    n_tau = round(dmp.tau_ / dt)
    n = n_tau + round(settle / dt)
    fds: list[NDArray[np.float64]] = []
    stop = _get(obs, "stop_reason")  # an initial state that violates a limit: no motion
    if stop is None:
        try:
            _control_loop(
                env, dmp, n, n_tau, dt, profile, coupling, self_motion, couple_settle, fds
            )
        except (SafetyStop, SimulationFault) as exc:
            if not catch_stops:
                raise
            stop = str(exc)
    elif not catch_stops:
        raise SafetyStop(stop, 0.0)
    hist = env.history()  # row 0: the reset, then one row per completed tick
    ts, ws = hist[1:, 0].copy(), hist[1:, 1:].copy()
    rec = env.recording(params or {}) if len(hist) >= 2 else None
    k = 0 if rec is None else min(n_tau + 1, len(rec.t))
    if k >= 2:
        rec = rec.replace(
            t=rec.t[:k],
            motion=rec.motion[:k],
            wrench=None if rec.wrench is None else rec.wrench[:k],
        )
    box_path = np.asarray(env.box_path)
    f_des = np.asarray(fds[: len(ts)]) if fds else None  # a stop may follow F_des
    ee, contact = np.asarray(env.ee_path), np.asarray(env.contact_history)
    return ExecutionResult(rec, ts, ws, f_des, box_path, ee, box_path[-1].copy(), contact, stop)


def _control_loop(
    env: Any,
    dmp: Any,
    n: int,
    n_tau: int,
    dt: float,
    profile: Callable[[float], NDArray[np.float64]] | None,
    coupling: Any,
    self_motion: Callable[[float], NDArray[np.float64]] | None,
    couple_settle: bool,
    fds: list[NDArray[np.float64]],
) -> None:
    """Run the control loop of :func:`execute_push` on the environment protocol.

    Every tick: ``F_des = profile(s)``, the coupling term from the environment's
    ``wrench_now()`` and ``jacobian_now()`` (the fields of the observation ``step`` would
    return), the DMP step, then ``env.step_fast`` (:mod:`sim.protocol`).
    """
    dmp_step = dmp.step
    step = env.step_fast
    inv_tau = 1.0 / dmp.tau_
    for k in range(n):
        z = None
        if profile is not None:
            # the DMP's progress s = -ln(x) / alpha_x = t / tau (no phase stopping here)
            s = min(k * dt * inv_tau, 1.0)
            fd = profile(s)
            fds.append(fd)
            if coupling is not None and (k < n_tau or couple_settle):
                F = env.wrench_now()
                if self_motion is not None:
                    F = F - self_motion(s)
                z = coupling(env.jacobian_now(), F, fd)
        y, yd, _ = dmp_step(dt, coupling=z)
        step(y, yd)


@dataclass
class PushingSkill:
    """A taught push: the DMP, its force model and the data they came from.

    Attributes
    ----------
    dmp : asm.dmp.DMP
    model : sensory model
        Fitted on the compensated recordings (``HMMGMRRegressor`` by default).
    demos : list of Demonstration
        Compensated recordings with the kept channels.
    raw : list of ExecutionResult
        The demonstration executions.
    reference : ExecutionResult
        The free-motion run.
    channels : tuple of str
        Kept wrench channels, in the order of the model's outputs.
    channel_index : tuple of int
        Their rows in the environment's wrench (for :class:`asm.coupling.ForceCoupling`).
    target : ndarray of shape (3,)
        Mean final box pose of the demonstrations: the target of the push.
    final_wrist_angle : float
    """

    dmp: Any
    model: Any
    demos: list[Any]
    raw: list[ExecutionResult]
    reference: ExecutionResult
    channels: tuple[str, ...]
    channel_index: tuple[int, ...]
    target: NDArray[np.float64]
    final_wrist_angle: float
    extra: dict[str, Any] = field(default_factory=dict)

    def self_motion(self, window_s: float = 0.030) -> Callable[[float], NDArray[np.float64]]:
        """``r(s)``: the smoothed free-motion wrench (all channels) at progress ``s``.

        The same 30 ms moving average as the offline compensation, linearly interpolated on
        the progress axis; used online by :func:`execute_push` (``self_motion=``).
        """
        from asm.preprocessing import moving_average

        ref = self.reference.recording
        w = np.asarray(moving_average(ref.wrench, window_s, t=ref.t))
        s_ref = np.asarray(ref.progress)
        cols = [w[:, j] for j in range(w.shape[1])]

        def r(s: float) -> NDArray[np.float64]:
            return np.array([np.interp(s, s_ref, c) for c in cols])

        return r

    def profile(self) -> Callable[[float], NDArray[np.float64]]:
        """``F_des(s)`` of the fitted model (task parameter: the final wrist angle if used)."""
        return self.model.profile([self.final_wrist_angle] if self.model.n_params_ else None)


def compensate(
    raw: Sequence[Any],
    reference: Any,
    *,
    window_s: float = 0.030,
    drop: Sequence[str] = DEFAULT_DROP,
) -> list[Any]:
    """Subtract the free-motion run and drop channels (Girgin and Ugur, §III-B and §III-C).

    Drops only the named channels that the recordings have (the planar environment records
    Fx, Fy, Mz only).
    """
    from asm.preprocessing import drop_channels, subtract_reference

    out = []
    for rec in raw:
        d = subtract_reference(rec, reference, window_s=window_s)
        present = [c for c in drop if c in d.channel_names]
        if present:
            d = drop_channels(d, present)
        out.append(d)
    return out


def build_pushing_skill(
    env: str = "planar",
    *,
    final_wrist_angle: float = 0.7,
    n_demos: int = 3,
    seed: int = 0,
    drop: Sequence[str] = DEFAULT_DROP,
    window_s: float = 0.030,
    model: Any = None,
    duration: float | None = None,
    settle: float = 0.5,
    env_kwargs: dict[str, Any] | None = None,
) -> PushingSkill:
    """Teach the push, record the demonstrations and fit the force model.

    Parameters
    ----------
    env : {"planar", "baxter"}, default="planar"
    final_wrist_angle : float, default=0.7
        Final wrist angle of the taught push (rad); recorded as the task parameter
        ``"wrist"`` of every demonstration.
    n_demos : int, default=3
        Re-executions without perturbation (Girgin and Ugur: 3).
    seed : int, default=0
        Demonstration ``i`` runs in an environment seeded ``seed + i``; the free-motion run
        uses ``seed + 1000``.
    drop : sequence of str, default=("Fz", "Mx", "My")
        Channels dropped before fitting.
    window_s : float, default=0.030
        Moving-average window of the self-motion compensation (s).
    model : estimator, optional
        Sensory model to fit; default ``HMMGMRRegressor(n_states=10, covariance_type="full")``.
        It is fitted on ``X = [s]`` (time as the only input).
    duration : float, optional
        Push duration (s); the environment's default when omitted.
    settle : float, default=0.5
        Seconds after the push in each execution.
    env_kwargs : dict, optional
        Extra environment arguments.

    Examples
    --------
    >>> from sim.pushing.demonstrator import build_pushing_skill
    >>> skill = build_pushing_skill("planar", n_demos=2)  # doctest: +SKIP
    >>> print(type(skill).__name__, skill.channels)  # doctest: +SKIP
    PushingSkill ('Fx', 'Fy', 'Mz')
    """
    from asm.hmm_gmr import HMMGMRRegressor
    from asm.table import stack_table

    if int(n_demos) != n_demos or n_demos < 1:
        raise ValueError(f"n_demos: expected a positive integer, got {n_demos!r}")
    kw = dict(env_kwargs or {})
    e0 = make_env(env, seed=seed, **kw)
    dmp = teach_dmp(e0, final_wrist_angle, duration=duration)
    params = {"wrist": float(final_wrist_angle)}
    raw = []
    for i in range(int(n_demos)):
        e = make_env(env, seed=seed + i, **kw)
        r = execute_push(e, dmp, settle=settle, params=params, catch_stops=False)
        raw.append(r)
    ref = execute_push(
        make_env(env, seed=seed + 1000, **kw),
        dmp,
        settle=settle,
        remove_box=True,
        params=params,
        catch_stops=False,
    )
    demos = compensate([r.recording for r in raw], ref.recording, window_s=window_s, drop=drop)
    names = demos[0].channel_names
    full = raw[0].recording.channel_names
    index = tuple(full.index(c) for c in names)
    X, y = stack_table(
        [np.empty(0)] * len(demos), [d.progress for d in demos], [d.wrench for d in demos]
    )
    est = model if model is not None else HMMGMRRegressor(n_states=10, covariance_type="full")
    est.fit(X, y)
    target = np.mean([r.box_final for r in raw], axis=0)
    return PushingSkill(
        dmp=dmp,
        model=est,
        demos=demos,
        raw=raw,
        reference=ref,
        channels=tuple(names),
        channel_index=index,
        target=target,
        final_wrist_angle=float(final_wrist_angle),
    )
