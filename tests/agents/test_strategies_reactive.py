"""patrolling_sim's graph strategies (RAND CR HCR HPCC GBS SEBS CBLS), decisively.

Each strategy is driven on a hand-drawn graph to a known state with forced actions,
then asked for its choice; the expected choice is worked out here from the rule in
docs/agents.md ("The rules"), the scores recomputed from the simulator's tables, not
read from the policy.
Conventions: resolution 0.1 m/px, speed 1 m/s -> 1 tick = 1 px step = 0.1 s; edge cost
= pixel steps; at t = 0 every vertex has idleness 0 and each start is a visit.
"""

from __future__ import annotations

import itertools
import math
import time
import warnings

import numpy as np
import pytest
from conftest import REPORT
from graphs import route

import agents
from agents.strategies.bayesian import MAP_TABLE, ConcurrentBayesianLearning, GreedyBayesian
from agents.strategies.bayesian import StateExchangeBayesian as SEBS
from agents.strategies.reactive import (
    ConscientiousReactive,
    HeuristicConscientiousReactive,
    HeuristicPathfinderCognitive,
)
from extraction.graph import MapInfo, build_graph
from topo_gym.algorithms import dijkstra
from topo_gym.env import TopoPatrolEnv

NAMES = ("RAND", "CR", "HCR", "HPCC", "GBS", "SEBS", "CBLS")
SPT = 0.1  # seconds per tick on every hand-drawn graph


# ---- hand-drawn graphs and a driver --------------------------------------------------
def graph(size, positions, edges):
    """``edges``: (u, v, *intermediate corners); straight legs between corners."""
    paths = [(u, v, route(positions[u], *mid, positions[v])) for u, v, *mid in edges]
    return build_graph(positions, paths, MapInfo(size[0], size[1], 0.1))


def costs(env) -> dict[tuple[int, int], int]:
    lay = env.layout
    return {
        (v, u): w
        for v in range(lay.n_vertices)
        for u, w in zip(lay.slot_neighbor[v], lay.slot_weight[v], strict=True)
        if u >= 0
    }


class Drive:
    """Reset an env and step it with forced moves (agent, target vertex)."""

    def __init__(self, g, n_agents, start, horizon=1000.0, seed=0):
        self.env = TopoPatrolEnv(map=g, n_agents=n_agents, start=start, speed=1.0, horizon=horizon)
        self.obs, self.info = self.env.reset(seed=seed)
        self.sim = self.env.sim

    def move(self, *pairs: tuple[int, int]) -> None:
        lay = self.env.layout
        for agent, target in pairs:
            assert self.info["agent"] == agent, (self.info["agent"], agent)
            v = self.info["vertex"]
            slot = lay.slot_neighbor[v].index(target)
            self.obs, _, _, _, self.info = self.env.step(slot)

    def ask(self, policy) -> int:
        """The vertex ``policy`` sends the deciding agent to (the env is not stepped)."""
        slot = policy.act(self.obs, self.info)
        return self.env.layout.slot_neighbor[self.info["vertex"]][slot]

    def play(self, policy) -> int:
        """Let ``policy`` decide and step the env with its choice; returns the target."""
        slot = policy.act(self.obs, self.info)
        target = self.env.layout.slot_neighbor[self.info["vertex"]][slot]
        self.obs, _, _, _, self.info = self.env.step(slot)
        return target

    def at(self) -> tuple[int, int, int]:
        return self.info["agent"], self.info["vertex"], self.sim.tick


def reset(policy, drive: Drive, seed: int = 0):
    policy.reset(drive.env, seed)
    return policy


def line_graph():
    """1 --10-- 0 --10-- 2 ----20---- 3."""
    p = [(15, 5), (5, 5), (25, 5), (45, 5)]
    return graph((50, 10), p, [(0, 1), (0, 2), (2, 3)])


def star_graph():
    """Centre 0; 1 east (cost 10), 2 north (30), 3 west (50)."""
    p = [(60, 60), (70, 60), (60, 30), (10, 60)]
    return graph((80, 80), p, [(0, 1), (0, 2), (0, 3)])


# ---- CR: own idleness --------------------------------------------------------------
def test_cr_uses_its_own_idleness_not_the_shared_one():
    d = Drive(line_graph(), 2, start=[0, 3])
    d.move((0, 1), (1, 2), (0, 0))  # t=0: 0 -> 1, 1 -> 2 (arrives t=20); t=10: 0 back to 0
    assert d.at() == (0, 0, 20)
    sim = d.sim
    # agent 1 has just visited 2: shared idleness 1: 10, 2: 0; agent 0's own: 1: 10, 2: 20
    assert (sim.tick - sim.last_visit[1], sim.tick - sim.last_visit[2]) == (10, 0)
    assert (sim.tick - sim.own_last_visit[0][1], sim.tick - sim.own_last_visit[0][2]) == (10, 20)
    assert d.ask(reset(ConscientiousReactive(), d)) == 2
    # a communicating rule on the same state goes the other way
    assert d.ask(reset(GreedyBayesian(), d)) == 1


def test_cr_single_neighbour_draws_nothing():
    d = Drive(line_graph(), 1, start=[1])  # vertex 1 is a dead end
    cr = reset(ConscientiousReactive(), d, seed=5)
    state = cr.rng.bit_generator.state
    assert d.ask(cr) == 0
    assert cr.rng.bit_generator.state == state


# ---- HCR: distance against idleness ---------------------------------------------------
def hcr_expected(d: Drive, agent: int, vertex: int) -> dict[int, float]:
    c = costs(d.env)
    nbrs = [u for u in d.env.layout.slot_neighbor[vertex] if u >= 0]
    idl = {u: d.sim.tick - d.sim.own_last_visit[agent][u] for u in nbrs}
    max_c = max(c[(vertex, u)] for u in nbrs)
    max_i = max(idl.values())
    return {u: (max_c - c[(vertex, u)]) / max_c + (idl[u] / max_i if max_i else 0.0) for u in nbrs}


def test_hcr_trades_distance_against_idleness():
    d = Drive(star_graph(), 1, start=[0])
    hcr = reset(HeuristicConscientiousReactive(), d)
    d.move((0, 1), (0, 0), (0, 2), (0, 0))
    assert d.at() == (0, 0, 80)  # own idleness 1: 70, 2: 30, 3: 80 ticks
    exp = hcr_expected(d, 0, 0)
    assert exp == pytest.approx({1: 0.8 + 70 / 80, 2: 0.4 + 30 / 80, 3: 0.0 + 1.0})
    assert hcr.scores(0, 0) == pytest.approx(exp)
    cr = reset(ConscientiousReactive(), d)
    assert d.ask(cr) == 3  # the most idle ...
    assert d.play(hcr) == 1  # ... loses to the near one: 1.675 > 1.0
    d.move((0, 0))
    assert d.at() == (0, 0, 100)  # idleness 1: 10, 2: 50, 3: 100
    exp = hcr_expected(d, 0, 0)
    assert exp == pytest.approx({1: 0.9, 2: 0.9, 3: 1.0})
    assert d.ask(hcr) == 3  # now idleness wins over distance


# ---- HPCC: goal over the whole graph, idle route, followed to the end --------------------
def hpcc_graph():
    """S=0, A=1, B=2, G=3, F=4, H=5.

    ::

        F (200 px north of S)
        |
        S --20-- A
        |        |20
        30       G
        |        |        B -> G: 20 east then 10 north (30)
        H --25-- B -------+
    """
    p = [(30, 230), (50, 230), (30, 260), (50, 250), (30, 30), (5, 260)]
    edges = [(0, 1), (1, 3), (0, 2), (2, 3, (50, 260)), (0, 4), (2, 5)]
    return graph((60, 280), p, edges)


def simple_paths(env, s, t):
    lay = env.layout
    stack = [[s]]
    while stack:
        path = stack.pop()
        if path[-1] == t:
            yield path
            continue
        for u in set(lay.slot_neighbor[path[-1]]) - {-1} - set(path):
            stack.append(path + [u])


def test_hpcc_goal_route_and_following():
    d = Drive(hpcc_graph(), 1, start=[0])
    c = costs(d.env)
    edges = [(0, 1), (1, 3), (0, 2), (2, 3), (0, 4), (2, 5)]
    assert [c[e] for e in edges] == [20, 20, 30, 30, 200, 25]
    d.move((0, 2), (0, 0), (0, 1), (0, 0))  # S->B->S->A->S
    assert d.at() == (0, 0, 100)
    sim = d.sim
    idl = np.array([sim.tick - x for x in sim.own_last_visit[0]], dtype=float)
    assert idl.tolist() == [0, 20, 70, 100, 100, 100]
    # goal: max over vertices of (max_d - d)/max_d + idl/max_idl, current vertex 0
    dist = np.array(dijkstra(d.env.layout, 0), dtype=float)
    score = (dist.max() - dist) / dist.max() + idl / idl.max()
    score[0] = 0
    goal = int(np.argmax(score))
    assert goal == 3 and sorted(score)[-2] < score[3]  # G (not a neighbour), unique
    # route: cheapest path on w(i->j) = (max_idl - idl_j)/max_idl + (c - min_c)/(max_c - min_c)
    lo, hi = min(c.values()), max(c.values())

    def rcost(path):
        return sum(
            (idl.max() - idl[j]) / idl.max() + (c[(i, j)] - lo) / (hi - lo)
            for i, j in itertools.pairwise(path)
        )

    paths = sorted(simple_paths(d.env, 0, 3), key=rcost)
    assert paths[0] == [0, 2, 3] and rcost(paths[0]) < rcost(paths[1])
    # the plain shortest path goes through A: the re-weighting picks the idle B
    shortest = min(simple_paths(d.env, 0, 3), key=lambda p: sum(map(c.get, itertools.pairwise(p))))
    assert shortest == [0, 1, 3]
    hpcc = reset(HeuristicPathfinderCognitive(), d)
    assert hpcc.scores(0, 0) == pytest.approx(score)
    assert d.play(hpcc) == 2 and hpcc.goals[0] == 3 and hpcc.routes[0] == [3]
    # at B a fresh HPCC would go for the never-visited leaf H (nearer than G) ...
    assert d.at() == (0, 2, 130)
    fresh = reset(HeuristicPathfinderCognitive(), d)
    fresh.act(d.obs, d.info)
    assert fresh.goals[0] == 5
    # ... but the robot keeps to its route, then chooses again at the goal
    assert d.play(hpcc) == 3 and hpcc.routes[0] == []
    assert d.at() == (0, 3, 160)
    d.play(hpcc)
    assert hpcc.goals[0] != 3


def test_hpcc_fallback_when_every_other_vertex_ties():
    # triangle of equal edges at t=0: both other vertices score 0 + 0 (d = max_d, idl 0),
    # and the cost term is 0/0 (all costs equal): best neighbour (HCR score, seeded tie)
    p = [(10, 10), (30, 10), (20, 20)]
    g = graph((40, 30), p, [(0, 1), (1, 2, (30, 20)), (2, 0, (10, 20))])
    d = Drive(g, 1, start=[0])
    assert set(costs(d.env).values()) == {20}
    seen = set()
    for seed in range(8):
        hpcc = reset(HeuristicPathfinderCognitive(), d, seed)
        assert hpcc.scores(0, 0).tolist() == [0.0, 0.0, 0.0]
        seen.add(d.ask(hpcc))
        assert hpcc.routes[0] == [] and hpcc.goals[0] in (1, 2)
    assert seen == {1, 2}


# ---- GBS and SEBS: probabilities ------------------------------------------------------
def gbs_p(idl_s, cost, g1=0.1, g2=100.0, edge_min=1.0):
    gain = idl_s / max(cost, edge_min)
    return g1 * math.exp(math.log(1 / g1) / g2 * gain) if gain < g2 else 1.0


def test_gbs_probabilities_and_choice():
    # centre 0; 1 east cost 1, 2 north cost 20, 3 south cost 500
    p = [(10, 30), (11, 30), (10, 10), (10, 530)]
    d = Drive(graph((30, 540), p, [(0, 1), (0, 2), (0, 3)]), 1, start=[0], horizon=1000)
    assert [costs(d.env)[(0, u)] for u in (1, 2, 3)] == [1, 20, 500]
    d.move((0, 2), (0, 0), (0, 3), (0, 0))
    assert d.at() == (0, 0, 1040)  # idleness 1: 104 s, 2: 102 s, 3: 50 s
    gbs = reset(GreedyBayesian(), d)
    assert (gbs.g1, gbs.g2, gbs.edge_min) == (0.1, 100.0, 1.0)
    probs = gbs.probabilities(0, 0)
    # gains 104 (>= G2: P = 1), 5.1, 0.1
    assert probs[1] == 1.0
    assert probs[2] == pytest.approx(0.1 * 10**0.051, rel=1e-12)
    assert probs[3] == pytest.approx(0.1 * 10**0.001, rel=1e-12)
    assert probs == pytest.approx(
        {u: gbs_p(i, c) for u, i, c in [(1, 104, 1), (2, 102, 20), (3, 50, 500)]}
    )
    assert d.ask(gbs) == 1
    # parameters: G2 = 200 and edge_min = 10
    gbs2 = reset(GreedyBayesian(g2=200, edge_min=10), d)
    exp = {
        u: gbs_p(i, c, g2=200, edge_min=10) for u, i, c in [(1, 104, 1), (2, 102, 20), (3, 50, 500)]
    }
    assert gbs2.probabilities(0, 0) == pytest.approx(exp, rel=1e-12)
    assert exp[1] == pytest.approx(0.1 * math.exp(math.log(10) / 200 * 10.4))
    assert d.ask(gbs2) == 1


def sebs_graph():
    """Centre 0; 1 east (10), 2 west (30); 3 -100- 1 (south of 1), 4 -100- 1 (east of 1)."""
    p = [(40, 120), (50, 120), (10, 120), (50, 220), (150, 120)]
    return graph((160, 230), p, [(0, 1), (0, 2), (1, 3), (1, 4)])


@pytest.mark.parametrize("n_agents", [2, 3])
def test_sebs_avoids_an_announced_vertex(n_agents):
    d = Drive(sebs_graph(), n_agents, start=[0, 3, 4][:n_agents])
    d.move((0, 2), *[(a, 1) for a in range(1, n_agents)], (0, 0))  # others head to 1
    assert d.at() == (0, 0, 60) and d.sim.heading[1] == n_agents - 1
    gbs, sebs = reset(GreedyBayesian(), d), reset(SEBS(), d)
    p_gbs = gbs.probabilities(0, 0)
    assert p_gbs == pytest.approx({1: gbs_p(6.0, 10), 2: gbs_p(3.0, 30)}, rel=1e-12)
    assert d.ask(gbs) == 1
    r, count = n_agents, n_agents - 1
    factor = 2 ** (r - count) / (2**r - 1)  # 2/3 for two robots, 2/7 for three
    assert sebs.probabilities(0, 0) == pytest.approx({1: p_gbs[1] * factor, 2: p_gbs[2]}, rel=1e-12)
    assert d.ask(sebs) == 2
    # CBLS drops the announced neighbour from its candidates
    cbls = reset(ConcurrentBayesianLearning(), d)
    assert cbls.decision_table(0, 0)["candidates"] == [2]
    assert d.ask(cbls) == 2


def test_gbs_map_table(anchors_dir):
    def env(name, n, speed=1.0):
        path = anchors_dir / "maps" / name / f"{name}.graph"
        return TopoPatrolEnv(map=str(path), n_agents=n, speed=speed)

    for name, n in [("grid", 2), ("example", 4), ("cumberland", 1), ("example", 3)]:
        e = env(name, n)
        g2s, edge_min = MAP_TABLE[name]
        pol = agents.make_policy("GBS")
        pol.reset(e, 0)
        assert (pol.g2, pol.edge_min) == (g2s.get(n, 100.0), edge_min)
        off = agents.make_policy("GBS", map_table=False)
        off.reset(e, 0)
        assert (off.g2, off.edge_min) == (100.0, 1.0)
        own = agents.make_policy("GBS", g2=42.0)
        own.reset(e, 0)
        assert (own.g2, own.edge_min) == (42.0, edge_min)
        sebs = agents.make_policy("SEBS")
        sebs.reset(e, 0)
        assert (sebs.g2, sebs.edge_min) == (100.0, 1.0)
    assert MAP_TABLE["grid"][0][2] == 17.70 and MAP_TABLE["example"][0][4] == 159.3
    with pytest.warns(UserWarning, match="1 m/s"):
        agents.make_policy("GBS").reset(env("grid", 2, speed=0.5), 0)
    with pytest.raises(ValueError, match="g1"):
        agents.make_policy("GBS", g1=2.0)
    with pytest.raises(ValueError, match="unknown parameters"):
        agents.make_policy("GBS", G2=3)


# ---- CBLS: Bayesian decision and the arc update ----------------------------------------
def cbls_graph():
    """Centre 0; 1 east (10), 2 north (20), 3 west (30); 4 west of 3 (20)."""
    p = [(50, 50), (60, 50), (50, 30), (20, 50), (0, 50)]
    return graph((70, 70), p, [(0, 1), (0, 2), (0, 3), (3, 4)])


def cbls_expected(d: Drive, weights: dict, c: int) -> dict:
    """The decision at c from the log alone (counts, running means of idleness).

    Returns vertex -> (prior, likelihood, posterior) and the normalised entropy.
    """
    sim, n = d.sim, d.env.layout.n_vertices
    count, avg, last = [0] * n, [0.0] * n, [0] * n
    for t, v, _ in sim.log:
        count[v] += 1
        avg[v] += ((t - last[v]) * SPT - avg[v]) / count[v]
        last[v] = t
    nb = {v: sorted({u for u in d.env.layout.slot_neighbor[v] if u >= 0}) for v in range(n)}

    def cur(v):
        return (avg[v] * count[v] + (sim.tick - last[v]) * SPT) / (count[v] + 1)

    cand = nb[c]  # one robot: nothing announced
    prior = []
    for v in cand:
        second = max(cur(j) for j in nb[v]) if len(nb[v]) > 1 else 0.0
        prior.append(cur(v) if second <= 0.001 else 0.75 * cur(v) + 0.25 * second)
    prior = np.array(prior) / sum(prior)
    total = sum(weights.values())
    like = np.array([weights[(c, v)] / total for v in cand])
    post = prior * like / (prior * like).sum()
    h = -(post * np.log2(post)).sum() / math.log2(len(cand))
    return {v: (prior[i], like[i], post[i]) for i, v in enumerate(cand)}, min(h, 1.0)


def by_vertex(table: dict) -> dict:
    keys = ("prior", "likelihood", "posterior")
    return {v: tuple(table[k][i] for k in keys) for i, v in enumerate(table["candidates"])}


def test_cbls_decision_and_arc_update():
    d = Drive(cbls_graph(), 1, start=[0])
    d.move((0, 3), (0, 4), (0, 3), (0, 0), (0, 1), (0, 0), (0, 3), (0, 0))
    assert d.at() == (0, 0, 180)
    cbls = reset(ConcurrentBayesianLearning(), d)
    w0 = cbls.arc_weights(0)
    assert len(w0) == 8 and set(w0.values()) == {1.0}
    exp, h = cbls_expected(d, w0, 0)
    table = cbls.decision_table(0, 0)
    assert sorted(table["candidates"]) == [1, 2, 3]
    got = by_vertex(table)
    for v in (1, 2, 3):
        assert got[v] == pytest.approx(exp[v], rel=1e-12)
        assert got[v][1] == pytest.approx(1 / 8)
    assert table["entropy"] == pytest.approx(h, rel=1e-12) and 0 < h < 1
    post = {v: e[2] for v, e in exp.items()}
    best = max(post, key=post.get)
    assert sorted(post.values())[-2] < post[best]
    assert d.play(cbls) == best == 2  # never-visited 2 (idleness 18 s) wins
    # arrival at 2 (t=200): idleness 1: 9 s, 2: 0, 3: 5 s -> +(1-H) on 0->1, -(1-H) on 0->2
    assert d.at() == (0, 2, 200)
    assert cbls.arc_weights(0) == w0  # not yet: the update comes with the next decision
    assert d.play(cbls) == 0  # a dead end: one candidate
    w1 = cbls.arc_weights(0)
    assert w1[(0, 1)] == pytest.approx(1 + (1 - h), rel=1e-12)
    assert w1[(0, 2)] == pytest.approx(1 - (1 - h), rel=1e-12)
    assert w1[(0, 3)] == 1.0 and all(w1[a] == 1.0 for a in w1 if a[0] != 0)
    # the 2 -> 0 decision had one candidate: nothing learnt from it
    assert d.at() == (0, 0, 220)
    exp, h2 = cbls_expected(d, w1, 0)
    table = cbls.decision_table(0, 0)
    got = by_vertex(table)
    for v in (1, 2, 3):
        assert got[v] == pytest.approx(exp[v], rel=1e-12)
    assert got[1][1] == pytest.approx(w1[(0, 1)] / sum(w1.values()))
    assert table["entropy"] == pytest.approx(h2, rel=1e-12)


def test_cbls_weights_are_clamped():
    d = Drive(cbls_graph(), 1, start=[0], horizon=20000)
    cbls = reset(ConcurrentBayesianLearning(), d)
    for _ in range(1500):
        d.play(cbls)
    for agent_w in cbls.weights:
        assert agent_w.min() >= 0.5 and agent_w.max() <= 2.0
    assert cbls.weights.min() < 1.0 < cbls.weights.max()


def test_cbls_ties_go_to_the_shorter_edge():
    # t=0: priors uniform (sum <= 0.001), equal likelihoods: a tie -> cost 10 edge, any seed
    for seed in range(5):
        d = Drive(cbls_graph(), 1, start=[0])
        cbls = reset(ConcurrentBayesianLearning(), d, seed)
        table = cbls.decision_table(0, 0)
        assert table["prior"] == pytest.approx([1 / 3] * 3) and table["entropy"] == 1.0
        assert d.ask(cbls) == 1


# ---- seeded tie-breaks -----------------------------------------------------------------
def square():
    p = [(10, 10), (30, 10), (30, 30), (10, 30)]
    return graph((40, 40), p, [(0, 1), (1, 2), (2, 3), (3, 0)])


@pytest.mark.parametrize("name", NAMES)
def test_seeded_ties_reproducible(name):
    g = square()

    def visits(seed):
        env = TopoPatrolEnv(map=g, n_agents=1, start=[0], speed=1.0, horizon=30.0)
        agents.run_episode(env, agents.make_policy(name), seed)
        return [v for _, v, _ in env.sim.log]

    runs = {seed: visits(seed) for seed in range(8)}
    assert all(visits(seed) == runs[seed] for seed in (0, 3))
    assert len({tuple(r) for r in runs.values()}) > 1


# ---- full episodes on the bundled office map --------------------------------------------
@pytest.mark.parametrize("name", NAMES)
def test_full_episode_on_office(name):
    for n in (1, 2, 4):
        env = TopoPatrolEnv(map="office", n_agents=n)
        policy = agents.make_policy(name)
        assert policy.name == name
        assert policy.communicates == (name in ("GBS", "SEBS", "CBLS"))
        m = agents.run_episode(env, policy, seed=n)
        assert env.sim.tick >= env.horizon_ticks - max(map(max, env.layout.slot_weight))
        assert 0 < m["agi"] <= m["wi"] <= env.horizon
        assert m["visits"] > 0


def test_rand_is_worse_than_cr_on_office():
    seeds = range(5)
    agi = {}
    start = time.perf_counter()
    for name in ("RAND", "CR"):
        env = TopoPatrolEnv(map="office", n_agents=2, horizon=600.0)
        agi[name] = [agents.run_episode(env, agents.make_policy(name), s)["agi"] for s in seeds]
    assert all(r > c for r, c in zip(agi["RAND"], agi["CR"], strict=True))
    REPORT.append(
        "office, 2 agents, 600 s, seeds 0-4, AGI: RAND "
        + " ".join(f"{x:.1f}" for x in agi["RAND"])
        + f" (mean {np.mean(agi['RAND']):.1f}); CR "
        + " ".join(f"{x:.1f}" for x in agi["CR"])
        + f" (mean {np.mean(agi['CR']):.1f}) [{time.perf_counter() - start:.2f} s]"
    )


def test_policies_raise_no_warnings():
    # at 1 m/s on a bundled map no policy warns (GBS's map table does not apply)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name in NAMES:
            env = TopoPatrolEnv(map="office", n_agents=2, horizon=60.0)
            agents.run_episode(env, agents.make_policy(name), 0)


def test_cbls_refuses_an_env_without_a_visit_log():
    """CBLS learns from the visit log; without it it would silently learn nothing."""
    env = TopoPatrolEnv(map="office", n_agents=2, keep_log=False)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"^CBLS learns from the visit log: .*keep_log=True"):
        ConcurrentBayesianLearning().reset(env, seed=0)
    # every other strategy plays without it
    for name in agents.policy_names():
        if name in ("CBLS", "ppo"):
            continue
        policy = agents.make_policy(name)
        obs, info = env.reset(seed=0)
        policy.reset(env, seed=0)
        for _ in range(20):
            obs, _, _, _, info = env.step(policy.act(obs, info))
