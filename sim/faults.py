"""Fault detection and safety limits shared by every simulated environment.

MuJoCo does not raise on instability: a NaN control prints one warning and carries on, and a
bad acceleration silently resets the state; stepping a state with non-finite positions
crashes the interpreter. :class:`PhysicsGuard` compares MuJoCo's warning counters before and
after each step and checks the state for non-finite values, and screens the state *before*
a step (:meth:`PhysicsGuard.check_before_step`, for states a user wrote into ``data``);
:class:`SafetyLimits` implements the protective stops of a real robot controller (force and
torque thresholds, joint position and speed limits, a workspace box).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["MAX_STATE", "PhysicsGuard", "SafetyLimits", "SafetyStop", "SimulationFault"]

#: largest admissible norm of ``qpos`` before a physics step (MuJoCo's ``mjMAXVAL``, 1e10):
#: stepping a non-finite or larger state can crash MuJoCo's collision code (a segmentation
#: fault, not an exception), so :meth:`PhysicsGuard.check_before_step` refuses it
MAX_STATE = 1e10


def _clock(time: float) -> str:
    """Format the time of a fault: 4 decimals, or 6 significant digits if huge."""
    return f"{time:.4f}" if abs(time) < 1e6 else f"{time:.6g}"


class SimulationFault(RuntimeError):
    """The physics became invalid (MuJoCo warning, NaN/inf state, blow-up).

    Examples
    --------
    >>> from sim.faults import SimulationFault
    >>> fault = SimulationFault("NaN in qpos", time=0.5)
    >>> print(isinstance(fault, RuntimeError), fault.reason)
    True NaN in qpos
    """

    def __init__(self, reason: str, time: float | None = None) -> None:
        self.reason = reason
        self.time = time
        where = "" if time is None else f" at t = {_clock(time)} s"
        super().__init__(f"simulation fault{where}: {reason}")


class SafetyStop(RuntimeError):
    """A safety limit was violated; the robot performed a protective stop.

    Examples
    --------
    >>> from sim.faults import SafetyStop
    >>> stop = SafetyStop("force 200 N above 150 N", time=1.25)
    >>> print(stop.reason, stop.time)
    force 200 N above 150 N 1.25
    """

    def __init__(self, reason: str, time: float | None = None) -> None:
        self.reason = reason
        self.time = time
        where = "" if time is None else f" at t = {_clock(time)} s"
        super().__init__(f"protective stop{where}: {reason}")


class PhysicsGuard:
    """Detect MuJoCo instabilities after each step.

    Parameters
    ----------
    model : mujoco.MjModel
    data : mujoco.MjData
    max_abs_qvel : float, default=1e3
        Any generalised velocity above this (rad/s or m/s) counts as a blow-up.
    disable_autoreset : bool, default=True
        Turn off MuJoCo's silent reset to ``qpos0`` on a bad acceleration, so a fault is
        reported instead of hidden.
    """

    def __init__(
        self, model, data, *, max_abs_qvel: float = 1e3, disable_autoreset: bool = True
    ) -> None:
        import mujoco

        self._mujoco = mujoco
        self.model = model
        self.data = data
        self.max_abs_qvel = float(max_abs_qvel)
        if disable_autoreset:
            model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
        self._names = [mujoco.mjtWarning(i).name for i in range(int(mujoco.mjtWarning.mjNWARNING))]
        # persistent views (MuJoCo never reallocates an MjData's buffers)
        self._warn = data.warning.number
        self._qvel = data.qvel
        self._qpos = data.qpos
        self._max_qvel2 = self.max_abs_qvel**2
        self._max_qpos2 = MAX_STATE**2
        self.reset()

    @property
    def warnings(self) -> NDArray:
        """MuJoCo's warning counters (``data.warning.number``), a live view: read, never write."""
        return self._warn

    @property
    def counts(self) -> NDArray[np.int64]:
        """The counters at the last :meth:`reset` or :meth:`check`: a warning fired if exceeded."""
        return self._counts

    @property
    def max_qvel2(self) -> float:
        """Bound of ``|qvel|^2`` (``max_abs_qvel`` squared), for compiled screens."""
        return self._max_qvel2

    @property
    def max_qpos2(self) -> float:
        """Bound of ``|qpos|^2`` (``MAX_STATE`` squared), for compiled screens."""
        return self._max_qpos2

    def _read(self) -> NDArray[np.int64]:
        # vectorised read (a per-item list comprehension cost ~250 µs per call)
        return np.array(self.data.warning.number, dtype=np.int64)

    def reset(self) -> None:
        """Re-read the warning counters (call after ``mj_resetData``)."""
        self._counts = self._read()
        self._count_bytes = self._warn.tobytes()

    def check_before_step(self) -> None:
        """Raise :class:`SimulationFault` if the state is not safe to step.

        ``|qpos| <= MAX_STATE`` and ``|qvel| <= max_abs_qvel`` (Euclidean norms; NaN fails
        both). About 1 µs. Call it before the first physics step of a control period: the
        state the previous period left was checked by :meth:`check`, so only a state written
        into ``data`` by the user in between can fail.
        """
        qp, qv = self._qpos, self._qvel
        if qp.dot(qp) <= self._max_qpos2 and qv.dot(qv) <= self._max_qvel2:
            return
        t = float(self.data.time)
        for name, v, bound in (("qpos", qp, MAX_STATE), ("qvel", qv, self.max_abs_qvel)):
            bad = np.flatnonzero(~(np.abs(v) <= bound))
            if bad.size:
                i = int(bad[0])
                raise SimulationFault(
                    f"data.{name}[{i}] = {float(v[i])!r} is non-finite or absurd (expected "
                    f"|{name}| <= {bound:g}); refusing to step it",
                    t,
                )
        raise SimulationFault(
            f"data.qpos/qvel norm out of bounds (expected |qpos| <= {MAX_STATE:g}, |qvel| <= "
            f"{self.max_abs_qvel:g}); refusing to step it",
            t,
        )

    def check(self) -> None:
        """Raise :class:`SimulationFault` if a warning fired or the state is invalid."""
        # fast path (about 1.5 µs): counters unchanged (compared as bytes); |qvel|^2 <= bound^2
        # implies every speed is finite and below the bound; a finite |qpos|^2 implies finite
        # positions (an overflow only sends it to the full test)
        if self._warn.tobytes() == self._count_bytes:
            qv, qp = self._qvel, self._qpos
            if qv.dot(qv) <= self._max_qvel2 and math.isfinite(qp.dot(qp)):
                return
        counts = self._read()
        fired = np.flatnonzero(counts > self._counts)
        self._counts = counts
        self._count_bytes = self._warn.tobytes()
        t = float(self.data.time)
        if fired.size:
            names = ", ".join(self._names[i] for i in fired)
            raise SimulationFault(f"MuJoCo warning(s) {names}", t)
        d = self.data
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            raise SimulationFault("non-finite joint position or velocity", t)
        if d.qvel.size and np.max(np.abs(d.qvel)) > self.max_abs_qvel:
            raise SimulationFault(
                f"joint velocity {np.max(np.abs(d.qvel)):.3g} exceeds {self.max_abs_qvel:g} "
                "(physics blow-up)",
                t,
            )


@dataclass
class SafetyLimits:
    """Protective-stop thresholds of a simulated robot.

    Parameters
    ----------
    max_force : float
        Largest admissible force magnitude at the wrist (N).
    max_torque : float
        Largest admissible torque magnitude at the wrist (N·m).
    joint_lower, joint_upper : array of shape (n_joints,), optional
        Joint position limits (rad).
    max_joint_speed : array of shape (n_joints,), optional
        Joint speed limits (rad/s).
    workspace_lower, workspace_upper : array of shape (3,), optional
        Axis-aligned box the tool centre point must stay in (m, world frame).

    Examples
    --------
    >>> import numpy as np
    >>> from sim.faults import SafetyLimits
    >>> limits = SafetyLimits(max_force=150.0)
    >>> print(limits.violation(wrench=np.array([0.0, 0.0, -200.0, 0.0, 0.0, 0.0])))
    force 200.0 N exceeds the limit 150.0 N
    """

    max_force: float = np.inf
    max_torque: float = np.inf
    joint_lower: NDArray[np.float64] | None = None
    joint_upper: NDArray[np.float64] | None = None
    max_joint_speed: NDArray[np.float64] | None = None
    workspace_lower: NDArray[np.float64] | None = None
    workspace_upper: NDArray[np.float64] | None = None
    joint_names: list[str] = field(default_factory=list)

    def violation(
        self,
        wrench: ArrayLike | None = None,
        q: ArrayLike | None = None,
        qd: ArrayLike | None = None,
        tcp: ArrayLike | None = None,
    ) -> str | None:
        """Return a description of the first violated limit, or ``None``."""
        if wrench is not None:
            w = np.asarray(wrench, dtype=np.float64)
            f = float(np.linalg.norm(w[:3]))
            if f > self.max_force:
                return f"force {f:.1f} N exceeds the limit {self.max_force:.1f} N"
            if w.shape[0] >= 6:
                m = float(np.linalg.norm(w[3:6]))
                if m > self.max_torque:
                    return f"torque {m:.2f} N·m exceeds the limit {self.max_torque:.2f} N·m"
        if q is not None and self.joint_lower is not None and self.joint_upper is not None:
            q = np.asarray(q, dtype=np.float64)
            bad = np.flatnonzero((q < self.joint_lower) | (q > self.joint_upper))
            if bad.size:
                i = int(bad[0])
                name = self.joint_names[i] if i < len(self.joint_names) else f"joint {i}"
                return (
                    f"{name} position {q[i]:.4f} rad outside "
                    f"[{self.joint_lower[i]:.4f}, {self.joint_upper[i]:.4f}] rad"
                )
        if qd is not None and self.max_joint_speed is not None:
            qd = np.asarray(qd, dtype=np.float64)
            bad = np.flatnonzero(np.abs(qd) > self.max_joint_speed)
            if bad.size:
                i = int(bad[0])
                name = self.joint_names[i] if i < len(self.joint_names) else f"joint {i}"
                lim = self.max_joint_speed[i]
                return f"{name} speed {abs(qd[i]):.3f} rad/s exceeds {lim:.3f} rad/s"
        if (
            tcp is not None
            and self.workspace_lower is not None
            and self.workspace_upper is not None
        ):
            p = np.asarray(tcp, dtype=np.float64)
            if np.any(p < self.workspace_lower) or np.any(p > self.workspace_upper):
                return f"tool centre point {np.round(p, 4).tolist()} m left the workspace box"
        return None

    def check(self, time: float | None = None, **state: ArrayLike) -> None:
        """Raise :class:`SafetyStop` if :meth:`violation` finds a violated limit."""
        reason = self.violation(**state)
        if reason is not None:
            raise SafetyStop(reason, time)


def check_timestep(model: Any, expected: float | None = None) -> float:
    """Return ``model.opt.timestep`` (s), checked positive and finite (and ``== expected``).

    A step of 0, a negative or a non-finite step lets every MuJoCo step succeed while
    ``data.time`` never moves (a loop waiting on the time would hang); a step other than the
    one the environment was built with desynchronises what is computed for it (the control
    period, the F/T filter, the limits' sub-step screens). Every MuJoCo environment of
    :mod:`sim` calls this at construction and before each control period.

    Parameters
    ----------
    model : mujoco.MjModel
    expected : float, optional
        The environment's physics step (s); None: any positive finite step.

    Returns
    -------
    float

    Raises
    ------
    SimulationFault
        Naming ``model.opt.timestep``, its value and what was expected.

    Examples
    --------
    >>> from sim.faults import check_timestep
    >>> from sim.pushing.series_elastic import load_scene
    >>> check_timestep(load_scene(None), expected=0.001)
    0.001
    """
    ts = float(model.opt.timestep)
    ok = math.isfinite(ts) and ts > 0 and (expected is None or ts == expected)
    if not ok:
        what = "" if math.isfinite(ts) and ts > 0 else " (time would never advance)"
        want = "a positive finite step" if expected is None else f"{expected:g} s"
        raise SimulationFault(
            f"model.opt.timestep = {ts!r} s{what}: expected the environment's physics "
            f"timestep {want}; restore model.opt.timestep (the control period, filters and "
            "limits are computed for it) or build a new environment"
        )
    return ts
