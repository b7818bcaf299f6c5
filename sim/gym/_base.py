"""What the four Gymnasium environments share: the step, its termination, faults, rendering.

Not public. A subclass builds its ``observation_space`` and ``action_space``, owns an inner
:mod:`sim` environment (``self.sim``) and implements ``_start`` (the reset), ``_advance``
(one action over the sub-ticks, letting :class:`sim.faults.SafetyStop` and
:class:`sim.faults.SimulationFault` through), ``_observation``, ``_progress``,
``_success``, ``_wrench``, ``_time`` (the simulated time, s) and ``_camera``; it may override
``_extra_info`` (more entries of ``info``, default none).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, MutableMapping
from typing import Any, ClassVar

import gymnasium
import numpy as np
from numpy.typing import NDArray

from asm.checks import check_flag
from sim.faults import SafetyStop, SimulationFault
from sim.gym.reward import REWARD_KEYWORDS, ForceProgressReward, RewardSettings

__all__ = [
    "MAX_ACTION_PERIOD",
    "MAX_ACTION_TICKS",
    "REWARD_ARGUMENTS",
    "AsmGymEnv",
    "check_flag",
    "check_in_range",
    "check_period",
    "pop_reward_keywords",
    "real_number",
    "render_fps",
    "reward_from",
]

#: The keyword arguments of :class:`ForceProgressReward` that every environment's constructor
#: takes too (all of its parameters but ``n_channels``: the fields of
#: :class:`~sim.gym.reward.RewardSettings`)
REWARD_ARGUMENTS = REWARD_KEYWORDS

#: Longest ``action_period`` (s): one ``step()`` simulates at most this much time (the
#: registered episodes last 6 to 8 s)
MAX_ACTION_PERIOD = 2.0
#: Most control ticks in one action (``action_period / control_dt``): bounds the time and
#: memory of one ``step()`` whatever the inner environment's control rate
MAX_ACTION_TICKS = 10_000


def real_number(name: str, value: Any, what: str = "a number") -> float:
    """Return ``value`` as a float if it is a real number (not a bool, str or array).

    Raises
    ------
    TypeError
        Naming ``name`` (``what`` describes the expected value in the message).
    """
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected {what}, got {type(value).__name__} {value!r}")
    return float(value)


def check_period(action_period: float, control_dt: float) -> int:
    """Return the control ticks per action: ``action_period / control_dt``, a whole number.

    ``action_period`` is at most :data:`MAX_ACTION_PERIOD` (2 s) and at most
    :data:`MAX_ACTION_TICKS` (10 000) control ticks.

    Raises
    ------
    TypeError
        Naming ``action_period`` if it is not a real number.
    ValueError
        Naming ``action_period`` if it is not a positive whole multiple of ``control_dt``, or
        above one of the bounds.
    """
    p = real_number("action_period", action_period, "a duration in seconds")
    if not (math.isfinite(p) and 0.0 < p <= MAX_ACTION_PERIOD):
        raise ValueError(
            f"action_period: expected a duration in (0, MAX_ACTION_PERIOD = "
            f"{MAX_ACTION_PERIOD:g}] s, a whole multiple of the control period {control_dt:g} "
            f"s, got {action_period!r}"
        )
    n = round(p / control_dt)
    if n < 1 or abs(n * control_dt - p) > 1e-9:
        raise ValueError(
            f"action_period: expected a positive whole multiple of the control period "
            f"{control_dt:g} s, got {action_period!r}"
        )
    if n > MAX_ACTION_TICKS:
        raise ValueError(
            f"action_period: {p:g} s is {n} control ticks of {control_dt:g} s, more than "
            f"MAX_ACTION_TICKS = {MAX_ACTION_TICKS}; expected at most "
            f"{MAX_ACTION_TICKS * control_dt:g} s"
        )
    return n


def render_fps(action_period: float) -> float:
    """Return the frames per second of one frame per action: an int from 1 Hz up, else exact.

    ``round(1 / action_period)`` for periods up to 1 s (50 for 20 ms); ``1 / action_period``
    for longer ones (0.5 for 2 s), never 0.
    """
    fps = 1.0 / action_period
    return round(fps) if fps >= 1.0 else fps


def check_in_range(
    name: str, value: float, upper: float, what: str = "a value", unit: str = ""
) -> float:
    """Return ``value`` as a float in ``(0, upper]``.

    Raises
    ------
    TypeError
        Naming ``name`` if ``value`` is not a real number.
    ValueError
        Naming ``name`` if ``value`` is not finite or not in ``(0, upper]`` (``what`` and
        ``unit`` describe the expected value in the message).
    """
    v = real_number(name, value, f"{what} in (0, {upper:g}]{unit}")
    if not (math.isfinite(v) and 0.0 < v <= upper):
        raise ValueError(f"{name}: expected {what} in (0, {upper:g}]{unit}, got {value!r}")
    return v


def pop_reward_keywords(kwargs: MutableMapping[str, Any]) -> dict[str, Any]:
    """Remove the reward's keywords (:data:`REWARD_ARGUMENTS`) from ``kwargs`` and return them.

    An environment's ``**kwargs`` hold the reward's keywords and its inner environment's;
    after this call ``kwargs`` holds the inner environment's only.
    """
    return {k: kwargs.pop(k) for k in REWARD_ARGUMENTS if k in kwargs}


def reward_from(
    n_channels: int, reward: RewardSettings | None, keywords: dict[str, Any]
) -> ForceProgressReward:
    """Build an environment's reward from its ``reward`` argument and the reward's keywords.

    Parameters
    ----------
    n_channels : int
        Wrench channels of the environment (6 or 3).
    reward : RewardSettings or None
        The settings (None: the defaults of :class:`~sim.gym.reward.RewardSettings`).
    keywords : dict
        Reward keywords given to the constructor (:func:`pop_reward_keywords`); each replaces
        that field of ``reward``.

    Returns
    -------
    ForceProgressReward

    Raises
    ------
    TypeError
        ``reward`` is neither a :class:`~sim.gym.reward.RewardSettings` nor None.
    """
    if reward is None:
        reward = RewardSettings()
    elif not isinstance(reward, RewardSettings):
        raise TypeError(
            f"reward: expected a sim.gym.reward.RewardSettings or None, got "
            f"{type(reward).__name__} {reward!r}"
        )
    return reward.replace(**keywords).build(n_channels)


class AsmGymEnv(gymnasium.Env):
    """Base of the Gymnasium environments of :mod:`sim.gym` (see the subclasses)."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 50}

    def _setup(
        self,
        reward: ForceProgressReward,
        action_period: float,
        render_mode: str | None,
        width: int,
        height: int,
    ) -> None:
        """Validate the shared arguments (call from ``__init__``)."""
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: expected one of {self.metadata['render_modes']} or None, got "
                f"{render_mode!r}"
            )
        for name, v in (("width", width), ("height", height)):
            size = real_number(name, v, "an image size of 16 to 4096 pixels")
            if not (16 <= size <= 4096 and size == int(size)):
                raise ValueError(f"{name}: expected an image size of 16 to 4096 pixels, got {v!r}")
        self.render_mode = render_mode
        self.width, self.height = int(width), int(height)
        self.reward_fn = reward
        self.action_period = float(action_period)
        self._renderer: Any = None
        self._ended: str | None = "call reset() first"
        self._last_progress = 0.0
        self._last_obs: NDArray[np.float64] = np.zeros(0)

    # ------------------------------------------------------------------ gymnasium API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float64], dict[str, Any]]:
        """Start an episode; ``seed`` seeds :attr:`np_random`, the source of all randomness.

        Returns
        -------
        observation : ndarray
        info : dict
            ``"stop_reason"`` (None, or an initial state that violates a limit) and the
            subclass's entries.

        Raises
        ------
        TypeError
            ``seed`` not an integer or None, ``options`` not a dict or None.
        ValueError
            ``seed`` negative, or ``options`` not empty (the environments take no reset
            options: the task's randomness comes from ``seed``).
        SimulationFault
            The inner environment's settling at its reset blew the physics up.
        """
        if seed is not None:
            if isinstance(seed, bool | np.bool_) or not isinstance(seed, numbers.Integral):
                raise TypeError(
                    f"seed: expected a non-negative integer or None, got "
                    f"{type(seed).__name__} {seed!r}"
                )
            if seed < 0:
                raise ValueError(f"seed: expected a non-negative integer or None, got {seed!r}")
            seed = int(seed)
        if options is not None and not isinstance(options, Mapping):
            raise TypeError(
                f"options: expected a dict or None, got {type(options).__name__} {options!r}"
            )
        if options:
            raise ValueError(
                f"options: this environment takes no reset options, got {sorted(options)!r}"
            )
        super().reset(seed=seed)
        self._start(int(self.np_random.integers(2**31 - 1)), {})
        self._ended = None
        self._last_progress = self._progress()
        self._last_obs = self._observation()
        # an initial state that violates a limit is in info["stop_reason"]; the first step
        # then terminates the episode with it
        return self._last_obs.copy(), self._info(self.sim.stop_reason, self._last_progress, {})

    def step(self, action: Any) -> tuple[NDArray[np.float64], float, bool, bool, dict[str, Any]]:
        """Apply one bounded action over ``action_period`` s (see the subclass).

        Returns
        -------
        observation, reward, terminated, truncated, info
            ``terminated`` on success or on a protective stop / simulation fault (the
            reason in ``info["stop_reason"]``); ``truncated`` is set by the registered time
            limit (``max_episode_steps``), never here. The observation and the reward are
            always finite: after a fault whose state is not finite, those observation
            entries keep their last finite values, no progress is credited and the force
            term is 0 (a non-finite state is a simulation fault even if the inner environment
            raised none).

        Raises
        ------
        TypeError
            An action that is not an array of real numbers (bool, complex, str, object),
            naming ``action``.
        ValueError
            A malformed action (wrong shape, non-finite, ragged), naming ``action``.
        RuntimeError
            Stepping before ``reset()`` or after the episode terminated.
        """
        a = self._check_action(action)
        if self._ended is not None:
            raise RuntimeError(f"step: the episode has ended ({self._ended}); call reset()")
        stop = self.sim.stop_reason
        if stop is None:
            try:
                self._advance(a)
            except SafetyStop as exc:
                stop = f"protective stop: {exc.reason}"
            except SimulationFault as exc:
                stop = f"simulation fault: {exc.reason}"
        progress = self._progress()
        obs = self._observation()
        bad = ~np.isfinite(obs)
        if bad.any() or not math.isfinite(progress):
            # a fault's non-finite state: the entries keep their last finite values, no
            # progress is credited, and the episode ends (a fault even if none was raised)
            obs[bad] = self._last_obs[bad]
            if not math.isfinite(progress):
                progress = self._last_progress
            if stop is None:
                stop = "simulation fault: non-finite state"
        success = stop is None and self._success()
        t = self._time()
        gain = min(max(progress, 0.0), 1.0) - min(max(self._last_progress, 0.0), 1.0)
        reward, terms = self.reward_fn(t, self._wrench(), gain, success, stop is not None)
        self._last_progress = progress
        self._last_obs = obs
        terminated = success or stop is not None
        if terminated:
            self._ended = "success" if success else stop
        info = self._info(stop, progress, terms)
        info["success"] = success
        return obs.copy(), reward, terminated, False, info

    def _check_action(self, action: Any) -> NDArray[np.float64]:
        """Return the action as float64, clipped to the action space's bounds."""
        space = self.action_space
        try:
            raw = np.asarray(action)
        except (TypeError, ValueError) as exc:  # a ragged list, ...
            raise ValueError(
                f"action: expected an array of shape {space.shape} of real numbers, got "
                f"{type(action).__name__} ({exc})"
            ) from None
        if raw.dtype.kind not in "iuf":
            raise TypeError(
                f"action: expected real numbers (the action space is {space.dtype}), got "
                f"dtype {raw.dtype}"
            )
        a = raw.astype(np.float64)
        if a.shape != space.shape:
            raise ValueError(f"action: expected shape {space.shape}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action: expected finite values, got {a.tolist()}")
        return np.clip(a, space.low.astype(np.float64), space.high.astype(np.float64))

    def _info(self, stop: str | None, progress: float, terms: dict[str, float]) -> dict[str, Any]:
        return {
            "stop_reason": stop,
            "progress": float(progress),
            "t": self._time(),
            "reward_terms": dict(terms),
            **self._extra_info(),
        }

    def _clip_obs(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Clip an observation into the space (readings past a limit are a stop anyway)."""
        s = self.observation_space
        return np.clip(x, s.low, s.high).astype(s.dtype, copy=False)

    # ------------------------------------------------------------------ rendering
    def render(self) -> NDArray[np.uint8] | None:
        """Return an RGB image (height, width, 3) of the scene, or None without a mode.

        The offscreen OpenGL backend is chosen once per process, each candidate tried in a
        subprocess first (:func:`sim.video.offscreen_renderer`: ``MUJOCO_GL`` if set, else
        EGL, then OSMesa without a screen), so a render never crashes the interpreter.

        Raises
        ------
        RuntimeError
            No offscreen OpenGL backend works here (the message names what was tried and
            what to install); every later render raises it again without a new attempt.
        """
        if self.render_mode is None:
            return None
        import mujoco

        from sim.video import offscreen_renderer

        if self._renderer is None:
            model = self.sim.model
            model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), self.width)
            model.vis.global_.offheight = max(int(model.vis.global_.offheight), self.height)
            self._renderer = offscreen_renderer(model, self.height, self.width)
        cam = mujoco.MjvCamera()
        lookat, distance, azimuth, elevation = self._camera()
        cam.lookat[:] = lookat
        cam.distance, cam.azimuth, cam.elevation = distance, azimuth, elevation
        opt = mujoco.MjvOption()
        opt.geomgroup[:] = 1  # also the collision-only geoms (fixtures, pegs)
        self._renderer.update_scene(self.sim.data, camera=cam, scene_option=opt)
        return self._renderer.render().copy()

    def _drop_renderer(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def close(self) -> None:
        """Release the renderer."""
        self._drop_renderer()
        super().close()

    # ------------------------------------------------------------------ subclass hooks
    def _start(self, seed: int, options: dict[str, Any]) -> None:  # pragma: no cover
        raise NotImplementedError

    def _advance(self, action: NDArray[np.float64]) -> None:  # pragma: no cover
        raise NotImplementedError

    def _observation(self) -> NDArray[np.float64]:  # pragma: no cover
        raise NotImplementedError

    def _progress(self) -> float:  # pragma: no cover
        raise NotImplementedError

    def _success(self) -> bool:  # pragma: no cover
        raise NotImplementedError

    def _wrench(self) -> NDArray[np.float64]:  # pragma: no cover
        raise NotImplementedError

    def _time(self) -> float:  # pragma: no cover
        raise NotImplementedError

    def _extra_info(self) -> dict[str, Any]:
        return {}

    def _camera(self) -> tuple[NDArray[np.float64], float, float, float]:  # pragma: no cover
        raise NotImplementedError
