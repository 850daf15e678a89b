"""TopoPatrol-v0 against the Gymnasium / SB3 API: checkers, registry, seeding, pickling,
infos, observation spaces, rendering and documentation."""

from __future__ import annotations

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from conftest import ANCHOR_MAP_NAMES, anchor_graph
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import topo_gym
from extraction.graph import MapInfo, build_graph
from topo_gym import env as env_module
from topo_gym.env import TopoPatrolEnv
from topo_gym.maps import MapSource, resolve

ENV_ID = "TopoPatrol-v0"
TEAM_SIZES = (1, 3, 8)
INFO_KEYS = {"agent", "vertex", "time", "action_mask", "igi", "iwi"}
REDERIVED = r"list a direction twice"  # move_base_arena's slots are re-derived


def make(map_arg=None, **kwargs) -> gym.Env:
    """gym.make with the move_base_arena re-derivation warning filtered out."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=f".*{REDERIVED}", category=UserWarning)
        if map_arg is not None:
            kwargs["map"] = map_arg
        return gym.make(ENV_ID, **kwargs)


def legal_action(info: dict, rng: np.random.Generator) -> int:
    return int(rng.choice(np.flatnonzero(info["action_mask"])))


def rollout(env: gym.Env, seed: int, steps: int = 300) -> list:
    """(obs, reward, terminated, truncated, info) of every step; resets (unseeded) at truncation."""
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    out = [(obs, 0.0, False, False, info)]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(legal_action(info, rng))
        out.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            obs, info = env.reset()
            out.append((obs, 0.0, False, False, info))
    return out


def start_positions(env: gym.Env) -> list[int]:
    return list(env.unwrapped.sim.position)


def line_graph(n: int = 3) -> object:
    """A line of ``n`` vertices, 10 px apart (1 s per edge at 0.1 m/px and 1 m/s)."""
    positions = [(20 + 10 * i, 50) for i in range(n)]
    edges = [(i, i + 1, np.array([(20 + 10 * i + s, 50) for s in range(11)])) for i in range(n - 1)]
    return build_graph(positions, edges, MapInfo(100, 100, 0.1))


# ---- checkers ---------------------------------------------------------------------------


def _check_both(env: gym.Env) -> None:
    """Both checkers pass, and neither warns about the spaces' bounds."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(env.unwrapped)
        sb3_check_env(env, warn=True)
    for w in caught:
        text = str(w.message)
        if REDERIVED in text:  # the checker re-makes the env (move_base_arena warns again)
            continue
        if "render_mode='human'" in text:  # the checker tries every mode; no display here
            continue
        # what the checkers say of infinite or odd bounds ("A Box observation space maximum
        # ... is infinity", SB3's "observation space ... bounds")
        assert not any(word in text for word in ("infinit", "Box", "space")), text


@pytest.mark.parametrize("n_agents", TEAM_SIZES)
def test_checkers_default_map(n_agents):
    env = make(n_agents=n_agents)
    _check_both(env)
    env.close()


@pytest.mark.parametrize("n_agents", TEAM_SIZES)
@pytest.mark.parametrize("name", ANCHOR_MAP_NAMES)
def test_checkers_anchor_graphs(anchors_dir, name, n_agents):
    path = anchor_graph(name)
    if name == "move_base_arena":
        with pytest.warns(UserWarning, match=REDERIVED):
            env = gym.make(ENV_ID, map=path, n_agents=n_agents)
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("error", UserWarning)  # no other graph warns
            env = gym.make(ENV_ID, map=path, n_agents=n_agents)
    if n_agents > env.unwrapped.layout.n_vertices:
        pytest.skip(f"{name} has fewer than {n_agents} vertices")
    _check_both(env)
    env.close()


@pytest.mark.parametrize("observation", ["local", "global"])
@pytest.mark.parametrize("reward", ["idleness", "visit"])
def test_checkers_modes(observation, reward):
    _check_both(make(n_agents=3, observation=observation, reward=reward))


@pytest.mark.parametrize("render_mode", ["rgb_array", "ansi"])
def test_checkers_with_render_mode(render_mode):
    _check_both(make(n_agents=2, render_mode=render_mode))


# ---- registry, seeding, determinism ------------------------------------------------------


def test_registered():
    assert ENV_ID in gym.registry
    assert gym.spec(ENV_ID).entry_point == "topo_gym.env:TopoPatrolEnv"
    assert isinstance(make().unwrapped, TopoPatrolEnv)
    assert topo_gym.TopoPatrolEnv is TopoPatrolEnv


@pytest.mark.parametrize("start", ["spread", "random"])
@pytest.mark.parametrize("n_agents", [1, 3])
def test_same_seed_same_rollout(start, n_agents):
    kwargs = dict(n_agents=n_agents, start=start, horizon=120.0)
    a = rollout(make(**kwargs), seed=7)
    b = rollout(make(**kwargs), seed=7)
    assert any(step[3] for step in a), "the rollout should cross a truncation"
    assert len(a) == len(b)
    for step_a, step_b in zip(a, b, strict=True):
        np.testing.assert_equal(step_a, step_b)


def test_same_seed_same_rollout_anchor(anchors_dir):
    kwargs = dict(map=anchor_graph("cumberland"), n_agents=3, observation="global")
    np.testing.assert_equal(rollout(make(**kwargs), 3), rollout(make(**kwargs), 3))


@pytest.mark.parametrize("start", ["spread", "random"])
def test_different_seeds_different_starts(start):
    env = make(n_agents=3, start=start)
    starts = []
    for seed in range(8):
        env.reset(seed=seed)
        starts.append(tuple(start_positions(env)))
        assert len(set(starts[-1])) == 3, "agents start on distinct vertices"
    assert len(set(starts)) >= 4, starts
    # and the same seed gives the same starts again
    env.reset(seed=3)
    assert tuple(start_positions(env)) == starts[3]


def test_different_seeds_different_rollouts():
    a = rollout(make(n_agents=3), seed=0, steps=50)
    b = rollout(make(n_agents=3), seed=1, steps=50)
    assert [s[4]["vertex"] for s in a] != [s[4]["vertex"] for s in b]


def test_spread_starts_are_far_apart():
    env = make(n_agents=3, start="spread")
    from topo_gym.algorithms import dijkstra

    lay = env.unwrapped.layout
    spread_gap, random_gap = [], []
    rng = np.random.default_rng(0)
    for seed in range(5):
        env.reset(seed=seed)
        s = start_positions(env)
        spread_gap.append(min(dijkstra(lay, s[0])[s[1]], dijkstra(lay, s[0])[s[2]]))
        r = rng.choice(lay.n_vertices, 3, replace=False)
        random_gap.append(
            min(dijkstra(lay, int(r[0]))[int(r[1])], dijkstra(lay, int(r[0]))[int(r[2])])
        )
    assert np.mean(spread_gap) > np.mean(random_gap)


def test_explicit_starts_and_reset_options():
    env = make(n_agents=2, start=[0, 5])
    _, info = env.reset(seed=0)
    assert start_positions(env) == [0, 5]
    assert info["agent"] == 0 and info["vertex"] == 0
    env.reset(seed=0, options={"start": [4, 1]})
    assert start_positions(env) == [4, 1]


# ---- pickling, close ---------------------------------------------------------------------


@pytest.mark.parametrize("unwrapped", [False, True])
def test_pickle_round_trip_steps_identically(unwrapped):
    env = make(n_agents=3, observation="global", horizon=60.0)
    if unwrapped:
        env = env.unwrapped
    rng = np.random.default_rng(0)
    _, info = env.reset(seed=11)
    for _ in range(20):
        _, _, _, _, info = env.step(legal_action(info, rng))
    clone = pickle.loads(pickle.dumps(env))
    assert type(clone) is type(env)
    resets = 0
    for _ in range(150):
        action = legal_action(info, rng)
        step, step_c = env.step(action), clone.step(action)
        np.testing.assert_equal(step, step_c)
        info = step[4]
        if step[3]:
            # unseeded: the generator's state was pickled too
            reset, reset_c = env.reset(), clone.reset()
            np.testing.assert_equal(reset, reset_c)
            info = reset[1]
            resets += 1
    assert resets >= 1
    # a fresh (never reset) env pickles too
    fresh = pickle.loads(pickle.dumps(make(n_agents=2)))
    np.testing.assert_equal(fresh.reset(seed=1), make(n_agents=2).reset(seed=1))


def test_close_twice():
    env = make(n_agents=2, render_mode="rgb_array")
    env.reset(seed=0)
    env.render()
    env.close()
    env.close()
    env.unwrapped.close()
    never_reset = make()
    never_reset.close()
    never_reset.close()


# ---- infos, masks, observations ------------------------------------------------------------


@pytest.mark.parametrize("n_agents", [1, 4])
def test_infos_masks_and_truncation(n_agents):
    env = make(n_agents=n_agents, horizon=150.0)
    unwrapped = env.unwrapped
    rng = np.random.default_rng(5)
    obs, info = env.reset(seed=5)
    steps, truncated = 0, False
    while not truncated:
        assert set(info) >= INFO_KEYS, info.keys()
        assert "metrics" not in info
        mask = info["action_mask"]
        assert mask.dtype == bool and mask.shape == (8,) and mask.any()
        np.testing.assert_array_equal(unwrapped.action_masks(), mask)
        np.testing.assert_array_equal(env.get_wrapper_attr("action_masks")(), mask)
        np.testing.assert_array_equal(obs["edge"], mask.astype(np.float32))
        assert 0 <= info["agent"] < n_agents
        assert info["vertex"] == unwrapped.sim.position[info["agent"]]
        assert 0 <= info["time"] <= 150.0
        assert 0 <= info["igi"] <= info["iwi"] <= info["time"] + 1e-9
        obs, reward, terminated, truncated, info = env.step(legal_action(info, rng))
        assert isinstance(reward, float) and reward >= 0.0  # the default visit reward
        assert terminated is False
        steps += 1
    assert steps > 5
    assert info["time"] == pytest.approx(150.0)
    metrics = info["metrics"]
    assert isinstance(metrics, dict)
    assert set(topo_gym.METRIC_NAMES) <= set(metrics)
    assert metrics["agi"] > 0 and metrics["wi"] >= metrics["agi"]
    assert set(info) >= INFO_KEYS


@pytest.mark.parametrize("observation", ["local", "global"])
def test_observation_bounds_are_finite_and_the_same_on_every_map_and_team(observation):
    """An SB3 model saved on one map and team loads on another: SB3 compares the spaces."""
    from stable_baselines3.common.utils import check_for_correct_spaces

    base = make("office", n_agents=1, observation=observation)
    for box in base.observation_space.spaces.values():
        assert np.isfinite(box.low).all() and np.isfinite(box.high).all()
    assert base.observation_space["travel_time"].high.max() == 1.0
    assert base.observation_space["agents_at"].high.max() == 1.0
    assert base.observation_space["neighbor_idleness"].high.max() == env_module.IDLENESS_BOUND
    for other in (make("office", n_agents=5, observation=observation), make("campus", n_agents=3)):
        if observation == "local" or other.unwrapped.map_name == "office":
            assert other.observation_space == base.observation_space
            check_for_correct_spaces(other, base.observation_space, base.action_space)
        else:  # only the size of every vertex's idleness differs between maps
            ours, its = base.observation_space.spaces, other.observation_space.spaces
            assert {k: v for k, v in ours.items() if k != "idleness"} == {
                k: v for k, v in its.items() if k != "idleness"
            }


def test_agents_at_and_heading_are_fractions_of_the_team():
    # a line 0 - 1 - 2 - 3; agent 0 at 0, agent 1 at 2, agent 2 at 1
    env = TopoPatrolEnv(map=line_graph(4), n_agents=3, start=[0, 2, 1], horizon=100.0)
    east, west = 2, 6
    obs, info = env.reset(seed=0)
    assert (info["agent"], info["vertex"]) == (0, 0)
    assert obs["agents_at"][east] == pytest.approx(1 / 3)  # agent 2 stands at vertex 1
    assert obs["agents_heading"][east] == 0.0
    obs, _, _, _, info = env.step(east)  # agent 0 heads for 1; agent 1 (at 2) decides
    assert (info["agent"], info["vertex"], info["time"]) == (1, 2, 0.0)
    assert obs["agents_at"][west] == pytest.approx(1 / 3)  # agent 2, still at 1
    assert obs["agents_heading"][west] == pytest.approx(1 / 3)  # agent 0, on its way to 1
    assert obs["agents_at"][east] == 0.0


def test_observed_idleness_is_clipped_to_its_bound():
    """One agent shuttles 0 <-> 1 for 1000 s; vertex 2 is never visited again: its idleness
    passes 100 x the total travel time (2 s) and the observations stop at the bound."""
    env = TopoPatrolEnv(
        map=line_graph(), n_agents=1, start=[1], horizon=1000.0, observation="global"
    )
    obs, info = env.reset(seed=0)
    east, west = 2, 6
    bound = env_module.IDLENESS_BOUND
    seen = []
    truncated = False
    while not truncated:
        at_middle = info["vertex"] == 1
        if at_middle:
            seen.append(float(obs["neighbor_idleness"][east]))
        obs, _, _, truncated, info = env.step(west if at_middle else east)
        assert obs in env.observation_space
    assert max(seen) == bound and seen[-1] == bound and min(seen) < bound
    assert obs["idleness"].max() == bound
    assert info["iwi"] > bound * env.idleness_scale  # the info still says the truth


def test_action_masks_returns_a_copy():
    env = make()
    _, info = env.reset(seed=0)
    mask = env.unwrapped.action_masks()
    mask[:] = False
    np.testing.assert_array_equal(env.unwrapped.action_masks(), info["action_mask"])
    assert info["action_mask"].any()


@pytest.mark.parametrize("name", [None, *ANCHOR_MAP_NAMES])
def test_observation_in_space_every_step(anchors_dir, name):
    map_arg = None if name is None else anchor_graph(name)
    env = make(map_arg, n_agents=3, observation="global", horizon=300.0)
    space = env.observation_space
    rng = np.random.default_rng(2)
    obs, info = env.reset(seed=2)
    assert obs in space
    for _ in range(300):
        obs, _, _, truncated, info = env.step(legal_action(info, rng))
        assert obs in space, {k: v for k, v in obs.items() if v not in space[k]}
        if truncated:
            obs, info = env.reset()
            assert obs in space


def test_illegal_actions_nearest_stay_in_space():
    env = make(n_agents=2)
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(200):
        obs, _, _, truncated, _ = env.step(int(rng.integers(8)))  # any direction is accepted
        assert obs in env.observation_space
        if truncated:
            env.reset()


def test_global_observation_has_idleness_of_size_n():
    env = make(n_agents=2, observation="global")
    n = env.unwrapped.layout.n_vertices
    assert env.observation_space["idleness"].shape == (n,)
    assert "idleness" not in make(n_agents=2).observation_space.spaces
    rng = np.random.default_rng(0)
    obs, info = env.reset(seed=0)
    np.testing.assert_array_equal(obs["idleness"], np.zeros(n, np.float32))
    for _ in range(40):
        obs, _, _, _, info = env.step(legal_action(info, rng))
    assert obs["idleness"].shape == (n,) and obs["idleness"].dtype == np.float32
    # idleness is divided by idleness_scale; its mean is the info's IGI
    scale = env.unwrapped.idleness_scale
    assert float(obs["idleness"].mean()) * scale == pytest.approx(info["igi"], rel=1e-5)
    assert float(obs["idleness"].max()) * scale == pytest.approx(info["iwi"], rel=1e-5)


def test_fresh_observation_arrays_every_call():
    env = make()
    obs1, _ = env.reset(seed=0)
    obs1["position"][:] = 7.0  # a user may modify what it was given
    obs2, _ = env.reset(seed=0)
    assert obs2["position"].max() <= 1.0


# ---- rendering, metadata, docstring -------------------------------------------------------


@pytest.mark.parametrize("map_arg", [None, "campus", "line"])
def test_render_rgb_array(map_arg):
    if map_arg == "line":
        map_arg = line_graph()
    env = make(map_arg, n_agents=2, render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(2):
        frame = env.render()
        assert isinstance(frame, np.ndarray)
        assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
        assert frame.shape[0] > 10 and frame.shape[1] > 10
        env.step(env.action_space.sample())


def test_render_a_graph_spread_over_a_huge_area_draws_at_the_output_size(tmp_path):
    """Two vertices 200,000 px apart and no map image: the frame is 720 px, and the
    canvas is never allocated at the vertices' spread (that would be 28 GiB)."""
    from extraction.graph import MapInfo, build_graph

    p = [(0, 0), (200_000, 150_000)]
    g = build_graph(p, [(0, 1, np.array([p[0], p[1]]))], MapInfo(100, 100, 0.05))
    env = make(g, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (540 + 48, 720, 3)  # the map, then the footer
    dark = np.argwhere(frame[:540].min(axis=2) < 200)
    assert (dark.min(axis=0)[:2] < 30).all() and (dark.max(axis=0)[:2] > [510, 690]).all()


def test_render_anchor_graph_rgb(anchors_dir):
    env = make(anchor_graph("grid"), n_agents=3, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3


def test_render_ansi():
    env = make(n_agents=2, render_mode="ansi")
    env.reset(seed=0)
    text = env.render()
    assert isinstance(text, str)
    assert "agent 0" in text and "agent 1" in text


def test_render_without_mode_returns_none():
    env = make().unwrapped
    env.reset(seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert env.render() is None


def test_metadata():
    modes = TopoPatrolEnv.metadata["render_modes"]
    assert set(modes) == {"rgb_array", "ansi", "human"}
    assert TopoPatrolEnv.metadata["render_fps"] > 0
    assert make().metadata["render_modes"] == modes


def test_docstring_sections():
    doc = TopoPatrolEnv.__doc__
    assert doc
    for section in (
        "Action Space",
        "Observation Space",
        "Rewards",
        "Episode End",
        "Arguments",
        "Version History",
    ):
        assert f"## {section}" in doc, section


def test_spaces():
    env = make(n_agents=3)
    assert env.action_space == gym.spaces.Discrete(8)
    assert isinstance(env.observation_space, gym.spaces.Dict)
    for key, box in env.observation_space.spaces.items():
        assert box.dtype == np.float32, key


def test_simulator_public_api_next_arrival():
    """PatrolSim's public state: the agent deciding now, then, while none decides, the
    agent arriving next (ties: the lowest id) and when."""
    env = TopoPatrolEnv(map=line_graph(), n_agents=2, horizon=100.0, start=[0, 2])
    env.reset(seed=0)
    sim = env.sim
    assert sim.started and sim.needs_decision() and sim.current() == 0
    assert sim.next_arrival() is None  # nobody is on the way yet
    sim.depart(0, env.layout.mask[0].argmax())  # 0 -> 1, 10 px
    assert sim.current() == 1 and sim.next_arrival() == 0 and sim.next_event_tick() == 10
    sim.depart(1, env.layout.mask[2].argmax())  # 2 -> 1, 10 px: arrives at the same tick
    assert not sim.needs_decision()
    assert sim.next_arrival() == 0 and sim.next_event_tick() == 10
    sim.advance()
    assert sim.tick == 10 and sim.current() == 0 and sim.next_arrival() is None


def test_a_resolved_map_makes_envs_without_resolving_again(monkeypatch):
    """resolve() returns a MapSource as it is: one resolution, many envs (evaluation)."""
    source = resolve("lab")
    assert resolve(source) is source
    calls = []
    monkeypatch.setattr(env_module, "resolve", lambda m: calls.append(m) or resolve(m))
    env = TopoPatrolEnv(map=source, n_agents=2)
    assert calls == [source] and env.map_name == "lab" and env.layout.graph is source.graph
    assert isinstance(calls[0], MapSource)
