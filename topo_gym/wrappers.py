"""TruncationMetrics: ``info["metrics"]`` on every truncated step, whoever truncates it.

``gym.make("TopoPatrol-v0", ...)`` applies it outside its own ``TimeLimit``
(``max_episode_steps``), so those cuts carry ``info["metrics"]`` as the horizon's does.
The env cannot see a ``TimeLimit`` applied by hand around it: wrap that one in turn,
``TruncationMetrics(TimeLimit(env, N))``, or call ``env.unwrapped.metrics()``.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym

from .env import TopoPatrolEnv
from .metrics import METRIC_NAMES
from .mixture import PatrolMixture


def truncation_metrics(env: TopoPatrolEnv) -> dict[str, float]:
    """``env.metrics()`` for an episode cut now: over [warmup, now], every figure NaN while
    that window is still empty (nothing measured yet)."""
    if env.sim.tick <= env.warmup_ticks:
        return dict.fromkeys(METRIC_NAMES, math.nan)
    return env.metrics()


class TruncationMetrics(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Adds ``info["metrics"]`` (:func:`truncation_metrics`) to a truncated step's info that
    has none, e.g. a ``TimeLimit`` cut; every other step passes unchanged."""

    def __init__(self, env: gym.Env):
        if not isinstance(env.unwrapped, (TopoPatrolEnv, PatrolMixture)):
            raise ValueError(
                f"TruncationMetrics: wraps a TopoPatrol-v0 or TopoPatrolMix-v0 env, "
                f"got {env.unwrapped!r}"
            )
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.Wrapper.__init__(self, env)

    def step(self, action: Any):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if truncated and "metrics" not in info:
            inner = self.env.unwrapped
            if isinstance(inner, PatrolMixture):  # the env of the pair in play
                inner = inner.current
            info = {**info, "metrics": truncation_metrics(inner)}
        return obs, reward, terminated, truncated, info
