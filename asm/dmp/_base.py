"""What :class:`asm.dmp.DMP` and :class:`asm.dmp.CartesianDMP` share, written once.

Hyper-parameter checks, the forcing-term basis, the parameter vector, persistence, the phase
queries, the step-wise execution's state (``reset`` helpers, ``set_offset``, the plan cache)
and the open-loop rollout built on ``step``.

References
----------
Kramberger et al. 2016, Appendix, eqs. 16-20 (the DMP); Girgin and Ugur, §II-B, eq. 6 (coupling).
"""

from __future__ import annotations

import math
from typing import Self

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator
from sklearn.utils.validation import check_is_fitted

from asm._checks import WEIGHT_MAX, check_int, check_scalar
from asm.dmp._forcing import design, make_basis, solve_weights
from asm.dmp._persistence import from_state
from asm.dmp._plan import _PlanCache, _StepPlan
from asm.dmp._run import _Run, new_run, prepare_step
from asm.dmp._validation import VALUE_MAX, VELOCITY_MAX, _check_array, _check_times
from asm.phase import ALPHA_S_MAX, ALPHA_X_MAX, TAU_MAX, TAU_MIN, CanonicalSystem, check_tau

_LN100 = math.log(100.0)
#: Upper bounds of the hyper-parameters (documented in :class:`asm.dmp.DMP`).
N_BASIS_MAX = 10_000
GAIN_MAX = 1e4
REST_PAD_MAX = 10.0


class _BaseDMP(BaseEstimator):
    """Shared machinery of :class:`DMP` and :class:`CartesianDMP`."""

    _n_forcing: int  # columns of weights_
    _width: int | None  # columns of a demonstration (None: any)
    _run = None  # state of the step-wise execution (set by reset)

    def __init__(
        self,
        n_basis: int = 50,
        alpha_z: float = 25.0,
        beta_z: float | None = None,
        alpha_x: float = _LN100,
        alpha_s: float = 0.0,
        overlap: float = 0.5,
        rest_pad: float = 0.1,
        phase_stopping: str = "time",
    ) -> None:
        self.n_basis = n_basis
        self.alpha_z = alpha_z
        self.beta_z = beta_z
        self.alpha_x = alpha_x
        self.alpha_s = alpha_s
        self.overlap = overlap
        self.rest_pad = rest_pad
        self.phase_stopping = phase_stopping

    # ----------------------------------------------------------------- hyper-parameters

    def _check_params(self) -> None:
        """Validate the hyper-parameters (ranges in :class:`DMP`) and build the basis.

        Nothing is stored when a parameter is rejected.
        """
        nb = check_int(self.n_basis, "n_basis", low=1, high=N_BASIS_MAX)
        az = check_scalar(self.alpha_z, "alpha_z", high=GAIN_MAX)
        bz = az / 4.0 if self.beta_z is None else check_scalar(self.beta_z, "beta_z", high=GAIN_MAX)
        ax = check_scalar(self.alpha_x, "alpha_x", high=ALPHA_X_MAX)
        a_s = check_scalar(self.alpha_s, "alpha_s", high=ALPHA_S_MAX, low_open=False)
        ov = check_scalar(self.overlap, "overlap", low=0.0, high=1.0, high_open=True)
        pad = check_scalar(self.rest_pad, "rest_pad", high=REST_PAD_MAX, low_open=False)
        if not isinstance(self.phase_stopping, str) or self.phase_stopping not in ("time", "phase"):
            raise ValueError(
                f"phase_stopping: expected 'time' or 'phase', got {self.phase_stopping!r}"
            )
        self._az, self._bz, self._ax, self._as = az, bz, ax, a_s
        self._ov, self._pad, self._mode, self._nb = ov, pad, self.phase_stopping, nb
        self.centers_, self.widths_, self._Q = make_basis(nb, ax, ov)

    def _design(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Normalised, phase-scaled basis ``x psi_i(x) / sum_j psi_j(x)``, shape (K, n_basis)."""
        return design(x, self.centers_, self.widths_)

    def _forcing(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._design(x) @ self.weights_

    def fit(
        self,
        t: ArrayLike,
        y: ArrayLike,
        yd: ArrayLike | None = None,
        ydd: ArrayLike | None = None,
    ) -> Self:
        """Imitate one demonstration.

        Parameters
        ----------
        t : array of shape (T,)
            Strictly increasing time stamps (s); ``T >= max(n_basis, 3)``.
        y : array of shape (T, n_dims)
            Positions (any unit, e.g. rad). For :class:`CartesianDMP` ``(T, 7)``: poses
            ``[x, y, z, qw, qx, qy, qz]`` (m, unit quaternion).
        yd, ydd : array of shape (T, n_dims), optional
            Velocities and accelerations; derived with :func:`numpy.gradient` when missing.
            For :class:`CartesianDMP` ``(T, 6)``: ``[v, omega]`` and ``[a, domega/dt]``
            (world frame), the angular velocity derived by
            :func:`asm.quaternion.angular_velocity`.

        Returns
        -------
        self

        References
        ----------
        Kramberger et al. 2016, Appendix, eq. 16 (the target forcing term).
        """
        t, y = self._check_demo(t, y, self._width)
        self._imitate(t, *self._targets(t, y, yd, ydd))
        return self

    def _check_demo(self, t: ArrayLike, y: ArrayLike, width: int | None):
        """Check the parameters, time stamps (T,) and positions (T, width) of a demonstration."""
        self._check_params()
        t = _check_times(t, "t")
        y = _check_array(y, "y", (t.size, width), VALUE_MAX)
        if y.shape[1] < 1:
            raise ValueError("y: expected at least one dimension (column)")
        span = float(t[-1] - t[0]) if t.size > 1 else 0.0
        if not TAU_MIN <= span <= TAU_MAX:
            raise ValueError(
                f"t: expected a duration t[-1] - t[0] in [{TAU_MIN:g}, {TAU_MAX:g}] s, "
                f"got {span:g} s"
            )
        need = max(self._nb, 3)
        if t.size < need:
            raise ValueError(
                f"t: expected at least {need} samples (n_basis={self._nb}), got {t.size}"
            )
        return t, y

    def _imitate(self, t, err, vel, acc, goal, start) -> None:
        """Fit the weights to the target forcing term (Kramberger et al. 2016, eq. 16)."""
        tau = float(t[-1] - t[0])
        F = tau * tau * acc - self._az * (self._bz * err - tau * vel)
        W = solve_weights(t, F, self._ax, self._pad, self.centers_, self.widths_)
        if not (np.all(np.isfinite(W)) and float(np.max(np.abs(W))) <= WEIGHT_MAX):
            raise ValueError(
                "y, yd, ydd: the demonstration needs forcing-term weights beyond "
                f"{WEIGHT_MAX:g} or non-finite ones (its target forcing term overflows); "
                "check its units and noise"
            )
        self._set_fitted(W, tau, goal, start, t - t[0])

    def _check_fitted(self) -> None:
        check_is_fitted(self, "weights_")

    def _plan(self, dt: float, tau: float) -> _StepPlan:
        """Build a fresh (uncached) step plan; the execution uses :attr:`_plan_cache`."""
        return _StepPlan(dt, tau, self._az, self._bz, self._ax, self._nb)

    def _target_times(self, t: ArrayLike | None, tau: float) -> NDArray[np.float64]:
        if t is None:
            return self.times_ * (tau / self.tau_)
        t = _check_times(t, "t")
        if t[0] < 0.0:
            raise ValueError("t: expected times since the start of the movement (>= 0 s)")
        return t

    @property
    def gains_(self) -> tuple[float, float]:
        """The fitted transformation system's gains ``(alpha_z, beta_z)`` (eq. 16).

        ``beta_z`` resolved (``alpha_z / 4`` when the parameter is None, critical damping);
        ``alpha_z * beta_z`` is the spring of ``tau^2 ydd`` towards the goal.
        """
        self._check_fitted()
        return self._az, self._bz

    # ----------------------------------------------------------------- parameter vector

    @property
    def vector_size_(self) -> int:
        """Length of :meth:`to_vector`: ``n_basis * n_forcing + 1 + goal size``."""
        self._check_fitted()
        return self.weights_.size + 1 + self.goal_.size

    def to_vector(self) -> NDArray[np.float64]:
        """Flat parameters ``[weights_.ravel() (row-major), tau_, goal_]``."""
        self._check_fitted()
        return np.concatenate((self.weights_.ravel(), [self.tau_], self.goal_))

    def from_vector(self, v: ArrayLike) -> Self:
        """Return a new fitted DMP with the parameters of ``v`` (see :meth:`to_vector`).

        The hyper-parameters, basis and ``start_`` are those of ``self``; the default time
        stamps are rescaled to the new ``tau``.
        """
        self._check_fitted()
        v = _check_array(v, "v", (self.vector_size_,))
        nw = self.weights_.size
        if float(np.max(np.abs(v[:nw]))) > WEIGHT_MAX:  # what loading would refuse
            raise ValueError(f"v: expected weights (the first {nw} entries) <= {WEIGHT_MAX:g}")
        size = self._pose_size(self.n_dims_)
        position = v[nw + 1 : nw + 1 + (3 if size == 7 else size)]  # not the goal quaternion
        if float(np.max(np.abs(position))) > VALUE_MAX:
            raise ValueError(
                f"v: expected a goal position (from index {nw + 1}) of magnitude <= {VALUE_MAX:g}"
            )
        tau = check_tau(float(v[nw]), f"v (tau at index {nw})")
        new = type(self)(**self.get_params())
        new._check_params()
        goal = self._goal_from_vector(v[nw + 1 :])
        new._set_fitted(
            v[:nw].reshape(self.weights_.shape).copy(),
            tau,
            goal,
            self.start_.copy(),
            self.times_ * (tau / self.tau_),
        )
        return new

    def _goal_from_vector(self, g: NDArray[np.float64]) -> NDArray[np.float64]:
        return g.copy()

    def _set_fitted(self, W, tau, goal, start, times) -> None:
        self.weights_ = W
        self.tau_ = float(tau)
        self.goal_ = goal
        self.start_ = start
        self.times_ = times
        self.n_dims_ = int(W.shape[1])
        self._run = None
        # step plans keyed by (dt, tau); the hyper-parameters are those of this fit
        self._plan_cache = _PlanCache((self._az, self._bz, self._ax, self._nb))

    # ----------------------------------------------------------------- persistence

    def _get_state(self) -> tuple[dict[str, np.ndarray], dict]:
        self._check_fitted()
        arrays = {
            "weights": self.weights_,
            "tau": np.array(self.tau_),
            "goal": self.goal_,
            "start": self.start_,
            "times": self.times_,
        }
        return arrays, {"params": self.get_params()}

    @classmethod
    def _from_state(cls, arrays: dict[str, np.ndarray], meta: dict) -> Self:
        return from_state(cls, arrays, meta)

    @staticmethod
    def _pose_size(n_forcing: int) -> int:
        return n_forcing

    # ----------------------------------------------------------------- phase queries

    @property
    def canonical_system_(self) -> CanonicalSystem:
        """The canonical system (eq. 18) with this DMP's ``alpha_x`` and ``alpha_s``."""
        self._check_fitted()
        return CanonicalSystem(alpha_x=self._ax, alpha_s=self._as)

    @property
    def phase(self) -> float:
        """Current phase ``x`` of the step-wise execution (1 at the start)."""
        return self._running().x

    @property
    def progress(self) -> float:
        """Current progress ``s = -ln(x) / alpha_x`` in [0, 1] (clipped at 1 after the end)."""
        r = self._run
        return min(-math.log((self._running() if r is None else r).x) / self._ax, 1.0)

    @property
    def time(self) -> float:
        """Seconds integrated since the last :meth:`reset`."""
        return self._running().t

    def _running(self) -> _Run:
        r = self._run  # a run exists only after fit (fit clears it) and reset
        if r is None:
            self._check_fitted()
            self.reset()
            r = self._run
        return r

    # ----------------------------------------------------------------- step-wise execution

    def reset(
        self,
        start: ArrayLike | None = None,
        goal: ArrayLike | None = None,
        tau: float | None = None,
    ) -> None:
        """Start a step-wise execution at rest at ``start`` with phase 1 and time 0.

        Parameters
        ----------
        start, goal : array of shape (n_dims,), optional
            Default: the demonstrated start and goal (poses (7,) for :class:`CartesianDMP`).
        tau : float, optional
            Duration (s), in [1e-6, 1e6]; default ``tau_``.

        Clears any offset set with :meth:`set_offset`. A rejected call changes nothing.
        """
        self._check_fitted()
        self._start_run(*self._resolve(start, goal, tau))

    def _init_run(self, y_state, g, tau, abg) -> _Run:
        self._run = r = new_run(self, y_state, g, tau, abg)
        return r

    def set_offset(self, dy: ArrayLike | None = None, dyd: ArrayLike | None = None) -> None:
        """Offsets added to the positions and velocities returned by :meth:`step`.

        The offsets (e.g. from an admittance law) change only the output, never the DMP's
        internal state, so removing them returns to the unperturbed movement. ``None``
        removes an offset; :meth:`reset` removes both. A rejected call changes neither.

        Parameters
        ----------
        dy : array of shape (n_dims,), optional
            Position offset (units of ``y``). For :class:`CartesianDMP`, ``[dp (m), dr
            (rad)]``: the position is shifted by ``dp`` and the orientation rotated by the
            world-frame rotation vector ``dr`` (``q_out = exp(dr/2) * q``). Finite, every
            entry of magnitude at most ``VALUE_MAX`` (1e9).
        dyd : array of shape (n_dims,), optional
            Velocity offset (units of ``y`` per second; ``[v, omega]`` for CartesianDMP).
            Finite, of magnitude at most ``VELOCITY_MAX`` (1e15).

        Raises
        ------
        ValueError
            If an offset is not a real finite array of shape (n_dims,) within its bound.
        """
        r = self._running()
        new_dy = (
            None if dy is None else self._offset(_check_array(dy, "dy", r.shape, VALUE_MAX).copy())
        )
        new_dyd = None if dyd is None else _check_array(dyd, "dyd", r.shape, VELOCITY_MAX).copy()
        r.dy, r.dyd = new_dy, new_dyd

    def _offset(self, dy: NDArray[np.float64]):
        return dy

    def step(
        self,
        dt: float,
        *,
        coupling: ArrayLike | None = None,
        phase_error: ArrayLike | None = None,
        slowdown: float = 1.0,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Integrate the closed loop over ``dt`` seconds.

        Parameters
        ----------
        dt : float
            Interval (s), > 0 (at most 1e5 sub-steps of ``tau / (10 n_basis)``).
        coupling : array of shape (n_dims,), optional
            ``zeta``, added to the right-hand side of ``tau dz/dt`` (Girgin and Ugur, §II-B,
            eq. 6), held over the interval; finite, with the sum of its magnitudes at most
            ``COUPLING_MAX`` (1e17). For :class:`CartesianDMP` ``(6,)``, ``[position,
            rotation]`` (added to ``tau dz/dt`` and ``tau d(eta)/dt``).
        phase_error : array of shape (k,), optional
            Error vector ``e`` for phase stopping (rate divided by ``1 + alpha_s ||e||^2``).
        slowdown : float, default=1.0
            Extra divisor (> 0) of the speed: of the phase rate, and with
            ``phase_stopping="time"`` of the whole DMP; 2 runs at half speed.

        Returns
        -------
        y, yd, ydd : ndarray
            Position, velocity and acceleration at the end of the interval (fresh arrays of
            shape (n_dims,)), with any :meth:`set_offset` offsets added to ``y`` and ``yd``.
            For :class:`CartesianDMP`: the pose ``[x, y, z, qw, qx, qy, qz]`` (7,), ``[v,
            omega]`` (6,) (m/s, rad/s, world frame) and ``[a, domega/dt]`` (6,).

        Raises
        ------
        ValueError
            If ``dt`` is not a finite positive interval, ``coupling`` is not a finite real
            array of the right shape within its bound, ``slowdown`` is not a finite positive
            factor or ``phase_error`` is not a finite real vector (or ``1 + alpha_s
            ||e||^2`` overflows). The state is then left as it was.

        Notes
        -----
        This is the control-loop fast path: the checks cost one sum over the coupling term.
        With every input within its bound the outputs are finite and the orientation a unit
        quaternion (:mod:`asm.dmp._validation`).
        :class:`CartesianDMP` integrates by :func:`asm._control_kernels.dmp_step`, :class:`DMP`
        by :func:`asm._control_kernels.joint_step` (compiled with numba when installed).

        References
        ----------
        Kramberger et al. 2016, Appendix, eqs. 16-18; Girgin and Ugur, §II-B, eq. 6; Ude et
        al. 2014 (orientation).
        """
        r, P, k, inv, fac = self._prepare(dt, coupling, phase_error, slowdown)
        return self._integrate(r, P, k, inv, fac, dt)

    # the checks of step's inputs and the loading of its interval (asm.dmp._run); bound
    # here, so step and the fused control kernels make one call, as to a method
    _prepare = prepare_step

    # ----------------------------------------------------------------- open loop

    def rollout(
        self,
        t: ArrayLike | None = None,
        *,
        start: ArrayLike | None = None,
        goal: ArrayLike | None = None,
        tau: float | None = None,
    ) -> NDArray[np.float64]:
        """Open-loop positions (poses ``(T, 7)`` for :class:`CartesianDMP`).

        Parameters
        ----------
        t : array of shape (T,), optional
            Times since the start of the movement (s), strictly increasing, ``>= 0``.
            Default: the fitted time stamps, rescaled by ``tau / tau_``.
        start, goal : array of shape (n_dims,) (poses (7,) for CartesianDMP), optional
            New start and goal (default: the demonstrated ones).
        tau : float, optional
            New duration (s); ``2 * tau_`` executes the same path at half speed.

        Returns
        -------
        ndarray of shape (T, n_dims) (``(T, 7)`` for CartesianDMP)
        """
        return self.rollout_full(t, start=start, goal=goal, tau=tau)[0]

    def rollout_full(
        self,
        t: ArrayLike | None = None,
        *,
        start: ArrayLike | None = None,
        goal: ArrayLike | None = None,
        tau: float | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Open-loop positions, velocities and accelerations, each of shape (T, n_dims).

        For :class:`CartesianDMP`: poses (T, 7), velocities and accelerations (T, 6). See
        :meth:`rollout` for the parameters. Integrated with the same recursion as
        :meth:`step` (for :class:`DMP` on a uniform grid as an IIR filter).
        """
        self._check_fitted()
        s, g, tau = self._resolve(start, goal, tau)
        tq = self._target_times(t, tau)
        grid = tq if tq[0] == 0.0 else np.concatenate(([0.0], tq))
        off = 0 if tq[0] == 0.0 else 1
        Y, Yd, Ydd = self._open_loop(s, g, tau, grid)
        return Y[off:], Yd[off:], Ydd[off:]

    def _loop_rollout(self, start, goal, tau, d, size):
        """Positions (K+1, size), velocities and accelerations (K+1, n_dims) by ``step``."""
        saved = self._run
        self.reset(start=start, goal=goal, tau=tau)
        n = self.n_dims_
        K = d.size + 1
        Y = np.empty((K, size))
        Yd = np.empty((K, n))
        Ydd = np.empty((K, n))
        run = self._run
        Y[0] = start
        Yd[0] = 0.0
        Ydd[0] = (run.W[4] - self._az * self._bz * run.W[0] + run.W[2]) / tau**2
        step = self.step
        for k, dt in enumerate(d.tolist(), start=1):
            Y[k], Yd[k], Ydd[k] = step(dt)
        self._run = saved
        return Y, Yd, Ydd
