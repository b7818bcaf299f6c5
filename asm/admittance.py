r"""Force/torque error feedback and the admittance law (Kramberger et al. 2016, §III-C).

Kramberger et al. adapt a generalized Cartesian trajectory while it is executed, following
Abu-Dakka et al. (2015): the difference between the generalized (expected) and the measured
force and torque, rotated by the current tool orientation ``q``,

.. math::

    (0, e_p) = q * (0, F_{gen} - F_{mes}) * \bar q, \qquad
    (0, e_q) = q * (0, M_{gen} - M_{mes}) * \bar q,             (14), (15)

drives an admittance law whose output -- a position offset and an orientation offset -- is
added to the DMP's desired pose. Rotating a vector by a unit quaternion is the same as
multiplying it by the rotation matrix ``R(q)``, so ``e_p = R(q) (F_gen - F_mes)``: the wrench
measured in the tool frame is brought into the (world) frame in which the offsets are added.

The admittance law here is, per Cartesian axis ``i`` (three translational, three rotational),

.. math::

    m_i \ddot{\delta}_i + d_i \dot{\delta}_i + k_i \delta_i = \sigma e_i,

with the sign ``sigma`` fixed by the sensor convention (see :class:`AdmittanceAdapter`). With
``m_i = 0`` it is a damper-spring (first order, time constant ``d_i / k_i``), with ``k_i = 0``
a pure damper (the offset integrates the error, as a velocity-resolved admittance does).

An optional integral term (off by default) adds ``delta_I``, ``d delta_I / dt = sigma k_I e``:
the commanded offset is ``delta + delta_I``. Against a stiff constraint (the bore's wall) a
spring-type law leaves a steady force error ``k delta_ss`` (the offset must push the nominal
path ``delta_ss`` into the wall: its distance from the wall plus the servo compliance); the
integral removes it (first-order decay at the rate ``k_I k_c k / (k + k_c)`` against a
contact stiffness ``k_c``), so the measured force converges to the generalized one where the
task constrains the motion (Abu-Dakka et al. 2015 integrate the force error likewise).

The law is discretised exactly (zero-order hold of the error over each control period): a step
response is exact at the sample instants at any control rate (1 kHz LWR-4, 50 Hz UR5).

Variance-aware gains (not in the paper; off by default): ``variance_scaling="inverse"`` and/or
``deadband_k`` shape the tool-frame errors ``(e_force, e_torque)`` by
:func:`asm.coupling.variance_shaped_error` before the rotation of eqs. 14-15, with the sensory
model's predicted standard deviation (or covariance) of the six channels given per step
(``step(..., sigma=...)``): the scaling divides the admittance's input (its compliance) by
``1 + sigma_c / sigma_ref_c`` per channel; the dead-band lets the offsets relax to zero while
every error lies within ``k`` standard deviations (Mahalanobis with a covariance).

The orientation offset is the rotation vector ``delta_rot`` (rad, world frame); the command is
``q_cmd = exp(delta_rot / 2) * q_dmp``, a unit quaternion by construction. Quaternions are
(w, x, y, z) unit quaternions.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm

from asm import _control_kernels as _ck
from asm._checks import check_scalar
from asm.coupling import _variance_shaped_error, check_variance_options
from asm.quaternion import _is_complex, qexp_rotvec, qmatrix, qmul4

__all__ = [
    "AdmittanceAdapter",
    "apply_offsets",
    "quat_exp",
    "quat_multiply",
    "quat_to_matrix",
    "tool_error",
]


# quaternion helpers (w, x, y, z): thin array wrappers of :mod:`asm.quaternion`'s fast paths
def quat_multiply(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """Hamilton product ``a * b`` of quaternions (w, x, y, z), shape (4,).

    ``a`` and ``b`` must be finite real arrays of shape (4,) (ValueError naming them).

    Examples
    --------
    >>> quat_multiply([0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0])  # i * j = k
    array([0., 0., 0., 1.])
    """
    aw, ax, ay, az = _vector(a, "a", 4, finite=True).tolist()
    bw, bx, by, bz = _vector(b, "b", 4, finite=True).tolist()
    return np.array(qmul4(aw, ax, ay, az, bw, bx, by, bz))


def quat_exp(rotvec: ArrayLike) -> NDArray[np.float64]:
    """Return the unit quaternion of the rotation by the rotation vector ``rotvec`` (rad).

    ``quat_exp(r) = (cos(|r|/2), sin(|r|/2) r/|r|)``; this is ``exp(r / 2)`` in the
    quaternion-logarithm convention of Cartesian DMPs (:func:`asm.quaternion.qexp_rotvec`).
    ``rotvec`` must be a finite real array of shape (3,) (ValueError naming it); any such
    vector gives a unit quaternion (the angle is taken modulo 4 pi, exactly).

    Examples
    --------
    >>> np.round(quat_exp([0.0, 0.0, np.pi]), 4)  # half a turn about z
    array([0., 0., 0., 1.])
    """
    rx, ry, rz = _vector(rotvec, "rotvec", 3, finite=True).tolist()
    return np.array(qexp_rotvec(rx, ry, rz))


#: Rotation matrix of a unit quaternion (:func:`asm.quaternion.qmatrix`).
quat_to_matrix = qmatrix


def _rotation(R: ArrayLike) -> NDArray[np.float64]:
    """Accept a rotation matrix (3, 3) or a unit quaternion (4,) and return the matrix."""
    what = "R: expected a finite rotation matrix (3, 3) or a unit quaternion (4,)"
    if _is_complex(R):
        raise ValueError(f"{what}, got complex values")
    try:
        a = np.asarray(R, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{what}, got {R!r}") from exc
    if a.shape == (4,):
        n = math.hypot(*a.tolist())  # no overflow (NaN stays NaN)
        if not math.isfinite(n) or abs(n - 1.0) > 1e-6:
            raise ValueError(f"R: expected a unit quaternion (w, x, y, z), got norm {n}")
        return quat_to_matrix(a)
    if a.shape != (3, 3) or not np.isfinite(a).all():
        raise ValueError(f"{what}, got shape {a.shape}")
    return a


def tool_error(
    wrench_gen: ArrayLike, wrench_mes: ArrayLike, q: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Eqs. 14-15: the generalized-minus-measured wrench rotated by the tool orientation.

    Parameters
    ----------
    wrench_gen, wrench_mes : array of shape (6,)
        Generalized (expected) and measured force and torque in the tool frame (N, N·m).
    q : array of shape (4,)
        Current tool orientation, unit quaternion (w, x, y, z), tool frame -> world frame.

    Returns
    -------
    e_p, e_q : ndarray of shape (3,)
        ``q * (0, F_gen - F_mes) * conj(q)`` and the same for the torque (world frame). A
        wrench that is not a finite real (6,) array, or a ``q`` that is not a finite unit
        quaternion (|norm - 1| <= 1e-6), is a ValueError naming the argument.

    Examples
    --------
    >>> np.round(tool_error([0, 0, -10.0, 0, 0, 0], [0, 0, -8.0, 0, 0, 0], [0, 1.0, 0, 0])[0], 3)
    array([0., 0., 2.])
    """
    g = _vector(wrench_gen, "wrench_gen", 6, finite=True)
    m = _vector(wrench_mes, "wrench_mes", 6, finite=True)
    qa = _vector(q, "q", 4, finite=True)
    n = math.hypot(*qa.tolist())  # no overflow
    if abs(n - 1.0) > 1e-6:
        raise ValueError(f"q: expected a unit quaternion (w, x, y, z), got norm {n:g}")
    qc = qa * np.array([1.0, -1.0, -1.0, -1.0])
    d = g - m
    ep = quat_multiply(quat_multiply(qa, np.concatenate([[0.0], d[:3]])), qc)[1:]
    eq = quat_multiply(quat_multiply(qa, np.concatenate([[0.0], d[3:]])), qc)[1:]
    return ep, eq


def apply_offsets(pose: ArrayLike, dp: ArrayLike, drot: ArrayLike) -> NDArray[np.float64]:
    """Add a position offset and a world-frame rotation-vector offset to a pose.

    Parameters
    ----------
    pose : array of shape (7,)
        ``[x, y, z, qw, qx, qy, qz]`` (m, unit quaternion).
    dp : array of shape (3,)
        Position offset (m, world frame).
    drot : array of shape (3,)
        Orientation offset as a rotation vector (rad, world frame).

    Returns
    -------
    ndarray of shape (7,)
        ``[p + dp, quat_exp(drot) * q]`` with the quaternion renormalised. ValueError (naming
        it) if an argument is not a finite real array of its shape, the position ``pose[:3]
        + dp`` overflows, or the quaternion ``pose[3:]`` is zero.

    Notes
    -----
    Computed by :func:`asm._control_kernels.apply_offsets` (compiled with numba when
    installed). Any finite ``drot`` gives a unit quaternion (its angle taken modulo 4 pi).

    Examples
    --------
    >>> apply_offsets([0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.01], [0.0, 0.0, 0.0])
    array([0.  , 0.  , 0.51, 1.  , 0.  , 0.  , 0.  ])
    """
    p = _vector(pose, "pose", 7)
    d = _vector(dp, "dp", 3)
    r = _vector(drot, "drot", 3)
    out = np.empty(7)
    try:
        _ck.apply_offsets(p, d, r, out)
    except ZeroDivisionError:  # a zero quaternion (renormalised by its norm)
        out[3] = math.nan
    if not math.isfinite(sum(out.tolist())):  # one sum: the inputs checked on the slow path
        for name, a in (("pose", p), ("dp", d), ("drot", r)):
            if not np.isfinite(a).all():
                raise ValueError(f"{name}: expected finite values (found NaN or inf)")
        if not np.isfinite(out[:3]).all():
            raise ValueError("pose, dp: the offset position overflows (finite inputs)")
        raise ValueError("pose: expected a non-zero quaternion pose[3:]")
    return out


def _vector(a: ArrayLike, name: str, n: int, *, finite: bool = False) -> NDArray[np.float64]:
    """Return ``a`` as a C-contiguous float64 array of shape (n,) (ValueError naming it).

    ``finite``: also refuse NaN and inf.
    """
    if (type(a) is not np.ndarray or a.dtype is not _F64) and _is_complex(a):
        raise ValueError(f"{name}: expected {n} real numbers, got complex values")
    try:
        v = np.ascontiguousarray(a, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{name}: expected {n} real numbers, got {a!r}") from exc
    if v.shape != (n,):
        raise ValueError(f"{name}: expected shape ({n},), got {v.shape}")
    if finite and not math.isfinite(sum(v.tolist())):
        raise ValueError(f"{name}: expected finite values (found NaN or inf)")
    return v


_EYE3 = np.eye(3)  # R=None (writable: numba types read-only arrays apart)
_F64 = np.dtype(np.float64)

#: Largest accepted admittance gain (stiffness, damping, mass, integral gain), SI units.
GAIN_MAX = 1e9
#: Largest accepted ``max_offset`` (m) and control period ``dt`` (s).
MAX_OFFSET_MAX = 1.0
DT_MAX = 10.0
#: Most discretisations (one per distinct ``dt``) an adapter keeps, least recently used
#: dropped first: a fixed control rate, or a handful of rates, never recomputes; a jittered
#: ``dt`` (every period distinct) recomputes every period in bounded memory (64 arrays of
#: (8, 6) floats, about 30 kB).
DT_CACHE_SIZE = 64


def _axis_gains(value: ArrayLike, name: str) -> NDArray[np.float64]:
    what = f"{name}: expected a finite non-negative scalar or 3 per-axis gains <= {GAIN_MAX:g}"
    if _is_complex(value) or isinstance(value, bool | str | bytes):
        raise ValueError(f"{what}, got {value!r}")
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{what}, got {value!r}") from exc
    if a.ndim == 0:
        a = np.full(3, float(a))
    if a.shape != (3,) or not np.all(np.isfinite(a)) or np.any(a < 0) or np.any(a > GAIN_MAX):
        raise ValueError(f"{what}, got {value!r}")
    return a


class AdmittanceAdapter:
    """Admittance law turning the rotated wrench error into pose offsets.

    Kramberger et al. 2016, §III-C. Per axis ``m ddelta + d ddelta/dt + k delta = sigma e``
    for the three translational axes (error ``e_p`` in N, offset in m) and the three
    rotational axes (error ``e_q`` in N·m, offset a rotation vector in rad), all in the frame
    the offsets are added in (the world frame of the DMP).

    Parameters
    ----------
    stiffness : float or array of shape (3,), default=2000.0
        Translational spring ``k`` (N/m). ``0`` makes a pure damper (the offset integrates the
        error). The steady-state offset under a constant error ``e`` is ``sigma e / k``.
    damping : float or array of shape (3,), default=200.0
        Translational damper ``d`` (N·s/m). With ``mass = 0`` the time constant is ``d / k``
        (here 0.1 s).
    mass : float or array of shape (3,), default=0.0
        Translational virtual mass ``m`` (kg). ``0`` gives a first-order damper-spring.
    rot_stiffness : float or array of shape (3,), default=20.0
        Rotational spring (N·m/rad).
    rot_damping : float or array of shape (3,), default=2.0
        Rotational damper (N·m·s/rad).
    rot_mass : float or array of shape (3,), default=0.0
        Rotational virtual inertia (kg·m²).
    integral_gain : float or array of shape (3,), default=0.0
        Translational integral gain ``k_I`` (m/(N·s)): a constant force error of 1 N moves the
        offset by ``k_I`` m per second. ``0`` switches it off.
    rot_integral_gain : float or array of shape (3,), default=0.0
        Rotational integral gain (rad/(N·m·s)).
    wrench_on : {"tool", "environment"}, default="tool"
        What the measured wrench acts on. ``"tool"`` (``sigma = -1``): the wrench the
        environment exerts on the tool, as the sensors of :mod:`sim` report it; the offset
        follows ``-e`` to yield to an unexpected contact force. ``"environment"``
        (``sigma = +1``): the wrench the tool applies to the environment, the estimate for
        which Kramberger et al. 2016 write ``e = F_gen - F_mes``; the offset follows ``e``.
    max_offset : float, default=0.02
        Bound in (0, 1] m on the translational offset norm and, times ``10`` (rad per 0.1 m),
        on the rotation angle (rad). The offset is a physical command, saturated beyond the
        bound; each saturated period is counted in :attr:`n_saturated_`, which the execution
        reports (nothing is clipped silently).
    variance_scaling : {None, "inverse"}, default=None
        ``"inverse"``: the error of channel ``c`` (Fx .. Mz, tool frame) is divided by
        ``1 + sigma_c / sigma_ref_c`` before the law, ``sigma`` given to :meth:`step`
        (module notes). ``None``: constant gains.
    sigma_ref : float or array of shape (6,), default=1.0
        Reference standard deviation(s) of the scaling (N for the forces, N·m for the
        torques).
    deadband_k : float, optional
        Dead-band in standard deviations (per channel, or Mahalanobis with a covariance);
        ``None``: none.

    Raises
    ------
    ValueError
        If a parameter is not a real number (array) or outside its range (the message names
        it; every gain finite, non-negative and at most ``GAIN_MAX`` = 1e9 in SI units).
        :meth:`step` raises for a ``dt`` outside (0, 10] s, errors that are not finite real
        vectors of shape (3,), an ``R`` that is not a finite rotation matrix or unit
        quaternion, or a bad ``sigma``, naming the argument, and leaves the state unchanged.

    Attributes
    ----------
    offset_ : ndarray of shape (6,)
        Current offsets ``[dp (m), drot (rad)]`` (spring-damper part plus integral part).
        This and the next two are read-only copies of the state (a new array per access).
    integral_ : ndarray of shape (6,)
        The integral part of :attr:`offset_`.
    velocity_ : ndarray of shape (6,)
        Their time derivatives (m/s, rad/s).
    n_saturated_ : int
        Control periods in which the offset was saturated at ``max_offset``.

    Notes
    -----
    Exact zero-order-hold discretisation: for each axis the state ``(delta, ddelta)`` (or
    ``delta`` alone when the mass is 0) advances by ``x+ = Ad x + Bd e`` with ``[Ad Bd; 0 I]
    = expm([A B; 0 0] dt)``; the matrices are cached per ``dt``, at most ``DT_CACHE_SIZE``
    (64), the least recently used dropped first. The period is computed by
    :func:`asm._control_kernels.admittance_step` (numba when installed) on the state array
    (4, 6); the variance-aware shaping of the errors stays in Python before it.

    References
    ----------
    Kramberger et al. 2016, §III-C, eqs. 14-15 (the rotated error driving the offsets).

    Examples
    --------
    >>> adapter = AdmittanceAdapter()  # k = 2000 N/m, d = 200 N s/m: time constant 0.1 s
    >>> for _ in range(1000): dp, drot = adapter.step(0.001, [0.0, 0.0, 10.0], [0.0, 0.0, 0.0])
    >>> np.round(dp * 1e3, 3)  # mm after 1 s of a 10 N error: -e / k (wrench_on="tool")
    array([ 0.,  0., -5.])
    """

    def __init__(
        self,
        stiffness: ArrayLike = 2000.0,
        damping: ArrayLike = 200.0,
        mass: ArrayLike = 0.0,
        rot_stiffness: ArrayLike = 20.0,
        rot_damping: ArrayLike = 2.0,
        rot_mass: ArrayLike = 0.0,
        *,
        integral_gain: ArrayLike = 0.0,
        rot_integral_gain: ArrayLike = 0.0,
        wrench_on: str = "tool",
        max_offset: float = 0.02,
        variance_scaling: str | None = None,
        sigma_ref: ArrayLike = 1.0,
        deadband_k: float | None = None,
    ) -> None:
        k = np.concatenate(
            [_axis_gains(stiffness, "stiffness"), _axis_gains(rot_stiffness, "rot_stiffness")]
        )
        d = np.concatenate(
            [_axis_gains(damping, "damping"), _axis_gains(rot_damping, "rot_damping")]
        )
        m = np.concatenate([_axis_gains(mass, "mass"), _axis_gains(rot_mass, "rot_mass")])
        self.ki = np.concatenate(
            [
                _axis_gains(integral_gain, "integral_gain"),
                _axis_gains(rot_integral_gain, "rot_integral_gain"),
            ]
        )
        for i in range(6):
            if m[i] == 0.0 and d[i] == 0.0:
                name = "damping" if i < 3 else "rot_damping"
                raise ValueError(
                    f"{name}: expected a positive damping on every axis with zero mass "
                    f"(axis {i} has mass 0 and damping 0)"
                )
        if not isinstance(wrench_on, str) or wrench_on not in ("tool", "environment"):
            raise ValueError(f"wrench_on: expected 'tool' or 'environment', got {wrench_on!r}")
        max_offset = check_scalar(max_offset, "max_offset", high=MAX_OFFSET_MAX, unit="m")
        sigma_ref, deadband_k = check_variance_options(variance_scaling, sigma_ref, deadband_k)
        if isinstance(sigma_ref, np.ndarray) and sigma_ref.shape != (6,):
            raise ValueError(f"sigma_ref: expected a scalar or 6 values, got {sigma_ref.shape}")
        self.k, self.d, self.m = k, d, m
        self.wrench_on = wrench_on
        self.sign = -1.0 if wrench_on == "tool" else 1.0
        self.max_offset = float(max_offset)
        self.variance_scaling = variance_scaling
        self.sigma_ref = sigma_ref
        self.deadband_k = deadband_k
        self._shaped = variance_scaling is not None or deadband_k is not None
        # discretisations per dt, least recently used first (at most DT_CACHE_SIZE), and the
        # last one used (the fixed-rate fast path: one float comparison)
        self._cache: dict[float, NDArray[np.float64]] = {}
        self._last_dt = math.nan
        self._last_coef = np.zeros((8, 6))
        self.reset()

    # ---------------------------------------------------------------------------------------
    def reset(self) -> None:
        """Zero the offsets and their velocities."""
        # rows: spring-damper part of the offset, its velocity, integral part, total offset
        # (the state of :func:`asm._control_kernels.admittance_step`); offset_, velocity_ and
        # integral_ return copies of its rows
        self._st = np.zeros((4, 6))
        self.n_saturated_ = 0

    # views of the state rows (for inspection; the kernel writes ``_st``)
    _x = property(lambda self: self._st[0])
    _v = property(lambda self: self._st[1])
    _i = property(lambda self: self._st[2])
    _total = property(lambda self: self._st[3])

    @property
    def offset_(self) -> NDArray[np.float64]:
        """Current offsets ``[dp (m), drot (rad)]``, shape (6,)."""
        return self._st[3].copy()

    @property
    def velocity_(self) -> NDArray[np.float64]:
        """Time derivatives of the offsets (m/s, rad/s), shape (6,)."""
        return self._st[1].copy()

    @property
    def integral_(self) -> NDArray[np.float64]:
        """The integral part of :attr:`offset_`, shape (6,)."""
        return self._st[2].copy()

    def time_constant(self) -> NDArray[np.float64]:
        """First-order time constants ``d / k`` (s) per axis (inf where ``k = 0``)."""
        with np.errstate(divide="ignore"):
            return np.where(self.k > 0, self.d / np.where(self.k > 0, self.k, 1.0), np.inf)

    def _discrete(self, dt: float) -> NDArray[np.float64]:
        """Return the discretisation over ``dt`` (cached), shape (8, 6).

        Rows ``a00, a01, a10, a11, b0, b1`` of ``[Ad Bd]`` per axis, the first-order flag
        (1 where the mass is 0) and ``k_I dt``: the ``coef`` of
        :func:`asm._control_kernels.admittance_step`. At most :data:`DT_CACHE_SIZE`
        periods are kept, the least recently used dropped first.
        """
        if dt == self._last_dt:
            return self._last_coef
        cache = self._cache
        got = cache.pop(dt, None)
        if got is None:
            got = self._compute_discrete(dt)
            if len(cache) >= DT_CACHE_SIZE:
                del cache[next(iter(cache))]  # the least recently used
        cache[dt] = got  # (re)inserted last: the most recently used
        self._last_dt, self._last_coef = dt, got
        return got

    def _compute_discrete(self, dt: float) -> NDArray[np.float64]:
        """Compute the exact zero-order-hold discretisation over ``dt`` (uncached), shape (8, 6)."""
        coef = np.zeros((8, 6))
        for i in range(6):
            m, d, k = self.m[i], self.d[i], self.k[i]
            if m > 0:
                M = np.zeros((3, 3))
                M[0, 1] = 1.0
                M[1, 0] = -k / m
                M[1, 1] = -d / m
                M[1, 2] = 1.0 / m
                E = expm(M * dt)  # finite for the gain bounds (checked below)
                coef[:6, i] = E[0, 0], E[0, 1], E[1, 0], E[1, 1], E[0, 2], E[1, 2]
            else:
                # first order: d x' = -k x + e; x' is reported as the finite difference
                if k > 0:
                    a = -k / d
                    coef[0, i] = np.exp(a * dt)
                    coef[4, i] = (coef[0, i] - 1.0) / a / d
                else:
                    coef[0, i] = 1.0
                    coef[4, i] = dt / d
        coef[6] = self.m == 0
        coef[7] = self.ki * dt
        if not np.isfinite(coef).all():
            raise ValueError(
                f"dt: the admittance law with these gains has no finite discretisation over "
                f"dt = {dt!r} s (mass, damping and stiffness too far apart)"
            )
        return coef

    def step(
        self,
        dt: float,
        e_force: ArrayLike,
        e_torque: ArrayLike,
        R: ArrayLike | None = None,
        sigma: ArrayLike | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Advance the admittance law by one control period.

        Parameters
        ----------
        dt : float
            Control period (s), in (0, 10].
        e_force, e_torque : array of shape (3,)
            ``F_gen - F_mes`` and ``M_gen - M_mes`` in the sensor (tool) frame (N, N·m).
        R : array of shape (3, 3) or (4,), optional
            Tool orientation (rotation matrix or unit quaternion w, x, y, z) mapping tool-frame
            vectors into the frame the offsets are added in: eqs. 14-15. ``None`` means the
            errors are already expressed in that frame.
        sigma : array of shape (6,) or (6, 6), optional
            Predicted standard deviation (N, N·m) or covariance of the wrench channels
            ``[F, M]`` in the frame of the errors; required with ``variance_scaling`` or
            ``deadband_k``, ignored without them.

        Returns
        -------
        dp : ndarray of shape (3,)
            Position offset (m).
        drot : ndarray of shape (3,)
            Orientation offset as a rotation vector (rad); ``quat_exp(drot)`` is the unit
            quaternion to left-multiply the DMP's orientation with.
        """
        if type(dt) is not float or not 0.0 < dt <= DT_MAX:  # NaN fails the comparison
            dt = check_scalar(dt, "dt", high=DT_MAX, unit="s")
        try:  # free unless it raises
            ef = np.ascontiguousarray(e_force, dtype=np.float64)
            et = np.ascontiguousarray(e_torque, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            ef = _vector(e_force, "e_force", 3)
            et = _vector(e_torque, "e_torque", 3)
        if ef.shape != (3,) or et.shape != (3,):
            name = "e_force" if ef.shape != (3,) else "e_torque"
            raise ValueError(
                f"{name}: expected shape (3,) (e_force, e_torque: got {ef.shape} and {et.shape})"
            )
        if self._shaped:
            ef, et = self._shape(ef, et, sigma)
        if R is None:
            Rm = _EYE3
        elif type(R) is np.ndarray and R.shape == (3, 3):
            try:
                Rm = np.ascontiguousarray(R, dtype=np.float64)
            except (TypeError, ValueError, OverflowError):
                Rm = _rotation(R)  # names R
        else:
            Rm = np.ascontiguousarray(_rotation(R))
        # dt is a float here (check_scalar returns one); a fixed rate reuses the last period's
        coef = self._last_coef if dt == self._last_dt else self._discrete(dt)
        n = _ck.admittance_step(self._st, coef, Rm, ef, et, self.sign, dt, self.max_offset)
        if n < 0:  # nothing changed
            if R is not None:
                _rotation(R)  # a non-finite rotation matrix is named as such
                if not np.allclose(Rm @ Rm.T, _EYE3, rtol=0.0, atol=1e-6):
                    raise ValueError(
                        "R: expected a rotation matrix (orthonormal to 1e-6); it turned the "
                        "finite errors into non-finite ones"
                    )
            name = "e_force" if not np.isfinite(ef).all() else "e_torque"
            raise ValueError(f"{name}: expected finite errors (e_force, e_torque)")
        self.n_saturated_ += n
        return self._st[3, :3].copy(), self._st[3, 3:].copy()

    def _shape(
        self, ef: NDArray[np.float64], et: NDArray[np.float64], sigma: ArrayLike | None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Apply the dead-band and the scaling to the tool-frame errors (slow path)."""
        for name, e in (("e_force", ef), ("e_torque", et)):
            if not np.all(np.isfinite(e)):
                raise ValueError(f"{name}: expected finite errors (e_force, e_torque)")
        e = _variance_shaped_error(
            np.concatenate([ef, et]), sigma, self.variance_scaling, self.sigma_ref, self.deadband_k
        )
        return np.ascontiguousarray(e[:3]), np.ascontiguousarray(e[3:])

    def __repr__(self) -> str:
        """Return the constructor call with the current parameters."""
        return (
            f"AdmittanceAdapter(stiffness={self.k[:3].tolist()}, damping={self.d[:3].tolist()}, "
            f"mass={self.m[:3].tolist()}, rot_stiffness={self.k[3:].tolist()}, "
            f"rot_damping={self.d[3:].tolist()}, rot_mass={self.m[3:].tolist()}, "
            f"integral_gain={self.ki[:3].tolist()}, rot_integral_gain={self.ki[3:].tolist()}, "
            f"wrench_on={self.wrench_on!r}{self._repr_variance()})"
        )

    def _repr_variance(self) -> str:
        out = ""
        if self.variance_scaling is not None:
            out += f", variance_scaling={self.variance_scaling!r}, sigma_ref={self.sigma_ref!r}"
        if self.deadband_k is not None:
            out += f", deadband_k={self.deadband_k!r}"
        return out
