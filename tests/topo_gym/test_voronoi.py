"""observation="voronoi": per exit, the part of its region the agent reaches first."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from graphs import four_vertex_line, route

from extraction.graph import MapInfo, build_graph
from topo_gym.env import TopoPatrolEnv
from topo_gym.layout import N_SLOTS
from topo_gym.regions import region_fields, region_tables
from topo_gym.teammates import distance_matrix
from topo_gym.voronoi import FIELDS, Voronoi, cell_of, voronoi_fields

E, W = 2, 6


def line_costs():
    # 0 -10- 1 -20- 2 -5- 3 (px)
    return distance_matrix(TopoPatrolEnv(map=four_vertex_line()).layout)


def test_the_cell_by_hand():
    D = line_costs()
    # agent 0 decides at 1; agent 1 heads for 3, there in 4 ticks: it reaches 2 at
    # 4 + 5 = 9 (agent 0: 20) and 3 at 4 (agent 0: 25); 0 and 1 stay agent 0's
    sim = SimpleNamespace(destination=[1, 3], arrival=[100, 104], tick=100)
    assert cell_of(D, 0, 1, sim).tolist() == [True, True, False, False]
    # heading for 3 but 30 ticks away: 3 at 30, 2 at 35; agent 0 needs 25 and 20
    sim = SimpleNamespace(destination=[1, 3], arrival=[100, 130], tick=100)
    assert cell_of(D, 0, 1, sim).tolist() == [True, True, True, True]
    # agent 1 decides at 2 (where it stands overrides its entry); agent 0 stands at 0
    # (arrived at 90): it reaches 1 at 10, agent 1 at 20
    sim = SimpleNamespace(destination=[0, 3], arrival=[90, 77], tick=100)
    assert cell_of(D, 1, 2, sim).tolist() == [False, False, True, True]


def test_ties_go_to_the_lowest_index():
    D = line_costs()
    sim = SimpleNamespace(destination=[1, 1], arrival=[100, 100], tick=100)
    assert cell_of(D, 0, 1, sim).all()
    assert not cell_of(D, 1, 1, sim).any()


def test_the_fields_by_hand():
    tables = region_tables(TopoPatrolEnv(map=four_vertex_line()).layout)
    idleness = np.array([4.0, 9.0, 1.0, 3.0])
    mine = np.array([True, True, False, True])
    got = voronoi_fields(tables, 1, idleness, mine, bound=3.5)  # at 1: W {0}, E {2, 3}
    want = {name: np.zeros(N_SLOTS) for name in got}
    want["voronoi_idleness"][W], want["voronoi_idleness"][E] = 3.5, 1.5  # (0 + 3) / 2
    want["voronoi_max"][W], want["voronoi_max"][E] = 3.5, 3.0
    want["voronoi_share"][W], want["voronoi_share"][E] = 1.0, 0.5
    for name, value in got.items():
        np.testing.assert_allclose(value, want[name])
        assert value.dtype == np.float32


@pytest.mark.parametrize("n_agents", [1, 3, 4])
def test_the_env_reads_the_simulator(n_agents):
    env = TopoPatrolEnv(map="office", n_agents=n_agents, observation="voronoi")
    assert set(FIELDS) <= set(env.observation_space.spaces)
    obs, info = env.reset(seed=5)
    tables = region_tables(env.layout)
    D = distance_matrix(env.layout)
    k = 1.0 / env.layout.total_weight
    for _ in range(60):  # the compiled pass against the numpy statement of the rules
        agent, v = info["agent"], info["vertex"]
        idleness = env.sim.idleness_all() * k
        want = voronoi_fields(tables, v, idleness, cell_of(D, agent, v, env.sim), 100.0)
        others = [d for j, d in enumerate(env.sim.destination) if j != agent]
        want.update(region_fields(tables, v, idleness, others, 1 / n_agents, 100.0))
        assert set(want) == set(FIELDS)
        for name, value in want.items():
            np.testing.assert_allclose(obs[name], value, rtol=1e-6, atol=1e-7)
            assert obs[name].dtype == np.float32 and obs[name].shape == (N_SLOTS,)
        if n_agents == 1:  # a team of one holds every vertex
            np.testing.assert_array_equal(obs["voronoi_idleness"], obs["region_idleness"])
            np.testing.assert_array_equal(obs["voronoi_share"], obs["region_share"] > 0)
        assert (obs["voronoi_share"] <= (obs["region_share"] > 0)).all()
        assert env.observation_space.contains(obs)
        obs, _, _, _, info = env.step(int(np.flatnonzero(info["action_mask"])[-1]))


@pytest.mark.parametrize(
    "destination, arrival, agent, v",
    [([1, 3], [100, 104], 0, 1), ([1, 1], [100, 100], 0, 1), ([1, 1], [100, 100], 1, 1),
     ([0, 3, 2], [90, 77, 120], 1, 2), ([2, 2, 2], [100, 100, 100], 2, 2)],
)  # fmt: skip
def test_the_compiled_pass_breaks_ties_as_the_rules(destination, arrival, agent, v):
    layout = TopoPatrolEnv(map=four_vertex_line()).layout
    idleness = np.array([40.0, 90.0, 10.0, 30.0])
    sim = SimpleNamespace(
        destination=destination, arrival=arrival, tick=100, idleness_all=lambda x=idleness: x
    )
    got = Voronoi(layout, bound=3.5).read(sim, agent, v, k=0.1)
    tables, D = region_tables(layout), distance_matrix(layout)
    want = voronoi_fields(tables, v, idleness * 0.1, cell_of(D, agent, v, sim), 3.5)
    others = [d for j, d in enumerate(destination) if j != agent]
    want.update(region_fields(tables, v, idleness * 0.1, others, 1 / len(destination), 3.5))
    for name, value in want.items():
        np.testing.assert_allclose(got[name], value, rtol=1e-6)


def parallel_edges_graph():
    """0 - 1 twice (east, 30 px, and a 50 px detour leaving north-east: its region is
    empty), 1 - 2 - 3 - 0 round a square, and a dead end 2 - 4."""
    p = [(10, 10), (40, 10), (40, 40), (10, 40), (60, 40)]
    detour = route(p[0], (20, 0), (50, 0), p[1])  # 50 px against 30
    edges = [(0, 1, route(p[0], p[1])), (0, 1, detour)]
    edges += [(a, b, route(p[a], p[b])) for a, b in ((1, 2), (2, 3), (3, 0), (2, 4))]
    return build_graph(p, edges, MapInfo(80, 80, 0.1))


@pytest.mark.parametrize("graph", ["office", "parallel"])
def test_the_compiled_pass_agrees_with_the_rules_on_random_teams(graph):
    source = parallel_edges_graph() if graph == "parallel" else graph
    layout = TopoPatrolEnv(map=source).layout
    tables, D = region_tables(layout), distance_matrix(layout)
    n = layout.n_vertices
    fields = Voronoi(layout, bound=0.5)
    rng = np.random.default_rng(7)
    ties = 0
    for _ in range(300):
        team = int(rng.integers(1, 6))
        agent, v = int(rng.integers(team)), int(rng.integers(n))
        destination = rng.integers(n, size=team).tolist()
        if rng.random() < 0.3:  # teammates on the agent's vertex: ties
            destination = [v] * team
        arrival = (100 + rng.integers(-20, 40, size=team) * (rng.random() < 0.7)).tolist()
        idleness = rng.random(n) * 2.0
        sim = SimpleNamespace(
            destination=destination, arrival=arrival, tick=100, idleness_all=lambda x=idleness: x
        )
        got = fields.read(sim, agent, v, k=0.5)
        mine = cell_of(D, agent, v, sim)
        want = voronoi_fields(tables, v, idleness * 0.5, mine, 0.5)
        others = destination[:agent] + destination[agent + 1 :]
        want.update(region_fields(tables, v, idleness * 0.5, others, 1 / team, 0.5))
        for name, value in want.items():
            np.testing.assert_allclose(got[name], value, rtol=1e-6, atol=1e-7)
        ties += team > 1 and destination == [v] * team
    assert ties > 20
