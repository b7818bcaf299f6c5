"""The reward of the Gymnasium environments: force tracking plus task progress.

One step's reward is

    r = -w_F ||e||^2 / F_0^2 + w_P (p_k - p_{k-1}) + b [success] - c [stop]

- ``e = [F_exp - F_mes, torque_weight (M_exp - M_mes)]`` (N) is the force error of the
  execution schemes (Kramberger et al. 2016, §III-C; Girgin and Ugur, eq. 5): the measured
  wrench against the wrench a sensory model expects at progress ``s`` (``expected_wrench``,
  e.g. ``skill.profile`` or ``model.profile(params)``); ``F_0`` (``force_scale``, N) makes it
  dimensionless. Without an expected wrench ``w_F`` is 0 (the term is absent).
- ``s = clip((t - profile_start) / profile_duration, 0, 1)`` is the ideal progress of a DMP
  without phase stopping, ``t`` the time since the reset (s); ``profile_duration`` is the
  skill's duration (``skill.dmp.tau_``).
- ``p`` is the task progress in ``[0, 1]`` (insertion: depth reached over hole depth;
  pushing: ``1 - d / d_0``, the box's distance ``d`` to the target over its distance at the
  reset), so the progress terms of an episode add up to its final progress.
- ``b`` (``success_bonus``) on the step that succeeds, ``c`` (``stop_penalty``) on a
  protective stop or a simulation fault.

:class:`RewardSettings` holds these arguments with their defaults, once: the reward's own
defaults are its fields', and every environment of :mod:`sim.gym` takes ``reward=
RewardSettings(...)`` plus the same names as keywords (:data:`REWARD_KEYWORDS`).

Examples
--------
>>> from sim.gym.reward import RewardSettings
>>> settings = RewardSettings(progress_weight=2.0)
>>> reward = settings.build(3)
>>> reward.progress_weight, reward.force_weight, reward.torque_weight
(2.0, 0.0, 10.0)
>>> reward(0.1, np.zeros(3), progress_gain=0.25, success=False, stopped=False)[0]
0.5
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["MAX_WEIGHT", "REWARD_KEYWORDS", "ForceProgressReward", "RewardSettings"]

#: Largest reward weight (``force_weight``, ``progress_weight``, ``success_bonus``,
#: ``stop_penalty``, ``torque_weight``) and ``force_scale`` (N): the reward of any finite
#: wrench then stays finite
MAX_WEIGHT = 1e6


@dataclasses.dataclass(frozen=True, eq=False)
class RewardSettings:
    """The arguments of :class:`ForceProgressReward` but ``n_channels``, with their defaults.

    The one place of the reward's defaults: :class:`ForceProgressReward` takes its defaults
    from here, and the environments of :mod:`sim.gym` take ``reward=RewardSettings(...)``
    and the same names as keywords. The values are checked when the reward is built
    (:meth:`build`), with the messages of :class:`ForceProgressReward`.

    Parameters
    ----------
    expected_wrench : callable or array-like of shape (m, n_channels), optional
        The expected wrench (N, N·m), see :class:`ForceProgressReward`.
    profile_duration : float, optional
        Time (s) over which ``s`` runs from 0 to 1; required with ``expected_wrench``.
    profile_start : float, default=0.0
        Time after the reset (s) at which ``s`` starts at 0.
    force_weight : float, optional
        ``w_F``; default 1.0 with an expected wrench, else 0.0.
    progress_weight, success_bonus, stop_penalty : float, default=1.0
        ``w_P``, ``b``, ``c``.
    torque_weight : float, default=10.0
        Weight of the moment error in ``e`` (N per N·m).
    force_scale : float, default=10.0
        ``F_0`` (N).

    Examples
    --------
    >>> RewardSettings().stop_penalty
    1.0
    >>> RewardSettings(stop_penalty=5.0).replace(success_bonus=2.0).build(6).stop_penalty
    5.0
    """

    expected_wrench: Callable[[float], ArrayLike] | ArrayLike | None = None
    profile_duration: float | None = None
    profile_start: float = 0.0
    force_weight: float | None = None
    progress_weight: float = 1.0
    success_bonus: float = 1.0
    stop_penalty: float = 1.0
    torque_weight: float = 10.0
    force_scale: float = 10.0

    def replace(self, **changes: Any) -> RewardSettings:
        """Return a copy with some fields replaced.

        Raises
        ------
        TypeError
            Naming a keyword that is not a field (and the fields).
        """
        unknown = [k for k in changes if k not in REWARD_KEYWORDS]
        if unknown:
            raise TypeError(
                f"{unknown[0]}: not a reward argument; expected one of {', '.join(REWARD_KEYWORDS)}"
            )
        return dataclasses.replace(self, **changes)

    def keywords(self) -> dict[str, Any]:
        """Return the fields as keyword arguments of :class:`ForceProgressReward` (not copied)."""
        return {k: getattr(self, k) for k in REWARD_KEYWORDS}

    def build(self, n_channels: int) -> ForceProgressReward:
        """Build the reward for ``n_channels`` wrench channels (6 or 3), checking every field."""
        return ForceProgressReward(n_channels, **self.keywords())


#: The names of the reward's arguments but ``n_channels``: the fields of
#: :class:`RewardSettings`, which the environments of :mod:`sim.gym` take as keywords too
REWARD_KEYWORDS = tuple(f.name for f in dataclasses.fields(RewardSettings))

_DEFAULT = RewardSettings()


def _number(name: str, value: Any, what: str) -> float:
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected {what}, got {type(value).__name__} {value!r}")
    return float(value)


def _finite_nonnegative(name: str, value: Any, upper: float = math.inf) -> float:
    what = "a finite non-negative number" + (f" of at most {upper:g}" if upper < math.inf else "")
    v = _number(name, value, what)
    if not (math.isfinite(v) and 0.0 <= v <= upper):
        raise ValueError(f"{name}: expected {what}, got {value!r}")
    return v


def _weight(name: str, value: Any) -> float:
    return _finite_nonnegative(name, value, MAX_WEIGHT)


class _CheckedProfile:
    """A user's ``expected_wrench(s)``, its output checked at every evaluation.

    Each call returns a float64 array of shape ``(k,)`` with finite entries, or raises
    ``ValueError`` naming ``expected_wrench`` and the phase ``s`` (the callable's own
    exceptions propagate unchanged).
    """

    def __init__(self, fn: Callable[[float], ArrayLike], k: int) -> None:
        self.fn = fn
        self.k = k

    def __call__(self, s: float) -> NDArray[np.float64]:
        out = self.fn(s)
        try:
            w = np.asarray(out, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"expected_wrench: the profile returned {type(out).__name__} at s = {s:.6g}, "
                f"expected {self.k} real numbers (N, N·m) ({exc})"
            ) from None
        if w.shape != (self.k,):
            raise ValueError(
                f"expected_wrench: the profile returned shape {w.shape} at s = {s:.6g}, "
                f"expected ({self.k},)"
            )
        if not np.all(np.isfinite(w)):
            raise ValueError(
                f"expected_wrench: the profile returned non-finite values {w.tolist()} at "
                f"s = {s:.6g}, expected finite forces and moments (N, N·m)"
            )
        return w


class ForceProgressReward:
    """Force-tracking and progress reward, with its weights (see the module).

    Parameters
    ----------
    n_channels : int
        Wrench channels: 6 (``[Fx, Fy, Fz, Mx, My, Mz]``) or 3 (planar ``[Fx, Fy, Mz]``).
    expected_wrench : callable or array-like of shape (m, n_channels), optional
        The expected wrench (N, N·m): a callable ``p(s) -> (n_channels,)`` of progress ``s``
        in ``[0, 1]`` (a sensory model's ``profile(params)``, ``skill.profile``), or ``m >= 2``
        samples on a uniform grid of ``s`` over ``[0, 1]`` (interpolated linearly).
    profile_duration : float, optional
        Time (s) over which ``s`` runs from 0 to 1; required with ``expected_wrench``.
    profile_start : float, default=0.0
        Time after the reset (s) at which ``s`` starts at 0.
    force_weight : float, optional
        ``w_F``; default 1.0 with an expected wrench, else 0.0 (a positive weight without
        one is a ``ValueError``).
    progress_weight : float, default=1.0
        ``w_P``.
    success_bonus : float, default=1.0
        ``b``.
    stop_penalty : float, default=1.0
        ``c``.
    torque_weight : float, default=10.0
        Weight of the moment error in ``e`` (N per N·m: 1 N·m counts as 10 N).
    force_scale : float, default=10.0
        ``F_0`` (N): a force error of this size costs ``w_F`` per step.

    Notes
    -----
    The defaults are those of :class:`RewardSettings`. The weights and ``force_scale`` lie
    in ``[0, MAX_WEIGHT]`` (1e6; ``force_scale`` above
    0). A callable ``expected_wrench`` is called at ``s = 0`` and ``s = 1`` here and its
    output checked at every evaluation: ``(n_channels,)`` finite numbers, else a
    ``ValueError`` naming ``expected_wrench`` and ``s``.

    Raises
    ------
    TypeError
        Naming the argument: a weight, ``profile_start`` or ``profile_duration`` that is not
        a real number (a string, None, a bool).
    ValueError
        Naming the argument: a weight negative, non-finite or above ``MAX_WEIGHT``, a
        profile of the wrong shape or with non-finite values, ``profile_duration`` missing
        or not positive.
    """

    def __init__(
        self,
        n_channels: int,
        expected_wrench: Callable[[float], ArrayLike] | ArrayLike | None = _DEFAULT.expected_wrench,
        profile_duration: float | None = _DEFAULT.profile_duration,
        *,
        profile_start: float = _DEFAULT.profile_start,
        force_weight: float | None = _DEFAULT.force_weight,
        progress_weight: float = _DEFAULT.progress_weight,
        success_bonus: float = _DEFAULT.success_bonus,
        stop_penalty: float = _DEFAULT.stop_penalty,
        torque_weight: float = _DEFAULT.torque_weight,
        force_scale: float = _DEFAULT.force_scale,
    ) -> None:
        if isinstance(n_channels, bool | np.bool_) or n_channels not in (3, 6):
            raise ValueError(f"n_channels: expected 3 or 6 wrench channels, got {n_channels!r}")
        self.n_channels = int(n_channels)
        self.n_forces = 3 if n_channels == 6 else 2
        self.progress_weight = _weight("progress_weight", progress_weight)
        self.success_bonus = _weight("success_bonus", success_bonus)
        self.stop_penalty = _weight("stop_penalty", stop_penalty)
        self.torque_weight = _weight("torque_weight", torque_weight)
        self.force_scale = _weight("force_scale", force_scale)
        if self.force_scale == 0.0:
            raise ValueError(f"force_scale: expected a positive force (N), got {force_scale!r}")
        self.profile_start = _finite_nonnegative("profile_start", profile_start)
        if force_weight is not None:
            _weight("force_weight", force_weight)
        self._profile = self._check_profile(expected_wrench)
        if self._profile is None:
            if force_weight is not None and float(force_weight) != 0.0:
                raise ValueError(
                    f"force_weight: {force_weight!r} needs an expected_wrench to track; "
                    "pass a profile (e.g. skill.profile) or leave force_weight unset"
                )
            self.force_weight = 0.0
            self.profile_duration = None
        else:
            weight = 1.0 if force_weight is None else force_weight
            self.force_weight = _weight("force_weight", weight)
            if profile_duration is None:
                raise ValueError(
                    "profile_duration: expected the duration (s) of the expected wrench "
                    "profile (e.g. skill.dmp.tau_), got None"
                )
            d = _number("profile_duration", profile_duration, "a positive duration (s)")
            if not (math.isfinite(d) and d > 0.0):
                raise ValueError(
                    f"profile_duration: expected a positive duration (s), got {profile_duration!r}"
                )
            self.profile_duration = d

    def _check_profile(
        self, expected: Callable[[float], ArrayLike] | ArrayLike | None
    ) -> Callable[[float], NDArray[np.float64]] | None:
        if expected is None:
            return None
        k = self.n_channels
        if callable(expected):
            profile = _CheckedProfile(expected, k)
            profile(0.0)  # early: a profile of the wrong shape fails at construction
            profile(1.0)
            return profile
        try:
            table = np.array(expected, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"expected_wrench: expected a callable or samples of shape (m >= 2, {k}) of "
                f"real numbers, got {type(expected).__name__} ({exc})"
            ) from None
        if table.ndim != 2 or table.shape[1] != k or table.shape[0] < 2:
            raise ValueError(
                f"expected_wrench: expected a callable or samples of shape (m >= 2, {k}), "
                f"got shape {table.shape}"
            )
        if not np.all(np.isfinite(table)):
            raise ValueError("expected_wrench: expected finite samples (N, N·m)")
        grid = np.linspace(0.0, 1.0, table.shape[0])
        return lambda s: np.array([np.interp(s, grid, table[:, j]) for j in range(k)])

    @property
    def tracks_force(self) -> bool:
        """Whether an expected wrench is tracked (``force_weight`` may still be 0)."""
        return self._profile is not None

    def phase(self, t: float) -> float:
        """Return the profile's progress ``s`` in ``[0, 1]`` at time ``t`` (s) since reset.

        Raises
        ------
        TypeError
            ``t`` not a real number.
        ValueError
            ``t`` not finite.
        """
        t = _number("t", t, "a time in seconds")
        if not math.isfinite(t):
            raise ValueError(f"t: expected a finite time in seconds, got {t!r}")
        if self.profile_duration is None:
            return 0.0
        return min(max((t - self.profile_start) / self.profile_duration, 0.0), 1.0)

    def expected(self, t: float) -> NDArray[np.float64] | None:
        """Return the expected wrench (n_channels,) (N, N·m) at time ``t`` (s), or None."""
        if self._profile is None:
            return None
        return self._profile(self.phase(t))

    def __call__(
        self,
        t: float,
        wrench: NDArray[np.float64],
        progress_gain: float,
        success: bool,
        stopped: bool,
    ) -> tuple[float, dict[str, float]]:
        """Return one step's reward and its terms.

        Parameters
        ----------
        t : float
            Time since the reset at the end of the step (s).
        wrench : ndarray of shape (n_channels,)
            Measured wrench at the end of the step (N, N·m).
        progress_gain : float
            ``p_k - p_{k-1}`` (dimensionless).
        success, stopped : bool
            The step succeeded / ended in a protective stop or a simulation fault.

        Returns
        -------
        reward : float
        terms : dict of str to float
            ``"force"``, ``"progress"``, ``"success"``, ``"stop"`` (their sum is the reward)
            and, with an expected wrench, ``"force_error"`` (``||e||``, N). On a stop whose
            measured wrench is not finite (a simulation fault) the force term is 0 and
            ``"force_error"`` absent.

        Raises
        ------
        ValueError
            ``wrench`` of the wrong shape (or not finite without a stop), ``progress_gain``
            not finite, or ``expected_wrench`` returning the wrong shape or non-finite
            values at this step's phase ``s`` (the message names ``s``).
        """
        measured = np.asarray(wrench, dtype=np.float64)
        if measured.shape != (self.n_channels,):
            raise ValueError(
                f"wrench: expected shape ({self.n_channels},) (N, N·m), got {measured.shape}"
            )
        gain = _number("progress_gain", progress_gain, "a finite number")
        if not math.isfinite(gain):
            raise ValueError(f"progress_gain: expected a finite number, got {progress_gain!r}")
        force = 0.0
        err_norm = None
        exp = self.expected(t)
        if exp is not None and not np.all(np.isfinite(measured)):
            if not stopped:
                raise ValueError(
                    f"wrench: expected finite values (N, N·m), got {measured.tolist()}"
                )
            exp = None  # a fault's non-finite reading: no force term, the stop penalty
        if exp is not None:
            e = exp - measured
            e[self.n_forces :] *= self.torque_weight
            err2 = float(e @ e)
            err_norm = math.sqrt(err2)
            force = -self.force_weight * err2 / self.force_scale**2
        terms = {
            "force": force,
            "progress": self.progress_weight * gain,
            "success": self.success_bonus if success else 0.0,
            "stop": -self.stop_penalty if stopped else 0.0,
        }
        reward = float(sum(terms.values()))
        if err_norm is not None:
            terms["force_error"] = err_norm
        return reward, terms
