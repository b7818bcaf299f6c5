"""Orientations given as roll, pitch, yaw, converted to asm's unit quaternions.

Readers accept a pose as position and roll/pitch/yaw (``x, y, z, roll, pitch, yaw``, the
angles in rad unless ``units`` names another unit) where asm holds ``x, y, z`` and the unit
quaternion ``(w, x, y, z)`` (:mod:`asm.quaternion`). The convention is that of ROS (REP 103;
``tf2::Quaternion::setRPY``, ``tf.transformations.quaternion_from_euler``) and URDF:
**extrinsic x-y-z**, i.e. the rotation ``R = Rz(yaw) Ry(pitch) Rx(roll)`` -- roll about the
fixed x axis first, then pitch about the fixed y axis, then yaw about the fixed z axis
(the same as intrinsic z-y'-x''). In scipy this is
``Rotation.from_euler("xyz", [roll, pitch, yaw])`` (lower case: extrinsic), whose
``as_quat()`` is ``(x, y, z, w)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["RPY_CONVENTION", "rpy_to_quaternion"]

#: How roll, pitch and yaw are read (in the messages and the docstrings).
RPY_CONVENTION = "extrinsic x-y-z (ROS, URDF): R = Rz(yaw) Ry(pitch) Rx(roll)"


def rpy_to_quaternion(rpy: ArrayLike) -> NDArray[np.float64]:
    """Convert roll, pitch, yaw (extrinsic x-y-z, rad) to unit quaternions ``(w, x, y, z)``.

    ``q = qz(yaw) qy(pitch) qx(roll)`` (Hamilton products of the elementary rotations about
    the fixed axes; see the module notes), the sign with ``w >= 0`` where ``w != 0``.

    Parameters
    ----------
    rpy : array-like of shape (..., 3)
        Roll, pitch, yaw (rad).

    Returns
    -------
    ndarray of shape (..., 4)
        Unit quaternions, scalar first.

    Examples
    --------
    >>> import numpy as np
    >>> rpy_to_quaternion([0.0, 0.0, np.pi / 2]).round(6)  # a quarter turn about z
    array([0.707107, 0.      , 0.      , 0.707107])
    >>> rpy_to_quaternion([[np.pi, 0.0, 0.0], [0.0, 0.0, 0.0]]).round(6)  # half turn about x
    array([[0., 1., 0., 0.],
           [1., 0., 0., 0.]])
    """
    a = np.asarray(rpy, dtype=np.float64)
    if a.shape[-1:] != (3,):
        raise ValueError(f"rpy: expected shape (..., 3) (roll, pitch, yaw), got {a.shape}")
    h = 0.5 * a
    cr, cp, cy = np.cos(h[..., 0]), np.cos(h[..., 1]), np.cos(h[..., 2])
    sr, sp, sy = np.sin(h[..., 0]), np.sin(h[..., 1]), np.sin(h[..., 2])
    q = np.stack(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ],
        axis=-1,
    )
    return np.where(q[..., :1] < 0, -q, q)
