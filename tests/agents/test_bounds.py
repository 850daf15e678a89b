"""WI lower bounds (agents.evaluation.bounds) and Held-Karp: exact cases and runs."""

from __future__ import annotations

import itertools
import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import ANCHORS_DIR, REPORT, anchor_graph, needs_anchors
from graphs import cycle_graph
from graphs import four_vertex_line as line_graph
from hypothesis import given, settings
from hypothesis import strategies as st

from agents import make_policy, run_episode
from agents.evaluation.bounds import (
    bound_info,
    held_karp_one_tree_bound,
    lower_bound,
    single_agent_bound,
    spanning_forest_weight,
    team_bound,
)
from agents.strategies.tsp import HELD_KARP_MAX, optimal_tour_length, tour_cost, tsp_tour
from topo_gym.algorithms import all_pairs
from topo_gym.env import TopoPatrolEnv

ANCHORS = ANCHORS_DIR
GRID = anchor_graph("grid")
EXAMPLE = anchor_graph("example")
ONE_R5 = anchor_graph("1r5")


def layout_of(graph_or_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = graph_or_path if not isinstance(graph_or_path, Path) else str(graph_or_path)
        return TopoPatrolEnv(map=m).unwrapped.layout


# ---- Held-Karp and the exact single-agent bound ------------------------------------------
@settings(max_examples=25, deadline=None, derandomize=True)
@given(st.integers(2, 7), st.integers(0, 10_000), st.booleans())
def test_held_karp_equals_brute_force(n, seed, symmetric):
    rng = np.random.default_rng(seed)
    d = rng.integers(1, 100, size=(n, n)).astype(float)
    if symmetric:
        d = np.minimum(d, d.T)
    np.fill_diagonal(d, 0.0)
    brute = min(tour_cost((0, *p), d) for p in itertools.permutations(range(1, n)))
    assert optimal_tour_length(d) == pytest.approx(brute)


def test_held_karp_limits():
    assert optimal_tour_length(np.zeros((1, 1))) == 0.0
    assert optimal_tour_length(np.array([[0, 3], [4, 0]])) == 7.0
    with pytest.raises(ValueError, match="at most|limited"):
        optimal_tour_length(np.ones((HELD_KARP_MAX + 1, HELD_KARP_MAX + 1)))


def test_single_agent_bound_exact_cases():
    assert single_agent_bound(layout_of(cycle_graph())) == (pytest.approx(16.0), True)
    assert single_agent_bound(layout_of(line_graph())) == (pytest.approx(7.0), True)
    assert single_agent_bound(layout_of(line_graph()), speed=2.0)[0] == pytest.approx(3.5)
    # k = 1: the tour bound beats the MST (3.5 s on the line)
    assert team_bound(layout_of(line_graph()), 1) == pytest.approx(3.5)
    assert lower_bound(layout_of(line_graph()), 1) == pytest.approx(7.0)
    info = bound_info(layout_of(line_graph()), 1)
    assert info.exact and "Held-Karp" in info.kind


def test_team_bound_is_the_spanning_forest_over_k():
    lay = layout_of(line_graph())  # MST edges 10, 20, 5
    assert spanning_forest_weight(lay, 1) == 35
    assert spanning_forest_weight(lay, 2) == 15  # drop the 20
    assert spanning_forest_weight(lay, 3) == 5
    assert spanning_forest_weight(lay, 4) == 0
    assert team_bound(lay, 2) == pytest.approx(15 * 0.1 / 2)
    assert lower_bound(lay, 3) == pytest.approx(5 * 0.1 / 3)
    cyc = layout_of(cycle_graph())  # MST drops the 50 px edge: 110 px
    assert spanning_forest_weight(cyc, 1) == 110
    assert spanning_forest_weight(cyc, 2) == 80
    with pytest.raises(ValueError, match="team size"):
        team_bound(lay, 0)
    with pytest.raises(ValueError, match="speed"):
        lower_bound(lay, 1, speed=0.0)


@needs_anchors
def test_1r5_bound_is_exact_and_accepts_an_env():
    env = TopoPatrolEnv(map=str(ONE_R5))
    seconds, exact = single_agent_bound(env)
    assert exact and seconds == pytest.approx(2 * 850 * 0.05)  # a tree: every edge twice
    assert lower_bound(env, 1) == pytest.approx(seconds)


# ---- certified bounds beyond Held-Karp ------------------------------------------------------
@settings(max_examples=15, deadline=None, derandomize=True)
@given(st.integers(4, 11), st.integers(0, 10_000))
def test_one_tree_bound_never_exceeds_the_optimum(n, seed):
    rng = np.random.default_rng(seed)
    pts = rng.random((n, 2)) * 100
    d = np.sqrt(((pts[:, None] - pts[None]) ** 2).sum(axis=2))
    opt = optimal_tour_length(d)
    hk = held_karp_one_tree_bound(d, upper=opt * 1.1)
    assert hk <= opt + 1e-7
    assert hk >= 0.7 * opt  # and it is not vacuous


@needs_anchors
@pytest.mark.parametrize("name", ["office", "grid", "example"])
def test_certified_single_agent_bound_brackets_the_tour(name):
    lay = layout_of({"grid": GRID, "example": EXAMPLE}.get(name, name))
    seconds, exact = single_agent_bound(lay)
    assert not exact  # more than 13 vertices
    tour = tsp_tour(lay).length_px * lay.resolution
    D, _ = all_pairs(lay)
    assert seconds <= tour + 1e-9
    assert seconds >= 0.9 * tour  # the 1-tree bound is tight on these maps
    assert seconds >= team_bound(lay, 1)
    if name == "grid":  # 25 vertices of a bipartite grid: the optimum is 26 edges of 76 px
        assert seconds <= 26 * 76 * lay.resolution + 1e-9


# ---- the bound holds for every policy --------------------------------------------------
POLICIES = [
    ("RAND", {}),
    ("CGG", {}),
    ("CGG", {"route": "tsp"}),
    ("TSP", {}),
    ("TSP", {"join": "spaced"}),
    ("MSP", {}),
    ("DTAG", {}),
]


@pytest.mark.slow
@needs_anchors
@pytest.mark.parametrize("k", [1, 2, 4])
@pytest.mark.parametrize("name", ["office", "grid", "example"])
def test_lower_bound_never_exceeds_any_policys_wi(name, k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = {"grid": str(GRID), "example": str(EXAMPLE)}.get(name, name)
        env = TopoPatrolEnv(map=m, n_agents=k, horizon=1800.0)
    bound = lower_bound(env.unwrapped.layout, k, env.unwrapped.speed)
    assert 2 * bound <= 1800.0  # the comparison is meaningful (docs/agents.md "Lower bounds")
    policies = list(POLICIES)
    if name == "grid" and k in (2, 4):
        policies.append(("MSP", {"route_dir": ANCHORS / "MSP" / "grid"}))
    worst = {}
    for pname, params in policies:
        label = pname + (
            "/" + "/".join(Path(str(v)).name for v in params.values()) if params else ""
        )
        for seed in (0, 1):
            wi = run_episode(env, make_policy(pname, **params), seed)["wi"]
            assert wi >= bound - 1e-9, (name, k, pname, params, seed, wi, bound)
            worst[label] = max(worst.get(label, 0.0), wi)
    REPORT.append(
        f"WI lower bound {name} k={k}: {bound:.1f} s; worst WI over seeds 0-1: "
        + ", ".join(f"{p} {w:.0f}" for p, w in worst.items())
    )
