"""TopoPatrol-v0: bad arguments raise a ValueError that names the argument; patrolling_sim's
initial poses."""

from __future__ import annotations

import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import topo_gym  # noqa: F401 - registers TopoPatrol-v0
from extraction import save_graph
from extraction.bundled import bundled_names
from extraction.graph import MapInfo, build_graph
from topo_gym.env import TopoPatrolEnv

ENV_ID = "TopoPatrol-v0"
OFFICE_VERTICES = 62


def make(**kwargs) -> gym.Env:
    return gym.make(ENV_ID, **kwargs)


def straight_graph(positions, pairs):
    """A TopoGraph with straight two-pixel-list edges between ``positions``."""
    edges = [(u, v, np.array([positions[u], positions[v]])) for u, v in pairs]
    return build_graph(positions, edges, MapInfo(100, 100, 0.1))


@pytest.fixture(scope="module")
def cumberland(anchors_dir) -> Path:
    return anchors_dir / "maps" / "cumberland" / "cumberland.graph"


@pytest.fixture(scope="module")
def poses_file(anchors_dir) -> Path:
    path = anchors_dir / "params" / "initial_poses.txt"
    if not path.is_file():
        pytest.skip(f"{path} missing")
    return path


# ---- map -------------------------------------------------------------------------------


def test_unknown_map_name_lists_bundled_and_suggests():
    with pytest.raises(ValueError, match=r"^map: unknown map 'offce'") as err:
        make(map="offce")
    message = str(err.value)
    assert "did you mean 'office'" in message
    names = bundled_names()
    assert {"office", "campus", "lab"} <= set(names)
    for name in names:
        assert name in message


def test_unknown_map_name_without_close_match():
    with pytest.raises(ValueError, match=r"^map: unknown map 'zzzz'") as err:
        make(map="zzzz")
    assert "did you mean" not in str(err.value)
    assert "bundled maps: " in str(err.value)


@pytest.mark.parametrize(
    "name", ["missing.graph", "missing.json", "missing.yaml", "missing.pgm", "no/such/dir/map"]
)
def test_missing_file(tmp_path, name):
    path = tmp_path / name
    with pytest.raises(ValueError, match=r"^map: .*no such file") as err:
        make(map=str(path))
    assert str(path) in str(err.value)


def test_missing_file_as_path_object(tmp_path):
    with pytest.raises(ValueError, match=r"^map: .*no such file"):
        make(map=tmp_path / "gone.graph")


def test_map_of_wrong_type():
    with pytest.raises(ValueError, match=r"^map: expected a bundled name or a path, got int"):
        make(map=42)


def test_unsupported_suffix(tmp_path):
    path = tmp_path / "notes.txt"
    path.write_text("hello\n")
    with pytest.raises(ValueError, match=r"^map: .*unsupported file type '\.txt'"):
        make(map=path)


def test_graph_with_isolated_vertex():
    graph = straight_graph([(10, 10), (20, 10), (50, 50)], [(0, 1)])
    with pytest.raises(ValueError, match=r"vertex 2 has no edge") as err:
        make(map=graph)
    assert "isolated" in str(err.value) and "reachable" in str(err.value)


def test_graph_with_two_components():
    graph = straight_graph([(10, 10), (20, 10), (50, 50), (60, 50)], [(0, 1), (2, 3)])
    with pytest.raises(ValueError, match=r"2 connected components") as err:
        make(map=graph)
    assert "needs one" in str(err.value)


def test_graph_file_with_two_components_names_the_file(tmp_path):
    graph = straight_graph(
        [(10, 10), (20, 10), (50, 50), (60, 50), (70, 50)], [(0, 1), (2, 3), (3, 4)]
    )
    path = tmp_path / "islands.graph"
    save_graph(graph, path)
    with pytest.raises(ValueError, match=r"^islands: the graph has 2 connected components"):
        make(map=path)


def test_graph_with_one_vertex():
    graph = build_graph([(10, 10)], [], MapInfo(100, 100, 0.1))
    with pytest.raises(ValueError, match=r"at least 2 vertices"):
        make(map=graph)


# ---- numbers ---------------------------------------------------------------------------


@pytest.mark.parametrize("n_agents", [0, -1, OFFICE_VERTICES + 1, 1000])
def test_n_agents_out_of_range(n_agents):
    with pytest.raises(ValueError, match=r"^n_agents must be between 1 and the 62 vertices") as err:
        make(n_agents=n_agents)
    assert str(n_agents) in str(err.value)


def test_n_agents_equal_to_vertex_count_is_fine():
    env = make(n_agents=OFFICE_VERTICES, start="random")
    env.reset(seed=0)
    assert sorted(env.unwrapped.sim.position) == list(range(OFFICE_VERTICES))


def test_n_agents_too_many_on_anchor(anchors_dir):
    with pytest.raises(ValueError, match=r"^n_agents must be between 1 and the 12 vertices of 1r5"):
        make(map=anchors_dir / "maps" / "1r5" / "1r5.graph", n_agents=13)


@pytest.mark.parametrize("n_agents", [2.5, "3", None, True])
def test_n_agents_not_an_integer(n_agents):
    with pytest.raises(ValueError, match=r"^n_agents must be an integer"):
        make(n_agents=n_agents)


@pytest.mark.parametrize("speed", [0, 0.0, -1.0, float("nan"), float("inf"), "fast", True])
def test_bad_speed(speed):
    with pytest.raises(ValueError, match=r"^speed must be a number > 0"):
        make(speed=speed)


@pytest.mark.parametrize("horizon", [0, 0.0, -5, float("nan"), float("inf"), None, True])
def test_bad_horizon(horizon):
    with pytest.raises(ValueError, match=r"^horizon must be a number > 0"):
        make(horizon=horizon)


@pytest.mark.parametrize("warmup", [-1.0, 100.0, 150.0, float("nan"), False])
def test_bad_warmup(warmup):
    with pytest.raises(ValueError, match=r"^warmup must be >= 0 and below horizon"):
        make(horizon=100.0, warmup=warmup)


def test_numpy_numbers_are_accepted():
    env = make(speed=np.float32(1.5), horizon=np.float64(60), warmup=np.int64(5))
    assert env.unwrapped.speed == 1.5 and env.unwrapped.horizon == 60.0


def test_masks_and_metrics_before_reset_say_so():
    env = make()
    with pytest.raises(RuntimeError, match=r"not started; call reset\(\)"):
        env.unwrapped.action_masks()
    with pytest.raises(RuntimeError, match=r"not started; call reset\(\)"):
        env.unwrapped.metrics()


def test_metrics_during_the_warm_up_say_when_they_start():
    """[warmup, now] is empty until the warm-up is over; after it the figures cover it."""
    env = make(map="lab", n_agents=3, horizon=700, warmup=150)
    obs, info = env.reset(seed=0)
    with pytest.raises(RuntimeError, match=r"warm-up runs to 150 s"):
        env.unwrapped.metrics()
    while env.unwrapped.sim.tick * env.unwrapped.seconds_per_tick <= 150:
        obs, _, _, _, info = env.step(int(info["action_mask"].argmax()))
    now = env.unwrapped.sim.tick * env.unwrapped.seconds_per_tick
    figures = env.unwrapped.metrics()
    assert 0 <= figures["agi"] <= figures["wi"] <= now


# ---- start -----------------------------------------------------------------------------


@pytest.mark.parametrize("ids", [[0, OFFICE_VERTICES], [-1, 3], [5, 10**6]])
def test_start_ids_out_of_range(ids):
    bad = next(v for v in ids if not 0 <= v < OFFICE_VERTICES)
    with pytest.raises(ValueError, match=rf"^start: vertex {bad} out of range") as err:
        make(n_agents=2, start=ids)
    assert f"0..{OFFICE_VERTICES - 1}" in str(err.value)


@pytest.mark.parametrize("ids", [[0], [0, 1, 2], []])
def test_start_wrong_number_of_ids(ids):
    with pytest.raises(ValueError, match=rf"^start lists {len(ids)} vertices for n_agents=2"):
        make(n_agents=2, start=ids)


@pytest.mark.parametrize("start", ["far", "Spread", "poses"])
def test_start_unknown_string(start):
    with pytest.raises(ValueError, match=r"^start="):
        make(start=start)


def test_start_not_ids():
    with pytest.raises(ValueError, match=r"^start must be"):
        make(n_agents=2, start=["a", "b"])


def test_bad_start_in_reset_options():
    env = make(n_agents=2)
    with pytest.raises(ValueError, match=r"^start: vertex 99 out of range"):
        env.reset(seed=0, options={"start": [0, 99]})


# ---- unknown and enumerated arguments -----------------------------------------------------


@pytest.mark.parametrize(
    "kwarg, suggestion",
    [
        ("n_agent", "n_agents"),
        ("horizn", "horizon"),
        ("observations", "observation"),
        ("speeds", "speed"),
        ("initial_pose", "initial_poses"),
    ],
)
def test_unknown_kwarg_did_you_mean(kwarg, suggestion):
    with pytest.raises(ValueError, match=rf"unknown argument '{kwarg}'") as err:
        make(**{kwarg: 1})
    message = str(err.value)
    assert f"did you mean '{suggestion}'" in message
    assert "n_agents" in message and "horizon" in message  # lists the arguments


def test_unknown_kwarg_without_close_match():
    with pytest.raises(ValueError, match=r"unknown argument 'colour'") as err:
        TopoPatrolEnv(colour="red")
    assert "did you mean" not in str(err.value)


@pytest.mark.filterwarnings("ignore:.*render_mode.*:UserWarning")  # gym.make warns first
@pytest.mark.parametrize(
    "name, value, choices",
    [
        ("observation", "globl", ("local", "global")),
        ("reward", "idle", ("idleness", "visit")),
        ("illegal_action", "skip", ("nearest", "raise")),
        ("render_mode", "rgb", ("rgb_array", "ansi")),
    ],
)
def test_bad_enumerated_values(name, value, choices):
    with pytest.raises(ValueError, match=rf"^{name}={value!r}: expected one of") as err:
        make(**{name: value})
    for choice in choices:
        assert choice in str(err.value)


# ---- actions -----------------------------------------------------------------------------


def test_illegal_action_raise_lists_legal_directions():
    env = make(n_agents=1, illegal_action="raise")
    _, info = env.reset(seed=0)
    mask = info["action_mask"]
    illegal = int(np.flatnonzero(~mask)[0])
    with pytest.raises(ValueError, match=rf"action {illegal} is not a legal direction") as err:
        env.step(illegal)
    legal = [int(k) for k in np.flatnonzero(mask)]
    assert str(legal) in str(err.value)
    # a legal action still works afterwards
    env.step(legal[0])


@pytest.mark.parametrize("illegal_action", ["nearest", "raise"])
@pytest.mark.parametrize("action", [-1, 8, 100])
def test_action_outside_discrete_space_raises(illegal_action, action):
    env = make(illegal_action=illegal_action).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match=rf"action {action} is not a legal direction"):
        env.step(action)


@pytest.mark.parametrize("action", [2.5, "N", None, [2]])
def test_action_that_is_not_an_integer_raises(action):
    env = make().unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"^action must be an integer direction index 0\.\.7"):
        env.step(action)


def test_numpy_integer_actions_are_accepted():
    env = make(n_agents=1).unwrapped
    _, info = env.reset(seed=0)
    legal = int(np.flatnonzero(info["action_mask"])[0])
    env.step(np.int64(legal))
    _, info = env.reset(seed=0)
    env.step(np.array(legal))


def test_initial_poses_must_be_a_path():
    with pytest.raises(ValueError, match=r"^initial_poses must be the path"):
        make(initial_poses=[[0.0, 0.0]])


def test_illegal_action_nearest_takes_nearest_legal():
    env = make(n_agents=1).unwrapped
    _, info = env.reset(seed=0)
    mask = info["action_mask"]
    illegal = int(np.flatnonzero(~mask)[0])
    expected = int(env.layout.nearest_legal[info["vertex"]][illegal])
    assert mask[expected]
    target = env.layout.slot_neighbor[info["vertex"]][expected]
    env.step(illegal)
    assert env.sim.destination[0] == target


# ---- patrolling_sim's initial poses ---------------------------------------------------------


def _poses(path: Path, key: str) -> list[tuple[float, float]]:
    for line in path.read_text().splitlines():
        m = re.match(rf"^\s*{re.escape(key)}\s*:\s*\[([^\]]*)\]", line)
        if m:
            values = [float(x) for x in m.group(1).split(",")]
            return list(zip(values[::2], values[1::2], strict=True))
    raise AssertionError(f"{key} not in {path}")


def test_poses_start_on_cumberland(cumberland, poses_file):
    env = make(map=cumberland, n_agents=4, start="poses:cumberland_4", initial_poses=poses_file)
    _, info = env.reset(seed=0)
    starts = list(env.unwrapped.sim.position)
    graph = env.unwrapped.layout.graph
    # nearest vertex in map-frame metres, computed here vertex by vertex
    metres = [graph.map.to_metres(v.col, v.row) for v in graph.vertices]
    expected = []
    for x, y in _poses(poses_file, "cumberland_4"):
        d = [float(np.hypot(vx - x, vy - y)) for vx, vy in metres]
        expected.append(int(np.argmin(d)))
        assert min(d) < 2.5, "every pose is close to a vertex of cumberland"
    assert starts == expected
    assert len(set(starts)) == 4
    assert info["vertex"] == starts[0]
    # poses do not depend on the seed
    env.reset(seed=123)
    assert list(env.unwrapped.sim.position) == expected


def test_poses_start_other_team_sizes(cumberland, poses_file):
    for key, n in (("cumberland_1", 1), ("cumberland_2", 2), ("cumberland_8", 8)):
        env = make(map=cumberland, n_agents=n, start=f"poses:{key}", initial_poses=poses_file)
        env.reset(seed=0)
        assert len(env.unwrapped.sim.position) == n


def _make_and_reset(**kwargs):
    env = make(**kwargs)  # poses may be checked at construction or at the first reset
    env.reset(seed=0)


def test_unknown_poses_key(cumberland, poses_file):
    with pytest.raises(ValueError, match=r"^start: no poses 'cumberland_44'") as err:
        _make_and_reset(
            map=cumberland, n_agents=4, start="poses:cumberland_44", initial_poses=poses_file
        )
    assert "did you mean 'cumberland_4'" in str(err.value)
    assert str(poses_file) in str(err.value)


def test_poses_count_differs_from_team(cumberland, poses_file):
    with pytest.raises(ValueError, match=r"'cumberland_4' has 4 poses for n_agents=3"):
        _make_and_reset(
            map=cumberland, n_agents=3, start="poses:cumberland_4", initial_poses=poses_file
        )


def test_poses_without_initial_poses_file(cumberland):
    with pytest.raises(ValueError, match=r"needs initial_poses="):
        _make_and_reset(map=cumberland, n_agents=4, start="poses:cumberland_4")


def test_poses_file_missing(cumberland, tmp_path):
    missing = tmp_path / "initial_poses.txt"
    with pytest.raises(ValueError, match=r"^initial_poses: .*no such file"):
        _make_and_reset(
            map=cumberland, n_agents=4, start="poses:cumberland_4", initial_poses=missing
        )


def test_poses_file_malformed(cumberland, tmp_path):
    path = tmp_path / "initial_poses.txt"
    path.write_text("cumberland_1: [2.3, 21.6, 4.0]\n")
    with pytest.raises(ValueError, match=r"odd number of coordinates"):
        _make_and_reset(map=cumberland, n_agents=1, start="poses:cumberland_1", initial_poses=path)


# ---- hardening: episode length, types, use before reset, long episodes ----------------------


def test_one_tick_or_less_per_episode_is_refused_naming_the_factors(tmp_path):
    """An episode must last at least one pixel step (it divided by zero below one)."""
    with pytest.raises(ValueError, match=r"^horizon=1e-12 s, speed=1 m/s and the map's") as err:
        make(horizon=1e-12)
    assert "at least one step" in str(err.value) and "0.05 m/px" in str(err.value)
    with pytest.raises(ValueError, match=r"^horizon=1800 s, speed=1e-300 m/s .*at least one"):
        make(speed=1e-300)
    graph = straight_graph([(10, 10), (20, 10)], [(0, 1)])
    huge = build_graph(
        [(10, 10), (20, 10)], [(0, 1, np.array([[10, 10], [20, 10]]))], MapInfo(100, 100, 1e300)
    )
    with pytest.raises(ValueError, match=r"resolution 1e\+300 m/px .*at least one step"):
        TopoPatrolEnv(map=huge, horizon=60)
    # exactly one step is an episode: a single decision, then truncation
    env = TopoPatrolEnv(map=graph, horizon=0.1)
    assert env.horizon_ticks == 1
    env.reset(seed=0)
    *_, truncated, info = env.step(int(env.action_masks().argmax()))
    assert truncated and info["metrics"]["agi"] == pytest.approx(0.05)


def test_more_than_1e10_ticks_per_episode_is_refused():
    graph = straight_graph([(10, 10), (20, 10)], [(0, 1)])  # 0.1 m/px
    assert TopoPatrolEnv(map=graph, horizon=1e9).horizon_ticks == 10**10  # the limit itself
    with pytest.raises(ValueError, match=r"^horizon=1e\+09 s, speed=2 m/s .* at most 1e\+10"):
        TopoPatrolEnv(map=graph, horizon=1e9, speed=2)
    with pytest.raises(ValueError, match=r"^horizon=1e\+300 s.* at most 1e\+10 per episode"):
        make(horizon=1e300)
    tiny = build_graph(
        [(10, 10), (20, 10)], [(0, 1, np.array([[10, 10], [20, 10]]))], MapInfo(100, 100, 1e-300)
    )
    with pytest.raises(ValueError, match=r"resolution 1e-300 m/px .* at most 1e\+10"):
        TopoPatrolEnv(map=tiny, horizon=60)


@pytest.mark.parametrize("render_mode", ["ansi", "rgb_array"])
def test_render_before_reset_says_so(render_mode):
    env = TopoPatrolEnv(render_mode=render_mode)
    with pytest.raises(RuntimeError, match=r"not started; call reset\(\)"):
        env.render()


def test_step_and_incremental_metrics_before_reset_say_so():
    env = TopoPatrolEnv()
    with pytest.raises(RuntimeError, match=r"^TopoPatrol-v0: the episode is not started; call"):
        env.step(0)
    with pytest.raises(RuntimeError, match=r"not started; call reset\(\)"):
        env.incremental_metrics()


def test_step_after_the_end_says_the_episode_is_over():
    graph = straight_graph([(10, 10), (20, 10)], [(0, 1)])
    env = TopoPatrolEnv(map=graph, horizon=0.1)
    env.reset(seed=0)
    env.step(int(env.action_masks().argmax()))
    with pytest.raises(RuntimeError, match=r"^TopoPatrol-v0: the episode is over; call reset"):
        env.step(int(env.action_masks().argmax()))


@pytest.mark.parametrize("options", [5, "start", [("start", "random")]])
def test_reset_options_must_be_a_dict(options):
    with pytest.raises(ValueError, match=r"^reset\(options=\.\.\.\) must be a dict or None"):
        make().reset(seed=0, options=options)


def test_reset_options_unknown_key_suggests():
    with pytest.raises(ValueError, match=r"^reset\(options=\.\.\.\): unknown key 'strat'") as err:
        make().reset(seed=0, options={"strat": "random"})
    assert "did you mean 'start'" in str(err.value)


@pytest.mark.parametrize("start", [[0.7, 1.2], [True, False], [0, 1.0], [np.float64(1), 2], 3])
def test_start_ids_must_be_integers(start):
    with pytest.raises(ValueError, match=r"^start must be .*a list of integer vertex ids"):
        make(n_agents=2, start=start)
    with pytest.raises(ValueError, match=r"^start must be .*a list of integer vertex ids"):
        make(n_agents=2).reset(seed=0, options={"start": start})


def test_start_ids_as_numpy_integers_are_accepted():
    env = make(n_agents=2, start=np.array([3, 5])).unwrapped
    env.reset(seed=0)
    assert env.sim.position == [3, 5]


@pytest.mark.parametrize("action", [True, False, np.bool_(True)])
def test_boolean_action_is_refused(action):
    env = make().unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"^action must be an integer direction index"):
        env.step(action)


@pytest.mark.parametrize("keep_log", [0, 1, "no", None])
def test_keep_log_must_be_a_bool(keep_log):
    with pytest.raises(ValueError, match=r"^keep_log must be True or False"):
        make(keep_log=keep_log)


def _drive(env, steps: int, seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        env.step(int(rng.choice(np.flatnonzero(env.action_masks()))))


@pytest.mark.slow
def test_without_a_log_an_episode_keeps_constant_memory():
    """keep_log=False keeps O(V) state: 20,000 more decisions leave the memory as it was
    (with the log they grow it by about a hundred bytes each), and the figures agree."""
    import tracemalloc

    grown = {}
    figures = {}
    for keep_log in (False, True):
        env = TopoPatrolEnv(map="lab", n_agents=3, horizon=1e6, warmup=30, keep_log=keep_log)
        env.reset(seed=4)
        _drive(env, 1_000, seed=1)
        tracemalloc.start()
        before = tracemalloc.get_traced_memory()[0]
        _drive(env, 20_000, seed=2)
        grown[keep_log] = tracemalloc.get_traced_memory()[0] - before
        tracemalloc.stop()
        figures[keep_log] = env.metrics()
        assert (len(env.sim.log) > 20_000) is keep_log
    assert grown[False] < 20_000  # bytes: no per-decision growth
    assert grown[True] > 20_000 * 50
    for name, value in figures[True].items():
        assert figures[False][name] == pytest.approx(value, rel=1e-9, abs=1e-9), name


def test_a_warm_up_that_rounds_to_the_horizon_is_refused():
    """warmup < horizon in seconds but the same tick: every episode's metrics would fail."""
    with pytest.raises(ValueError, match=r"^warmup must end at least one step \(0\.05 s\)"):
        make(map="lab", horizon=10, warmup=9.99999999999)
    env = make(map="lab", horizon=10, warmup=9.95).unwrapped  # one step before: fine
    assert (env.warmup_ticks, env.horizon_ticks) == (199, 200)


@pytest.mark.parametrize("seed", ["a", -1, 1.5, True, [3]])
def test_reset_seed_must_be_a_non_negative_integer(seed):
    """Gymnasium's own check raised its error type (or accepted a bool as seed 1)."""
    with pytest.raises(ValueError, match=r"^reset\(seed=\.\.\.\) must be None or an integer >= 0"):
        make().reset(seed=seed)


def test_reset_seed_as_a_numpy_integer_is_accepted():
    a, _ = make().reset(seed=np.int64(3))
    b, _ = make().reset(seed=3)
    assert all(np.array_equal(a[k], b[k]) for k in a)
