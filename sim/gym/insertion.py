"""Peg-in-hole as a Gymnasium environment (Kramberger et al. 2016): ``asm/PegInHole-v0``.

:class:`PegInHoleEnv` wraps :class:`sim.insertion.env.InsertionEnv` (KUKA LWR-4 at 1 kHz or
UR5 at 50 Hz, a round or square peg). Each episode draws the hole depth uniformly from
``depth_range`` (the paper's 4-16 cm by default) with :attr:`np_random` and builds the scene
for it; the peg starts ``start_height`` above the hole's entry.

Action (``float32``): a Cartesian offset of the commanded tool (peg-tip) pose per step,
``[dx, dy, dz]`` (m, world frame, each in ``[-max_step, max_step]``, 2 mm by default) or,
with ``orientation=True``, ``[dx, dy, dz, rx, ry, rz]`` with a world-frame rotation vector
(rad, each in ``[-max_rotation_step, max_rotation_step]``, 0.01 rad by default). The offset
moves a reference pose (starting at the reset pose and clipped to the robot's workspace box);
the reference is interpolated linearly over the ``action_period`` (20 ms: 20 control ticks
of the LWR-4, one of the UR5) and streamed to the position-controlled robot, so a reference
inside the hole's wall becomes a contact force. Actions outside the bounds are clipped.

Observation (``float64``, shape (16,)), clipped to these bounds:

====== ======================================= ===============================================
index  quantity                                bounds
====== ======================================= ===============================================
0-2    peg-tip position minus the hole entry   ``±workspace_margin`` (x, y), ``[-(max depth +
       (m, world)                              5 mm), 0.35]`` (z)
3-6    tool orientation ``qw, qx, qy, qz``     ``[-1, 1]``
7-12   wrench ``Fx, Fy, Fz, Mx, My, Mz``       ``±max_force`` (N), ``±max_torque`` (N·m)
       (environment on peg, tool frame)
13     hole depth (m)                          ``[0, MAX_DEPTH]`` (0.5 m)
14     insertion progress: depth / hole depth  ``[-1, 1]``
15     time since the reset (s)                ``[0, inf)``
====== ======================================= ===============================================

Reward: :class:`sim.gym.reward.ForceProgressReward` with progress ``p`` = insertion depth
over hole depth, clipped to ``[0, 1]``. Termination: success when the peg tip is within
``success_tolerance`` of the bottom; a protective stop or a simulation fault (reason in
``info["stop_reason"]``). The time limit (``max_episode_steps``) is the registered one.

Rendering: ``render_mode="rgb_array"`` through ``mujoco.Renderer`` on an offscreen OpenGL
backend chosen by itself, each candidate tried in a subprocess first
(:func:`sim.video.offscreen_renderer`: ``MUJOCO_GL`` if set, else EGL, then OSMesa without a
screen); when none works, ``render()`` raises a ``RuntimeError`` saying what to install.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from asm.quaternion import qexp_rotvec, qmul4, slerp
from sim.gym._base import (
    AsmGymEnv,
    check_flag,
    check_in_range,
    check_period,
    pop_reward_keywords,
    real_number,
    render_fps,
    reward_from,
)
from sim.gym.reward import RewardSettings
from sim.insertion.env import InsertionEnv
from sim.insertion.scene import MAX_DEPTH

__all__ = ["PAPER_DEPTH_RANGE", "PegInHoleEnv"]

#: Hole depths of the paper's experiments (m): the library spans 4 to 16 cm
PAPER_DEPTH_RANGE = (0.04, 0.16)


def _check_depth_range(depth_range: Any) -> tuple[float, float]:
    """Return ``(low, high)`` hole depths (m) with ``0 < low <= high <= MAX_DEPTH``.

    Raises
    ------
    TypeError
        Naming ``depth_range`` if it is not a pair of real numbers.
    ValueError
        Naming ``depth_range`` if the bounds are not finite or out of order or range.
    """
    what = f"a pair (low, high) of hole depths with 0 < low <= high <= {MAX_DEPTH} m"
    if isinstance(depth_range, str | bytes) or not isinstance(depth_range, Sequence | np.ndarray):
        raise TypeError(f"depth_range: expected {what}, got {type(depth_range).__name__}")
    if len(depth_range) != 2:
        raise ValueError(f"depth_range: expected {what}, got {len(depth_range)} values")
    lo, hi = (real_number("depth_range", v, what) for v in depth_range)
    if not (0.0 < lo <= hi <= MAX_DEPTH):
        raise ValueError(f"depth_range: expected {what}, got {tuple(depth_range)!r}")
    return lo, hi


class PegInHoleEnv(AsmGymEnv):
    """Peg-in-hole with a position-controlled arm, one bounded pose offset per step.

    Parameters
    ----------
    robot : {"lwr4", "ur5"} or RobotDescription, default="lwr4"
    peg : {"round", "square"}, default="round"
    depth_range : (float, float), default=(0.04, 0.16)
        Hole depths drawn uniformly per episode (m); equal bounds fix the depth.
    action_period : float, default=0.02
        Time one action lasts (s), a whole multiple of the robot's control period, at most
        :data:`sim.gym._base.MAX_ACTION_PERIOD` (2 s) and
        :data:`~sim.gym._base.MAX_ACTION_TICKS` (10 000) control ticks.
    max_step : float, default=0.002
        Bound of each position offset per step (m), in ``(0, 0.05]``.
    orientation : bool, default=False
        Also command a rotation offset (action of shape (6,)).
    max_rotation_step : float, default=0.01
        Bound of each rotation-vector component per step (rad), in ``(0, 0.5]``.
    success_tolerance : float, default=0.002
        Success when the peg tip is this close to the hole's bottom (m), in ``(0, 0.05]``.
    start_height : float, default=0.005
        Peg tip above the entry plane at the reset (m).
    init_offset_std, init_tilt_std : float, default=0.0
        Random lateral offset (m) and tilt (rad) of the reset pose, drawn from
        :attr:`np_random` (through the inner environment's seed).
    reward : RewardSettings, optional
        The reward (:class:`sim.gym.reward.ForceProgressReward`) with its settings
        (:class:`sim.gym.reward.RewardSettings`, default ``RewardSettings()``); the expected
        wrench is in the tool frame, like the observation's (e.g. ``skill.profile``).
    render_mode : {"rgb_array"} or None, default=None
    width, height : int, default=320, 240
        Image size (pixels).
    **env_kwargs
        The reward's keywords (``expected_wrench``, ``profile_duration``, ``profile_start``,
        ``force_weight``, ``progress_weight``, ``success_bonus``, ``stop_penalty``,
        ``torque_weight``, ``force_scale``: :data:`sim.gym.reward.REWARD_KEYWORDS`), each
        replacing that field of ``reward``; the others are passed to
        :class:`sim.insertion.env.InsertionEnv` (``clearance``, ``friction``,
        ``control_rate``, ``max_force``, ``max_torque``, ``workspace_margin``, ...).

    Raises
    ------
    TypeError
        An argument of the wrong type (a string for a number, a number for ``orientation``),
        naming it.
    ValueError
        An argument out of its range, naming it and the range.
    """

    def __init__(
        self,
        robot: str = "lwr4",
        peg: str = "round",
        depth_range: tuple[float, float] = PAPER_DEPTH_RANGE,
        action_period: float = 0.02,
        max_step: float = 0.002,
        *,
        orientation: bool = False,
        max_rotation_step: float = 0.01,
        success_tolerance: float = 0.002,
        start_height: float = 0.005,
        init_offset_std: float = 0.0,
        init_tilt_std: float = 0.0,
        reward: RewardSettings | None = None,
        render_mode: str | None = None,
        width: int = 320,
        height: int = 240,
        **env_kwargs: Any,
    ) -> None:
        reward_keywords = pop_reward_keywords(env_kwargs)
        self.depth_range = _check_depth_range(depth_range)
        hi = self.depth_range[1]
        self.max_step = check_in_range("max_step", max_step, 0.05, unit=" m")
        self.max_rotation_step = check_in_range(
            "max_rotation_step", max_rotation_step, 0.5, unit=" rad"
        )
        self.success_tolerance = check_in_range(
            "success_tolerance", success_tolerance, 0.05, "a distance", " m"
        )
        self.orientation = check_flag("orientation", orientation)
        self._kw = dict(
            robot=robot,
            peg=peg,
            start_height=start_height,
            init_offset_std=init_offset_std,
            init_tilt_std=init_tilt_std,
            **env_kwargs,
        )
        self.sim = InsertionEnv(depth=hi, **self._kw)  # validates the arguments
        self._n_sub = check_period(action_period, self.sim.control_dt)
        rew = reward_from(6, reward, reward_keywords)
        self._setup(rew, action_period, render_mode, width, height)
        self.metadata = {**self.metadata, "render_fps": render_fps(self.action_period)}
        n_act = 6 if self.orientation else 3
        a_hi = np.full(n_act, self.max_step, dtype=np.float32)
        a_hi[3:] = self.max_rotation_step
        self.action_space = spaces.Box(-a_hi, a_hi, dtype=np.float32)
        s = self.sim.safety
        entry = self.sim.hole_entry_pose[:3]
        o_lo = np.concatenate(
            [
                s.workspace_lower - entry,
                -np.ones(4),
                [-s.max_force] * 3,
                [-s.max_torque] * 3,
                [0.0, -1.0, 0.0],
            ]
        )
        o_lo[2] = -(hi + 0.005)
        o_hi = np.concatenate(
            [
                s.workspace_upper - entry,
                np.ones(4),
                [s.max_force] * 3,
                [s.max_torque] * 3,
                [MAX_DEPTH, 1.0, np.inf],
            ]
        )
        self.observation_space = spaces.Box(o_lo, o_hi, dtype=np.float64)
        self._obs = self.sim.reset()
        self._ref = self._obs.tcp_pose.copy()

    # ------------------------------------------------------------------ hooks
    def _start(self, seed: int, options: dict[str, Any]) -> None:
        lo, hi = self.depth_range
        if hi > lo:  # a new hole: a new scene (and renderer)
            depth = float(self.np_random.uniform(lo, hi))
            self._drop_renderer()
            self.sim = InsertionEnv(depth=depth, seed=seed, **self._kw)
            self._obs = self.sim.reset()
        else:  # the same hole: reseed the pre-insertion variability
            self._obs = self.sim.reset(seed=seed)
        self._ref = self._obs.tcp_pose.copy()
        self._ref[3:] /= np.linalg.norm(self._ref[3:])

    def _advance(self, action: NDArray[np.float64]) -> None:
        s = self.sim.safety
        prev = self._ref
        ref = prev.copy()
        ref[:3] = np.clip(prev[:3] + action[:3], s.workspace_lower, s.workspace_upper)
        u = np.arange(1, self._n_sub + 1) / self._n_sub
        poses = np.empty((self._n_sub, 7))
        poses[:, :3] = prev[:3] + u[:, None] * (ref[:3] - prev[:3])
        if self.orientation and np.any(action[3:]):
            dq = qexp_rotvec(*action[3:].tolist())
            ref[3:] = qmul4(*dq, *prev[3:].tolist())
            ref[3:] /= np.linalg.norm(ref[3:])
            poses[:, 3:] = slerp(
                np.tile(prev[3:], (self._n_sub, 1)), np.tile(ref[3:], (self._n_sub, 1)), u
            )
        else:
            poses[:, 3:] = prev[3:]
        self._ref = ref
        for pose in poses:
            self._obs = self.sim.step(pose)

    def _observation(self) -> NDArray[np.float64]:
        o = self.sim.obs
        x = np.concatenate(
            [
                o.tcp_pose[:3] - self.sim.hole_entry_pose[:3],
                o.tcp_pose[3:],
                o.wrench,
                [self.sim.depth, self._progress(), self.sim.t],
            ]
        )
        return self._clip_obs(x)

    def _progress(self) -> float:
        o = self.sim.obs
        return min(max(o.insertion_depth / self.sim.depth, -1.0), 1.0)

    def _success(self) -> bool:
        o = self.sim.obs
        return bool(o.insertion_depth >= self.sim.depth - self.success_tolerance)

    def _wrench(self) -> NDArray[np.float64]:
        return self.sim.wrench_now()

    def _time(self) -> float:
        return self.sim.t

    def _extra_info(self) -> dict[str, Any]:
        o = self.sim.obs
        return {
            "depth": self.sim.depth,
            "insertion_depth": float(o.insertion_depth),
            "target": self._ref.copy(),
            "tcp_pose": o.tcp_pose.copy(),
        }

    def _camera(self) -> tuple[NDArray[np.float64], float, float, float]:
        entry = self.sim.hole_entry_pose[:3]
        return entry - np.array([0.0, 0.0, 0.5 * self.sim.depth]), 0.6, 135.0, -15.0
