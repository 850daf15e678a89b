"""TopoPatrolMix-v0 (PatrolMixture): a map and a team size drawn at each reset, seeded;
options pick the pair; one observation and action space for every pair; bad maps and
team sizes refused by name; the Gymnasium and SB3 checkers pass."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from graphs import cycle_graph, four_vertex_line
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import topo_gym  # noqa: F401 - registers the envs
from topo_gym.env import TopoPatrolEnv
from topo_gym.maps import MapSource, resolve
from topo_gym.mixture import PatrolMixture

#: two small hand-drawn maps (4 and 5 vertices), named
LINE = MapSource("line", four_vertex_line(), None)
CYCLE = MapSource("cycle", cycle_graph(), None)


def mixture(**kwargs) -> PatrolMixture:
    return PatrolMixture(maps=[LINE, CYCLE], n_agents=[1, 2, 3], horizon=30.0, **kwargs)


def play(env: gym.Env, seed: int | None, steps: int = 12) -> tuple:
    """(pair, observations, rewards) of an episode's first ``steps`` steps from a reset,
    acting on the lowest legal direction."""
    obs, info = env.reset(seed=seed)
    seen, rewards = [np.concatenate([v.ravel() for v in obs.values()])], []
    for _ in range(steps):
        obs, reward, _, truncated, step_info = env.step(int(np.argmax(env.action_masks())))
        assert (step_info["map"], step_info["n_agents"]) == (info["map"], info["n_agents"])
        seen.append(np.concatenate([v.ravel() for v in obs.values()]))
        rewards.append(reward)
        if truncated:
            break
    return (info["map"], info["n_agents"]), np.array(seen), rewards


def test_same_seed_same_pairs_and_episodes():
    a, b = mixture(), mixture()
    runs_a = [play(a, 7)] + [play(a, None) for _ in range(15)]
    runs_b = [play(b, 7)] + [play(b, None) for _ in range(15)]
    for (pa, oa, ra), (pb, ob, rb) in zip(runs_a, runs_b, strict=True):
        assert pa == pb
        np.testing.assert_array_equal(oa, ob)
        assert ra == rb
    pairs = [p for p, _, _ in runs_a]
    # every map and team size is drawn (16 draws of 6 pairs)
    assert {m for m, _ in pairs} == {"line", "cycle"} and {k for _, k in pairs} == {1, 2, 3}
    # reseeding repeats the episode; another seed draws another sequence
    again = play(a, 7)
    assert again[0] == runs_a[0][0]
    np.testing.assert_array_equal(again[1], runs_a[0][1])
    other = [mixture().reset(seed=s)[1] for s in range(8)]
    assert len({(i["map"], i["n_agents"]) for i in other}) > 1


def test_options_pick_the_pair_and_info_names_it():
    env = mixture()
    for pick, want in (
        ({"map": 1, "n_agents": 3}, ("cycle", 3)),
        ({"map": "line", "n_agents": 2}, ("line", 2)),
        ({"map": "cycle", "n_agents": 1}, ("cycle", 1)),
    ):
        _, info = env.reset(seed=0, options=pick)
        assert (info["map"], info["n_agents"]) == want
        assert env.current.map_name == want[0] and env.current.n_agents == want[1]
        assert len(env.current.sim.position) == want[1]
        _, _, _, _, info = env.step(int(np.argmax(env.action_masks())))
        assert (info["map"], info["n_agents"]) == want
    # a pick does not change what the generator draws next
    a, b = mixture(), mixture()
    a.reset(seed=3, options={"map": 0})
    b.reset(seed=3)
    assert a.reset()[1]["map"] == b.reset()[1]["map"]
    # the start option reaches the env
    _, info = env.reset(seed=0, options={"map": "line", "n_agents": 2, "start": [0, 3]})
    assert sorted(env.current.sim.position) == [0, 3]


@pytest.mark.parametrize(
    ("options", "words"),
    [
        ({"map": "office"}, "map 'office' is not one of the mixture's maps"),
        ({"map": 2}, "indices 0..1 or names line, cycle"),
        ({"n_agents": 4}, "n_agents 4 is not one of the mixture's team sizes [1, 2, 3]"),
        ({"team": 2}, "unknown key 'team'"),
    ],
)
def test_bad_options_name_the_value(options, words):
    with pytest.raises(ValueError, match=None) as exc:
        mixture().reset(seed=0, options=options)
    assert words in str(exc.value)


def test_spaces_are_the_local_ones_of_every_pair():
    env = mixture()
    for m in ("line", "cycle"):
        for k in (1, 2, 3):
            obs, _ = env.reset(seed=1, options={"map": m, "n_agents": k})
            assert env.observation_space.contains(obs)
            single = TopoPatrolEnv(map=LINE if m == "line" else CYCLE, n_agents=k)
            assert single.observation_space == env.observation_space
            assert single.action_space == env.action_space
    # the bundled maps too
    big = PatrolMixture(maps=["office", resolve("lab")], n_agents=[1, 4])
    assert big.observation_space == env.observation_space
    assert big.map_names == ["office", "lab"]


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"maps": ["office", "nowhere_map"]}, "unknown map 'nowhere_map'"),
        ({"maps": [LINE, CYCLE], "n_agents": [1, 5]}, "a team of 5 does not fit map 'line'"),
        ({"maps": [CYCLE], "n_agents": [6]}, "map 'cycle' (5 vertices)"),
        ({"maps": [LINE], "n_agents": [0]}, "n_agents: 0 is not a team size"),
        ({"maps": [LINE], "n_agents": [2, 2]}, "team size 2 is given twice"),
        ({"maps": [LINE], "n_agents": []}, "non-empty list"),
        ({"maps": []}, "maps is empty"),
        ({"maps": "office"}, "maps must be a list of maps"),
        ({"maps": [LINE, LINE]}, "two maps are named 'line'"),
        ({"maps": [LINE], "observation": "global"}, "observation='global'"),
        ({"maps": [LINE], "map": "office"}, "not map"),
        ({"maps": [LINE], "horizon": -1}, "horizon must be a number > 0"),
    ],
)
def test_bad_maps_and_team_sizes_are_refused_by_name(kwargs, words):
    with pytest.raises(ValueError) as exc:
        PatrolMixture(**kwargs)
    assert words in str(exc.value)


def test_checkers_pass_and_gym_make_cuts_carry_metrics():
    env = gym.make("TopoPatrolMix-v0", maps=[LINE, CYCLE], n_agents=[1, 2, 3], horizon=30.0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(env.unwrapped)
        sb3_check_env(env, warn=True)
    said = [str(w.message) for w in caught]
    # the checker tries every render mode; there is no display here
    assert [t for t in said if "render_mode='human'" not in t] == [], said
    made = gym.make("TopoPatrolMix-v0", maps=[LINE, CYCLE], n_agents=[1, 2], max_episode_steps=3)
    made.reset(seed=0)
    for _ in range(3):
        *_, truncated, info = made.step(0)
    assert truncated and set(info["metrics"]) >= {"agi", "wi"}
    assert made.unwrapped.metrics()["agi"] == info["metrics"]["agi"]
    made.close()


def test_a_whole_episode_ends_with_the_pairs_metrics():
    env = mixture()
    _, info = env.reset(seed=5, options={"map": "cycle", "n_agents": 2})
    truncated = False
    while not truncated:
        _, _, _, truncated, info = env.step(int(np.argmax(env.action_masks())))
    assert info["metrics"] == env.metrics() == env.current.metrics()
    assert info["map"] == "cycle" and info["time"] == pytest.approx(30.0)
