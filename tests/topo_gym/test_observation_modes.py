"""What every optional observation mode promises: the same bounds for every map and team
size (one model plays any), what a team of one reads, and that the mixture takes it."""

from __future__ import annotations

import numpy as np
import pytest

from topo_gym.env import TopoPatrolEnv
from topo_gym.mixture import PatrolMixture
from topo_gym.observations import mode_of

#: mode -> (a field it adds, what that field reads for a team of one)
ALONE = {
    "teammates": ("teammate_time", 1.0),
    "regions": ("region_agents", 0.0),
    "voronoi": ("region_agents", 0.0),
}


@pytest.mark.parametrize("mode", sorted(ALONE))
def test_a_team_of_one_and_the_bounds_of_every_map_and_team(mode):
    field, alone = ALONE[mode]
    one = TopoPatrolEnv(map="office", observation=mode)
    obs, _ = one.reset(seed=0)
    assert np.all(obs[field] == alone)
    if mode == "voronoi":  # a team of one holds every vertex of every region
        np.testing.assert_array_equal(obs["voronoi_share"], obs["region_share"] > 0)
    four = TopoPatrolEnv(map="lab", n_agents=4, observation=mode)
    assert one.observation_space == four.observation_space
    obs, info = four.reset(seed=3)
    for _ in range(50):
        assert four.observation_space.contains(obs)
        obs, _, _, _, info = four.step(int(np.flatnonzero(info["action_mask"])[0]))


@pytest.mark.parametrize("mode", sorted(ALONE))
def test_the_mixture_takes_it(mode):
    mix = PatrolMixture(maps=["office", "lab"], n_agents=[1, 3], observation=mode)
    obs, _ = mix.reset(seed=1)
    assert ALONE[mode][0] in obs and mix.observation_space.contains(obs)


@pytest.mark.parametrize("mode", ["local", "global", "teammates", "regions", "voronoi"])
def test_the_mode_is_told_by_the_fields_of_the_space(mode):
    env = TopoPatrolEnv(map="lab", n_agents=2, observation=mode)
    assert mode_of(env.observation_space.spaces) == mode
