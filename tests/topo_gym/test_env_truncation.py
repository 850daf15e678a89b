"""info["metrics"] on every truncation: the env's horizon, gym.make's max_episode_steps
(TimeLimit inside the registered TruncationMetrics), and a TimeLimit applied by hand."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import TimeLimit

import topo_gym
from topo_gym.env import TopoPatrolEnv
from topo_gym.wrappers import TruncationMetrics

ENV_ID = "TopoPatrol-v0"


def first_legal(info: dict) -> int:
    return int(np.flatnonzero(info["action_mask"])[0])


def run(env: gym.Env, seed: int = 0) -> tuple[list[dict], int]:
    """Infos of every step of one episode, and how many steps it took."""
    _, info = env.reset(seed=seed)
    infos, done = [], False
    while not done:
        _, _, terminated, truncated, info = env.step(first_legal(info))
        infos.append(info)
        done = terminated or truncated
    return infos, len(infos)


def test_max_episode_steps_cut_carries_the_metrics_so_far():
    env = gym.make(ENV_ID, n_agents=2, max_episode_steps=25)
    infos, steps = run(env)
    assert steps == 25
    assert all("metrics" not in info for info in infos[:-1])
    metrics = infos[-1]["metrics"]
    assert set(metrics) == set(topo_gym.METRIC_NAMES)
    assert metrics == env.unwrapped.metrics()  # over [0, now]: the cut's time, not the horizon
    assert infos[-1]["time"] < env.unwrapped.horizon and metrics["agi"] > 0


def test_the_readme_loop_under_max_episode_steps():
    env = gym.make(ENV_ID, map="office", n_agents=3, horizon=1800, max_episode_steps=40)
    obs, info = env.reset(seed=0)
    while True:
        action = int(info["action_mask"].argmax())
        obs, reward, terminated, truncated, info = env.step(action)
        if truncated:
            assert info["metrics"]["agi"] > 0 and info["metrics"]["wi"] > 0
            break


def test_the_horizon_still_gives_the_env_own_metrics_under_a_time_limit():
    env = gym.make(ENV_ID, n_agents=2, horizon=60.0, max_episode_steps=10_000)
    infos, steps = run(env)
    assert steps < 10_000 and infos[-1]["time"] == pytest.approx(60.0)
    assert infos[-1]["metrics"] == env.unwrapped.metrics()


def test_a_time_limit_by_hand_needs_the_wrapper_outside_it():
    raw = TimeLimit(TopoPatrolEnv(n_agents=2), 15)
    infos, steps = run(raw)
    assert steps == 15 and "metrics" not in infos[-1]  # the env cannot see that cut
    assert set(raw.unwrapped.metrics()) == set(topo_gym.METRIC_NAMES)  # ask it instead
    wrapped = TruncationMetrics(TimeLimit(TopoPatrolEnv(n_agents=2), 15))
    infos, steps = run(wrapped)
    assert steps == 15 and infos[-1]["metrics"] == wrapped.unwrapped.metrics()
    # also around gym.make's stack
    made = TruncationMetrics(TimeLimit(gym.make(ENV_ID, n_agents=2), 15))
    assert run(made)[0][-1]["metrics"] == made.unwrapped.metrics()


def test_a_cut_inside_the_warm_up_gives_nan_metrics():
    env = gym.make(ENV_ID, n_agents=2, warmup=600.0, max_episode_steps=3)
    infos, _ = run(env)
    metrics = infos[-1]["metrics"]
    assert set(metrics) == set(topo_gym.METRIC_NAMES)
    assert all(math.isnan(v) for v in metrics.values())
    with pytest.raises(RuntimeError, match="warm-up"):
        env.unwrapped.metrics()


def test_the_wrapper_order_survives_the_spec():
    env = gym.make(ENV_ID, n_agents=2, max_episode_steps=7)
    assert isinstance(env, TruncationMetrics) and isinstance(env.env, TimeLimit)
    again = gym.make(env.spec)
    assert isinstance(again, TruncationMetrics) and isinstance(again.env, TimeLimit)
    assert not isinstance(again.env.env, TruncationMetrics)
    assert run(again)[1] == 7


def test_the_wrapper_refuses_another_env():
    with pytest.raises(ValueError, match="TruncationMetrics: wraps a TopoPatrol-v0"):
        TruncationMetrics(gym.make("CartPole-v1"))
