"""Kinematics of the three-joint planar arm of the planar pushing env.

Shoulder, elbow and wrist, all axes vertical, seen from above: world frame = robot base
frame, ``x`` frontal (away from the robot), ``y`` to the robot's left, angles
counter-clockwise. The end-effector point is the centre of the gripper's pushing face;
``phi = q1 + q2 + q3 + hand_offset`` is the heading of the face normal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["PlanarArm"]


@dataclass(frozen=True)
class PlanarArm:
    """Kinematics of the three-joint planar arm.

    Parameters
    ----------
    lengths : tuple of 3 floats, default=(0.40, 0.40, 0.12)
        Shoulder→elbow, elbow→wrist, wrist→pushing-face centre (m).
    hand_offset : float, default=1.0669
        Angle of the pushing-face normal relative to the hand link's zero (rad): the gripper is
        mounted so that the wrist joint reads about 0.7 rad at the end of the taught push.
    joint_lower, joint_upper : tuple of 3 floats
        Joint limits (rad).
    max_speed : tuple of 3 floats
        Joint speed limits (rad/s); Baxter's shoulder/elbow and wrist values.

    Examples
    --------
    >>> import numpy as np
    >>> from sim.pushing.planar_arm import PlanarArm
    >>> arm = PlanarArm()
    >>> print(np.round(arm.fk(np.zeros(3)), 4))  # stretched along x: x, y, hand angle
    [0.92   0.     1.0669]
    """

    lengths: tuple[float, float, float] = (0.40, 0.40, 0.12)
    hand_offset: float = 1.0669
    joint_lower: tuple[float, float, float] = (-2.6, -2.6, -3.059)
    joint_upper: tuple[float, float, float] = (2.6, 2.6, 3.059)
    max_speed: tuple[float, float, float] = (1.5, 1.5, 4.0)

    def __post_init__(self) -> None:
        """Check the fields: three finite numbers each (ValueError naming the field).

        ``lengths`` in (0, 5] m, ``hand_offset`` in [-2 pi, 2 pi] rad, ``joint_lower <
        joint_upper`` within [-2 pi, 2 pi] rad, ``max_speed`` in (0, 100] rad/s.
        """
        from asm.checks import check_scalar

        tau = 2.0 * math.pi
        check_scalar(self.hand_offset, "hand_offset", low=-tau, high=tau, low_open=False)
        for name, low, high, low_open in (
            ("lengths", 0.0, 5.0, True),
            ("joint_lower", -tau, tau, False),
            ("joint_upper", -tau, tau, False),
            ("max_speed", 0.0, 100.0, True),
        ):
            v = getattr(self, name)
            if isinstance(v, str | bytes) or np.ndim(v) != 1 or len(v) != 3:
                raise ValueError(f"{name}: expected 3 numbers, got {v!r}")
            for x in v:
                check_scalar(x, name, low=low, high=high, low_open=low_open)
        if not all(lo < hi for lo, hi in zip(self.joint_lower, self.joint_upper, strict=True)):
            raise ValueError(
                f"joint_lower, joint_upper: expected lower < upper for each joint, got "
                f"{self.joint_lower!r}, {self.joint_upper!r}"
            )

    def fk(self, q: ArrayLike) -> NDArray[np.float64]:
        """End-effector pose ``(x, y, phi)`` of joint angles ``q`` (3,) or (T, 3).

        Raises
        ------
        ValueError
            ``q`` is not finite numbers of shape (3,) or (T, 3) (naming ``q``).
        """
        q = _joint_rows(q, "q")
        l1, l2, l3 = self.lengths
        a1 = q[..., 0]
        a2 = a1 + q[..., 1]
        a3 = a2 + q[..., 2]
        x = l1 * np.cos(a1) + l2 * np.cos(a2) + l3 * np.cos(a3)
        y = l1 * np.sin(a1) + l2 * np.sin(a2) + l3 * np.sin(a3)
        return np.stack([x, y, a3 + self.hand_offset], axis=-1)

    def fk_fast(self, q0: float, q1: float, q2: float) -> tuple[float, float, float]:
        """Scalar forward kinematics (control-loop fast path)."""
        l1, l2, l3 = self.lengths
        a1 = q0
        a2 = a1 + q1
        a3 = a2 + q2
        return (
            l1 * math.cos(a1) + l2 * math.cos(a2) + l3 * math.cos(a3),
            l1 * math.sin(a1) + l2 * math.sin(a2) + l3 * math.sin(a3),
            a3 + self.hand_offset,
        )

    def fk_jac(self, q0: float, q1: float, q2: float) -> tuple[float, ...]:
        """Scalar forward kinematics and Jacobian terms (control-loop fast path).

        Returns ``(x, y, phi, s23, s3, c23, c3)``: the Jacobian is
        ``[[-y, -s23, -s3], [x, c23, c3], [1, 1, 1]]``, the same floats as :meth:`jacobian`
        and :meth:`fk_fast`.
        """
        l1, l2, l3 = self.lengths
        a1 = q0
        a2 = a1 + q1
        a3 = a2 + q2
        s1, s2, s3 = l1 * math.sin(a1), l2 * math.sin(a2), l3 * math.sin(a3)
        c1, c2, c3 = l1 * math.cos(a1), l2 * math.cos(a2), l3 * math.cos(a3)
        return (c1 + c2 + c3, s1 + s2 + s3, a3 + self.hand_offset, s2 + s3, s3, c2 + c3, c3)

    def jacobian(self, q: ArrayLike) -> NDArray[np.float64]:
        """Jacobian (3, 3) of ``[vx, vy, wz]`` of the end-effector point w.r.t. the joints."""
        q = _joint_rows(q, "q")
        if q.shape != (3,):
            raise ValueError(f"q: expected 3 joint angles (rad), got shape {q.shape}")
        l1, l2, l3 = self.lengths
        a1 = q[0]
        a2 = a1 + q[1]
        a3 = a2 + q[2]
        s1, s2, s3 = l1 * math.sin(a1), l2 * math.sin(a2), l3 * math.sin(a3)
        c1, c2, c3 = l1 * math.cos(a1), l2 * math.cos(a2), l3 * math.cos(a3)
        return np.array(
            [
                [-(s1 + s2 + s3), -(s2 + s3), -s3],
                [c1 + c2 + c3, c2 + c3, c3],
                [1.0, 1.0, 1.0],
            ]
        )

    def ik(self, pose: ArrayLike, *, elbow: int = -1) -> NDArray[np.float64]:
        """Closed-form inverse kinematics of poses ``(x, y, phi)`` (3,) or (T, 3).

        Parameters
        ----------
        pose : array-like of shape (3,) or (T, 3)
            End-effector positions (m) and face-normal headings (rad).
        elbow : {-1, +1}, default=-1
            Sign of the elbow angle (``-1``: elbow to the right of the shoulder-wrist line).

        Raises
        ------
        ValueError
            If a pose is out of reach or ``elbow`` is not ±1.
        """
        if isinstance(elbow, bool | np.bool_) or elbow not in (-1, 1):
            raise ValueError(f"elbow: expected -1 or +1, got {elbow!r}")
        p = _joint_rows(pose, "pose", "finite (x, y, phi) rows (m, rad)")
        single = p.ndim == 1
        p = np.atleast_2d(p)
        if p.shape[1] != 3 or not np.all(np.isfinite(p)):
            raise ValueError(f"pose: expected finite (x, y, phi) rows, got shape {p.shape}")
        l1, l2, l3 = self.lengths
        a3 = p[:, 2] - self.hand_offset
        wx = p[:, 0] - l3 * np.cos(a3)
        wy = p[:, 1] - l3 * np.sin(a3)
        c2 = (wx**2 + wy**2 - l1**2 - l2**2) / (2 * l1 * l2)
        if np.any(np.abs(c2) > 1.0):
            k = int(np.flatnonzero(np.abs(c2) > 1.0)[0])
            raise ValueError(f"pose: row {k} {p[k].round(4).tolist()} is out of the arm's reach")
        q2 = elbow * np.arccos(c2)
        q1 = np.arctan2(wy, wx) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
        q3 = a3 - q1 - q2
        q = np.stack([q1, q2, np.unwrap(q3)], axis=1)
        return q[0] if single else q


def _joint_rows(value: ArrayLike, name: str, what: str = "joint angles (rad)") -> NDArray:
    """Return ``value`` as finite float64 of shape (..., 3) (ValueError naming ``name``)."""
    expected = f"finite {what} of shape (3,) or (T, 3)"
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name}: expected {expected}, got {value!r}") from None
    if a.ndim == 0 or a.shape[-1] != 3 or not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: expected {expected}, got shape {a.shape}")
    return a
