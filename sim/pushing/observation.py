"""The observation both pushing environments return after a reset or a control tick.

:class:`PushObservation` satisfies :class:`sim.protocol.Observation`; the Baxter env fills it
with 7 joints and a 6-axis wrench, the planar env with 3 joints and ``[Fx, Fy, Mz]``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["PushObservation"]


@dataclass(slots=True)
class PushObservation:
    """State after one control tick (or a reset) of a pushing environment, world frame.

    Attributes
    ----------
    t : float
        Simulated time since the reset (s).
    q, qd : ndarray of shape (n,)
        Joint angles (rad) and velocities (rad/s); n = 7 (Baxter) or 3 (planar).
    ee_pose : ndarray of shape (7,) or (3,)
        End-effector pose: ``[x, y, z, qw, qx, qy, qz]`` (m, unit quaternion; Baxter's
        site ``right_ee``) or ``(x, y, phi)`` (m, rad; the planar pushing-face centre).
    wrench : ndarray of shape (6,) or (3,)
        Filtered wrench exerted by the environment on the end effector:
        ``[Fx, Fy, Fz, Mx, My, Mz]`` or ``[Fx, Fy, Mz]`` (N, N·m), moments about the
        end-effector point.
    jacobian : ndarray of shape (6, 7) or (3, 3)
        Jacobian of the end-effector point, rows ``[linear; angular]`` (planar:
        ``[vx, vy, wz]``).
    box_pose : ndarray of shape (3,)
        Box centre and heading in the table plane ``(x, y, yaw)`` (m, m, rad).
    contact : bool
        Whether the box touches the gripper.
    stop_reason : str or None
        Why the episode stopped (set by a reset whose initial state violates a limit, or
        by the stop of this tick), else None.
    saturated : bool
        Whether an actuator saturated during the tick (Baxter: a joint torque at its effort
        limit; planar: the servo at a joint speed limit).

    Examples
    --------
    >>> from sim.pushing.planar_env import PlanarPushingEnv
    >>> obs = PlanarPushingEnv().reset()
    >>> print(type(obs).__name__, obs.q.shape, obs.box_pose.shape, obs.contact)
    PushObservation (3,) (3,) False
    """

    t: float
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    ee_pose: NDArray[np.float64]
    wrench: NDArray[np.float64]
    jacobian: NDArray[np.float64]
    box_pose: NDArray[np.float64]
    contact: bool
    stop_reason: str | None = None
    saturated: bool = False

    def __getitem__(self, key: str) -> Any:
        """Dict-style access (``obs["wrench"]``), like a gym info dict."""
        return getattr(self, key)
