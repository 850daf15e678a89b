"""Every strategy of agents.strategies (but ppo, which needs a model) runs through
patrol_v0's AEC env, reading ``env.unwrapped``, and patrols exactly as through the
Gymnasium env from the same seed."""

from __future__ import annotations

import warnings

import pytest

from agents.strategies import POLICIES, make_policy, run_episode
from topo_gym import patrol_v0
from topo_gym.env import TopoPatrolEnv
from topo_gym.maps import resolve

NAMES = [name for name in POLICIES if name != "ppo"]
SEED = 5


@pytest.fixture(scope="module")
def env_kwargs() -> dict:
    """A short patrol of the bundled office map (resolved once) by three agents."""
    return {"map": resolve("office"), "n_agents": 3, "horizon": 240.0}


def run_aec(env, policy, seed: int) -> dict:
    """One episode of ``policy`` through the AEC env; returns the metrics every agent got."""
    env.reset(seed=seed)
    policy.reset(env, seed)
    final = {}
    for agent in env.agent_iter():
        obs, _, terminated, truncated, info = env.last()
        if terminated or truncated:
            final[agent] = info["metrics"]
            env.step(None)
            continue
        assert info["agent"] == env.unwrapped.sim.current() and info["deciding"]
        env.step(policy.act(obs, info))
    assert set(final) == set(env.possible_agents)
    assert all(m == final["agent_0"] for m in final.values())
    return final["agent_0"]


@pytest.mark.parametrize("name", NAMES)
def test_strategy_through_the_aec_env_patrols_as_through_the_gymnasium_env(name, env_kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # route-file and constant notes of some strategies
        gym_env = TopoPatrolEnv(**env_kwargs)
        expected = run_episode(gym_env, make_policy(name), SEED)
        env = patrol_v0.env(**env_kwargs)
        metrics = run_aec(env, make_policy(name), SEED)
    assert expected["visits"] > 3 * env_kwargs["n_agents"]
    assert metrics == expected
    assert env.unwrapped.sim.log == gym_env.sim.log


def test_every_strategy_but_ppo_is_covered():
    assert set(NAMES) == set(POLICIES) - {"ppo"} and len(NAMES) >= 11
