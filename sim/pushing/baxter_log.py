"""The episode log of the Baxter pushing env: its observations, histories and recording.

:class:`BaxterEpisodeLog` is the part of :class:`sim.pushing.baxter_env.BaxterPushingEnv`
that reads the list of observations the environment keeps since its last reset (the reset's
observation first, then one per completed control tick).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim.pushing.observation import PushObservation

__all__ = ["BaxterEpisodeLog", "PushObservation"]


class BaxterEpisodeLog:
    """Histories and recording of a Baxter pushing episode (a base class of the env).

    The environment provides ``_log`` (a list of
    :class:`sim.pushing.baxter_env.PushObservation`), ``joint_names`` and its settings.
    """

    _log: list[PushObservation]
    joint_names: tuple[str, ...]

    def history(self) -> NDArray[np.float64]:
        """Return time and wrench since the last reset, shape (T, 7) (the reset's row first).

        Columns ``[t (s), Fx, Fy, Fz (N), Mx, My, Mz (N·m)]`` (:mod:`sim.protocol`).
        """
        log = self._log
        return np.column_stack([[o.t for o in log], [o.wrench for o in log]])

    @property
    def observations(self) -> list[PushObservation]:
        """Every observation since the last reset (the reset's first)."""
        return list(self._log)

    @property
    def box_path(self) -> NDArray[np.float64]:
        """Box poses ``(x, y, yaw)`` at every tick since the last reset, shape (T, 3)."""
        return np.array([o.box_pose for o in self._log])

    @property
    def ee_path(self) -> NDArray[np.float64]:
        """End-effector poses ``[x, y, z, qw, qx, qy, qz]`` since the last reset, (T, 7)."""
        return np.array([o.ee_pose for o in self._log])

    @property
    def wrench_history(self) -> NDArray[np.float64]:
        """Wrench of every tick since the last reset, shape (T, 6) (N, N·m)."""
        return np.array([o.wrench for o in self._log])

    @property
    def contact_history(self) -> NDArray[np.bool_]:
        """Whether the gripper touched the box at each recorded tick, shape (T,)."""
        return np.array([o.contact for o in self._log], dtype=bool)

    def recording(self, params: dict[str, float] | None = None, **metadata: Any):
        """Return the episode so far as an :class:`asm.data.Demonstration` (kind ``"joint"``).

        Parameters
        ----------
        params : dict, optional
            Task parameters of the episode (e.g. ``{"wrist_angle": 0.45}``).
        **metadata
            Extra entries for the recording's metadata.

        Returns
        -------
        asm.data.Demonstration
            Time stamps, joint angles, the wrench; ``metadata`` holds the box path, the box
            start and target, contact flags, the stop reason and the environment settings.
        """
        from asm.data import Demonstration

        log = self._log
        if len(log) < 2:
            raise ValueError("recording: fewer than 2 samples since reset")
        box_path = self.box_path
        meta = {
            "environment": type(self).__name__,
            "box_path": box_path.tolist(),
            "box_start_pose": self.box_start_pose.tolist(),
            "box_final_pose": box_path[-1].tolist(),
            "target_pose": self.target_pose.tolist(),
            "contact": [bool(o.contact) for o in log],
            "stop_reason": self.stop_reason,
            "wrench_source": self.wrench_source,
            "compensation": self.compensation,
            "misplacement": self.misplacement,
            "seed": self.seed,
            "joint_names": list(self.joint_names),
            "control_dt": self.control_dt,
        }
        meta.update(metadata)
        return Demonstration(
            np.array([o.t for o in log]),
            np.array([o.q for o in log]),
            np.array([o.wrench for o in log]),
            kind="joint",
            params=params,
            channel_names=["Fx", "Fy", "Fz", "Mx", "My", "Mz"],
            metadata=meta,
        )
