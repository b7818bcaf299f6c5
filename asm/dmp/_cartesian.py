"""The Cartesian DMP (:class:`CartesianDMP`): position plus unit-quaternion orientation.

References
----------
Kramberger et al. 2016, Appendix, eqs. 16-20; Ude et al. 2014 (orientation).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from asm import _control_kernels as _ck
from asm.dmp._base import _BaseDMP
from asm.dmp._validation import ACCELERATION_MAX, VALUE_MAX, VELOCITY_MAX, _check_array
from asm.phase import check_tau
from asm.quaternion import (
    angular_velocity,
    check_unit,
    make_continuous,
    qexp,
    qmul4,
    rotation_error,
)


class CartesianDMP(_BaseDMP):
    """Cartesian DMP: position plus unit-quaternion orientation (Ude et al. 2014).

    Poses are ``[x, y, z, qw, qx, qy, qz]`` (metres; unit quaternion, scalar first).
    Velocities and accelerations are ``[v, omega]`` and ``[a, domega/dt]`` with the angular
    velocity in the world frame (rad/s). Parameters as for :class:`DMP`.

    Attributes
    ----------
    weights_ : ndarray of shape (n_basis, 6)
        Forcing-term weights, columns ``[x, y, z, rx, ry, rz]``.
    tau_ : float
        Duration of the demonstration (s).
    goal_, start_ : ndarray of shape (7,)
        Last and first demonstrated poses.
    n_dims_ : int
        6, the degrees of freedom (the pose has 7 numbers).
    times_ : ndarray of shape (T,)
        Demonstration time stamps relative to the first (s).

    Notes
    -----
    Input quaternions are (w, x, y, z) and must have unit norm within ``1e-6`` (they are
    then renormalised).
    Their signs are made continuous along the sequence (``q`` and ``-q`` are the same
    orientation), and the first is taken with ``w >= 0``, so a demonstration and its
    antipodal copy give identical DMPs. The rotation goal error ``2 log(g * conj(q))`` takes
    the shortest path (at most pi radians). Hyper-parameter ranges as for :class:`DMP`.

    References
    ----------
    Kramberger et al. 2016, Appendix, eqs. 16-20 (position and quaternion DMP, after Ude et
    al. 2014).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.dmp import ACCELERATION_MAX, COUPLING_MAX, VALUE_MAX, VELOCITY_MAX, CartesianDMP
    >>> from asm.synthetic import make_insertion_trajectories
    >>> (t, pose), = make_insertion_trajectories([0.1], n_samples=100)
    >>> dmp = CartesianDMP(n_basis=20).fit(t, pose)
    >>> out = dmp.rollout(t)
    >>> print(out.shape, np.round(out[-1, :3], 3), np.round(pose[-1, :3], 3))
    (100, 7) [0.5  0.01 0.2 ] [0.5  0.01 0.2 ]
    >>> print(VALUE_MAX, VELOCITY_MAX, ACCELERATION_MAX, COUPLING_MAX)
    1000000000.0 1000000000000000.0 1e+21 1e+17
    """

    _n_forcing = 6

    @staticmethod
    def _pose_size(n_forcing: int) -> int:
        return 7

    _width = 7  # columns of a demonstration

    def _targets(self, t, y, yd, ydd):
        """Goal error, velocity, acceleration (T, 6), goal and start (7,) of a demonstration.

        Velocities derived with :func:`numpy.gradient` for the position and
        :func:`asm.quaternion.angular_velocity` for the orientation; accelerations with
        :func:`numpy.gradient`.
        """
        q = check_unit(y[:, 3:], "y[:, 3:] (quaternions)")
        q = make_continuous(q)
        if q[0, 0] < 0.0:
            q = -q
        p = y[:, :3]
        if yd is None:
            vel = np.hstack((np.gradient(p, t, axis=0, edge_order=2), angular_velocity(t, q)))
        else:
            vel = _check_array(yd, "yd", (t.size, 6), VELOCITY_MAX)
        acc = (
            np.gradient(vel, t, axis=0, edge_order=2)
            if ydd is None
            else _check_array(ydd, "ydd", (t.size, 6), ACCELERATION_MAX)
        )
        goal = np.concatenate((p[-1], q[-1]))
        err = np.hstack((p[-1] - p, rotation_error(q[-1], q)))
        return err, vel, acc, goal, np.concatenate((p[0], q[0]))

    def _goal_from_vector(self, g: NDArray[np.float64]) -> NDArray[np.float64]:
        g = g.copy()
        nq = math.hypot(*g[3:].tolist())  # no overflow
        if not nq > 1e-9:
            raise ValueError("v: the goal quaternion (last 4 entries) has zero norm")
        g[3:] /= nq
        return g

    def _resolve(self, start, goal, tau):
        s = self.start_ if start is None else _check_array(start, "start", (7,), VALUE_MAX).copy()
        g = self.goal_ if goal is None else _check_array(goal, "goal", (7,), VALUE_MAX).copy()
        if start is not None:
            s[3:] = check_unit(s[3:], "start[3:] (quaternion)")
        if goal is not None:
            g[3:] = check_unit(g[3:], "goal[3:] (quaternion)")
        tau = self.tau_ if tau is None else check_tau(tau, "tau")
        return s, g, tau

    def _start_run(self, s, g, tau) -> None:
        r0 = rotation_error(g[3:], s[3:])
        state = np.concatenate((s[:3], -r0))
        abg = np.concatenate((self._az * self._bz * g[:3], np.zeros(3)))
        r = self._init_run(state, g, tau, abg)
        # orientation state of the kernel: [q (4), goal q (4), goal error (3)]
        r.q = np.concatenate((s[3:], g[3:], r0))

    def _offset(self, dy: NDArray[np.float64]):
        return (tuple(dy[:3].tolist()), tuple(qexp(0.5 * dy[3:]).tolist()))

    def _integrate(self, r, P, k, inv, fac, dt):
        """Run the sub-steps of :meth:`step` after its checks, with the exact quaternion update.

        The sub-steps are :func:`asm._control_kernels.dmp_step` (compiled with numba when
        installed); the orientation state ``r.q`` is ``[q, goal q, goal error]`` (11,).
        """
        c = r.ab_tau2 if r.phase_only or fac == 1.0 else r.ab_tau2 / (fac * fac)
        out = np.empty(19)
        r.x = _ck.dmp_step(r.W, r.Wext, r.Q, P, r.q, r.x, k, r.m, inv, c, out)
        r.t += dt
        pose, vel, acc = out[:7], out[7:13], out[13:]
        if r.dy is not None:
            (dx, dy, dz), (ow, ox, oy, oz) = r.dy
            qw, qx, qy, qz = pose[3:].tolist()
            pose = np.array(
                (pose[0] + dx, pose[1] + dy, pose[2] + dz, *qmul4(ow, ox, oy, oz, qw, qx, qy, qz))
            )
        if r.dyd is not None:
            vel = vel + r.dyd
        return pose, vel, acc

    def _open_loop(self, s, g, tau, grid):
        """Poses, velocities, accelerations on ``grid`` (from 0) by the loop over ``step``."""
        d = np.diff(grid)
        if d.size and d.max() - d.min() <= 1e-9 * d.mean():
            d = np.full(d.size, grid[-1] / d.size)
        return self._loop_rollout(s, g, tau, d, 7)
