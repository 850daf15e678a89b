"""patrol_v0, TopoPatrol-v0 through PettingZoo: PettingZoo's own API and seed tests, the
same episode as the Gymnasium env, what agents in transit see, and the errors."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from graphs import cycle_graph, four_vertex_line
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, seed_test

from topo_gym import patrol_v0
from topo_gym.env import TopoPatrolEnv
from topo_gym.metrics import METRIC_NAMES

#: (map, horizon s): episodes short enough to end inside PettingZoo's test cycles
MAPS = {"office": ("office", 60.0), "line": (four_vertex_line(), 20.0)}
CYCLES = 300
OUR_WARNING = "reset options ['options'] ignored"  # api tests pass options={"options": 1}


def kwargs_for(map_key: str, n_agents: int) -> dict:
    graph, horizon = MAPS[map_key]
    return {"map": graph, "n_agents": n_agents, "horizon": horizon}


def run_checked(check) -> None:
    """Run a PettingZoo check; every warning it raises must be the reset-options one."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check()
    others = {str(w.message) for w in caught if OUR_WARNING not in str(w.message)}
    assert others == set()


# ---- PettingZoo's own tests ----------------------------------------------------------------
@pytest.mark.parametrize("n_agents", [1, 3])
@pytest.mark.parametrize("map_key", list(MAPS))
def test_pettingzoo_api_and_seed_tests_pass(map_key, n_agents):
    kw = kwargs_for(map_key, n_agents)
    run_checked(lambda: api_test(patrol_v0.env(**kw), num_cycles=CYCLES))
    run_checked(lambda: parallel_api_test(patrol_v0.parallel_env(**kw), num_cycles=CYCLES))
    run_checked(lambda: seed_test(lambda: patrol_v0.env(**kw), num_cycles=CYCLES))
    run_checked(lambda: parallel_seed_test(lambda: patrol_v0.parallel_env(**kw), num_cycles=CYCLES))


@pytest.mark.parametrize("n_agents", [1, 3])
@pytest.mark.parametrize("map_key", list(MAPS))
def test_episodes_end_inside_the_api_tests_cycles(map_key, n_agents):
    """So the api tests above went through truncation and the final step(None)s."""
    env = patrol_v0.env(**kwargs_for(map_key, n_agents))
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    turns = 0
    for agent in env.agent_iter(n_agents * CYCLES):
        obs, _, _, truncated, info = env.last()
        assert env.truncations[agent] == truncated
        env.step(None if truncated else int(rng.choice(np.flatnonzero(obs["action_mask"]))))
        turns += 1
    assert env.agents == [] and turns < n_agents * CYCLES

    par = patrol_v0.parallel_env(**kwargs_for(map_key, n_agents))
    obs, infos = par.reset(seed=0)
    steps = 0
    while par.agents:
        actions = {
            a: int(np.flatnonzero(o["action_mask"])[0])
            for a, o in obs.items()
            if infos[a]["deciding"]
        }
        obs, _, _, truncations, infos = par.step(actions)
        steps += 1
    assert all(truncations.values()) and steps < CYCLES


# ---- the same episode as the Gymnasium env ------------------------------------------------
def greedy(observation: dict, mask: np.ndarray) -> int:
    """The legal direction towards the most idle neighbour (lowest index on ties)."""
    return int(np.argmax(np.where(mask > 0, observation["neighbor_idleness"], -1.0)))


def gym_episode(kw: dict, seed: int):
    env = gym.make("TopoPatrol-v0", **kw)
    obs, info = env.reset(seed=seed)
    starts = list(env.unwrapped.sim.position)
    total, decisions, truncated = 0.0, 0, False
    while not truncated:
        obs, reward, terminated, truncated, info = env.step(greedy(obs, info["action_mask"]))
        assert not terminated
        total += reward
        decisions += 1
    return info["metrics"], env.unwrapped.sim.log, starts, total, decisions


def parallel_episode(kw: dict, seed: int):
    env = patrol_v0.parallel_env(**kw)
    obs, infos = env.reset(seed=seed)
    starts = list(env.unwrapped.sim.position)
    total, decisions = 0.0, 0
    while env.agents:
        actions = {
            a: greedy(obs[a]["observation"], obs[a]["action_mask"])
            for a in env.agents
            if infos[a]["deciding"]
        }
        decisions += len(actions)
        obs, rewards, terminations, truncations, infos = env.step(actions)
        assert set(rewards) == set(infos) == set(env.possible_agents)
        assert len(set(rewards.values())) == 1 and not any(terminations.values())
        total += rewards["agent_0"]
    metrics = infos["agent_0"]["metrics"]
    assert all(infos[a]["metrics"] == metrics for a in env.possible_agents)
    return metrics, env.unwrapped.sim.log, starts, total, decisions


def aec_episode(kw: dict, seed: int):
    env = patrol_v0.env(**kw)
    env.reset(seed=seed)
    starts = list(env.unwrapped.sim.position)
    returns = dict.fromkeys(env.possible_agents, 0.0)
    decisions, final = 0, {}
    for agent in env.agent_iter():
        assert env.truncations[agent] or env.unwrapped.sim.current() == int(agent[6:])
        obs, reward, _, truncated, info = env.last()
        returns[agent] += reward
        if truncated:
            final[agent] = info["metrics"]
            env.step(None)
            continue
        env.step(greedy(obs["observation"], obs["action_mask"]))
        decisions += 1
    assert set(final) == set(env.possible_agents)
    assert len({tuple(m.items()) for m in final.values()}) == 1
    assert max(returns.values()) == pytest.approx(min(returns.values()), rel=1e-12, abs=1e-15)
    return final["agent_0"], env.unwrapped.sim.log, starts, returns["agent_0"], decisions


EPISODES = {
    "office": {"map": "office", "horizon": 300.0},
    "cycle-visit-warmup": {"map": cycle_graph(), "horizon": 120.0, "warmup": 10.0},
    "line-visit": {"map": four_vertex_line(), "horizon": 60.0, "reward": "visit"},
}


@pytest.mark.parametrize("driver", [parallel_episode, aec_episode], ids=["parallel", "aec"])
@pytest.mark.parametrize("case", list(EPISODES))
def test_two_agents_give_the_gymnasium_envs_metrics_exactly(case, driver):
    kw = {**EPISODES[case], "n_agents": 2}
    metrics, log, starts, total, decisions = gym_episode(kw, seed=7)
    pz_metrics, pz_log, pz_starts, pz_total, pz_decisions = driver(kw, seed=7)
    assert set(metrics) == set(METRIC_NAMES) and metrics["visits"] > 4
    assert pz_starts == starts
    assert pz_log == log
    assert pz_metrics == metrics
    assert pz_decisions == decisions
    assert pz_total == pytest.approx(total, rel=1e-9, abs=1e-12)


def test_simultaneous_arrivals_decide_in_one_parallel_step():
    """On the line 0 -10- 1 -20- 2 -5- 3 (px, 0.1 s each): agent_0 goes 0 -> 1 while
    agent_1 goes 2 -> 3 -> 2; both arrive at t = 1 s and decide in the same step, on
    observations taken before either departs."""
    env = patrol_v0.parallel_env(map=four_vertex_line(), n_agents=2, start=[0, 2], horizon=9.0)
    obs, infos = env.reset(seed=0)
    assert all(infos[a]["deciding"] for a in env.agents)  # both decide at t = 0
    obs, _, _, _, infos = env.step({"agent_0": 2, "agent_1": 2})  # E, E
    assert [infos[a]["deciding"] for a in env.agents] == [False, True]
    assert infos["agent_1"]["time"] == pytest.approx(0.5)
    obs, _, _, _, infos = env.step({"agent_1": 6})  # W; agent_0 in transit: left out
    assert [infos[a]["deciding"] for a in env.agents] == [True, True]
    assert [infos[a]["vertex"] for a in env.agents] == [1, 2]
    assert infos["agent_0"]["time"] == infos["agent_1"]["time"] == pytest.approx(1.0)
    seen = obs["agent_1"]["observation"]
    assert seen["agents_at"][6] > 0 and not seen["agents_heading"].any()  # agent_0 at 1
    env.step({"agent_0": 2, "agent_1": 2})  # both leave: 1 -> 2 (2 s), 2 -> 3 (0.5 s)
    assert env.unwrapped.sim.moving == [True, False] and env.unwrapped.sim.position[1] == 3


# ---- agents in transit -----------------------------------------------------------------------
def test_agents_in_transit_keep_the_observation_they_chose_on():
    env = patrol_v0.parallel_env(map=four_vertex_line(), n_agents=2, start=[0, 3], horizon=30.0)
    obs, infos = env.reset(seed=0)
    chosen = {a: obs[a]["observation"] for a in env.agents}
    # agent_0 goes 0 -> 1 (10 px, 1 s), agent_1 goes 3 -> 2 (5 px, 0.5 s): agent_1 arrives
    obs, rewards, _, _, infos = env.step({"agent_0": 2, "agent_1": 6})
    sim = env.unwrapped.sim
    assert infos["agent_1"]["deciding"] and infos["agent_1"]["vertex"] == 2
    assert obs["agent_1"]["action_mask"].tolist() == env.unwrapped.layout.mask[2].tolist()
    moving = infos["agent_0"]
    assert moving["deciding"] is False and moving["destination"] == 1 == sim.destination[0]
    assert moving["arrival_time"] == pytest.approx(1.0) and moving["time"] == pytest.approx(0.5)
    assert obs["agent_0"]["action_mask"].dtype == np.int8
    assert not obs["agent_0"]["action_mask"].any() and not moving["action_mask"].any()
    assert obs["agent_0"]["observation"] is chosen["agent_0"]
    assert env.observation_space("agent_0").contains(obs["agent_0"])
    # its action is ignored, whatever it is
    obs, _, _, _, infos = env.step({"agent_0": "ignored", "agent_1": 6})
    assert sim.position[0] == 1 and infos["agent_0"]["deciding"]


def test_aec_selection_is_the_next_arrival_and_others_see_their_last_turn():
    env = patrol_v0.env(map=four_vertex_line(), n_agents=2, start=[0, 3], horizon=30.0)
    env.reset(seed=0)
    assert env.agent_selection == "agent_0"
    env.step(2)  # 0 -> 1: 1 s; agent_1 still stands at 3 at t = 0
    assert env.agent_selection == "agent_1" and env.infos["agent_1"]["deciding"]
    assert not env.observe("agent_0")["action_mask"].any()
    assert env.infos["agent_0"]["deciding"] is False
    env.step(6)  # 3 -> 2: 0.5 s, before agent_0's arrival
    assert env.agent_selection == "agent_1"
    assert env.infos["agent_1"]["vertex"] == 2 and env.infos["agent_1"]["time"] == 0.5
    env.step(2)  # 2 -> 3: arrives at 1.0 s, agent_0 at 1.0 s too: lowest id first
    assert env.agent_selection == "agent_0" and env.unwrapped.sim.tick == 10
    env.step(6)
    assert env.agent_selection == "agent_1"


# ---- what the strategies read, rendering ---------------------------------------------------
@pytest.mark.parametrize("make", [patrol_v0.env, patrol_v0.raw_env, patrol_v0.parallel_env])
def test_unwrapped_exposes_the_composed_envs_state(make):
    env = make(map=four_vertex_line(), n_agents=2, horizon=10.0, render_mode="ansi", speed=2.0)
    env.reset(seed=1)
    raw = env.unwrapped
    inner = raw.gym_env
    assert isinstance(inner, TopoPatrolEnv) and str(raw) == "patrol_v0"
    assert raw.layout is inner.layout and raw.sim is inner.sim
    assert (raw.seconds_per_tick, raw.speed, raw.map_name) == (0.05, 2.0, inner.map_name)
    assert raw.keep_log and raw.horizon == 10.0 and raw.n_agents == 2
    assert raw.np_random is inner.np_random
    assert env.render() == inner.render() and isinstance(env.render(), str)
    assert env.observation_space("agent_1") is env.observation_space("agent_1")
    assert env.observation_space("agent_1") is not env.observation_space("agent_0")


# ---- errors ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "bad",
    [{"n_agents": 0}, {"reward": "visits"}, {"mapp": "office"}, {"horizon": -1.0}],
    ids=["n_agents", "reward", "unknown", "horizon"],
)
def test_bad_arguments_give_the_gymnasium_envs_errors(bad):
    with pytest.raises(ValueError) as gym_error:
        TopoPatrolEnv(**{"map": four_vertex_line(), **bad})
    for make in (patrol_v0.env, patrol_v0.raw_env, patrol_v0.parallel_env):
        with pytest.raises(ValueError) as error:
            make(**{"map": four_vertex_line(), **bad})
        assert str(error.value) == str(gym_error.value)


def test_parallel_step_checks_every_action_before_anything_moves():
    env = patrol_v0.parallel_env(
        map=four_vertex_line(), n_agents=2, start=[1, 2], illegal_action="raise"
    )
    env.reset(seed=0)
    sim = env.unwrapped.sim
    for actions, message in (
        ({"agent_0": 2}, "no action for agent_1, which stands at vertex 2"),
        ({"agent_0": 2, "agent_1": 3.5}, "action of agent_1 must be an integer direction"),
        ({"agent_0": 2, "agent_1": True}, "action of agent_1 must be an integer direction"),
        ({"agent_0": 2, "agent_1": 0}, r"action 0 of agent_1 is not a legal direction at vert"),
        ({"agent_0": 2, "agent_1": 9}, "action 9 of agent_1 is not a legal direction"),
        ({"agent_0": 2, "agent_1": 2, "agent_7": 0}, "unknown agent 'agent_7'"),
        ([2, 2], "takes a dict of agent name -> action"),
    ):
        with pytest.raises(ValueError, match=message):
            env.step(actions)
        assert sim.tick == 0 and not any(sim.moving)
    env.step({"agent_0": np.int64(2), "agent_1": 6})  # 1 -> 2 and 2 -> 1, 20 px each
    assert sim.tick == 20 and sim.position == [2, 1] and not any(sim.moving)


def test_aec_errors():
    raw = patrol_v0.raw_env(map=four_vertex_line(), n_agents=1, start=[0], horizon=1.0)
    with pytest.raises(RuntimeError, match="call reset"):
        raw.step(0)
    with pytest.raises(RuntimeError, match="call reset"):
        raw.observe("agent_0")
    raw.reset(seed=0)
    with pytest.raises(ValueError, match="unknown agent 'agent_1'"):
        raw.observe("agent_1")
    with pytest.raises(ValueError, match="not a legal direction|integer direction"):
        raw.step("N")
    raw.step(2)  # 0 -> 1 takes 1 s: the horizon
    assert raw.truncations["agent_0"] and "metrics" in raw.infos["agent_0"]
    with pytest.raises(ValueError, match="only valid action is None"):
        raw.step(2)
    raw.step(None)
    assert raw.agents == []
    with pytest.raises(RuntimeError, match="episode is over"):
        raw.step(None)


def test_reset_options_start_is_used_and_unknown_ones_warn():
    env = patrol_v0.parallel_env(map=four_vertex_line(), n_agents=2)
    with pytest.warns(UserWarning, match=r"reset options \['begin'\] ignored"):
        env.reset(seed=0, options={"start": [3, 1], "begin": 1})
    assert env.unwrapped.sim.position == [3, 1]
    with pytest.raises(ValueError, match="options"):
        env.reset(options=[1])


def test_documented_like_pettingzoos_envs():
    sections = ("Agents", "Action Space", "Observation Space", "Rewards", "Starting State")
    sections += ("Episode End", "Arguments", "Version History")
    assert [s for s in sections if f"## {s}\n" not in patrol_v0.__doc__] == []
    for cls in (patrol_v0.PatrolAECEnv, patrol_v0.PatrolParallelEnv):
        assert "in transit" in cls.__doc__ and "action_mask" in cls.__doc__
