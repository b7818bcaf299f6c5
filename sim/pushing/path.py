"""A taught push: the end-effector path in the table plane and its joint trajectory.

Both pushing environments teach their curved push (Girgin and Ugur, §III-A: the push is
taught once by kinesthetic teaching, here scripted) as a :class:`PushPath`:
:func:`sim.pushing.baxter_path.default_push_path` (7 joints) and
:func:`sim.pushing.planar_path.default_push_path` (3 joints).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["PushPath", "min_jerk"]


def min_jerk(s: NDArray[np.float64]) -> NDArray[np.float64]:
    """Minimum-jerk time law ``10 s^3 - 15 s^4 + 6 s^5`` of a progress ``s`` in [0, 1].

    Examples
    --------
    >>> import numpy as np
    >>> from sim.pushing.path import min_jerk
    >>> np.round(min_jerk(np.array([0.0, 0.5, 1.0])), 3)
    array([0. , 0.5, 1. ])
    """
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


@dataclass(frozen=True)
class PushPath:
    """A taught push: the end-effector path in the table plane and its joint trajectory.

    Attributes
    ----------
    t : ndarray of shape (T,)
        Time stamps (s), starting at 0.
    planar : ndarray of shape (T, 3)
        End-effector ``(x, y, yaw)`` in the table plane (m, m, rad).
    ee_poses : ndarray of shape (T, p)
        End-effector poses as the environment reports them: world-frame
        ``[x, y, z, qw, qx, qy, qz]`` (Baxter, p = 7) or ``(x, y, phi)`` (planar, p = 3).
    q : ndarray of shape (T, n_joints)
        Joint trajectory reaching ``ee_poses`` (rad).
    box_start : ndarray of shape (3,)
        Default box pose ``(x, y, yaw)`` at the start.
    box_goal : ndarray of shape (3,)
        Where the box would end if it stayed flush against the pushing face.
    final_wrist_angle : float
        The wrist joint at the end, ``q[-1, -1]`` (rad).
    metadata : dict
        Geometry of the path (lengths in m, angles in rad).

    Examples
    --------
    >>> from sim.pushing.path import PushPath
    >>> from sim.pushing.planar_path import default_push_path
    >>> path = default_push_path(final_wrist_angle=0.7)
    >>> print(isinstance(path, PushPath), path.planar.shape, path.box_goal.shape)
    True (4001, 3) (3,)
    """

    t: NDArray[np.float64]
    planar: NDArray[np.float64]
    ee_poses: NDArray[np.float64]
    q: NDArray[np.float64]
    box_start: NDArray[np.float64]
    box_goal: NDArray[np.float64]
    final_wrist_angle: float
    metadata: dict[str, Any] = field(default_factory=dict)

    def __iter__(self) -> Iterator[NDArray[np.float64]]:
        """Unpack as ``t, q = path``."""
        return iter((self.t, self.q))

    def resample(self, dt: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Time stamps and joint trajectory at another sampling period (cubic spline).

        Parameters
        ----------
        dt : float
            Sampling period (s), e.g. the control period; at most the path's duration.

        Returns
        -------
        t : ndarray of shape (T,)
        q : ndarray of shape (T, n_joints)
        """
        from scipy.interpolate import CubicSpline

        if not (np.isfinite(dt) and 0 < dt <= float(self.t[-1])):
            raise ValueError(
                f"dt: expected a sampling period in (0, {float(self.t[-1])}] s, got {dt}"
            )
        n = round(float(self.t[-1]) / dt) + 1
        t = np.linspace(0.0, float(self.t[-1]), n)
        q = CubicSpline(self.t, self.q, axis=0, bc_type="clamped")(t)
        return t, q
