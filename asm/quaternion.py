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
    "qexp",
    "qlog",
    "qmul",
    "rotation_error",
]

#: Tolerance on ``| ||q|| - 1 |`` accepted for input quaternions.
UNIT_ATOL = 1e-6

_SMALL = 1e-12


def qmul(p: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
    """Hamilton product ``p * q``.

    Parameters
    ----------
    p, q : array of shape (..., 4)
        Quaternions ``(w, x, y, z)``; leading axes broadcast.

    Returns
    -------
    ndarray of shape (..., 4)
    """
    p = np.asarray(p, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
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
    """Conjugate ``(w, -x, -y, -z)`` (the inverse of a unit quaternion)."""
    q = np.array(q, dtype=np.float64)
    q[..., 1:] *= -1.0
    return q


def qlog(q: ArrayLike, *, shortest: bool = False) -> NDArray[np.float64]:
    """Logarithm of unit quaternions.

    Parameters
    ----------
    q : array of shape (..., 4)
        Unit quaternions ``(w, x, y, z)``.
    shortest : bool, default=False
        If true, ``q`` is first replaced by ``-q`` where ``w < 0`` so that the result has
        norm ``<= pi/2`` (the rotation of at most pi radians between the two orientations).

    Returns
    -------
    ndarray of shape (..., 3)
        ``theta * u`` with ``q = (cos theta, sin theta * u)``; half the rotation vector.
    """
    q = np.asarray(q, dtype=np.float64)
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
        Half rotation vectors (radians).

    Returns
    -------
    ndarray of shape (..., 4)
    """
    r = np.asarray(r, dtype=np.float64)
    th = np.linalg.norm(r, axis=-1)
    s = np.where(th > _SMALL, np.sin(th) / np.where(th > _SMALL, th, 1.0), 1.0)
    return np.concatenate((np.cos(th)[..., None], r * s[..., None]), axis=-1)


def rotation_error(g: ArrayLike, q: ArrayLike) -> NDArray[np.float64]:
    """Goal error of the orientation DMP, ``2 log(g * conj(q))`` along the shortest path.

    Parameters
    ----------
    g, q : array of shape (..., 4)
        Unit quaternions (goal and current orientation).

    Returns
    -------
    ndarray of shape (..., 3)
        Rotation vector (radians, world frame) that turns ``q`` into ``g``.
    """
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
        If ``q`` does not end in an axis of size 4, holds NaN or inf, or a norm differs from
        one by more than ``atol``.
    """
    q = np.asarray(q, dtype=np.float64)
    if q.ndim == 0 or q.shape[-1] != 4:
        raise ValueError(
            f"{name}: expected quaternions (w, x, y, z) of shape (..., 4), got shape {q.shape}"
        )
    if not np.all(np.isfinite(q)):
        raise ValueError(f"{name}: quaternions hold NaN or inf")
    n = np.linalg.norm(q, axis=-1)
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

    Returns
    -------
    ndarray of shape (T, 4)
    """
    q = np.asarray(q, dtype=np.float64)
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
    """
    t = np.asarray(t, dtype=np.float64)
    q = make_continuous(q)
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


# --- scalar fast paths for the control loop (no validation) -------------------------------


def _qmul4(
    aw: float, ax: float, ay: float, az: float, bw: float, bx: float, by: float, bz: float
) -> tuple[float, float, float, float]:
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def _rotvec_to_goal(
    gw: float, gx: float, gy: float, gz: float, qw: float, qx: float, qy: float, qz: float
) -> tuple[float, float, float]:
    """``2 log(g * conj(q))`` along the shortest path, on scalars."""
    w = gw * qw + gx * qx + gy * qy + gz * qz
    x = -gw * qx + gx * qw - gy * qz + gz * qy
    y = -gw * qy + gx * qz + gy * qw - gz * qx
    z = -gw * qz - gx * qy + gy * qx + gz * qw
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    nv = math.sqrt(x * x + y * y + z * z)
    if nv > _SMALL:
        k = 2.0 * math.atan2(nv, w) / nv
    else:
        k = 2.0 / w
    return x * k, y * k, z * k
