"""Unit-quaternion helpers for orientation DMPs (Ude et al. 2014).

All quaternions are ``(w, x, y, z)`` with the scalar part first. Functions accept arrays of
shape ``(..., 4)`` (quaternions) or ``(..., 3)`` (rotation or tangent vectors) and work
element-wise over the leading axes.

Conventions
-----------
- ``qlog(q)`` returns the 3-vector ``theta * u`` for ``q = (cos theta, sin theta * u)``, so
  ``2 * qlog(q)`` is the rotation vector (angle times axis, radians) of ``q``; ``qexp`` is its
  inverse: ``qexp(r / 2)`` is the quaternion of the rotation vector ``r``.
- Angular velocities are in the world (spatial) frame: ``dq/dt = 1/2 * omega * q``.
- ``q`` and ``-q`` are the same orientation; :func:`make_continuous` picks signs so that
  consecutive samples of a sequence lie in the same hemisphere.
- The scalar fast paths at the end (``qmul4``, ``qconj4``, ``rotvec4``, ``rotation_error4``,
  ``qexp_rotvec``, ``qrotate4``, ``qmatrix9``, ``qmatrix``) take and return Python floats for
  the 1 kHz control loop (DMP step, admittance law, IK helpers); the compiled kernels of
  :mod:`asm._control_kernels` compile the scalar ones with numba and call them; offline batch
  work may equally use :class:`scipy.spatial.transform.Rotation`.

References
----------
Kramberger et al. 2016, Appendix (the orientation DMP after Ude et al. 2014: goal error
``2 log(g * conj(q))``, update ``q <- exp(r/2) * q``) and §III-C, eqs. 14-15 (a vector rotated
by ``q * (0, v) * conj(q)``, i.e. by :func:`qmatrix`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "UNIT_ATOL",
    "angular_velocity",
    "check_unit",
    "make_continuous",
    "qconj",
    "qconj4",
    "qexp",
    "qexp_rotvec",
    "qlog",
    "qmatrix",
    "qmul",
    "qmul4",
    "qrotate4",
    "rotation_error",
    "rotation_error4",
    "rotvec4",
    "slerp",
]

#: Tolerance on ``| ||q|| - 1 |`` accepted for input quaternions.
UNIT_ATOL = 1e-6

_SMALL = 1e-12
#: Squared norm above which the scalar helpers rescale a rotation vector before its norm
#: (the plain sum of squares overflows near 1.3e154).
_SCALE_ABOVE = 1e300


def _is_complex(value: object) -> bool:
    """Whether ``value`` is a complex array or number (cheap: no conversion).

    A complex ndarray would be cast to float64 with only a ComplexWarning, so the checks ask
    first; a list holding complex numbers fails the conversion itself (a TypeError they name).
    """
    if isinstance(value, np.ndarray):
        return value.dtype.kind == "c"
    return isinstance(value, complex | np.complexfloating)


def _float_array(
    value: ArrayLike,
    name: str,
    last: int | None,
    nonfinite: str = "expected finite values (found NaN or inf)",
) -> NDArray[np.float64]:
    """Return ``value`` as a finite float64 array whose last axis has ``last`` entries.

    The one check of the public array helpers: a value that is not numeric (a string, a
    complex number, ``None``, an integer beyond the float range), an array without the
    expected last axis, or NaN/inf raise :class:`ValueError` naming ``name``.
    """
    what = "quaternions (w, x, y, z)" if last == 4 else "vectors" if last == 3 else "numbers"
    shape = "(..., 4)" if last == 4 else f"(..., {last})" if last else "(...)"
    if _is_complex(value):
        raise ValueError(f"{name}: expected real {what} of shape {shape}, got complex values")
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{name}: expected real {what} of shape {shape}, got {value!r}") from exc
    if last is not None and (a.ndim == 0 or a.shape[-1] != last):
        raise ValueError(f"{name}: expected {what} of shape {shape}, got shape {a.shape}")
    if not np.isfinite(a).all():
        raise ValueError(f"{name}: {nonfinite}")
    return a


def _norm_last(r: NDArray[np.float64]) -> NDArray[np.float64]:
    """Euclidean norm over the last axis, without overflow for any finite ``r``."""
    with np.errstate(over="ignore"):
        n = np.linalg.norm(r, axis=-1)
    if np.isfinite(n).all():
        return n
    m = np.max(np.abs(r), axis=-1, keepdims=True)  # rescaled where the squares overflowed
    return m[..., 0] * np.linalg.norm(r / np.where(m > 0.0, m, 1.0), axis=-1)


def qmul(p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
    """Hamilton product ``p * q``.

    Parameters
    ----------
    p, q : array of shape (..., 4)
        Quaternions ``(w, x, y, z)``, finite and real; leading axes broadcast (else a
        ValueError naming the argument).

    Returns
    -------
    ndarray of shape (..., 4)

    Examples
    --------
    >>> qmul([0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0])  # i * j = k
    array([0., 0., 0., 1.])
    """
    p = _float_array(p, "p", 4)
    q = _float_array(q, "q", 4)
    try:
        np.broadcast_shapes(p.shape, q.shape)
    except ValueError:
        raise ValueError(
            f"p, q: expected leading axes that broadcast, got shapes {p.shape} and {q.shape}"
        ) from None
    pw, px, py, pz = np.moveaxis(p, -1, 0)
    qw, qx, qy, qz = np.moveaxis(q, -1, 0)
    return np.stack(
        (
            pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
        ),
        axis=-1,
    )


def qconj(q: ArrayLike) -> NDArray[np.float64]:
    """Conjugate ``(w, -x, -y, -z)`` (the inverse of a unit quaternion), shape (..., 4).

    ``q`` must be a finite real array of shape (..., 4) (ValueError naming it).

    Examples
    --------
    >>> qconj([0.5, 0.5, 0.5, 0.5])
    array([ 0.5, -0.5, -0.5, -0.5])
    """
    q = _float_array(q, "q", 4).copy()
    q[..., 1:] *= -1.0
    return q


def qlog(q: ArrayLike, *, shortest: bool = False) -> NDArray[np.float64]:
    """Logarithm of unit quaternions.

    Parameters
    ----------
    q : array of shape (..., 4)
        Unit quaternions ``(w, x, y, z)``, finite and real (else a ValueError).
    shortest : bool, default=False
        If true, ``q`` is first replaced by ``-q`` where ``w < 0`` so that the result has
        norm ``<= pi/2`` (the rotation of at most pi radians between the two orientations).

    Returns
    -------
    ndarray of shape (..., 3)
        ``theta * u`` with ``q = (cos theta, sin theta * u)``; half the rotation vector.

    Examples
    --------
    >>> np.round(2 * qlog([np.cos(np.pi / 4), np.sin(np.pi / 4), 0.0, 0.0]), 4)  # pi/2 about x
    array([1.5708, 0.    , 0.    ])
    """
    q = _float_array(q, "q", 4)
    w = q[..., 0]
    v = q[..., 1:]
    if shortest:
        sign = np.where(w < 0.0, -1.0, 1.0)
        w = w * sign
        v = v * sign[..., None]
    nv = np.linalg.norm(v, axis=-1)
    theta = np.arctan2(nv, w)
    big = nv > _SMALL
    # theta / sin(theta) -> 1 / w as the vector part vanishes
    k = np.where(big, theta / np.where(big, nv, 1.0), 1.0 / np.where(w == 0.0, 1.0, w))
    return v * k[..., None]


def qexp(r: ArrayLike) -> NDArray[np.float64]:
    """Exponential of pure quaternions ``(0, r)``: the unit quaternion ``(cos|r|, sin|r| r/|r|)``.

    Parameters
    ----------
    r : array of shape (..., 3)
        Half rotation vectors (radians), finite and real (else a ValueError).

    Returns
    -------
    ndarray of shape (..., 4)
        Unit quaternions, for every finite ``r``: the norm is computed without overflow and
        the sine and cosine are periodic (NumPy reduces their argument exactly), so a huge
        ``r`` gives the rotation of its angle modulo 2 pi -- a meaningful one only while the
        angle's float spacing is small (below 1e-7 rad up to |r| = 1e9).

    Examples
    --------
    >>> np.round(qexp([np.pi / 4, 0.0, 0.0]), 4)  # qexp(r / 2): pi/2 about x
    array([0.7071, 0.7071, 0.    , 0.    ])
    """
    r = _float_array(r, "r", 3)
    th = _norm_last(r)
    s = np.where(th > _SMALL, np.sin(th) / np.where(th > _SMALL, th, 1.0), 1.0)
    return np.concatenate((np.cos(th)[..., None], r * s[..., None]), axis=-1)


def rotation_error(g: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
    """Goal error of the orientation DMP, ``2 log(g * conj(q))`` along the shortest path.

    Parameters
    ----------
    g, q : array of shape (..., 4)
        Unit quaternions (goal and current orientation), finite and real (else a ValueError).

    Returns
    -------
    ndarray of shape (..., 3)
        Rotation vector (radians, world frame) that turns ``q`` into ``g``.

    Examples
    --------
    >>> np.round(rotation_error(qexp([0.0, 0.0, 0.05]), [1.0, 0.0, 0.0, 0.0]), 4)  # 0.1 rad about z
    array([0. , 0. , 0.1])
    """
    g = _float_array(g, "g", 4)
    q = _float_array(q, "q", 4)
    return 2.0 * qlog(qmul(g, qconj(q)), shortest=True)


def check_unit(q: ArrayLike, name: str, atol: float = UNIT_ATOL) -> NDArray[np.float64]:
    """Validate finite unit quaternions.

    Parameters
    ----------
    q : array of shape (..., 4)
        Quaternions to check.
    name : str
        Argument name used in the error message.
    atol : float, default=1e-6
        Accepted deviation of the norm from one.

    Returns
    -------
    ndarray of shape (..., 4)
        ``q`` renormalised to unit norm (a change of at most ``atol``).

    Raises
    ------
    ValueError
        If ``q`` is not numeric, does not end in an axis of size 4, holds NaN or inf, or a
        norm differs from one by more than ``atol``.

    Examples
    --------
    >>> check_unit([[1.0, 0.0, 0.0, 1e-7]], "q").shape, UNIT_ATOL
    ((1, 4), 1e-06)
    """
    q = _float_array(q, name, 4, "quaternions hold NaN or inf")
    n = _norm_last(q)
    bad = np.abs(n - 1.0) > atol
    if np.any(bad):
        worst = float(n.ravel()[np.argmax(np.abs(n - 1.0).ravel())])
        raise ValueError(
            f"{name}: expected unit quaternions (|norm - 1| <= {atol:g}); "
            f"found {int(np.count_nonzero(bad))} with norms up to {worst:.6g}"
        )
    return q / n[..., None]


def make_continuous(q: ArrayLike) -> NDArray[np.float64]:
    """Choose the sign of each quaternion of a sequence so consecutive ones have ``dot >= 0``.

    ``q`` and ``-q`` describe the same orientation, so this changes no orientation; it removes
    the jumps that would otherwise corrupt differentiation and regression. The first
    quaternion keeps its sign.

    Parameters
    ----------
    q : array of shape (T, 4)
        Finite real quaternions (else a ValueError).

    Returns
    -------
    ndarray of shape (T, 4)

    Examples
    --------
    >>> make_continuous([[0.5, 0.5, 0.5, 0.5], [-0.5, -0.5, -0.5, -0.5]])[1]
    array([0.5, 0.5, 0.5, 0.5])
    """
    q = _float_array(q, "q", 4)
    if q.ndim != 2:
        raise ValueError(f"q: expected a sequence of quaternions of shape (T, 4), got {q.shape}")
    if q.shape[0] < 2:
        return q.copy()
    d = np.einsum("ij,ij->i", q[1:], q[:-1])
    flips = np.concatenate(([1.0], np.cumprod(np.where(d < 0.0, -1.0, 1.0))))
    return q * flips[:, None]


def angular_velocity(t: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
    """World-frame angular velocity of a sampled unit-quaternion trajectory.

    The rotation between consecutive samples, ``r_k = 2 log(q_{k+1} * conj(q_k))``, divided
    by the interval gives the mean angular velocity at the interval's midpoint; the velocity
    at each sample is the linear interpolation of the two neighbouring midpoint values
    (which equals :func:`numpy.gradient`'s second-order central difference for vector-space
    data), and linear extrapolation at both ends (second order, as ``edge_order=2``).

    Parameters
    ----------
    t : array of shape (T,)
        Strictly increasing time stamps (s), ``T >= 3``.
    q : array of shape (T, 4)
        Unit quaternions; the sign is made continuous first.

    Returns
    -------
    ndarray of shape (T, 3)
        Angular velocity (rad/s).

    Raises
    ------
    ValueError
        If ``t`` is not a finite strictly increasing (T,) array with ``T >= 3``, or ``q`` not
        a finite (T, 4) array.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> np.round(angular_velocity(t, qexp(np.outer(0.5 * t, [0.0, 0.0, 1.0])))[5], 6)  # 1 rad/s
    array([0., 0., 1.])
    """
    t = _float_array(t, "t", None)
    if t.ndim != 1 or t.size < 3 or np.any(np.diff(t) <= 0.0):
        raise ValueError(
            f"t: expected at least 3 strictly increasing time stamps of shape (T,), got "
            f"shape {t.shape}"
        )
    q = make_continuous(q)
    if q.shape[0] != t.size:
        raise ValueError(f"q: expected shape ({t.size}, 4) (one per time stamp), got {q.shape}")
    h = np.diff(t)
    r = 2.0 * qlog(qmul(q[1:], qconj(q[:-1])), shortest=True)
    v = r / h[:, None]  # midpoint velocities, (T-1, 3)
    out = np.empty((t.size, 3))
    a = h[:-1, None]
    b = h[1:, None]
    out[1:-1] = (b * v[:-1] + a * v[1:]) / (a + b)
    # linear extrapolation of midpoint values to the end samples
    h0, h1 = h[0], h[1]
    out[0] = v[0] - (v[1] - v[0]) * (0.5 * h0) / (0.5 * (h0 + h1))
    hm, hn = h[-1], h[-2]
    out[-1] = v[-1] + (v[-1] - v[-2]) * (0.5 * hm) / (0.5 * (hm + hn))
    return out


def slerp(q0: ArrayLike, q1: ArrayLike, u: ArrayLike) -> NDArray[np.float64]:
    """Spherical linear interpolation between rows of ``q0`` and ``q1`` at fractions ``u``.

    ``q(u) = exp(u log(q1 conj(q0))) q0`` along the shorter arc (``log`` of the relative
    rotation with non-negative scalar part), renormalised; ``u = 0`` gives ``q0``, ``u = 1``
    gives ``q1`` or ``-q1`` (the same orientation), all in ``q0``'s hemisphere.

    Parameters
    ----------
    q0, q1 : array of shape (n, 4)
        Quaternions ``(w, x, y, z)``, finite and real with non-zero rows (normalised here).
    u : array of shape (n,)
        Finite fractions in ``[0, 1]``.

    Returns
    -------
    ndarray of shape (n, 4)
        Unit quaternions. A bad argument is a ValueError naming it.

    Examples
    --------
    >>> np.round(slerp([[1.0, 0.0, 0.0, 0.0]], [[0.0, 0.0, 0.0, 1.0]], [0.5]), 4)
    array([[0.7071, 0.    , 0.    , 0.7071]])
    """
    q0 = _float_array(q0, "q0", 4)
    q1 = _float_array(q1, "q1", 4)
    u = _float_array(u, "u", None)
    n0 = _norm_last(q0)[..., None]
    n1 = _norm_last(q1)[..., None]
    for name, n in (("q0", n0), ("q1", n1)):
        if not np.all(n > 0.0):
            raise ValueError(f"{name}: expected non-zero quaternions (found a zero row)")
    q0 = q0 / n0
    q1 = q1 / n1
    # the same arc as exp(u log(q1 conj(q0))) q0, in its cheaper sine-weight form
    d = np.einsum("...i,...i->...", q0, q1)
    q1 = np.where((d < 0)[..., None], -q1, q1)
    theta = np.arccos(np.clip(np.abs(d), 0.0, 1.0))
    small = theta < 1e-8
    safe = np.where(small, 1.0, np.sin(theta))
    w0 = np.where(small, 1.0 - u, np.sin((1.0 - u) * theta) / safe)
    w1 = np.where(small, u, np.sin(u * theta) / safe)
    q = w0[..., None] * q0 + w1[..., None] * q1
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


# --- scalar fast paths for the control loop (Python floats, no validation) -----------------
#
# One quaternion is four floats (w, x, y, z), a rotation vector three; results are tuples.
# These are the 1 kHz paths of the DMP step, the admittance law and the IK helpers: a call
# costs a fraction of a microsecond where the array functions above cost several.


def qmul4(
    aw: float, ax: float, ay: float, az: float, bw: float, bx: float, by: float, bz: float
) -> tuple[float, float, float, float]:
    """Hamilton product ``a * b`` of two quaternions given as 4 + 4 floats.

    Examples
    --------
    >>> qmul4(0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)  # i * j = k
    (0.0, 0.0, 0.0, 1.0)
    """
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def qconj4(w: float, x: float, y: float, z: float) -> tuple[float, float, float, float]:
    """Conjugate ``(w, -x, -y, -z)`` (the inverse of a unit quaternion).

    Examples
    --------
    >>> qconj4(0.5, 0.5, 0.5, 0.5)
    (0.5, -0.5, -0.5, -0.5)
    """
    return (w, -x, -y, -z)


def rotvec4(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """Rotation vector ``2 log(q)`` (rad) of a unit quaternion, along the shortest path.

    ``q`` is replaced by ``-q`` when ``w < 0``, so the angle is at most pi; below a vector
    norm of 1e-12 the limit ``2 v / w`` is used.

    Examples
    --------
    >>> [round(v, 4) for v in rotvec4(*qexp_rotvec(0.0, 0.0, 0.1))]
    [0.0, 0.0, 0.1]
    """
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    nv = math.sqrt(x * x + y * y + z * z)
    k = 2.0 * math.atan2(nv, w) / nv if nv > _SMALL else 2.0 / w
    return x * k, y * k, z * k


def rotation_error4(
    gw: float, gx: float, gy: float, gz: float, qw: float, qx: float, qy: float, qz: float
) -> tuple[float, float, float]:
    """Goal error ``2 log(g * conj(q))`` (rad, world frame) along the shortest path.

    The scalar form of :func:`rotation_error`: the product and :func:`rotvec4` fused.

    Examples
    --------
    >>> [round(v, 4) for v in rotation_error4(*qexp_rotvec(0.0, 0.0, 0.1), 1.0, 0.0, 0.0, 0.0)]
    [0.0, 0.0, 0.1]
    """
    w = gw * qw + gx * qx + gy * qy + gz * qz
    x = -gw * qx + gx * qw - gy * qz + gz * qy
    y = -gw * qy + gx * qz + gy * qw - gz * qx
    z = -gw * qz - gx * qy + gy * qx + gz * qw
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    nv = math.sqrt(x * x + y * y + z * z)
    k = 2.0 * math.atan2(nv, w) / nv if nv > _SMALL else 2.0 / w
    return x * k, y * k, z * k


def qexp_rotvec(rx: float, ry: float, rz: float) -> tuple[float, float, float, float]:
    """Return the unit quaternion of the rotation by the rotation vector ``r`` (rad), exp(r/2).

    ``(cos(|r|/2), sin(|r|/2) r / |r|)``; below ``|r| = 1e-12`` the first-order
    ``(1, r / 2)`` (of unit norm to rounding). A unit quaternion for every finite ``r``:
    beyond ``|r|^2 = 1e300`` the norm is taken of the rescaled vector (no overflow), and the
    half angle's sine and cosine are periodic (the angle taken modulo 4 pi, exactly).

    Examples
    --------
    >>> [round(v, 4) for v in qexp_rotvec(0.0, 0.0, np.pi)]  # half a turn about z
    [0.0, 0.0, 0.0, 1.0]
    """
    angle2 = rx * rx + ry * ry + rz * rz
    if not angle2 <= _SCALE_ABOVE:  # overflowing squares (or NaN): rescale first
        m = max(abs(rx), abs(ry), abs(rz))
        angle = m * math.sqrt((rx / m) ** 2 + (ry / m) ** 2 + (rz / m) ** 2)
    else:
        angle = math.sqrt(angle2)
    if angle < _SMALL:
        return 1.0, 0.5 * rx, 0.5 * ry, 0.5 * rz
    k = math.sin(0.5 * angle) / angle
    return math.cos(0.5 * angle), k * rx, k * ry, k * rz


def qrotate4(
    rx: float, ry: float, rz: float, qw: float, qx: float, qy: float, qz: float
) -> tuple[float, float, float, float]:
    """Rotate ``q`` by the world-frame rotation vector ``r`` (rad): ``exp(r/2) * q``, unit.

    The result is renormalised (multiplied by the reciprocal norm); for ``|r|^2 <= 1e-24``
    ``q`` is returned unchanged. This is the orientation update of the Cartesian DMP step.
    For every finite ``r`` the result is a unit quaternion (as :func:`qexp_rotvec`: the norm
    of the rescaled vector beyond ``|r|^2 = 1e300``, periodic sine and cosine).

    Examples
    --------
    >>> [round(v, 4) for v in qrotate4(0.0, 0.0, np.pi, 1.0, 0.0, 0.0, 0.0)]
    [0.0, 0.0, 0.0, 1.0]
    """
    th2 = rx * rx + ry * ry + rz * rz
    if th2 <= 1e-24:
        return qw, qx, qy, qz
    if not th2 <= _SCALE_ABOVE:  # overflowing squares (or NaN): rescale first
        m = max(abs(rx), abs(ry), abs(rz))
        th = m * math.sqrt((rx / m) ** 2 + (ry / m) ** 2 + (rz / m) ** 2)
    else:
        th = math.sqrt(th2)
    cw = math.cos(0.5 * th)
    sk = math.sin(0.5 * th) / th
    bx, by, bz = rx * sk, ry * sk, rz * sk
    w = cw * qw - bx * qx - by * qy - bz * qz
    x = cw * qx + bx * qw + by * qz - bz * qy
    y = cw * qy - bx * qz + by * qw + bz * qx
    z = cw * qz + bx * qy - by * qx + bz * qw
    n = 1.0 / math.sqrt(w * w + x * x + y * y + z * z)
    return w * n, x * n, y * n, z * n


def qmatrix9(
    w: float, x: float, y: float, z: float
) -> tuple[float, float, float, float, float, float, float, float, float]:
    """Rotation matrix of the unit quaternion ``(w, x, y, z)`` as 9 floats, row-major."""
    return (
        1 - 2 * (y * y + z * z),
        2 * (x * y - w * z),
        2 * (x * z + w * y),
        2 * (x * y + w * z),
        1 - 2 * (x * x + z * z),
        2 * (y * z - w * x),
        2 * (x * z - w * y),
        2 * (y * z + w * x),
        1 - 2 * (x * x + y * y),
    )


def qmatrix(q: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrix (3, 3) of the unit quaternion ``q = (w, x, y, z)`` (:func:`qmatrix9`).

    ``q`` must be 4 finite real numbers (an array, list or tuple; ValueError naming it).

    Examples
    --------
    >>> qmatrix([0.0, 0.0, 0.0, 1.0]) @ [1.0, 0.0, 0.0]  # half a turn about z
    array([-1.,  0.,  0.])
    """
    try:  # the per-tick path: 4 numbers of any sequence type
        w, x, y, z = (float(v) for v in q)
    except (TypeError, ValueError, OverflowError):
        a = _float_array(q, "q", 4)  # names what is wrong; else the shape is
        raise ValueError(f"q: expected one quaternion of shape (4,), got shape {a.shape}") from None
    if not (math.isfinite(w) and math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        raise ValueError("q: expected finite values (found NaN or inf)")
    return np.array(qmatrix9(w, x, y, z)).reshape(3, 3)
