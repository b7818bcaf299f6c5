"""The joint-space DMP (:class:`DMP`): fit, open-loop rollout and the closed-loop step.

References
----------
Kramberger et al. 2016, Appendix, eqs. 16-20; Girgin and Ugur, §II-B, eq. 6.
"""

from __future__ import annotations

import numpy as np
import scipy.signal

from asm import _control_kernels as _ck
from asm.dmp._base import _BaseDMP
from asm.dmp._validation import ACCELERATION_MAX, VALUE_MAX, VELOCITY_MAX, _check_array
from asm.phase import check_tau

#: Most sub-steps times dimensions of one open-loop rollout on a uniform grid (its IIR filter
#: holds about 112 bytes per sub-step and dimension: at most about 1.1 GB).
ROLLOUT_WORK_MAX = 10_000_000


class DMP(_BaseDMP):
    """N-dimensional discrete DMP (joint space), Kramberger et al. 2016, Appendix, eqs. 16-20.

    Parameters
    ----------
    n_basis : int, default=50
        Number of radial basis functions per dimension, in [1, 10000].
    alpha_z : float, default=25.0
        Damping gain of the transformation system (1), in (0, 1e4].
    beta_z : float, optional
        Stiffness gain (1), in (0, 1e4]; default ``alpha_z / 4`` (critical damping).
    alpha_x : float, default=ln(100)
        Decay of the canonical system, in (0, 100]; ``x(tau) = exp(-alpha_x)`` (0.01 by
        default).
    alpha_s : float, default=0.0
        Phase-stopping gain, in [0, 1e12]: the phase rate is divided by
        ``1 + alpha_s ||e||^2`` for the error ``e`` given to :meth:`step` (units
        1 / unit(e)^2).
    phase_stopping : {"time", "phase"}, default="time"
        How the slow-down factor ``k = (1 + alpha_s ||e||^2) * slowdown`` acts. ``"time"``:
        on the whole DMP, i.e. ``tau`` is replaced by ``k * tau`` in eqs. 16-18 for the
        interval, so the movement follows the same path more slowly and waits while the
        error is large (velocities scale by ``1/k``). ``"phase"``: on the canonical system
        only (eq. 18 as written); the transformation system keeps pulling towards the goal
        with the forcing term frozen, so the path cuts short.
    overlap : float, default=0.5
        Value of each basis function at the neighbouring centre, in (0, 1).
    rest_pad : float, default=0.1
        Length, in units of ``tau``, of a rest at the goal appended to the demonstration for
        the regression only (target forcing term 0 for phases just after the end). It keeps
        the DMP at its goal after the nominal end (phase stopping, long executions), where
        the last basis function would otherwise keep pushing; 0 disables it; at most 10.

    Attributes
    ----------
    weights_ : ndarray of shape (n_basis, n_dims)
        Forcing-term weights (in the units of ``tau * dz/dt``, i.e. of ``y``).
    tau_ : float
        Duration of the demonstration (s).
    goal_, start_ : ndarray of shape (n_dims,)
        Last and first demonstrated positions.
    n_dims_ : int
        Number of dimensions.
    times_ : ndarray of shape (T,)
        Demonstration time stamps relative to the first (s), the default rollout times.
    centers_, widths_ : ndarray of shape (n_basis,)
        Basis centres ``c_i`` (phase) and widths ``h_i``.
    vector_size_ : int
        Length of the flat parameter vector.

    Notes
    -----
    The hyper-parameters are checked by :meth:`fit` (``__init__`` only stores them); a
    duration ``tau`` given to :meth:`reset` or :meth:`rollout`, and a demonstration's
    duration, must lie in [1e-6, 1e6] s, and one :meth:`step` may take at most 1e5 sub-steps
    of ``tau / (10 n_basis)``, a rollout at most ``ROLLOUT_WORK_MAX`` (1e7) sub-steps times
    dimensions. Step plans (per ``(dt, tau)``) are cached per fitted DMP (at
    most 512).

    Magnitudes are bounded so that no finite input can overflow the integration
    (:mod:`asm.dmp._validation`, also ``asm.dmp.VALUE_MAX`` etc.): positions (demonstrated,
    start, goal) and position or rotation-vector offsets at most ``VALUE_MAX`` = 1e9 (units
    of ``y``, rad), velocities at most ``VELOCITY_MAX`` = 1e15 and demonstrated
    accelerations ``ACCELERATION_MAX`` = 1e21 per second (squared), a coupling term's summed
    magnitude at most ``COUPLING_MAX`` = 1e17. Beyond them the call raises
    :class:`ValueError` naming the argument.

    References
    ----------
    Kramberger et al. 2016, Appendix, eqs. 16-20; Girgin and Ugur, §II-B, eq. 6 (coupling term).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.dmp import DMP
    >>> t = np.linspace(0.0, 1.0, 101)
    >>> y = np.column_stack([np.sin(0.5 * np.pi * t), t**2])  # two joints, 0 -> 1
    >>> dmp = DMP(n_basis=20).fit(t, y)
    >>> path = dmp.rollout(t, goal=[2.0, 1.0])  # the same shape towards a new goal
    >>> print(path.shape, np.round(path[-1], 2))
    (101, 2) [2. 1.]
    >>> dmp.reset()
    >>> y1, yd1, ydd1 = dmp.step(0.01)  # one control period
    >>> print(np.round(y1, 4))
    [0.0018 0.0001]
    """

    _n_forcing = 0  # any number of columns

    _width = None  # any number of columns

    def _targets(self, t, y, yd, ydd):
        """Goal error, velocity, acceleration (T, n_dims), goal and start of a demonstration."""
        yd = (
            np.gradient(y, t, axis=0, edge_order=2)
            if yd is None
            else _check_array(yd, "yd", y.shape, VELOCITY_MAX)
        )
        ydd = (
            np.gradient(yd, t, axis=0, edge_order=2)
            if ydd is None
            else _check_array(ydd, "ydd", y.shape, ACCELERATION_MAX)
        )
        g = y[-1].copy()
        return g - y, yd, ydd, g, y[0].copy()

    def _open_loop(self, y0, g, tau, grid):
        """Positions, velocities, accelerations on ``grid`` (from 0): IIR filter or loop."""
        n = self.n_dims_
        if grid.size == 1:
            Y = y0[None, :].copy()
            Yd = np.zeros((1, n))
            f0 = self._forcing(np.ones(1))[0]
            Ydd = ((self._az * self._bz * (g - y0) + f0) / tau**2)[None, :]
            return Y, Yd, Ydd
        d = np.diff(grid)
        if d.max() - d.min() <= 1e-9 * d.mean():
            Y, Yd, Ydd = self._uniform_rollout(
                y0, g, tau, float(grid[-1] / (grid.size - 1)), grid.size - 1
            )
        else:
            Y, Yd, Ydd = self._loop_rollout(y0, g, tau, d, n)
        return Y, Yd, Ydd

    def _resolve(self, start, goal, tau):
        n = self.n_dims_
        y0 = self.start_ if start is None else _check_array(start, "start", (n,), VALUE_MAX)
        g = self.goal_ if goal is None else _check_array(goal, "goal", (n,), VALUE_MAX)
        tau = self.tau_ if tau is None else check_tau(tau, "tau")
        return y0, g, tau

    def _uniform_rollout(self, y0, g, tau, dt, K):
        """Exact recursion of :meth:`step` on ``K`` equal intervals, as an IIR filter."""
        plan = self._plan_cache.get(dt, tau)
        m, h, P = plan.m, plan.h, plan.P
        Kf = K * m
        if Kf * len(y0) > ROLLOUT_WORK_MAX:  # the filter's work arrays: ~112 bytes each
            raise ValueError(
                f"t: the rollout needs {Kf} sub-steps of tau / (10 n_basis) = {h:.3g} s for "
                f"{len(y0)} dimensions; expected at most {ROLLOUT_WORK_MAX:g} sub-steps times "
                "dimensions (fewer or shorter intervals, or a longer tau)"
            )
        x = np.exp(-self._ax * h * np.arange(Kf + 1) / tau)
        f = self._forcing(x)  # (Kf+1, n)
        c = self._az * self._bz * g
        A = P[:2, :2]
        # d_k = input part of s_{k+1} = A s_k + d_k, for both rows (y, z): shape (Kf, 2, n)
        d = (
            P[:2, 2, None, None] * f[None, :-1]
            + P[:2, 3, None, None] * f[None, 1:]
            + (P[:2, 4, None] * c)[:, None, :]
        )
        d = np.moveaxis(d, 0, 1)
        S = np.empty((Kf + 1, 2, len(y0)))
        S[0, 0] = y0
        S[0, 1] = 0.0
        S[1] = A @ S[0] + d[0]
        if Kf >= 2:
            p = A[0, 0] + A[1, 1]
            q = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
            e = d[1:] + np.einsum("ij,kjn->kin", A - p * np.eye(2), d[:-1])
            e = e.reshape(Kf - 1, -1)
            s1 = S[1].ravel()
            s0 = S[0].ravel()
            zi = np.stack((p * s1 - q * s0, -q * s1))
            out, _ = scipy.signal.lfilter([1.0], [1.0, -p, q], e, axis=0, zi=zi)
            S[2:] = out.reshape(Kf - 1, 2, -1)
        S = S[::m]
        f = f[::m]
        Y = S[:, 0]
        Yd = S[:, 1] / tau
        Ydd = (c - self._az * self._bz * Y - self._az * S[:, 1] + f) / tau**2
        return Y, Yd, Ydd

    def _start_run(self, y0, g, tau) -> None:
        self._init_run(y0, g, tau, self._az * self._bz * g)

    def _integrate(self, r, P, k, inv, fac, dt):
        """Run the sub-steps of :meth:`step` after its checks (one-step map ``P``, decay ``k``).

        The sub-steps are :func:`asm._control_kernels.joint_step` (compiled with numba when
        installed); :meth:`step` has loaded the coupling term into ``r.W4``.
        """
        out = np.empty((3, r.n))
        r.x = _ck.joint_step(r.W, r.Wext, r.Q, P, r.x, k, r.m, inv, out)
        r.t += dt
        y, yd = out[0], out[1]
        if r.dy is not None:
            y = y + r.dy
        if r.dyd is not None:
            yd = yd + r.dyd
        return y, yd, out[2]
