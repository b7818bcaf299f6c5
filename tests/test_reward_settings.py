"""The Gymnasium reward owns its defaults: RewardSettings, and the environments that take it."""

from __future__ import annotations

import dataclasses
import inspect

import numpy as np
import pytest

pytest.importorskip("gymnasium", reason="the 'gym' extra is not installed")

from sim.gym.insertion import PegInHoleEnv
from sim.gym.pushing import BaxterPushEnv, PlanarPushEnv
from sim.gym.reward import REWARD_KEYWORDS, ForceProgressReward, RewardSettings

ENVS = (PegInHoleEnv, BaxterPushEnv, PlanarPushEnv)


def _settings_of(reward: ForceProgressReward) -> dict:
    return {
        k: getattr(reward, k)
        for k in (
            "profile_duration",
            "profile_start",
            "force_weight",
            "progress_weight",
            "success_bonus",
            "stop_penalty",
            "torque_weight",
            "force_scale",
        )
    }


def test_the_reward_takes_its_defaults_from_the_settings():
    params = inspect.signature(ForceProgressReward).parameters
    assert tuple(params)[1:] == REWARD_KEYWORDS
    for f in dataclasses.fields(RewardSettings):
        assert params[f.name].default == f.default, f.name


@pytest.mark.parametrize("env_cls", ENVS, ids=lambda c: c.__name__)
def test_no_environment_repeats_the_reward_keywords(env_cls):
    params = inspect.signature(env_cls).parameters
    assert not set(REWARD_KEYWORDS) & set(params)
    assert params["reward"].default is None


@pytest.mark.parametrize("env_cls", [PlanarPushEnv, PegInHoleEnv], ids=lambda c: c.__name__)
def test_reward_settings_and_keywords_build_the_same_reward(env_cls):
    profile = np.zeros((2, 3 if env_cls is PlanarPushEnv else 6))
    default = env_cls().reward_fn
    assert _settings_of(default) == _settings_of(RewardSettings().build(default.n_channels))
    settings = RewardSettings(expected_wrench=profile, profile_duration=2.0, stop_penalty=3.0)
    by_settings = env_cls(reward=settings).reward_fn
    by_keywords = env_cls(expected_wrench=profile, profile_duration=2.0, stop_penalty=3.0).reward_fn
    assert _settings_of(by_settings) == _settings_of(by_keywords)
    assert (by_settings.stop_penalty, by_settings.force_weight) == (3.0, 1.0)
    # a keyword replaces that field of reward=
    both = env_cls(reward=settings, stop_penalty=0.5, success_bonus=2.0).reward_fn
    assert (both.stop_penalty, both.success_bonus, both.profile_duration) == (0.5, 2.0, 2.0)


def test_settings_are_checked_when_the_reward_is_built():
    with pytest.raises(ValueError, match="progress_weight"):
        PlanarPushEnv(reward=RewardSettings(progress_weight=-1.0))
    with pytest.raises(TypeError, match=r"reward: expected a sim\.gym\.reward\.RewardSettings"):
        PlanarPushEnv(reward={"progress_weight": 1.0})
    with pytest.raises(TypeError, match="force_weigth: not a reward argument"):
        RewardSettings().replace(force_weigth=1.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        RewardSettings().stop_penalty = 2.0  # type: ignore[misc]
