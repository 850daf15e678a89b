"""GBS and CBLS against patrolling_sim's source (``algorithms.cpp``, ``CBLS_Agent.cpp``):
hand-checked cases of the rules the baselines hinge on (docs/baselines-notes.md).

- GBS's P is increasing in the gain below G2, so GBS takes the neighbour with the
  highest ``idl / max(cost, edge_min)``; with no announcements a robot reaching the
  vertex a teammate just left sees what the teammate saw and follows it.
- CBLS's learning step reads the candidates' idleness after the arrival has reset the
  chosen vertex (``update_likelihood_new`` after the idleness table update in
  ``onGoalComplete``): the arc just taken is always lowered.
- CBLS's prior weighs the current idleness ``1 / (count + 1)`` against the mean of the
  idleness seen at past visits.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from graphs import route

from agents import make_policy
from agents.strategies.bayesian import ConcurrentBayesianLearning, gbs_probability
from extraction.graph import MapInfo, build_graph
from topo_gym.env import TopoPatrolEnv

SPT = 0.1  # seconds per tick on the hand-drawn graph (0.1 m/px at 1 m/s)


def star():
    """Centre 0; 1 east (10 px), 2 north (20 px), 3 west (30 px)."""
    p = [(50, 50), (60, 50), (50, 30), (20, 50)]
    paths = [(0, v, route(p[0], p[v])) for v in (1, 2, 3)]
    return build_graph(p, paths, MapInfo(70, 70, 0.1))


def step_to(env, info, target: int):
    """Step the deciding agent to neighbour ``target``; returns the new info."""
    slot = env.layout.slot_neighbor[info["vertex"]].index(target)
    return env.step(slot)[-1]


# ---- GBS ------------------------------------------------------------------------------
def test_gbs_probability_by_hand():
    # gain = 30 s / 10 px = 3 < G2 = 100: P = 0.1 * exp(ln(10) / 100 * 3) = 0.1 * 10^0.03
    assert gbs_probability([30.0], [10], 0.1, 100.0, 1.0)[0] == pytest.approx(0.1 * 10**0.03)
    # edge_min = 50 px lifts a 5 px edge to 50: gain = 100 / 50 = 2
    assert gbs_probability([100.0], [5], 0.1, 100.0, 50.0)[0] == pytest.approx(0.1 * 10**0.02)
    # gain >= G2: P = 1 (the source's saturation)
    assert gbs_probability([1000.0], [10], 0.1, 100.0, 1.0)[0] == 1.0


def test_gbs_is_greedy_in_gain_below_g2():
    # P = G1 exp(ln(1/G1)/G2 gain) increases with the gain: GBS's choice is the highest
    # idleness / cost, whatever G1 < 1 and G2 are, until the gain saturates at G2.
    rng = np.random.default_rng(7)
    for _ in range(200):
        idl, cost = rng.uniform(0, 500, 6), rng.integers(1, 200, 6)
        g1, g2 = rng.uniform(0.01, 0.9), rng.uniform(600, 1000)
        p = gbs_probability(idl, cost, g1, g2, 1.0)
        assert np.argmax(p) == np.argmax(idl / cost)
    # patrolling_sim's per-map G2 values (9-220) sit well above the gains met at 1 m/s on
    # those maps (at most 3.5, 30 and 11 on grid, example, cumberland over 1800 s).


def test_gbs_follows_a_teammate_sebs_does_not(anchors_dir):
    """On 1r5 with 4 robots, most GBS decisions send a robot down the edge a teammate is
    already travelling (it has announced nothing, and the vertex ahead is still idle);
    SEBS, which divides P by the announcements, never does."""
    graph = anchors_dir / "maps" / "1r5" / "1r5.graph"

    def following(name: str) -> float:
        env = TopoPatrolEnv(map=str(graph), n_agents=4, horizon=600.0)
        obs, info = env.reset(seed=0)
        policy = make_policy(name)
        policy.reset(env, 0)
        sim, lay = env.sim, env.layout
        came_from = [None] * 4
        same = total = 0
        truncated = False
        while not truncated:
            a, v = info["agent"], info["vertex"]
            slot = policy.act(obs, info)
            u = lay.slot_neighbor[v][slot]
            total += 1
            same += any(
                b != a and sim.moving[b] and came_from[b] == v and sim.destination[b] == u
                for b in range(4)
            )
            came_from[a] = v
            obs, _, _, truncated, info = env.step(slot)
        return same / total

    assert following("GBS") > 0.5
    assert following("SEBS") == 0.0


# ---- CBLS -----------------------------------------------------------------------------
def test_cbls_current_idleness_weighs_one_over_count_plus_one():
    env = TopoPatrolEnv(map=star(), n_agents=1, start=[0], horizon=100.0)
    _, info = env.reset(seed=0)
    cbls = ConcurrentBayesianLearning()
    cbls.reset(env, 0)
    for target in (1, 0, 1, 0):  # visits of 1 at t = 10 (idleness 1 s) and 30 (2 s)
        info = step_to(env, info, target)
    assert (info["vertex"], env.sim.tick) == (0, 40)
    cbls._sync()
    assert cbls.node_count[1] == 2 and cbls.avg_idl[1] == pytest.approx(1.5)
    # now 1 has idleness 1 s: (1.5 * 2 + 1) / 3
    assert cbls.cur_avg_idl(1) == pytest.approx(4 / 3)
    # 2 was never visited (start-of-episode 0): its idleness 4 s is its whole estimate
    assert cbls.cur_avg_idl(2) == pytest.approx(4.0)


def test_cbls_learning_lowers_the_arc_just_taken():
    """The source updates the idleness table (the chosen vertex to 0) before
    ``update_likelihood_new``: the chosen candidate is the least idle one and its arc
    loses ``1 - H``; the most idle other candidates gain ``1 - H``."""
    env = TopoPatrolEnv(map=star(), n_agents=1, start=[0], horizon=100.0)
    _, info = env.reset(seed=0)
    cbls = ConcurrentBayesianLearning()
    cbls.reset(env, 0)
    info = step_to(env, info, 1)  # arrive at 1 at t = 10: idleness 1: 0, 2: 10, 3: 10 ticks
    assert (info["vertex"], env.sim.tick) == (1, 10)
    h = 0.5
    cbls.pending[0] = (0, 1, [1, 2, 3], h)  # the decision at 0 that chose 1
    cbls._learn(0, 1)
    w = cbls.arc_weights(0)
    assert w[(0, 1)] == pytest.approx(1 - (1 - h))
    assert w[(0, 2)] == w[(0, 3)] == pytest.approx(1 + (1 - h))
    assert w[(1, 0)] == w[(2, 0)] == w[(3, 0)] == 1.0


def run_agi(env, policy, seed: int = 0) -> float:
    """One episode of ``policy`` from ``env.reset(seed=seed)``: its AGI (s)."""
    obs, info = env.reset(seed=seed)
    policy.reset(env, seed)
    truncated = False
    while not truncated:
        obs, _, _, truncated, info = env.step(policy.act(obs, info))
    return info["metrics"]["agi"]


class FixedLikelihood(ConcurrentBayesianLearning):
    """CBLS without its learning step: every arc weight stays 1."""

    def _learn(self, agent: int, vertex: int) -> None:
        self.pending[agent] = None


def test_cbls_learning_does_not_worsen_a_long_run(anchors_dir):
    """cumberland, 2 robots, 10800 s with a 3600 s warm-up: the learned likelihoods do not
    make AGI worse than fixed ones (measured: 349 s learned, 722 s fixed, seed 0). Its AGI
    still grows with the run's length (217 s over 1800 s, warm-up 600 s): that comes from the prior, the
    source's rule (docs/baselines-notes.md)."""
    graph = str(anchors_dir / "maps" / "cumberland" / "cumberland.graph")
    env = TopoPatrolEnv(map=graph, n_agents=2, horizon=10800.0, warmup=3600.0)
    learned = run_agi(env, ConcurrentBayesianLearning())
    assert math.isfinite(learned) and learned < run_agi(env, FixedLikelihood())


def test_cbls_idleness_prior_does_not_grow_with_learning_time(anchors_dir):
    """``prior="idleness"`` (not patrolling_sim's: the shared idleness in place of
    ``cur_avg``): cumberland, 2 robots, the late window of a 10800 s run (warm-up 3600 s)
    is no worse than that of a 1800 s run (warm-up 600 s); measured 99.5 s and 105.4 s
    (seed 0), where the source's prior gives 349 s and 217 s."""
    graph = str(anchors_dir / "maps" / "cumberland" / "cumberland.graph")
    short = TopoPatrolEnv(map=graph, n_agents=2, horizon=1800.0, warmup=600.0)
    long = TopoPatrolEnv(map=graph, n_agents=2, horizon=10800.0, warmup=3600.0)
    early = run_agi(short, make_policy("CBLS", prior="idleness"))
    late = run_agi(long, make_policy("CBLS", prior="idleness"))
    assert late <= early
    # and it patrols better than the source's prior over the same long run
    assert late < run_agi(long, make_policy("CBLS"))


def test_cbls_prior_is_checked():
    with pytest.raises(ValueError, match=r"^CBLS: prior='mean': expected one of average, idleness"):
        make_policy("CBLS", prior="mean")
