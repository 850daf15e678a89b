"""A saved model plays any map and team with the same observation layout, and is
refused, naming the field, where the layout differs."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium import spaces

pytest.importorskip("sb3_contrib")

from sb3_contrib import MaskablePPO  # noqa: E402

from agents.strategies import make_policy  # noqa: E402
from topo_gym.env import TopoPatrolEnv  # noqa: E402


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    env = TopoPatrolEnv("office", n_agents=2)
    path = tmp_path_factory.mktemp("model") / "m.zip"
    MaskablePPO("MultiInputPolicy", env, n_steps=64, batch_size=64, seed=0).save(path)
    return path


def test_a_model_plays_other_maps_and_teams(saved):
    policy = make_policy("ppo", path=str(saved))
    for env in (TopoPatrolEnv("campus", n_agents=5), TopoPatrolEnv("lab", n_agents=1)):
        policy.check_env(env, "that env")


def test_other_bounds_are_refused_naming_the_field(saved):
    policy = make_policy("ppo", path=str(saved))
    old = dict(policy.model.observation_space.spaces)
    old["agents_at"] = spaces.Box(0.0, 2.0, (8,), np.float32)  # counts, as before v0.1
    policy.model.observation_space = spaces.Dict(old)
    with pytest.raises(ValueError, match="agents_at"):
        policy.check_env(TopoPatrolEnv("office", n_agents=2), "office")
