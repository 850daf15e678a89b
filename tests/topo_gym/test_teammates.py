"""observation="teammates": how soon a teammate could reach each neighbour."""

from __future__ import annotations

import pytest
from graphs import four_vertex_line

from topo_gym.env import TopoPatrolEnv
from topo_gym.layout import N_SLOTS
from topo_gym.teammates import distance_matrix

E, W = 2, 6  # the line's slots


def test_the_field_by_hand_on_a_line():
    # 0 -10- 1 -20- 2 -5- 3 (px): agent 0 starts at 1, agent 1 at 3; whichever decides
    # first, the other's soonest arrival at each neighbour is worked out by hand
    env = TopoPatrolEnv(map=four_vertex_line(), n_agents=2, start=[1, 3], observation="teammates")
    obs, info = env.reset(seed=0)
    k = 1.0 / env.layout.total_weight  # ticks -> idleness_scale units (35 px of edges)
    agent = info["agent"]
    # at 1, the teammate at 3: 3 -> 0 is 35 px, 3 -> 2 is 5 px; at 3 (one edge, west to
    # 2), the teammate at 1: 1 -> 2 is 20 px
    expected = {W: 35 * k, E: 5 * k} if agent == 0 else {W: 20 * k}
    field = obs["teammate_time"]
    for slot in range(N_SLOTS):
        assert field[slot] == pytest.approx(expected.get(slot, 1.0))
    # the deciding agent leaves; the other decides while its teammate is on its way
    obs, _, _, _, info = env.step(W if agent == 1 else E)
    other = info["agent"]
    assert other != agent
    t = env.sim.tick
    rest = env.sim.arrival[agent] - t
    dest = env.sim.destination[agent]
    D = distance_matrix(env.layout)
    v = env.sim.position[other]
    for slot, u in enumerate(env.layout.slot_neighbor[v]):
        want = 1.0 if u < 0 else min((rest + D[dest, u]) * k, 1.0)
        assert obs["teammate_time"][slot] == pytest.approx(want)


def test_distances_are_shortest_paths():
    env = TopoPatrolEnv(map=four_vertex_line())
    D = distance_matrix(env.layout)
    assert D[0].tolist() == [0, 10, 30, 35] and D[3].tolist() == [35, 25, 5, 0]
    assert not D.flags.writeable
