"""Cartesian control by damped least squares inverse kinematics on MuJoCo's Jacobian.

Quaternions are (w, x, y, z) unit quaternions. A pose is a 7-vector ``[x, y, z, qw, qx, qy,
qz]`` (m, unit quaternion) in the world frame. Velocities and pose errors are 6-vectors
``[v; omega]`` (m/s or m; rad/s or rad), world frame.

The IK runs on the *commanded* joint positions (a separate kinematic :class:`mujoco.MjData`),
as a position-controlled robot's Cartesian interface does: the joint servo's deflection under
contact is not fed back into the command, so a target inside an obstacle produces a contact
force set by the servo stiffness instead of an ever-growing command.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm.checks import check_scalar
from asm.quaternion import qconj4, qmul4, rotvec4

__all__ = [
    "DLSInverseKinematics",
    "pose_error",
    "quat_conj",
    "quat_log",
    "quat_mul",
]

_dot = np.dot


def quat_mul(a: NDArray, b: NDArray) -> NDArray:
    """Hamilton product ``a * b`` of (w, x, y, z) quaternions, shape (4,).

    An array wrapper of :func:`asm.quaternion.qmul4`.
    """
    return np.array(qmul4(*a, *b))


def quat_conj(q: NDArray) -> NDArray:
    """Conjugate (inverse of a unit quaternion), (w, x, y, z), shape (4,)."""
    return np.array(qconj4(*q))


def quat_log(q: NDArray) -> NDArray:
    """Rotation vector (axis * angle, rad) of a unit quaternion, shortest rotation, shape (3,).

    An array wrapper of :func:`asm.quaternion.rotvec4`.
    """
    return np.array(rotvec4(*q))


def pose_error(target: ArrayLike, current: ArrayLike) -> NDArray[np.float64]:
    """World-frame pose error ``[p_t - p_c; log(q_t * conj(q_c))]``, shape (6,) (m, rad)."""
    t = np.asarray(target, dtype=np.float64)
    c = np.asarray(current, dtype=np.float64)
    out = np.empty(6)
    out[:3] = t[:3] - c[:3]
    out[3:] = quat_log(quat_mul(t[3:], quat_conj(c[3:])))
    return out


class DLSInverseKinematics:
    """Damped least squares IK for one site or body, on a private kinematic copy of the model.

    ``dq = J^T (J J^T + lambda^2 I)^-1 e`` with ``J`` the (6, n) world-frame Jacobian
    ``[linear; angular]`` of the controlled frame (:func:`mujoco.mj_jacSite` or
    :func:`mujoco.mj_jacBody`) restricted to the controlled joints, and ``e`` the pose error
    ``[p_t - p; rotation vector of q_t * conj(q)]``. One solver serves every arm of ``sim``
    (the LWR 4 and UR5 of the insertion, the Baxter arm of the pushing):

    - :meth:`step` / :meth:`step_with_jacobian`: one or a few iterations per control tick
      (the per-step joint change capped at ``max_step`` in its largest component);
    - :meth:`solve`: iterate one target to convergence (e.g. a pre-insertion pose);
    - :meth:`solve_path`: a path of position or pose targets, each from the previous
      solution, with an orientation weight, a null-space pull towards a rest posture and the
      joint limits (the Baxter pushing's IK);
    - :meth:`fk` and :meth:`jacobian_at`: pose(s) and Jacobian at given joint positions.

    Parameters
    ----------
    model : mujoco.MjModel
    site : str
        Name of the controlled site (e.g. ``"tcp"``), or of a body with ``frame="body"``.
    dof_indices : array-like of int, shape (n,)
        Velocity indices of the controlled joints (a subset of the model's, in the order of
        ``qpos_indices``); see :meth:`for_joints` to give joint names instead.
    qpos_indices : array-like of int, shape (n,)
        Position indices of the same joints (hinge or slide joints).
    damping : float, default=1e-3
        lambda (m); small next to the pose errors of one control period is fine away from
        singularities.
    max_step : float, default=0.05
        Largest joint change per iteration of :meth:`step` and :meth:`solve` (rad); larger
        steps are scaled down uniformly (direction kept).
    lower, upper : array-like of shape (n,), optional
        Joint limits (rad) used by :meth:`solve_path` (and by :meth:`solve` when given
        there); default: unlimited.
    frame : {"site", "body"}, default="site"
        Whether ``site`` names a site or a body.

    References
    ----------
    Kramberger et al. 2016, §IV: the position-controlled robots track Cartesian poses
    through their inverse kinematics; Girgin and Ugur, §III: the Baxter arm's joint-space
    DMP is taught from Cartesian waypoints. The damped least squares step is the standard
    one (Nakamura and Hanafusa 1986; Wampler 1986).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        site: str,
        dof_indices: ArrayLike,
        qpos_indices: ArrayLike,
        damping: float = 1e-3,
        max_step: float = 0.05,
        *,
        lower: ArrayLike | None = None,
        upper: ArrayLike | None = None,
        frame: str = "site",
    ) -> None:
        if not isinstance(frame, str) or frame not in ("site", "body"):
            raise ValueError(f"frame: expected 'site' or 'body', got {frame!r}")
        if not isinstance(model, mujoco.MjModel):
            raise TypeError(f"model: expected a mujoco.MjModel, got {type(model).__name__}")
        if not isinstance(site, str):  # mj_name2id crashes the interpreter on None
            raise TypeError(f"site: expected the name of a {frame} (a str), got {site!r}")
        obj = mujoco.mjtObj.mjOBJ_SITE if frame == "site" else mujoco.mjtObj.mjOBJ_BODY
        site_id = int(mujoco.mj_name2id(model, obj, site))
        if site_id < 0:
            raise ValueError(f"site: no {frame} named {site!r} in the model")
        dofs = _indices("dof_indices", dof_indices)
        qidx = _indices("qpos_indices", qpos_indices)
        if dofs.shape != qidx.shape:
            raise ValueError(
                f"dof_indices, qpos_indices: expected the same length, got {dofs.size} and "
                f"{qidx.size}"
            )
        if dofs.size and (dofs.min() < 0 or dofs.max() >= model.nv):
            raise ValueError(f"dof_indices: expected indices in [0, {model.nv}), got {dofs}")
        if qidx.size and (qidx.min() < 0 or qidx.max() >= model.nq):
            raise ValueError(f"qpos_indices: expected indices in [0, {model.nq}), got {qidx}")
        # damping beyond 1e3 m (or its square beyond the float range) leaves no step at all
        damping = check_scalar(damping, "damping", high=1e3, low_open=False, unit="m")
        max_step = check_scalar(max_step, "max_step", high=1e3, unit="rad")
        n = dofs.size
        self.lower = _limits("lower", lower, n, -np.inf)
        self.upper = _limits("upper", upper, n, np.inf)
        self.model = model
        self.data = mujoco.MjData(model)
        self.frame = frame
        self.site_id = site_id
        self.dofs = dofs
        self.qidx = qidx
        self.damping = damping
        self.damping2 = damping**2
        self.max_step = max_step
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))
        self._jac = np.zeros((6, len(self.dofs)))
        self._eye = np.eye(6)
        self._quat = np.zeros(4)
        self._qc = np.zeros(4)
        self._qe = np.zeros(4)
        self._rv = np.zeros(3)
        self._err = np.zeros(6)
        self._a = np.zeros((6, 6))
        self._y = np.zeros(6)
        self._damp_eye = self.damping2 * np.eye(6)
        self._contiguous = bool(
            len(self.dofs) and np.all(np.diff(self.dofs) == 1) and np.all(np.diff(self.qidx) == 1)
        )
        self._q0 = int(self.qidx[0]) if len(self.qidx) else 0
        self._q1 = self._q0 + len(self.qidx)
        # persistent views (MuJoCo never reallocates the MjData buffers)
        self._v_qpos = self.data.qpos[self._q0 : self._q1]
        if frame == "site":
            self._v_xpos = self.data.site_xpos[site_id]
            self._v_xmat = self.data.site_xmat[site_id]
        else:
            self._v_xpos = self.data.xpos[site_id]
            self._v_xmat = self.data.xmat[site_id]
        self._err_p = self._err[:3]
        self._err_r = self._err[3:]
        self._max_step2 = self.max_step * self.max_step

    @classmethod
    def for_joints(
        cls, model: mujoco.MjModel, site: str, joints: list[str] | tuple[str, ...], **kwargs: Any
    ) -> DLSInverseKinematics:
        """Build the solver for the joints named ``joints`` (hinge or slide), in that order.

        Parameters
        ----------
        model : mujoco.MjModel
        site : str
            Controlled site (or body, with ``frame="body"``).
        joints : sequence of str
            Joint names.
        **kwargs
            ``damping``, ``max_step``, ``lower``, ``upper``, ``frame`` as in the class.

        Returns
        -------
        DLSInverseKinematics
        """
        ids = [int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)) for j in joints]
        missing = [j for j, i in zip(joints, ids, strict=True) if i < 0]
        if missing:
            raise ValueError(f"joints: no joint(s) named {missing} in the model")
        dofs = [int(model.jnt_dofadr[i]) for i in ids]
        qidx = [int(model.jnt_qposadr[i]) for i in ids]
        return cls(model, site, dofs, qidx, **kwargs)

    def forward(self, q: NDArray) -> None:
        """Set the kinematic copy to joint positions ``q`` (n,) and update poses/Jacobians."""
        self.data.qpos[self.qidx] = q
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)

    def kernel_views(self) -> tuple[NDArray | None, NDArray, NDArray]:
        """Return the views of :attr:`data` kernels use: qpos (None if strided), xpos, xmat."""
        return (self._v_qpos if self._contiguous else None), self._v_xpos, self._v_xmat

    def pose(self) -> NDArray[np.float64]:
        """Pose ``[x, y, z, qw, qx, qy, qz]`` of the frame at the last :meth:`forward`, (7,)."""
        out = np.empty(7)
        out[:3] = self._v_xpos
        mujoco.mju_mat2Quat(self._quat, self._v_xmat)
        out[3:] = self._quat
        return out

    def jacobian(self) -> NDArray[np.float64]:
        """(6, n) world-frame Jacobian ``[linear; angular]`` at the last :meth:`forward`.

        A view into a buffer that the next call overwrites: copy it to keep it.
        """
        if self.frame == "site":
            mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, self.site_id)
        else:
            mujoco.mj_jacBody(self.model, self.data, self._jacp, self._jacr, self.site_id)
        if self._contiguous:
            a, b = int(self.dofs[0]), int(self.dofs[-1]) + 1
            self._jac[:3] = self._jacp[:, a:b]
            self._jac[3:] = self._jacr[:, a:b]
        else:
            self._jac[:3] = self._jacp[:, self.dofs]
            self._jac[3:] = self._jacr[:, self.dofs]
        return self._jac

    def fk(self, q: ArrayLike) -> NDArray[np.float64]:
        """Pose(s) of the controlled frame at joint positions ``q``.

        Parameters
        ----------
        q : array-like of shape (n,) or (T, n)
            Joint positions (rad).

        Returns
        -------
        ndarray of shape (7,) or (T, 7)
            World-frame pose(s) ``[x, y, z, qw, qx, qy, qz]`` (m, unit quaternion).
        """
        Q = self._joint_array("q", q)
        out = np.empty((Q.shape[0], 7))
        for i, qi in enumerate(Q):
            self.forward(qi)
            out[i, :3] = self._v_xpos
            mujoco.mju_mat2Quat(out[i, 3:], self._v_xmat)
        return out[0] if np.ndim(q) == 1 else out

    def jacobian_at(self, q: ArrayLike) -> NDArray[np.float64]:
        """World-frame Jacobian (6, n) ``[linear; angular]`` at joint positions ``q`` (n,).

        Returns a fresh array.
        """
        Q = self._joint_array("q", q)
        if np.ndim(q) != 1:
            raise ValueError(f"q: expected shape ({self.dofs.size},), got {np.shape(q)}")
        self.forward(Q[0])
        return self.jacobian().copy()

    def _joint_array(self, name: str, q: ArrayLike) -> NDArray[np.float64]:
        Q = np.atleast_2d(np.asarray(q, dtype=np.float64))
        n = self.dofs.size
        if np.ndim(q) not in (1, 2) or Q.shape[1] != n:
            raise ValueError(f"{name}: expected shape ({n},) or (T, {n}), got {np.shape(q)}")
        if not np.all(np.isfinite(Q)):
            raise ValueError(f"{name}: expected finite joint positions (rad)")
        return Q

    def pose_error(self, target: NDArray) -> NDArray[np.float64]:
        """Return the world-frame error ``[dp; rotation vector]`` (6,) of ``target``.

        Relative to the frame's pose at the last :meth:`forward`; a view into a buffer, copy
        it to keep it.
        """
        np.subtract(target[:3], self._v_xpos, out=self._err_p)
        mujoco.mju_mat2Quat(self._quat, self._v_xmat)
        mujoco.mju_negQuat(self._qc, self._quat)
        qe = self._qe
        mujoco.mju_mulQuat(qe, target[3:], self._qc)  # a contiguous view: no copy needed
        if qe[0] < 0.0:
            qe *= -1.0
        mujoco.mju_quat2Vel(self._err_r, qe, 1.0)
        return self._err

    def step(self, q: NDArray, target: NDArray, n_iter: int = 1) -> NDArray[np.float64]:
        """Joint positions that move the site from ``q`` towards ``target`` (7,).

        Parameters
        ----------
        q : ndarray of shape (n,)
            Current commanded joint positions (rad).
        target : ndarray of shape (7,)
            Target site pose (m, unit quaternion w, x, y, z).
        n_iter : int, default=1
            DLS iterations.

        Returns
        -------
        ndarray of shape (n,)
        """
        q = np.array(q, dtype=np.float64)
        for _ in range(n_iter):
            self.forward(q)
            err = self.pose_error(target)
            jac = self.jacobian()
            a = self._a
            _dot(jac, jac.T, out=a)  # the BLAS product of @, without matmul's dispatch
            a += self._damp_eye
            mujoco.mju_cholFactor(a, 0.0)
            mujoco.mju_cholSolve(self._y, a, err)
            dq = jac.T.dot(self._y)
            big = float(np.max(np.abs(dq)))
            if big > self.max_step:
                dq *= self.max_step / big
            q += dq
        return q

    def step_with_jacobian(self, q: NDArray, target: NDArray, jac: NDArray) -> NDArray[np.float64]:
        """One DLS step from ``q`` towards ``target`` with a given (6, n) Jacobian.

        The pose error is evaluated at ``q`` (forward kinematics on the private copy); the
        Jacobian may come from a nearby configuration, e.g. the measured joint positions
        of a stiff servo tracking ``q`` (a relative error of the servo deflection, ~1e-4).

        Parameters
        ----------
        q : ndarray of shape (n,)
            Commanded joint positions (rad).
        target : ndarray of shape (7,)
            Target site pose.
        jac : ndarray of shape (6, n)
            World-frame site Jacobian ``[linear; angular]``.

        Returns
        -------
        ndarray of shape (n,)
        """
        if self._contiguous:
            self._v_qpos[:] = q
        else:
            self.data.qpos[self.qidx] = q
        mujoco.mj_kinematics(self.model, self.data)
        err = self.pose_error(target)
        a = self._a
        jt = jac.T
        _dot(jac, jt, out=a)  # the BLAS product of @, without matmul's dispatch
        a += self._damp_eye
        mujoco.mju_cholFactor(a, 0.0)
        y = self._y
        mujoco.mju_cholSolve(y, a, err)
        dq = jt.dot(y)
        if dq.dot(dq) > self._max_step2:  # cheap test before the max
            big = float(np.abs(dq).max())
            if big > self.max_step:
                dq *= self.max_step / big
        dq += q
        return dq

    def solve(
        self,
        q0: NDArray,
        target: NDArray,
        tol: float = 1e-9,
        max_iter: int = 500,
        lower: NDArray | None = None,
        upper: NDArray | None = None,
    ) -> tuple[NDArray[np.float64], float]:
        """Iterate to convergence (offline use, e.g. a pre-insertion configuration).

        Returns
        -------
        q : ndarray of shape (n,)
        residual : float
            Norm of the final pose error (m and rad mixed).
        """
        q = np.array(q0, dtype=np.float64)
        res = np.inf
        for _ in range(max_iter):
            self.forward(q)
            res = float(np.linalg.norm(self.pose_error(np.asarray(target, dtype=np.float64))))
            if res < tol:
                break
            q = self.step(q, target, 1)
            if lower is not None and upper is not None:
                q = np.minimum(np.maximum(q, lower), upper)
        return q, res

    def solve_path(
        self,
        targets: ArrayLike,
        q_seed: ArrayLike,
        *,
        damping: float | None = None,
        max_iter: int = 200,
        tol: float = 1e-6,
        orientation_weight: float = 0.3,
        q_rest: ArrayLike | None = None,
        rest_gain: float = 0.1,
        max_step_norm: float = 0.2,
        limit_margin: float = 1e-4,
    ) -> NDArray[np.float64]:
        """Damped least squares IK along a path of waypoints, within the joint limits.

        Each waypoint is solved starting from the previous solution (the first from
        ``q_seed``); each iteration's step is confined to ``[lower + limit_margin,
        upper - limit_margin]``.

        Parameters
        ----------
        targets : array-like of shape (T, 3) or (T, 7)
            Positions (m), or poses ``[x, y, z, qw, qx, qy, qz]`` (unit quaternions). With
            positions only, the orientation at ``q_seed`` is held.
        q_seed : array-like of shape (n,)
            Starting joint positions (rad).
        damping : float, optional
            lambda of this solve (default: the solver's ``damping``).
        max_iter : int, default=200
            Iterations per waypoint.
        tol : float, default=1e-6
            Convergence threshold on the (weighted) task error norm (m).
        orientation_weight : float, default=0.3
            Metres per radian when mixing position and orientation errors.
        q_rest : array-like of shape (n,), optional
            Preferred posture (rad): the redundancy is pulled towards it in the null space
            of the task; NaN entries mean no preference for that joint. Default: ``q_seed``.
        rest_gain : float, default=0.1
            Fraction of the posture error corrected per iteration in the null space.
        max_step_norm : float, default=0.2
            Largest Euclidean norm of one iteration's joint change (rad).
        limit_margin : float, default=1e-4
            Distance kept from the joint limits (rad).

        Returns
        -------
        ndarray of shape (T, n)
            Joint positions (rad).

        Raises
        ------
        ValueError
            Malformed arguments, or a waypoint not reached within 1 mm / 0.01 rad
            (unreachable or beyond the joint limits), naming the waypoint.
        """
        n = self.dofs.size
        X = np.asarray(targets, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] not in (3, 7) or X.shape[0] < 1:
            raise ValueError(f"targets: expected shape (T, 3) or (T, 7), got {X.shape}")
        if not np.all(np.isfinite(X)):
            raise ValueError("targets: expected finite values")
        q = np.asarray(q_seed, dtype=np.float64).copy()
        if q.shape != (n,):
            raise ValueError(f"q_seed: expected shape ({n},), got {q.shape}")
        if X.shape[1] == 3:
            quat0 = self.fk(q)[3:]
            X = np.hstack([X, np.tile(quat0, (X.shape[0], 1))])
        else:
            nrm = np.linalg.norm(X[:, 3:], axis=1)
            if np.any(np.abs(nrm - 1.0) > 1e-6):
                raise ValueError("targets: quaternions (columns 3:7) must be unit (w, x, y, z)")
        q_rest = q.copy() if q_rest is None else np.asarray(q_rest, dtype=np.float64)
        if q_rest.shape != (n,):
            raise ValueError(f"q_rest: expected shape ({n},), got {q_rest.shape}")
        free = np.isnan(q_rest)
        q_rest = np.where(free, 0.0, q_rest)
        lo, hi = self.lower + limit_margin, self.upper - limit_margin
        lam2 = self.damping2 if damping is None else float(damping) ** 2
        out = np.empty((X.shape[0], n))
        for k, x in enumerate(X):
            q, err = _solve_waypoint(
                self,
                q, x, lam2, max_iter, tol, orientation_weight, q_rest, free, rest_gain,
                max_step_norm, lo, hi,
            )  # fmt: skip
            pos_err = float(np.linalg.norm(err[:3]))
            ang_err = float(np.linalg.norm(err[3:]) / orientation_weight)
            if pos_err > 1e-3 or ang_err > 1e-2:
                raise ValueError(
                    f"targets: waypoint {k} {np.round(x, 4).tolist()} not reached "
                    f"(position error {pos_err * 1e3:.2f} mm, orientation error "
                    f"{ang_err:.4f} rad); it is out of reach or beyond the joint limits"
                )
            out[k] = q
        return out


def _indices(name: str, value: Any) -> NDArray[np.int64]:
    """Return ``value`` as a flat array of int64 indices, or raise naming ``name``."""
    what = f"{name}: expected a sequence of integer indices, got {value!r}"
    if isinstance(value, str | bytes) or value is None:
        raise TypeError(what)
    try:
        items = np.asarray(value).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise TypeError(what) from exc
    if items.size == 0:
        return np.zeros(0, dtype=np.int64)
    ok = items.dtype.kind in "iu" or (
        items.dtype == object
        and all(isinstance(v, int | np.integer) and not isinstance(v, bool) for v in items.tolist())
    )
    if not ok:
        raise TypeError(what)
    vals = [int(v) for v in items.tolist()]
    if any(abs(v) > 2**31 for v in vals):
        raise ValueError(what)
    return np.array(vals, dtype=np.int64)


def _limits(name: str, value: ArrayLike | None, n: int, default: float) -> NDArray[np.float64]:
    """Joint limits ``value`` as an (n,) array (``default`` everywhere when None)."""
    if value is None:
        return np.full(n, default)
    if isinstance(value, str | bytes):
        raise TypeError(f"{name}: expected {n} joint limits (rad), got {value!r}")
    try:
        v = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise TypeError(f"{name}: expected {n} joint limits (rad), got {value!r}") from exc
    if v.shape != (n,) or np.any(np.isnan(v)):
        raise ValueError(f"{name}: expected {n} joint limits (rad), got {value!r}")
    return v.copy()


def _solve_waypoint(
    ik: DLSInverseKinematics,
    q: NDArray,
    x: NDArray,
    lam2: float,
    max_iter: int,
    tol: float,
    w: float,
    q_rest: NDArray,
    free: NDArray,
    rest_gain: float,
    max_step_norm: float,
    lo: NDArray,
    hi: NDArray,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Iterate :meth:`DLSInverseKinematics.solve_path`'s update for one waypoint.

    Returns ``(q, weighted error)``.
    """
    _, xpos, xmat = ik.kernel_views()
    err = np.empty(6)
    cur = np.empty(4)
    neg = np.empty(4)
    dq4 = np.empty(4)
    eye6 = np.eye(6)
    for _ in range(max_iter):
        ik.forward(q)
        err[:3] = x[:3] - xpos
        mujoco.mju_mat2Quat(cur, xmat)
        mujoco.mju_negQuat(neg, cur)
        mujoco.mju_mulQuat(dq4, x[3:], neg)
        mujoco.mju_quat2Vel(err[3:], dq4, 1.0)
        err[3:] *= w
        J = ik.jacobian().copy()
        J[3:] *= w
        A = J.T @ np.linalg.inv(J @ J.T + lam2 * eye6)
        null = rest_gain * (q_rest - q)
        null[free] = 0.0
        null -= A @ (J @ null)
        if np.linalg.norm(err) < tol and np.linalg.norm(null) < 10 * tol:
            break
        dq = A @ err + null
        step = np.linalg.norm(dq)
        if step > max_step_norm:
            dq *= max_step_norm / step
        q = np.clip(q + dq, lo, hi)
    return q, err
