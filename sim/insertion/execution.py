"""Executing a peg-in-hole skill with on-line adaptation and phase stopping.

:func:`execute` runs an :class:`asm.Skill` (a movement and a sensory model at the task
parameters) in an :class:`sim.insertion.env.InsertionEnv`-like environment. The control loop
is the same for every execution scheme: read the observation, look up the expected wrench at
the current progress, slow the movement where the forces disagree, let the scheme turn the
force error into a command, stop on success, timeout, protective stop or physics fault. How
the error becomes a command is the scheme's business (:mod:`sim.insertion.schemes`):
``"cartesian_admittance"`` (Kramberger et al. 2016, §III-C, eqs. 14-15) and
``"joint_coupling"`` (Girgin and Ugur, eqs. 5-6) are built in; any object with the members
of :class:`sim.insertion.schemes.ExecutionScheme` can be passed instead.

Phase stopping (both schemes, Ude et al. 2014; Abu-Dakka et al. 2015): the whole DMP --
canonical *and* transformation system -- is time-scaled, ``tau -> tau (1 + alpha_s ||e||^2)``
with ``e = [F_gen - F_mes, torque_weight (M_gen - M_mes)]`` (N), so the movement itself (not
only the phase) waits where the forces disagree. It is implemented by advancing the DMP by
``dt / (1 + alpha_s ||e||^2)`` of its own time per control period ``dt``; the slow-down
factor is quantised to steps of 2^(1/24) (2.9 %) so the DMP's per-interval integration
constants can be cached.

Every execution is recorded as a :class:`asm.data.Demonstration` (pose, wrench, the task
parameters), so it can be fitted and plotted like a demonstration.

Examples
--------
>>> from asm import Skill
>>> from sim.insertion.demonstrator import record_library
>>> from sim.insertion.env import InsertionEnv
>>> from sim.insertion.execution import execute
>>> library = record_library("lwr4", "round", depths=(0.14, 0.12))  # doctest: +SKIP
>>> skill = Skill.from_library(library, params=[0.13])  # doctest: +SKIP
>>> result = execute(InsertionEnv("lwr4", "round", depth=0.13), skill)  # doctest: +SKIP
>>> print(result.success, result.stop_reason)  # doctest: +SKIP
True None
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from asm.admittance import AdmittanceAdapter
from asm.checks import check_scalar
from asm.coupling import ForceCoupling
from asm.ilc import IterativeOffsetLearner
from asm.phase import ALPHA_S_DEFAULT
from sim.faults import SafetyStop, SimulationFault
from sim.insertion.schemes import (
    DEFAULT_JOINT_K1,
    SCHEMES,
    ExecutionScheme,
    _cached_copy,  # noqa: F401 - where the plan-cache tests find it
    dmp_start_pose,
    joint_trajectory,
    make_scheme,
    observation_field,
)

__all__ = [
    "DEFAULT_JOINT_K1",
    "SCHEMES",
    "ExecutionResult",
    "execute",
    "ideal_duration",
    "joint_trajectory",
]


@dataclass
class ExecutionResult:
    """What one execution did, sample by sample (one row per control period).

    Attributes
    ----------
    scheme : str
        The scheme's ``name`` (``"cartesian_admittance"``, ``"joint_coupling"`` or a user
        scheme's).
    t : ndarray (T,)
        Time since the start of the execution (s).
    progress : ndarray (T,)
        The DMP's progress ``s`` in [0, 1] (``s = -ln(x) / alpha_x``) at each sample.
    ideal_progress : ndarray (T,)
        ``min(t / tau, 1)``: the progress without phase stopping.
    expected_wrench : ndarray (T, 6)
        The reference wrench used by the controller at each sample (tool frame, N, N·m).
    measured_wrench : ndarray (T, 6)
        The measured wrench (tool frame, environment on the tool, N, N·m).
    offsets : ndarray (T, 6)
        The total pose offsets applied ``[dp (m), drot (rad)]`` (adapter + feed-forward; zeros
        in the joint scheme).
    adapter_offsets : ndarray (T, 6)
        The part produced by the on-line admittance law (what the learned feed-forward learns).
    pose_command : ndarray (T, 7)
        The pose sent to the robot (cartesian scheme) or the DMP's pose (joint scheme).
    tcp_pose : ndarray (T, 7)
        The measured tool pose ``[x, y, z, qw, qx, qy, qz]``.
    depth : ndarray (T,)
        Insertion depth (m) at each sample.
    tau : float
        Ideal duration without phase stopping (s).
    duration : float
        Time until the progress reached 1 (s), or until the execution stopped.
    target_depth : float
        Hole depth the skill was made for (m).
    depth_reached : float
        Largest insertion depth reached (m).
    success : bool
        The movement finished (progress 1, no stop) and the peg reached
        ``target_depth - depth_tolerance``.
    stop_reason : str or None
        Why the execution ended early: a protective stop (``"protective stop: ..."``), a
        physics fault (``"simulation fault: ..."``), ``"timeout"`` or the environment's own
        reason; ``None`` if it finished.
    protective_stop : bool
        A safety limit stopped the robot.
    n_saturated : int
        Control periods in which the admittance offset was saturated.
    recording : asm.data.Demonstration or None
        The execution as a Cartesian recording (pose, wrench in the tool frame).
    wall_time : float
        Wall-clock time of the execution (s).
    info : dict
        Free labels added by the caller (e.g. robot, peg, depth, method in the experiment).
    """

    scheme: str
    t: NDArray[np.float64]
    progress: NDArray[np.float64]
    ideal_progress: NDArray[np.float64]
    expected_wrench: NDArray[np.float64]
    measured_wrench: NDArray[np.float64]
    offsets: NDArray[np.float64]
    adapter_offsets: NDArray[np.float64]
    pose_command: NDArray[np.float64]
    tcp_pose: NDArray[np.float64]
    depth: NDArray[np.float64]
    tau: float
    duration: float
    target_depth: float
    depth_reached: float
    success: bool
    stop_reason: str | None
    protective_stop: bool
    n_saturated: int = 0
    recording: Any = None
    wall_time: float = 0.0
    info: dict = field(default_factory=dict)

    @property
    def relative_duration(self) -> float:
        """Execution time relative to the ideal duration ``tau`` (1 = no phase stopping)."""
        return self.duration / self.tau

    def force_rmse(self, reference: NDArray[np.float64] | None = None) -> float:
        """RMS force-tracking error ``sqrt(mean_t ||F_ref(t) - F_mes(t)||^2)`` (N).

        ``reference`` (T, 3 or 6) defaults to the controller's own reference
        (:attr:`expected_wrench`).
        """
        return self._rmse(reference, slice(0, 3))

    def torque_rmse(self, reference: NDArray[np.float64] | None = None) -> float:
        """RMS torque-tracking error (N·m), like :meth:`force_rmse`."""
        return self._rmse(reference, slice(3, 6))

    def _rmse(self, reference: NDArray[np.float64] | None, cols: slice) -> float:
        ref = self.expected_wrench if reference is None else np.asarray(reference)
        d = ref[:, cols] - self.measured_wrench[:, cols]
        return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))

    @property
    def peak_force(self) -> float:
        """Largest measured force magnitude (N)."""
        return float(np.max(np.linalg.norm(self.measured_wrench[:, :3], axis=1)))

    def summary(self) -> dict[str, Any]:
        """Return the scalar figures of the execution as a flat dict (one table row)."""
        return {
            "scheme": self.scheme,
            "force_rmse_N": self.force_rmse(),
            "torque_rmse_Nm": self.torque_rmse(),
            "peak_force_N": self.peak_force,
            "duration_s": self.duration,
            "ideal_duration_s": self.tau,
            "relative_duration": self.relative_duration,
            "target_depth_m": self.target_depth,
            "depth_reached_m": self.depth_reached,
            "success": bool(self.success),
            "protective_stop": bool(self.protective_stop),
            "stop_reason": self.stop_reason or "",
            "n_saturated": int(self.n_saturated),
        }


# --------------------------------------------------------------------------------------------
def ideal_duration(skill) -> float:
    """Return the DMP's temporal scaling ``tau`` (s): the duration without phase stopping."""
    return float(skill.dmp.tau_)


def _expected_fn(skill, expected) -> Callable[[float], NDArray[np.float64]]:
    if expected is not None:
        return expected
    return skill.expected_wrench


def _approach(env, obs, target: NDArray[np.float64], duration: float, dt: float):
    """Move the tool from its current pose to ``target`` (min-jerk, slerp), then settle."""
    from asm.quaternion import qconj, qexp, qlog, qmul

    p0 = np.asarray(observation_field(obs, "tcp_pose"), dtype=np.float64)
    q0 = p0[3:7]
    qt = target[3:7] if float(target[3:7] @ q0) >= 0 else -target[3:7]
    dq = qmul(qt, qconj(q0))
    rot = 2.0 * np.asarray(qlog(dq))
    dist = float(np.linalg.norm(target[:3] - p0[:3]))
    if dist < 1e-4 and float(np.linalg.norm(rot)) < 1e-3:
        return obs
    if not (np.isfinite(duration) and duration > 0):
        raise ValueError(f"approach_time: expected a positive duration in s, got {duration!r}")
    n = max(1, math.ceil(duration / dt))
    # the whole path at once (element-wise the same arithmetic as pose by pose)
    u = np.arange(1, n + 1) / n
    sm = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
    poses = np.empty((n, 7))
    poses[:, :3] = p0[:3] + sm[:, None] * (target[:3] - p0[:3])
    poses[:, 3:] = qmul(qexp((0.5 * sm)[:, None] * rot), q0)
    for pose in poses:
        pose[3:] /= np.linalg.norm(pose[3:])
        obs = env.step(pose)
    hold = np.concatenate([target[:3], qt])
    for _ in range(max(1, math.ceil(0.1 / dt))):
        obs = env.step(hold)
    return obs


def _skill_params(skill, env) -> dict[str, float]:
    """Task parameters of a skill as a dict: ``{"depth": h}`` for a single parameter."""
    p = getattr(skill, "params", None)
    if p is None:
        return {"depth": float(env.depth)} if hasattr(env, "depth") else {}
    if isinstance(p, dict):
        return {str(k): float(v) for k, v in p.items()}
    a = np.asarray(p, dtype=np.float64).reshape(-1)
    if a.size == 1:
        return {"depth": float(a[0])}
    return {f"p{i}": float(v) for i, v in enumerate(a)}


def _make_recording(res: ExecutionResult, params: dict[str, float]):
    from asm.data import Demonstration

    # strictly increasing time is required; the execution loop guarantees it
    return Demonstration(
        res.t,
        res.tcp_pose,
        res.measured_wrench,
        kind="cartesian",
        params=params,
        param_units={k: "m" for k in params if k == "depth"},
        metadata={
            "source": "execution",
            "scheme": res.scheme,
            "stop_reason": res.stop_reason or "",
        },
    )


class _Trace:
    """The per-period record of an execution (preallocated rows; ``n`` of them used)."""

    def __init__(self, n_rows: int) -> None:
        self.t = np.empty(n_rows)
        self.s = np.empty(n_rows)
        self.expected = np.empty((n_rows, 6))
        self.measured = np.empty((n_rows, 6))
        self.offsets = np.zeros((n_rows, 6))
        self.adapter = np.zeros((n_rows, 6))
        self.command = np.empty((n_rows, 7))
        self.tcp = np.empty((n_rows, 7))
        self.depth = np.empty(n_rows)


@dataclass
class _End:
    """How the control loop ended: rows used, the stop and when the progress reached 1."""

    n: int
    stop_reason: str | None
    protective: bool
    finished: bool
    t_done: float


def _control_loop(
    env, sch: ExecutionScheme, obs, p_exp, tr: _Trace, dt, gain, tw2, max_duration, hold, pre
) -> _End:
    """Run the loop of :func:`execute` from ``obs`` until it ends; fill ``tr`` row by row.

    ``gain`` is the phase-stopping gain ``alpha_s`` (0: no phase stopping), ``tw2`` the
    squared torque weight, ``pre`` the reason of a stop during the approach (or None).
    """
    n_max = tr.t.size - 1
    stop_reason, protective = (pre, True) if pre is not None else (None, False)
    finished, t_done, i = False, np.inf, 0
    t0 = float(observation_field(obs, "t"))
    pose_d = np.asarray(observation_field(obs, "tcp_pose"), dtype=np.float64)
    ad_off = np.zeros(6)
    asarray, f64 = np.asarray, np.float64
    progress, command, send = sch.progress, sch.command, sch.send
    T_t, T_s, T_exp, T_mes, T_tcp, T_depth = tr.t, tr.s, tr.expected, tr.measured, tr.tcp, tr.depth
    T_ad, T_cmd, T_off = tr.adapter, tr.command, tr.offsets
    while True:
        if isinstance(obs, dict):
            tcp, w, t_obs, depth_obs = (obs[k] for k in _READ)
        else:
            tcp, w, t_obs, depth_obs = obs.tcp_pose, obs.wrench, obs.t, obs.insertion_depth
        w = asarray(w, dtype=f64)
        s = progress()
        f_exp = asarray(p_exp(s), dtype=f64)
        t_i = float(t_obs) - t0
        T_t[i], T_s[i], T_exp[i], T_mes[i] = t_i, s, f_exp, w
        T_tcp[i], T_depth[i], T_ad[i] = tcp, float(depth_obs), ad_off
        if pre is not None:
            T_cmd[i] = tcp
            break
        if s >= 1.0 - 1e-9:
            if not finished:
                finished, t_done = True, T_t[i]
            if T_t[i] >= t_done + hold - 1e-9:
                T_cmd[i] = pose_d
                T_off[i] = T_off[i - 1] if i else 0.0
                break
        if i >= n_max or (not finished and t_i >= max_duration - 1e-9):
            stop_reason = "timeout"
            T_cmd[i] = pose_d
            break
        err = f_exp - w
        if gain > 0:
            # ||e_F||^2 + w^2 ||e_M||^2 on Python floats (the same sums as err[:3] @ err[:3])
            e0, e1, e2, e3, e4, e5 = err.tolist()
            e2 = (e0 * e0 + e1 * e1 + e2 * e2) + tw2 * (e3 * e3 + e4 * e4 + e5 * e5)
            slowdown = _quantise(1.0 + gain * e2)
        else:
            slowdown = 1.0
        try:
            target, T_cmd[i], pose_d, T_off[i], ad_off = command(obs, s, f_exp, err, dt / slowdown)
            obs = send(env, target)
        except SafetyStop as exc:
            stop_reason, protective = f"protective stop: {exc.reason}", True
            break
        except SimulationFault as exc:
            stop_reason = f"simulation fault: {exc.reason}"
            break
        i += 1
        env_stop = (
            obs.get("stop_reason") if isinstance(obs, dict) else getattr(obs, "stop_reason", None)
        )
        if env_stop:
            stop_reason = str(env_stop)
            protective = protective or "protective" in stop_reason
            _record_last(tr, i, obs, t0, s, f_exp, ad_off)
            break
    return _End(i + 1, stop_reason, protective, finished, float(t_done))


_READ = ("tcp_pose", "wrench", "t", "insertion_depth")


def _record_last(tr: _Trace, i: int, obs, t0: float, s: float, f_exp, ad_off) -> None:
    """Record the observation at which the environment stopped (commands as the row before)."""
    tr.t[i] = float(observation_field(obs, "t")) - t0
    tr.s[i] = s
    tr.expected[i] = f_exp
    tr.measured[i] = np.asarray(observation_field(obs, "wrench"), dtype=np.float64)
    tr.tcp[i] = np.asarray(observation_field(obs, "tcp_pose"), dtype=np.float64)
    tr.depth[i] = float(observation_field(obs, "insertion_depth"))
    tr.command[i] = tr.command[i - 1]
    tr.offsets[i] = tr.offsets[i - 1]
    tr.adapter[i] = ad_off


#: Bounds of :func:`execute`'s arguments: an execution (and its hold, and the approach) lasts
#: at most MAX_EXECUTION_S of simulated time (the trace is allocated for it); gains and the
#: torque weight at most MAX_GAIN (alpha_s = 1e6 1/N^2 stops the phase at a 1 mN error).
MAX_EXECUTION_S, MAX_GAIN = 600.0, 1e6


def _check_arguments(
    phase_stopping: Any,
    record: Any,
    alpha_s: Any,
    torque_weight: Any,
    max_duration: Any,
    hold: Any,
    approach_time: Any,
    depth_tolerance: Any,
    expected: Any,
    tau: float,
) -> tuple[bool, bool, float, float, float, float, float, float]:
    """Check :func:`execute`'s scalar, flag and callable arguments; return them converted.

    ``max_duration=None`` becomes ``3 tau`` (at most :data:`MAX_EXECUTION_S`).
    """
    flags = []
    for name, value in (("phase_stopping", phase_stopping), ("record", record)):
        if not isinstance(value, bool | np.bool_):
            raise TypeError(f"{name}: expected a bool, got {value!r}")
        flags.append(bool(value))
    gain = check_scalar(alpha_s, "alpha_s", high=MAX_GAIN, low_open=False, unit="1/N^2")
    weight = check_scalar(
        torque_weight, "torque_weight", high=MAX_GAIN, low_open=False, unit="N/(N m)"
    )
    if max_duration is None:
        max_duration = min(3.0 * tau, MAX_EXECUTION_S)
    longest = check_scalar(max_duration, "max_duration", high=MAX_EXECUTION_S, unit="s")
    held = check_scalar(hold, "hold", high=MAX_EXECUTION_S, low_open=False, unit="s")
    approach = check_scalar(approach_time, "approach_time", high=MAX_EXECUTION_S, unit="s")
    tol = check_scalar(depth_tolerance, "depth_tolerance", high=1.0, low_open=False, unit="m")
    if expected is not None and not callable(expected):
        raise TypeError(f"expected: expected a callable p(s) -> (6,) or None, got {expected!r}")
    return flags[0], flags[1], gain, weight, longest, held, approach, tol


def _reset_and_approach(env, dmp, approach_time: float, dt: float):
    """Reset the environment and move to the DMP's start pose; ``(obs, stop reason or None)``."""
    obs = env.reset()
    try:
        return _approach(env, obs, dmp_start_pose(dmp), approach_time, dt), None
    except SafetyStop as exc:
        obs = env.obs if getattr(env, "obs", None) is not None else obs
        return obs, f"protective stop: {exc.reason} (during the approach)"


def execute(
    env,
    skill,
    *,
    scheme: str | ExecutionScheme = "cartesian_admittance",
    phase_stopping: bool = True,
    alpha_s: float = ALPHA_S_DEFAULT,
    torque_weight: float = 10.0,
    adapter: AdmittanceAdapter | None = None,
    feedforward: IterativeOffsetLearner | None = None,
    coupling: ForceCoupling | None = None,
    expected: Callable[[float], NDArray[np.float64]] | None = None,
    max_duration: float | None = None,
    depth_tolerance: float = 0.005,
    joint_dmp_kwargs: dict | None = None,
    hold: float = 0.0,
    approach_time: float = 0.5,
    record: bool = True,
) -> ExecutionResult:
    """Run one skill execution with on-line adaptation and phase stopping.

    Parameters
    ----------
    env : InsertionEnv
        The environment; it is reset here. Its ``control_dt`` is the control period.
    skill : asm.Skill
        Movement (``skill.dmp``, a Cartesian DMP) and expected wrench
        (``skill.expected_wrench(s)`` -> (6,), tool frame) at the task parameters.
    scheme : {"cartesian_admittance", "joint_coupling"} or ExecutionScheme
        A built-in name (built by :func:`sim.insertion.schemes.make_scheme` from the four
        arguments below) or a scheme object with its own parameters (those four stay None).
    phase_stopping : bool, default=True
        Slow the phase by ``1 + alpha_s ||e||^2`` where the forces disagree.
    alpha_s : float, default=asm.phase.ALPHA_S_DEFAULT (0.03 1/N^2)
        Phase-stopping gain (1/N²): at the default an error of 5.8 N halves the phase rate.
    torque_weight : float, default=10.0
        Weight of the torque error in the phase-stopping error (N per N·m).
    adapter, feedforward : optional
        The admittance law (reset here) and the learned feed-forward (not updated here) of
        ``"cartesian_admittance"``: :class:`sim.insertion.schemes.CartesianAdmittance`.
    coupling, joint_dmp_kwargs : optional
        The coupling term and the joint DMP's arguments of ``"joint_coupling"``:
        :class:`sim.insertion.schemes.JointCoupling`.
    expected : callable, optional
        Override of the reference wrench ``p(s) -> (6,)`` (default ``skill.expected_wrench``).
    max_duration : float, optional
        Longest execution (s), at most :data:`MAX_EXECUTION_S`; default ``3 tau``. Reaching it
        ends with ``"timeout"``.
    depth_tolerance : float, default=0.005
        Success needs ``depth_reached >= target_depth - depth_tolerance`` (m).
    hold : float, default=0.0
        Keep controlling (adaptation on, DMP at its end) for this long (s) after the progress
        reached 1, e.g. to let a contact force settle. :attr:`ExecutionResult.duration`
        remains the time at which the progress reached 1.
    approach_time : float, default=0.5
        The tool is first moved to the DMP's start pose (minimum jerk, slerp) in this time
        (s) and held for 0.1 s, not part of the result; skipped if already there.
    record : bool, default=True
        Build :attr:`ExecutionResult.recording`.

    Returns
    -------
    ExecutionResult

    References
    ----------
    Kramberger et al. 2016, §III-C, eqs. 14-15 (``"cartesian_admittance"``, phase stopping);
    Girgin and Ugur, eqs. 5-6 (``"joint_coupling"``).
    """
    sch = make_scheme(
        scheme,
        adapter=adapter,
        feedforward=feedforward,
        coupling=coupling,
        joint_dmp_kwargs=joint_dmp_kwargs,
    )
    tau = ideal_duration(skill)
    checked = _check_arguments(
        phase_stopping, record, alpha_s, torque_weight, max_duration, hold, approach_time,
        depth_tolerance, expected, tau,
    )  # fmt: skip
    phase_stopping, record, alpha_s, torque_weight, max_duration = checked[:5]
    hold, approach_time, depth_tolerance = checked[5:]
    dt = float(env.control_dt)
    p_exp = _expected_fn(skill, expected)
    params = _skill_params(skill, env)
    target_depth = float(params.get("depth", getattr(env, "depth", np.nan)))
    wall0 = time.perf_counter()
    obs, pre_stop = _reset_and_approach(env, skill.dmp, approach_time, dt)
    sch.start(env, skill, obs, dt)
    tr = _Trace(math.ceil((max_duration + hold) / dt) + 1)
    gain = alpha_s if phase_stopping else 0.0
    end = _control_loop(
        env, sch, obs, p_exp, tr, dt, gain, torque_weight**2, max_duration, hold, pre_stop
    )
    res = _result(sch, tr, end, tau, target_depth, depth_tolerance)
    res.wall_time = time.perf_counter() - wall0
    if record and end.n >= 2:
        res.recording = _make_recording(res, params)
    return res


def _result(sch, tr: _Trace, end: _End, tau, target_depth, depth_tolerance) -> ExecutionResult:
    """Build the :class:`ExecutionResult` of a finished loop (copies of the used rows)."""
    sl = slice(0, end.n)
    t_arr = tr.t[sl].copy()
    depth_reached = float(np.max(tr.depth[sl]))
    success = bool(
        end.finished
        and end.stop_reason is None
        and np.isfinite(target_depth)
        and depth_reached >= target_depth - depth_tolerance
    )
    extra = sch.finish()
    return ExecutionResult(
        scheme=str(sch.name),
        t=t_arr,
        progress=tr.s[sl].copy(),
        ideal_progress=np.minimum(t_arr / tau, 1.0),
        expected_wrench=tr.expected[sl].copy(),
        measured_wrench=tr.measured[sl].copy(),
        offsets=tr.offsets[sl].copy(),
        adapter_offsets=tr.adapter[sl].copy(),
        pose_command=tr.command[sl].copy(),
        tcp_pose=tr.tcp[sl].copy(),
        depth=tr.depth[sl].copy(),
        tau=tau,
        duration=float(end.t_done) if end.finished else float(t_arr[-1]),
        target_depth=target_depth,
        depth_reached=depth_reached,
        success=success,
        stop_reason=end.stop_reason,
        protective_stop=end.protective,
        n_saturated=int(extra.get("n_saturated", 0)),
    )


_Q = 2.0 ** (1.0 / 24.0)
_LOG_Q = math.log(_Q)


def _quantise(slowdown: float) -> float:
    """Round a slow-down factor >= 1 to the nearest power of 2^(1/24).

    The DMP is stepped over ``dt / slowdown``, so the quantisation bounds the distinct
    intervals, and so the step plans the DMP caches, to 24 per doubling of the slow-down.
    """
    if slowdown <= 1.0:
        return 1.0
    return _Q ** round(math.log(slowdown) / _LOG_Q)
