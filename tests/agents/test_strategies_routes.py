"""Route strategies (CGG, MSP, TSP), the tour solver and DTAG on known cases.

Hand-drawn graphs use resolution 0.1 m/px and speed 1 m/s, so one pixel step
is 0.1 s and every expected time below is exact.
"""

from __future__ import annotations

import warnings
from collections import deque

import numpy as np
import pytest
from conftest import ANCHORS_DIR, anchor_graph, needs_anchors
from graphs import cycle_graph, polygon_graph, route
from graphs import four_vertex_line as line_graph
from hypothesis import given, settings
from hypothesis import strategies as st

from agents import make_policy, run_episode
from agents.strategies.cgg import cyclic_route
from agents.strategies.dtag import DynamicTaskAssignment
from agents.strategies.msp import load_msp_route, partition, vertex_loads
from agents.strategies.routes import Cyclic, MultilevelSubgraph, SharedTour
from agents.strategies.tsp import optimal_tour_length, solve_tour, tour_cost, tsp_tour
from extraction.graph import MapInfo, build_graph
from topo_gym.algorithms import all_pairs, check_closed_walk, walk_length
from topo_gym.env import TopoPatrolEnv
from topo_gym.layout import Layout

ANCHORS = ANCHORS_DIR
GRID = anchor_graph("grid")
EXAMPLE = anchor_graph("example")
CUMBERLAND = anchor_graph("cumberland")
ONE_R5 = anchor_graph("1r5")


# ---- hand-drawn graphs ----------------------------------------------------------------
def even_cycle_graph():
    """8-cycle of 10 px edges around a square: one lap = 8 s."""
    pts = [(10, 10), (20, 10), (30, 10), (30, 20), (30, 30), (20, 30), (10, 30), (10, 20)]
    return polygon_graph(pts)


def dtag_graph(with_d: bool = False):
    """Vertex 0 at (30, 50); A = 1 straight east (40 px, 4 m away); B = 2 reached by a
    50 px detour but only 1 m away; C = 3 40 px east of A.

    At t = 0 (A, B, C never visited: 100 s each), from vertex 0:
    U(A) = 100 - 0.75*40 - 5*4 = 50, U(B) = 100 - 0.75*50 - 5*1 = 57.5,
    U(C) = 100 - 0.75*80 - 5*8 = 0.  B wins only thanks to the euclidean term.
    ``with_d`` adds D = 4, 10 px north of vertex 0.
    """
    p = [(30, 50), (70, 50), (30, 60), (110, 50)]
    edges = [
        (0, 1, route(p[0], p[1])),
        (0, 2, route(p[0], (10, 50), (10, 60), p[2])),
        (1, 3, route(p[1], p[3])),
    ]
    if with_d:
        p.append((30, 40))
        edges.append((0, 4, route(p[0], p[4])))
    return build_graph(p, edges, MapInfo(130, 80, 0.1))


def make_env(graph, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return TopoPatrolEnv(map=graph, **kw)


ROUTE_POLICIES = [
    ("CGG", {}),
    ("CGG", {"route": "tsp"}),
    ("TSP", {}),
    ("TSP", {"join": "spaced"}),
    ("MSP", {}),
]


def _ids(p):
    return p[0] + "".join(f"-{v}" for v in p[1].values())


# ---- known results ---------------------------------------------------------------------
@pytest.mark.parametrize("policy", ROUTE_POLICIES, ids=_ids)
def test_one_agent_on_a_cycle_has_wi_equal_to_the_lap_time(policy):
    env = make_env(cycle_graph(), n_agents=1, horizon=200.0, warmup=20.0)
    for seed in (0, 1, 2):
        metrics = run_episode(env, make_policy(policy[0], **policy[1]), seed)
        assert metrics["wi"] == pytest.approx(16.0, abs=1e-9)
        assert metrics["max_interval"] == pytest.approx(16.0, abs=1e-9)


@pytest.mark.parametrize("policy", ROUTE_POLICIES, ids=_ids)
def test_one_agent_on_a_line_has_wi_twice_its_length(policy):
    env = make_env(line_graph(), n_agents=1, horizon=100.0, warmup=10.0)
    for seed in (0, 1, 2):
        metrics = run_episode(env, make_policy(policy[0], **policy[1]), seed)
        assert metrics["wi"] == pytest.approx(7.0, abs=1e-9)


def test_cgg_route_shapes_circuit_and_out_and_back():
    cyc = Layout(cycle_graph())
    r = cyclic_route(cyc)
    assert len(r) == 5 and sorted(r) == list(range(5))  # the Hamiltonian circuit
    line = Layout(line_graph())
    r = cyclic_route(line)
    assert r in ([0, 1, 2, 3, 2, 1], [3, 2, 1, 0, 1, 2])  # the path out and back
    assert walk_length(line, r) == 70


def test_shared_tour_spacing_in_time():
    """Two robots two vertices apart on an 8 s cycle of equal edges.

    Joining where they stand, the gaps are 2 s and 6 s (WI 6 s); joining spaced,
    robot 1 walks back to the phase half a lap behind robot 0 (WI 4 s).
    """
    graph = even_cycle_graph()
    env = make_env(graph, n_agents=2, start=[0, 2], horizon=100.0, warmup=20.0)
    stand = run_episode(env, SharedTour(), 0)
    spaced = run_episode(env, SharedTour(join="spaced"), 0)
    assert stand["wi"] == pytest.approx(6.0, abs=1e-9)
    assert spaced["wi"] == pytest.approx(4.0, abs=1e-9)


@needs_anchors
@pytest.mark.parametrize("cls", [Cyclic, SharedTour, MultilevelSubgraph])
def test_route_followers_join_where_they_stand(cls):
    env = make_env(str(GRID), n_agents=4, start="random")
    env.reset(seed=3)
    pol = cls()
    pol.reset(env, 3)
    sim = env.unwrapped.sim
    for a in range(4):
        route = pol.routes[a]
        check_closed_walk(env.unwrapped.layout, route)
        s = sim.position[a]
        if s in route:
            assert route[pol.index[a]] == s and not pol.approach[a]
        else:  # goes by the shortest path to the nearest route vertex
            D, _ = all_pairs(env.unwrapped.layout)
            target = route[pol.index[a]]
            assert pol.approach[a][-1] == target
            assert D[s, target] == D[s, route].min()


@needs_anchors
def test_cgg_dfs_is_seeded_and_deterministic():
    for path in (GRID, EXAMPLE, CUMBERLAND, ONE_R5):
        routes = {}
        for seed in (0, 1, 2):
            a = cyclic_route(Layout(make_env(str(path)).unwrapped.layout.graph), seed=seed)
            b = cyclic_route(Layout(make_env(str(path)).unwrapped.layout.graph), seed=seed)
            assert a == b  # fresh layouts (no cache): same seed, same route
            layout = Layout(make_env(str(path)).unwrapped.layout.graph)
            check_closed_walk(layout, a)
            assert set(a) == set(range(layout.n_vertices))
            routes[seed] = tuple(a)
        if path == EXAMPLE:
            assert len(set(routes.values())) > 1  # the seed matters
    # the grid has a Hamiltonian path but (25 vertices, bipartite) no circuit: out and back
    r = cyclic_route(Layout(make_env(str(GRID)).unwrapped.layout.graph))
    assert len(r) == 2 * 25 - 2
    # and the same episode twice gives the same visits
    env = make_env(str(GRID), n_agents=3, horizon=300.0)
    logs = []
    for _ in range(2):
        run_episode(env, Cyclic(route_seed=5), 7)
        logs.append(list(env.unwrapped.sim.log))
    assert logs[0] == logs[1]


# ---- tours -------------------------------------------------------------------------------
@st.composite
def metric_closures(draw, max_n=9):
    n = draw(st.integers(3, max_n))
    w = np.full((n, n), np.inf)
    np.fill_diagonal(w, 0.0)
    for v in range(1, n):  # a random spanning tree, then extra edges
        u = draw(st.integers(0, v - 1))
        w[u, v] = w[v, u] = draw(st.integers(1, 100))
    for _ in range(draw(st.integers(0, n))):
        u, v = draw(st.integers(0, n - 1)), draw(st.integers(0, n - 1))
        if u != v:
            w[u, v] = w[v, u] = min(w[u, v], draw(st.integers(1, 100)))
    for k in range(n):
        w = np.minimum(w, w[:, k : k + 1] + w[k : k + 1, :])
    return w


@settings(max_examples=40, deadline=None, derandomize=True)
@given(metric_closures())
def test_tsp_heuristic_matches_held_karp_on_small_graphs(dist):
    tour = solve_tour(dist, seed=0)
    assert sorted(tour) == list(range(len(dist)))
    assert tour_cost(tour, dist) == pytest.approx(optimal_tour_length(dist), abs=1e-9)


@needs_anchors
def test_tsp_tour_walk_is_a_closed_walk_through_every_vertex():
    for path in (GRID, EXAMPLE, ONE_R5):
        layout = make_env(str(path)).unwrapped.layout
        tour = tsp_tour(layout, seed=0)
        check_closed_walk(layout, list(tour.walk))
        assert sorted(tour.order) == list(range(layout.n_vertices))
        assert set(tour.walk) == set(range(layout.n_vertices))
        D, _ = all_pairs(layout)
        assert tour.length_px == walk_length(layout, tour.walk) == tour_cost(tour.order, D)
        assert tsp_tour(layout, seed=0) == tour  # deterministic (and cached)
    grid = make_env(str(GRID)).unwrapped.layout
    assert tsp_tour(grid).length_px == 26 * 76  # 25 vertices, odd: one repeat (optimal)
    r5 = make_env(str(ONE_R5)).unwrapped.layout
    assert tsp_tour(r5).length_px == optimal_tour_length(all_pairs(r5)[0]) == 2 * r5.total_weight


# ---- MSP -------------------------------------------------------------------------------
@needs_anchors
@pytest.mark.parametrize("map_name", ["office", "grid"])
def test_msp_partitions_are_connected_and_cover(map_name):
    layout = make_env(str(GRID) if map_name == "grid" else map_name).unwrapped.layout
    loads = vertex_loads(layout)
    for k in range(1, 9):
        parts = partition(layout, k)
        assert len(parts) == k
        flat = sorted(v for p in parts for v in p)
        assert flat == list(range(layout.n_vertices))  # cover, disjoint
        nx_graph = layout.graph.to_networkx()
        import networkx as nx

        for p in parts:
            assert nx.is_connected(nx_graph.subgraph(p))
        part_loads = [loads[p].sum() for p in parts]
        assert max(part_loads) <= 1.5 * sum(part_loads) / k  # measured <= 1.31
        assert partition(layout, k) == parts  # deterministic


@needs_anchors
def test_msp_each_robot_patrols_its_own_part():
    env = make_env("office", n_agents=4, horizon=600.0)
    pol = MultilevelSubgraph()
    run_episode(env, pol, 0)
    assert sorted(pol.assignment) == [0, 1, 2, 3]
    for a in range(4):
        part = pol.parts[pol.assignment[a]]
        assert set(pol.routes[a]) == set(part)  # routes stay inside their part


@needs_anchors
def test_msp_route_files_grid_and_1r5_load():
    grid = make_env(str(GRID)).unwrapped.layout
    files = sorted((ANCHORS / "MSP" / "grid").glob("grid_*_*"))
    assert len(files) == 45
    teams = {}
    for f in files:
        route = load_msp_route(f, grid)
        check_closed_walk(grid, route)
        k = int(f.name.split("_")[1])
        teams.setdefault(k, set()).update(route)
    assert all(cover == set(range(25)) for cover in teams.values())  # every team covers
    r5 = make_env(str(ONE_R5)).unwrapped.layout
    for f in sorted((ANCHORS / "MSP").glob("1r-5-map_*")):
        check_closed_walk(r5, load_msp_route(f, r5))
    # the policy reads them (robot i -> file i)
    env = make_env(str(GRID), n_agents=2, horizon=600.0)
    pol = MultilevelSubgraph(route_dir=ANCHORS / "MSP" / "grid")
    metrics = run_episode(env, pol, 0)
    assert pol.routes[0] == load_msp_route(ANCHORS / "MSP" / "grid" / "grid_2_0", grid)
    assert metrics["cycles"] > 0


@needs_anchors
@pytest.mark.parametrize("name", ["example", "cumberland"])
def test_msp_route_files_of_example_and_cumberland_are_refused(name):
    layout = make_env(str(anchor_graph(name))).unwrapped.layout
    files = sorted((ANCHORS / "MSP" / name).glob(f"{name}_*_*"))
    assert files
    problems = ("length header", "out of range", "not neighbours", "does not return")
    for f in files:
        with pytest.raises(ValueError) as err:
            load_msp_route(f, layout)
        assert str(f) in str(err.value)
        assert any(p in str(err.value) for p in problems)
    env = make_env(str(anchor_graph(name)), n_agents=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=f"{name}_2_0"):
        MultilevelSubgraph(route_dir=ANCHORS / "MSP" / name).reset(env, 0)


def test_msp_route_file_problems_are_named(tmp_path):
    layout = Layout(line_graph())  # 0-1-2-3
    cases = {
        "header": ("5 0 1 2 1 0 1", "length header says 5 vertices but 6 follow"),
        "token": ("3 0 x 0", "'x' is not an integer"),
        "range": ("3 0 4 0", "vertex 4 out of range"),
        "hop": ("3 0 2 0", "vertices 0 and 2 (positions 1, 2) are not neighbours"),
        "open": ("3 0 1 2", "does not return to its start"),
        "short": ("1 0", "at least 2 vertices"),
        "empty": ("", "empty"),
    }
    for name, (text, message) in cases.items():
        f = tmp_path / name
        f.write_text(text)
        with pytest.raises(ValueError, match="MSP route file .*" + name) as err:
            load_msp_route(f, layout)
        assert message in str(err.value)
    good = tmp_path / "good"
    good.write_text("5\n0 1 2 1 0\n")
    assert load_msp_route(good, layout) == [0, 1, 2, 1]
    with pytest.raises(ValueError, match="no such file"):
        load_msp_route(tmp_path / "missing", layout)
    env = make_env(line_graph(), n_agents=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"line_2_0: no such file"):
        MultilevelSubgraph(route_dir=tmp_path, route_name="line").reset(env, 0)


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="route="):
        Cyclic(route="hamilton")
    with pytest.raises(ValueError, match="join="):
        SharedTour(join="even")
    with pytest.raises(ValueError, match="unknown parameters"):
        MultilevelSubgraph(teams=3)
    with pytest.raises(ValueError, match="no such directory"):
        MultilevelSubgraph(route_dir="/nonexistent/MSP")


# ---- DTAG ------------------------------------------------------------------------------
def test_dtag_utility_on_a_hand_made_graph():
    env = make_env(dtag_graph(), n_agents=1, start=[0], horizon=60.0)
    obs, info = env.reset(seed=0)
    pol = DynamicTaskAssignment()
    pol.reset(env, 0)
    idl = pol.idleness_table(0)
    assert idl.tolist() == [0.0, 100.0, 100.0, 100.0]  # start vertex visited at t = 0
    u = pol.utilities(0, 0)
    assert u[0] == -np.inf
    assert u[1:] == pytest.approx([50.0, 57.5, 0.0], abs=1e-9)
    slot = pol.act(obs, info)
    assert env.unwrapped.layout.slot_neighbor[0][slot] == 2  # B: the euclidean term decides
    assert pol.goal[0] == 2
    # from B (t = 5 s): U(A) = 105 - 0.75*90 - 5*4 (A is 4 m from the robot's start,
    # vertex 0) beats C (105 - 0.75*130 - 5*8) and vertex 0 (5 - 0.75*50), and the robot
    # goes there through vertex 0 without choosing again on the way
    obs, _, _, _, info = env.step(slot)
    assert info["vertex"] == 2 and info["time"] == pytest.approx(5.0)
    u = pol.utilities(0, 2)
    assert u[1:] == pytest.approx([105 - 67.5 - 5 * 4.0, -np.inf, 105 - 97.5 - 5 * 8.0])
    assert u[0] == pytest.approx(5 - 37.5)
    visited, goals = [], []
    for _ in range(2):
        slot = pol.act(obs, info)
        goals.append(pol.goal[0])
        obs, _, _, _, info = env.step(slot)
        visited.append(info["vertex"])
    assert goals == [1, 1] and visited == [0, 1]  # vertex 0 is on the way to A: same goal
    assert info["time"] == pytest.approx(14.0)
    assert pol.idleness_table(0)[3] == pytest.approx(114.0)  # C never visited: 100 s + 14 s


def test_dtag_distance_term_is_from_the_robot_start():
    """patrolling_sim's distance_from_origin: at vertex 1 (t = 5 s), having started at 0,
    U(2) = 105 - 0.75*100 - 5*10 = -20 and U(3) = 105 - 0.75*100 - 5*1 = 25 (3 is 1 m
    from the start, 10 m from here): the robot heads back towards its start, to 3."""
    p = [(0, 0), (100, 0), (200, 0), (0, 20)]
    edges = [
        (0, 1, route(p[0], p[1])),
        (1, 2, route(p[1], p[2])),
        (1, 3, route(p[1], (80, 20), p[3])),
    ]
    graph = build_graph(p, edges, MapInfo(220, 40, 0.05))
    env = make_env(graph, n_agents=1, start=[0], horizon=30.0)
    obs, info = env.reset(seed=0)
    pol = DynamicTaskAssignment()
    pol.reset(env, 0)
    obs, _, _, _, info = env.step(pol.act(obs, info))
    assert info["vertex"] == 1 and info["time"] == pytest.approx(5.0)
    u = pol.utilities(0, 1)
    assert u[2] == pytest.approx(105 - 75 - 5 * 10.0) and u[3] == pytest.approx(105 - 75 - 5 * 1.0)
    assert env.unwrapped.layout.slot_neighbor[1][pol.act(obs, info)] == 3


def test_dtag_avoids_announced_goals_and_recomputes_on_conflict():
    """Robot 0 at vertex 0 takes B (as above; D, a start vertex, reads 0 s). Robot 1 at D
    would take B too: U(B) = 100 - 0.75*60 - 5*2 = 45 > U(A) = 100 - 0.75*50 - 5*sqrt(17)
    = 41.88; with B announced (idleness 0 for it) it takes A."""
    env = make_env(dtag_graph(with_d=True), n_agents=2, start=[0, 4], horizon=60.0)
    obs, info = env.reset(seed=0)
    pol = DynamicTaskAssignment()
    pol.reset(env, 0)
    assert info["agent"] == 0
    u1 = pol.utilities(1, 4)
    assert u1[2] == pytest.approx(45.0) and u1[1] == pytest.approx(62.5 - 5 * np.sqrt(17.0))
    obs, _, _, _, info = env.step(pol.act(obs, info))  # robot 0 announces B
    assert pol.goal[0] == 2 and info["agent"] == 1 and info["time"] == 0.0
    assert pol.idleness_table(1)[2] == 0.0  # announced by robot 0: idleness 0 for robot 1
    assert pol.idleness_table(0)[2] == 100.0  # but not for robot 0 itself
    env.step(pol.act(obs, info))
    assert pol.goal[1] == 1  # A, not B
    assert pol.plan[1] == deque([1])  # the rest of the shortest path D -> 0 -> A
    # conflict: another robot announces robot 1's goal -> robot 1 recomputes
    pol.goal[0] = 1
    pol.act(obs, {"agent": 1, "vertex": 0})
    assert pol.goal[1] != 1


def test_dtag_falls_back_to_the_best_neighbour():
    # two-vertex graph: the only candidate is announced by the other robot
    two = build_graph([(5, 5), (25, 5)], [(0, 1, route((5, 5), (25, 5)))], MapInfo(30, 10, 0.1))
    env = make_env(two, n_agents=2, start=[0, 1], horizon=30.0)
    env.reset(seed=0)
    pol = DynamicTaskAssignment()
    pol.reset(env, 0)
    pol.goal[1] = 1
    assert pol.choose_goal(0, 0) == 1 and pol.n_fallbacks == 1
    metrics = run_episode(env, pol, 0)
    assert metrics["wi"] > 0


@needs_anchors
def test_dtag_is_seeded_and_patrols_every_vertex():
    env = make_env(str(EXAMPLE), n_agents=3, horizon=900.0)
    a = run_episode(env, DynamicTaskAssignment(), 4)
    log_a = list(env.unwrapped.sim.log)
    b = run_episode(env, DynamicTaskAssignment(), 4)
    assert a == b and log_a == list(env.unwrapped.sim.log)
    assert a["cycles"] >= 1  # every vertex visited at least twice


@needs_anchors
def test_registry_builds_the_route_strategies():
    for name, cls in (("CGG", Cyclic), ("MSP", MultilevelSubgraph), ("TSP", SharedTour)):
        assert isinstance(make_policy(name), cls)
    assert isinstance(make_policy("DTAG"), DynamicTaskAssignment)
    assert make_policy("DTAG").communicates and not make_policy("CGG").communicates


@needs_anchors
def test_msp_extreme_team_sizes():
    # one robot per vertex: one-vertex parts step out to their cheapest neighbour and back
    env = make_env(line_graph(), n_agents=4, horizon=30.0)
    pol = MultilevelSubgraph()
    metrics = run_episode(env, pol, 0)
    assert [len(p) for p in pol.parts] == [1, 1, 1, 1]
    assert all(len(r) == 2 for r in pol.routes)
    # 0 <-> 1 and 2 <-> 3 (cheapest neighbours), two robots each in opposite phase: the
    # 10 px edge makes every visit of 0 and 1 1 s apart; nobody crosses the 20 px edge
    assert metrics["wi"] == pytest.approx(1.0)
    # more than 8 robots: greedy assignment of parts
    env = make_env("office", n_agents=10, horizon=300.0)
    pol = MultilevelSubgraph()
    run_episode(env, pol, 0)
    assert sorted(pol.assignment) == list(range(10))
