"""observation="teammates": how soon a teammate could reach each neighbour."""

from __future__ import annotations

import numpy as np
import pytest
from graphs import four_vertex_line

from topo_gym.env import TopoPatrolEnv
from topo_gym.layout import N_SLOTS
from topo_gym.mixture import PatrolMixture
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


def test_a_team_of_one_reads_one_everywhere_and_bounds_are_the_same():
    one = TopoPatrolEnv(map="office", observation="teammates")
    obs, _ = one.reset(seed=0)
    assert np.all(obs["teammate_time"] == 1.0)
    four = TopoPatrolEnv(map="lab", n_agents=4, observation="teammates")
    assert one.observation_space == four.observation_space
    obs, info = four.reset(seed=3)
    for _ in range(50):
        assert four.observation_space.contains(obs)
        obs, _, _, _, info = four.step(int(np.flatnonzero(info["action_mask"])[0]))


def test_the_mixture_takes_it():
    mix = PatrolMixture(maps=["office", "lab"], n_agents=[1, 3], observation="teammates")
    obs, _ = mix.reset(seed=1)
    assert "teammate_time" in obs and mix.observation_space.contains(obs)


def test_distances_are_shortest_paths():
    env = TopoPatrolEnv(map=four_vertex_line())
    D = distance_matrix(env.layout)
    assert D[0].tolist() == [0, 10, 30, 35] and D[3].tolist() == [35, 25, 5, 0]
    assert not D.flags.writeable
