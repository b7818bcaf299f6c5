"""Box pushing (Girgin and Ugur) in Gymnasium: ``asm/BaxterPush-v0``, ``asm/PlanarPush-v0``.

:class:`BaxterPushEnv` wraps :class:`sim.pushing.baxter_env.BaxterPushingEnv` (MuJoCo, the
7-joint right arm, a 6-axis wrench), :class:`PlanarPushEnv` wraps
:class:`sim.pushing.planar_env.PlanarPushingEnv` (pymunk, a 3-joint planar arm, wrench
``[Fx, Fy, Mz]``). The box is placed with the inner environment's placement noise, seeded
from :attr:`np_random` at every reset; the target is the box pose at the end of the taught
push (``box_target_pose``; planar: the push whose face follows the path tangent,
``default_push_path(tangent_final_wrist_angle())``, not the default oblique 0.7 rad one).
Streaming the taught joint path as actions (one sample per step) reaches it in about 160
steps in both environments (``tests/test_gym.py``).

Action (``float32``, shape (n,), n = 7 or 3): a joint-target offset per step (rad, each in
``[-max_joint_step, max_joint_step]``, 0.02 rad by default). The offset moves a joint
reference (starting at the reset joints, clipped to the joint limits); the reference is
interpolated linearly over the ``action_period`` (20 ms, 20 control ticks of 1 ms) and sent
to the joint position servos. Actions outside the bounds are clipped.

Observation (``float64``, shape (2n + k + 5,): 25 for Baxter, 14 planar, with k wrench
channels), clipped to these bounds:

============= ============================================ =====================================
entries       quantity                                     bounds
============= ============================================ =====================================
n             joint angles (rad)                           the safety joint limits
n             joint velocities (rad/s)                     ``±`` joint speed limits (Baxter),
                                                           ``±`` servo speed limits (planar)
6 or 3        wrench on the end effector (N, N·m, world)   ``±max_force``; moments ``±max_torque``
                                                           (Baxter), ``(-inf, inf)`` (planar Mz)
3             box pose minus target ``(dx, dy, dyaw)``     ``±1`` m, ``±pi`` rad (yaw wrapped)
1             progress ``1 - d / d_0``                     ``[-1, 1]``
1             time since the reset (s)                     ``[0, inf)``
============= ============================================ =====================================

``d`` is the box centre's distance to the target's (m), ``d_0`` its value at the reset. Reward:
:class:`sim.gym.reward.ForceProgressReward` with progress ``p = 1 - d / d_0`` clipped to
``[0, 1]``. Termination: success when ``d <= success_tolerance``; a protective stop or a
simulation fault (reason in ``info["stop_reason"]``). After a stop the observation holds the
last completed tick's joints with the wrench and box pose at the stop.

Rendering (``render_mode="rgb_array"``): Baxter through ``mujoco.Renderer`` on an offscreen
OpenGL backend chosen by itself (:func:`sim.video.offscreen_renderer`: ``MUJOCO_GL`` if set,
else EGL, then OSMesa without a screen); the planar pymunk scene seen from above, drawn with
matplotlib as the pushing videos draw it (:class:`sim.video.PushTopView`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from sim.faults import SafetyStop, SimulationFault
from sim.gym._base import (
    AsmGymEnv,
    check_in_range,
    check_period,
    pop_reward_keywords,
    render_fps,
    reward_from,
)
from sim.gym.reward import ForceProgressReward, RewardSettings

__all__ = ["ArmPushEnv", "BaxterPushEnv", "PlanarPushEnv"]


class _PushEnv(AsmGymEnv):
    """Shared part of the two pushing environments (see the module)."""

    def _build(
        self,
        inner: Any,
        action_period: float,
        max_joint_step: float,
        success_tolerance: float,
        reward: Callable[[int], ForceProgressReward],
        render_mode: str | None,
        width: int,
        height: int,
        speed: NDArray[np.float64],
        max_torque: float,
    ) -> None:
        """Validate the arguments, build the spaces and reset ``inner``.

        ``reward`` is the reward, built by :func:`sim.gym._base.reward_from` for ``inner``'s
        wrench channels: a callable ``reward(n_channels)``.
        """
        self.sim = inner
        v = check_in_range("max_joint_step", max_joint_step, 0.2, unit=" rad")
        self.max_joint_step = v
        self.success_tolerance = check_in_range(
            "success_tolerance", success_tolerance, 0.5, "a distance", " m"
        )
        self._n_sub = check_period(action_period, inner.control_dt)
        k = len(inner.wrench_names)
        self._setup(reward(k), action_period, render_mode, width, height)
        self.metadata = {**self.metadata, "render_fps": render_fps(self.action_period)}
        n = inner.n_joints
        self.action_space = spaces.Box(-v, v, shape=(n,), dtype=np.float32)
        s = inner.safety
        self._q_lo = np.asarray(s.joint_lower, dtype=np.float64)
        self._q_hi = np.asarray(s.joint_upper, dtype=np.float64)
        nf = 3 if k == 6 else 2
        w_hi = np.r_[[s.max_force] * nf, [max_torque] * (k - nf)]
        lo = np.r_[self._q_lo, -speed, -w_hi, -1.0, -1.0, -math.pi, -1.0, 0.0]
        hi = np.r_[self._q_hi, speed, w_hi, 1.0, 1.0, math.pi, 1.0, np.inf]
        self.observation_space = spaces.Box(lo, hi, dtype=np.float64)
        self.target = np.asarray(inner.box_target_pose, dtype=np.float64)
        self._obs = inner.reset()
        self._start_common()

    def _start_common(self) -> None:
        self._q_ref = self._obs.q.copy()
        self._d0 = max(self._distance(self._obs.box_pose), 1e-9)
        self._box = self._obs.box_pose.copy()
        self._w = self._obs.wrench.copy()

    def _distance(self, box: NDArray[np.float64]) -> float:
        return float(math.hypot(box[0] - self.target[0], box[1] - self.target[1]))

    # ------------------------------------------------------------------ hooks
    def _start(self, seed: int, options: dict[str, Any]) -> None:
        self._obs = self.sim.reset(seed=seed)  # the model stays: the renderer is kept
        self._start_common()

    def _advance(self, action: NDArray[np.float64]) -> None:
        prev = self._q_ref
        ref = np.clip(prev + action, self._q_lo, self._q_hi)
        self._q_ref = ref
        env = self.sim
        try:
            for i in range(1, self._n_sub):
                env.step_fast(prev + (i / self._n_sub) * (ref - prev))
            self._obs = env.step(ref)
            self._box = self._obs.box_pose.copy()
            self._w = self._obs.wrench.copy()
        except (SafetyStop, SimulationFault):
            self._box = np.asarray(env.box_pose, dtype=np.float64)
            self._w = env.wrench_now()
            raise

    def _observation(self) -> NDArray[np.float64]:
        o = self._obs
        rel = self._box - self.target
        rel[2] = math.remainder(rel[2], 2.0 * math.pi)
        x = np.concatenate([o.q, o.qd, self._w, rel, [self._progress(), self._time()]])
        return self._clip_obs(x)

    def _progress(self) -> float:
        return min(max(1.0 - self._distance(self._box) / self._d0, -1.0), 1.0)

    def _success(self) -> bool:
        return self._distance(self._box) <= self.success_tolerance

    def _wrench(self) -> NDArray[np.float64]:
        return self._w

    def _time(self) -> float:
        return float(self._obs.t)  # after a stop: the last completed tick's

    def _extra_info(self) -> dict[str, Any]:
        return {
            "box_pose": self._box.copy(),
            "box_target_pose": self.target.copy(),
            "distance": self._distance(self._box),
            "target": self._q_ref.copy(),
        }


class BaxterPushEnv(_PushEnv):
    """Baxter's right arm pushing a 5 kg box towards the taught push's end pose.

    Parameters
    ----------
    misplacement : float, default=0.0
        The box starts this much further away (+x, m; Girgin and Ugur's misplaced box: 0.05).
    action_period : float, default=0.02
        Time one action lasts (s), a whole multiple of ``control_dt`` (1 ms), at most
        :data:`sim.gym._base.MAX_ACTION_PERIOD` (2 s) and
        :data:`~sim.gym._base.MAX_ACTION_TICKS` (10 000) control ticks.
    max_joint_step : float, default=0.02
        Bound of each joint-target offset per step (rad), in ``(0, 0.2]``.
    success_tolerance : float, default=0.02
        Success when the box centre is this close to the target's (m), in ``(0, 0.5]``.
    reward : RewardSettings, optional
        The reward (:class:`sim.gym.reward.ForceProgressReward`) with its settings
        (:class:`sim.gym.reward.RewardSettings`, default ``RewardSettings()``); the expected
        wrench is ``[Fx, Fy, Fz, Mx, My, Mz]`` in the world frame, like the observation's.
    render_mode : {"rgb_array"} or None, default=None
    width, height : int, default=320, 240
    **env_kwargs
        The reward's keywords (``expected_wrench``, ``profile_duration``, ``profile_start``,
        ``force_weight``, ``progress_weight``, ``success_bonus``, ``stop_penalty``,
        ``torque_weight``, ``force_scale``: :data:`sim.gym.reward.REWARD_KEYWORDS`), each
        replacing that field of ``reward``; the others are passed to
        :class:`sim.pushing.baxter_env.BaxterPushingEnv` (``wrench_source``,
        ``placement_noise``, ``wrench_noise``, ``safety``, ...).

    Raises
    ------
    TypeError
        An argument of the wrong type (a string for a number, ...), naming it.
    ValueError
        An argument out of its range, naming it and the range.
    """

    def __init__(
        self,
        misplacement: float = 0.0,
        action_period: float = 0.02,
        max_joint_step: float = 0.02,
        success_tolerance: float = 0.02,
        *,
        reward: RewardSettings | None = None,
        render_mode: str | None = None,
        width: int = 320,
        height: int = 240,
        **env_kwargs: Any,
    ) -> None:
        keywords = pop_reward_keywords(env_kwargs)
        inner = self._inner_env(misplacement, env_kwargs)
        s = inner.safety
        speed = np.asarray(s.max_joint_speed, dtype=np.float64)
        self._build(
            inner,
            action_period,
            max_joint_step,
            success_tolerance,
            lambda k: reward_from(k, reward, keywords),
            render_mode,
            width,
            height,
            speed,
            float(s.max_torque),
        )

    def _inner_env(self, misplacement: float, env_kwargs: dict[str, Any]) -> Any:
        """Build the simulation the wrapper drives (Baxter's here)."""
        from sim.pushing.baxter_env import BaxterPushingEnv

        return BaxterPushingEnv(misplacement=misplacement, **env_kwargs)

    def _camera(self) -> tuple[NDArray[np.float64], float, float, float]:
        mid = 0.5 * (self._box[:2] + self.target[:2])
        return np.array([mid[0], mid[1], 0.8]), 1.4, 180.0, -45.0


class ArmPushEnv(BaxterPushEnv):
    """An arm of your own pushing the 5 kg box (:class:`sim.pushing.mujoco_env.MujocoPushingEnv`).

    The same task, observation, action and reward as :class:`BaxterPushEnv`, on any 6- or
    7-joint MJCF arm: Baxter's closed-gripper block at its tool frame, the table below its
    home pose. Not registered with Gymnasium (an id cannot name your arm): build it directly
    and wrap it as any Gymnasium environment.

    Parameters
    ----------
    robot : RobotDescription
        The arm (:meth:`sim.robots.arms.RobotDescription.from_mjcf`), taken by value.
    misplacement, action_period, max_joint_step, success_tolerance, reward, render_mode,
    width, height, **env_kwargs
        As in :class:`BaxterPushEnv` (``env_kwargs`` go to ``MujocoPushingEnv``).

    Examples
    --------
    >>> from sim.gym.pushing import ArmPushEnv
    >>> from sim.robots.arms import RobotDescription
    >>> arm = RobotDescription.from_mjcf("panda.xml", tool="attachment_site")  # doctest: +SKIP
    >>> env = ArmPushEnv(arm, misplacement=0.05)  # doctest: +SKIP
    >>> obs, info = env.reset(seed=0)  # doctest: +SKIP
    """

    def __init__(self, robot: Any, *args: Any, **kwargs: Any) -> None:
        self._robot = robot
        super().__init__(*args, **kwargs)

    def _inner_env(self, misplacement: float, env_kwargs: dict[str, Any]) -> Any:
        from sim.pushing.mujoco_env import MujocoPushingEnv

        return MujocoPushingEnv(robot=self._robot, misplacement=misplacement, **env_kwargs)

    def _camera(self) -> tuple[NDArray[np.float64], float, float, float]:
        mid = 0.5 * (self._box[:2] + self.target[:2])
        return np.array([mid[0], mid[1], self.sim.scene.table_top + 0.05]), 1.4, 180.0, -45.0


class PlanarPushEnv(_PushEnv):
    """The planar three-joint arm pushing a 5 kg box (pymunk), rendered from above.

    Parameters
    ----------
    misplacement, action_period, max_joint_step, success_tolerance
        As :class:`BaxterPushEnv`.
    reward : RewardSettings, optional
        The reward's settings, as for :class:`BaxterPushEnv`; the expected wrench is
        ``[Fx, Fy, Mz]`` (N, N·m), world frame.
    render_mode : {"rgb_array"} or None, default=None
        ``"rgb_array"``: the table seen from above, as the pushing videos draw it (the
        target dashed, the box's and the gripper's paths since the reset; matplotlib, no
        OpenGL; :class:`sim.video.PushTopView`).
    width, height : int, default=320, 240
        Image size (pixels).
    **env_kwargs
        The reward's keywords, as for :class:`BaxterPushEnv`; the others are passed to
        :class:`sim.pushing.planar_env.PlanarPushingEnv`.
    """

    def __init__(
        self,
        misplacement: float = 0.0,
        action_period: float = 0.02,
        max_joint_step: float = 0.02,
        success_tolerance: float = 0.02,
        *,
        reward: RewardSettings | None = None,
        render_mode: str | None = None,
        width: int = 320,
        height: int = 240,
        **env_kwargs: Any,
    ) -> None:
        from sim.pushing.planar_env import PlanarPushingEnv

        self._view: Any = None
        self._trail: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []

        keywords = pop_reward_keywords(env_kwargs)
        inner = PlanarPushingEnv(misplacement=misplacement, **env_kwargs)
        speed = np.asarray(inner.arm.max_speed, dtype=np.float64)
        self._build(
            inner,
            action_period,
            max_joint_step,
            success_tolerance,
            lambda k: reward_from(k, reward, keywords),
            render_mode,
            width,
            height,
            speed,
            math.inf,
        )

    def _start_common(self) -> None:
        super()._start_common()
        self._view = None  # the start moved: a new view
        self._trail = [(self._box.copy(), self._gripper())]

    def _advance(self, action: NDArray[np.float64]) -> None:
        try:
            super()._advance(action)
        finally:
            if self.render_mode is not None:
                self._trail.append((self._box.copy(), self._gripper()))

    def _gripper(self) -> NDArray[np.float64]:
        return np.asarray(self._obs.ee_pose[:2], dtype=np.float64).copy()

    def render(self) -> NDArray[np.uint8] | None:
        """Return the table seen from above (height, width, 3), or None without a mode."""
        if self.render_mode is None:
            return None
        if self._view is None:
            from sim.video import PushTopView

            box0, grip0 = self._trail[0]
            self._view = PushTopView(
                self.target, box0, grip0, self.sim.box_side, self.width, self.height
            )
        boxes = np.array([b for b, _ in self._trail])
        grippers = np.array([g for _, g in self._trail])
        return self._view.draw(boxes, grippers, self._time())

    def close(self) -> None:
        """Release the view."""
        self._view = None
        super().close()
