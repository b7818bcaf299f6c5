"""Gymnasium environments of the asm simulations (optional extra ``gym``).

Importing :mod:`sim.gym` registers four environment ids with Gymnasium:

============================ ============================================= ===================
id                           task                                          ``max_episode_steps``
============================ ============================================= ===================
``asm/PegInHole-v0``         KUKA LWR-4, round peg, hole depth drawn per   400 (8 s)
                             episode from 4-16 cm (Kramberger et al. 2016)
``asm/PegInHoleUR5-v0``      UR5, round wooden peg (1.2 mm clearance),     400 (8 s)
                             hole depth drawn per episode from 4-16 cm
``asm/BaxterPush-v0``        Baxter pushes a 5 kg box to the taught push's 300 (6 s)
                             end pose (Girgin and Ugur)
``asm/PlanarPush-v0``        the planar three-joint pusher (pymunk)        300 (6 s)
============================ ============================================= ===================

One step lasts 20 ms (``action_period``, at most :data:`sim.gym._base.MAX_ACTION_PERIOD` =
2 s and :data:`~sim.gym._base.MAX_ACTION_TICKS` = 10 000 control ticks). Every constructor
argument and ``reset``/``step`` input of the wrong type or out of range raises ``TypeError``
or ``ValueError`` naming it. The classes are :class:`sim.gym.insertion.PegInHoleEnv`,
:class:`sim.gym.pushing.BaxterPushEnv` and :class:`sim.gym.pushing.PlanarPushEnv` (loaded
when first used); their module docstrings give the observation and action spaces (units,
bounds, dtypes) and :mod:`sim.gym.reward` the reward.

>>> import gymnasium, sim.gym  # doctest: +SKIP
>>> env = gymnasium.make("asm/PegInHole-v0")  # doctest: +SKIP
"""

from __future__ import annotations

try:
    import gymnasium
except ImportError as exc:  # pragma: no cover - exercised without the extra
    raise ImportError('sim.gym needs gymnasium (>= 1.0): pip install ".[gym]"') from exc

from asm.lazy import lazy_exports

#: id -> (entry point, max_episode_steps, keyword arguments)
ENV_SPECS: dict[str, tuple[str, int, dict]] = {
    "asm/PegInHole-v0": (
        "sim.gym.insertion:PegInHoleEnv",
        400,
        {"robot": "lwr4", "peg": "round"},
    ),
    "asm/PegInHoleUR5-v0": (
        "sim.gym.insertion:PegInHoleEnv",
        400,
        {"robot": "ur5", "peg": "round", "material": "wood"},
    ),
    "asm/BaxterPush-v0": ("sim.gym.pushing:BaxterPushEnv", 300, {}),
    "asm/PlanarPush-v0": ("sim.gym.pushing:PlanarPushEnv", 300, {}),
}

_EXPORTS = {
    "PegInHoleEnv": "sim.gym.insertion",
    "ArmPushEnv": "sim.gym.pushing",
    "BaxterPushEnv": "sim.gym.pushing",
    "PlanarPushEnv": "sim.gym.pushing",
    "ForceProgressReward": "sim.gym.reward",
    "RewardSettings": "sim.gym.reward",
}

__all__ = ["ENV_SPECS", "register_envs", *sorted(_EXPORTS)]


def register_envs() -> list[str]:
    """Register the ids of :data:`ENV_SPECS` with Gymnasium (done on import; idempotent).

    Returns
    -------
    list of str
        The ids newly registered by this call.
    """
    new = []
    for env_id, (entry, steps, kwargs) in ENV_SPECS.items():
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id, entry_point=entry, max_episode_steps=steps, kwargs=dict(kwargs)
        )
        new.append(env_id)
    return new


register_envs()

__getattr__, __dir__ = lazy_exports("sim.gym", _EXPORTS, globals())
