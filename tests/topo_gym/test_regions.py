"""observation="regions": per exit, what lies beyond it."""

from __future__ import annotations

import numpy as np
import pytest
from graphs import cycle_graph, four_vertex_line

from topo_gym.algorithms import distinct_neighbours
from topo_gym.env import TopoPatrolEnv
from topo_gym.layout import N_SLOTS
from topo_gym.regions import OUTSIDE, region_fields, region_of, region_tables

E, S, W = 2, 4, 6
X = OUTSIDE


def test_regions_of_a_line():
    # 0 -10- 1 -20- 2 -5- 3: from 1, vertex 0 lies west, 2 and 3 east
    env = TopoPatrolEnv(map=four_vertex_line())
    table = region_of(env.layout)
    assert table.tolist() == [[X, E, E, E], [W, X, E, E], [W, W, X, E], [W, W, W, X]]
    assert not table.flags.writeable


def test_regions_of_a_cycle_break_ties_to_the_lowest_slot():
    # the 5-cycle 0 -20- 1 -30- 2 -30- 3 -50- 4 -30- 0 (px); from 0, east leads to 1, south
    # to 4; vertex 3 is 80 px either way, so it goes to the lower slot, east (2 < 4)
    env = TopoPatrolEnv(map=cycle_graph())
    lay = env.layout
    row = region_of(lay)[0]
    east = int(np.flatnonzero(lay.neighbor_array[0] == 1)[0])
    south = int(np.flatnonzero(lay.neighbor_array[0] == 4)[0])
    assert (east, south) == (E, S)
    assert row.tolist() == [X, E, E, E, S]
    # from 2 (neighbours 1 west, 3 south): 0 is 50 px by 1 and 80 px by 3; 4 is 80 px by 3,
    # 80 px by 1 too: the tie goes to the lower slot
    row2 = region_of(lay)[2]
    slot_to = {int(u): k for k, u in enumerate(lay.neighbor_array[2]) if u >= 0}
    lower = min(slot_to[1], slot_to[3])
    assert row2.tolist() == [slot_to[1], slot_to[1], X, slot_to[3], lower]


def test_the_fields_by_hand():
    env = TopoPatrolEnv(map=four_vertex_line())
    tables = region_tables(env.layout)
    idleness = np.array([4.0, 9.0, 1.0, 3.0])
    # at 1: west {0}, east {2, 3}; two other agents bound for 3 and for 1 itself
    got = region_fields(tables, 1, idleness, [3, 1], team=1 / 3, bound=3.5)
    want_mean = np.zeros(N_SLOTS)
    want_mean[W], want_mean[E] = 3.5, 2.0  # 4 clipped at the bound; (1 + 3) / 2
    want_max = np.zeros(N_SLOTS)
    want_max[W], want_max[E] = 3.5, 3.0
    np.testing.assert_allclose(got["region_idleness"], want_mean)
    np.testing.assert_allclose(got["region_max"], want_max)
    share = np.zeros(N_SLOTS)
    share[W], share[E] = 0.25, 0.5
    np.testing.assert_allclose(got["region_share"], share)
    agents = np.zeros(N_SLOTS)
    agents[E] = 1 / 3  # the agent bound for 1 stands in no region
    np.testing.assert_allclose(got["region_agents"], agents)
    for field in got.values():
        assert field.dtype == np.float32 and field.shape == (N_SLOTS,)


def test_the_env_reads_the_simulator():
    env = TopoPatrolEnv(map="office", n_agents=3, observation="regions")
    obs, info = env.reset(seed=4)
    tables = region_tables(env.layout)
    k = 1.0 / env.layout.total_weight
    for _ in range(40):
        agent, v = info["agent"], info["vertex"]
        others = [d for j, d in enumerate(env.sim.destination) if j != agent]
        want = region_fields(tables, v, env.sim.idleness_all() * k, others, 1 / 3, 100.0)
        for name, value in want.items():
            np.testing.assert_array_equal(obs[name], value)
        # regions lie beyond edges, and every neighbour's cheapest edge has one
        assert (obs["edge"][obs["region_share"] > 0] == 1).all()
        cheapest = [k for _, k, _ in distinct_neighbours(env.layout)[v]]
        assert (obs["region_share"][cheapest] > 0).all()
        assert env.observation_space.contains(obs)
        obs, _, _, _, info = env.step(int(np.flatnonzero(info["action_mask"])[-1]))


@pytest.mark.parametrize("start", [[0], [1], [3]])
def test_every_other_vertex_is_in_one_region(start):
    env = TopoPatrolEnv(map=four_vertex_line(), start=start, observation="regions")
    obs, _ = env.reset(seed=0)
    assert obs["region_share"].sum() == pytest.approx(0.75)
