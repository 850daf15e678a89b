"""start="spread": farthest-point placement by path cost, compiled over per-layout arrays.

The expected placements are worked out by hand on small graphs, and checked against a
plain reference (networkx's Dijkstra, then the placement rule in Python) on random
graphs with one-way costs and parallel edges, with both of the compiled searches (the
bucket queue and the binary heap)."""

from __future__ import annotations

import gc
import itertools
import weakref

import networkx as nx
import numpy as np
import pytest
from graphs import cycle_graph, four_vertex_line

from extraction.graph import DIRECTIONS, Edge, MapInfo, Neighbor, TopoGraph, Vertex
from topo_gym.algorithms import (
    compressed_rows,
    dijkstra,
    distances_from,
    farthest_points,
    shortest_path_tree,
)
from topo_gym.env import TopoPatrolEnv
from topo_gym.layout import Layout
from topo_gym.starts import spread, start_vertices

QUEUES = [None, True, False]  # the layout's own choice, buckets forced, heap forced


def make_graph(n: int, links: list[tuple[int, int, int, int]]) -> TopoGraph:
    """Vertices 0..n-1 on a row; each link (u, v, cost u->v, cost v->u) takes the next
    free compass slot at both ends (so parallel links are separate slots)."""
    vertices = [Vertex(i, 10.0 + 10 * i, 10.0) for i in range(n)]
    edges = []
    for u, v, w_uv, w_vu in links:
        su, sv = len(vertices[u].neighbors), len(vertices[v].neighbors)
        vertices[u].neighbors.append(Neighbor(v, DIRECTIONS[su], w_uv))
        vertices[v].neighbors.append(Neighbor(u, DIRECTIONS[sv], w_vu))
        edges.append(Edge(u, v, w_uv, float(w_uv), su, sv))
    return TopoGraph(vertices, edges, MapInfo(20 + 10 * n, 20, 0.1))


def random_graph(rng: np.random.Generator, n: int, max_cost: int) -> TopoGraph:
    """Connected (a random spanning tree, then extra links), degree <= 8, one-way costs
    drawn independently in 1..max_cost, some parallel links."""
    degree = [0] * n
    links = []

    def link(u: int, v: int) -> None:
        w1, w2 = (int(x) for x in rng.integers(1, max_cost + 1, size=2))
        links.append((u, v, w1, w2))
        degree[u] += 1
        degree[v] += 1

    order = rng.permutation(n).tolist()
    for i in range(1, n):
        candidates = [u for u in order[:i] if degree[u] < 7]
        link(candidates[int(rng.integers(len(candidates)))], order[i])
    for _ in range(n):
        u, v = (int(x) for x in rng.integers(n, size=2))
        if u != v and degree[u] < 8 and degree[v] < 8:
            link(u, v)  # may repeat an existing pair: a parallel edge
    return make_graph(n, links)


def grid(side: int, cost: int = 10) -> TopoGraph:
    """side x side 4-connected lattice, ``cost`` px between neighbours."""
    vertices = [Vertex(r * side + c, 10.0 * c, 10.0 * r) for r in range(side) for c in range(side)]
    edges = []
    for r, c in itertools.product(range(side), range(side)):
        v = r * side + c
        for dr, dc, there, back in ((0, 1, "E", "W"), (1, 0, "S", "N")):
            if r + dr < side and c + dc < side:
                u = v + dr * side + dc
                vertices[v].neighbors.append(Neighbor(u, there, cost))
                vertices[u].neighbors.append(Neighbor(v, back, cost))
                edges.append(Edge(v, u, cost, float(cost), 0, 0))
    return TopoGraph(vertices, edges, MapInfo(10 * side + 10, 10 * side + 10, 0.05))


def reference_costs(graph: TopoGraph) -> list[list[float]]:
    """networkx's Dijkstra over the neighbour tables (costs as listed on the departing
    side; the cheapest of parallel edges)."""
    g = nx.MultiDiGraph()
    g.add_nodes_from(range(graph.n_vertices))
    for v in graph.vertices:
        for nb in v.neighbors:
            g.add_edge(v.id, nb.id, weight=nb.weight_px)
    out = []
    for s in range(graph.n_vertices):
        lengths = nx.single_source_dijkstra_path_length(g, s, weight="weight")
        out.append([float(lengths.get(v, np.inf)) for v in range(graph.n_vertices)])
    return out


def reference_spread(costs: list[list[float]], first: int, k: int) -> list[int]:
    """The placement rule, plainly: the vertex farthest from its nearest chosen one,
    lowest id on a tie."""
    chosen = [first]
    while len(chosen) < k:
        gaps = [
            (min(costs[c][v] for c in chosen), -v) for v in range(len(costs)) if v not in chosen
        ]
        chosen.append(-max(gaps)[1])
    return chosen


# ---- by hand ---------------------------------------------------------------------------
def test_spread_on_a_line_by_hand():
    """0 -10- 1 -20- 2 -5- 3. From 0: costs 0 10 30 35, so 3; nearest of {0, 3}: 0 10 5 0,
    so 1; then 2. From 2: costs 30 20 0 5: 0; nearest of {2, 0}: 0 10 0 5: 1; then 3."""
    lay = Layout(four_vertex_line())
    assert spread(lay, 4, 0) == [0, 3, 1, 2]
    assert spread(lay, 4, 2) == [2, 0, 1, 3]
    assert spread(lay, 1, 3) == [3]


def test_spread_on_a_cycle_breaks_ties_by_lowest_id():
    """5-cycle 0-1-2-3-4-0 with costs 20 30 30 50 30. From 0: 0 20 50 80 30 (3 is 80 both
    ways round); nearest of {0, 3}: 0 20 30 0 30, a tie of 2 and 4: 2; then
    0 20 0 0 30: 4; then 1."""
    lay = Layout(cycle_graph())
    assert spread(lay, 5, 0) == [0, 3, 2, 4, 1]
    assert spread(lay, 3, 0) == [0, 3, 2]


def test_spread_measures_costs_from_the_chosen_vertices():
    """Star centre 1, leaves 0, 2, 3; one-way costs 0<->1 10/10, 1->2 30, 2->1 5,
    1->3 20, 3->1 40. From 0, leaving: 2 costs 40, 3 costs 30, so 2 (costs towards 0
    would have picked 3: 15 against 50)."""
    lay = Layout(make_graph(4, [(0, 1, 10, 10), (1, 2, 30, 5), (1, 3, 20, 40)]))
    assert dijkstra(lay, 0) == [0.0, 10.0, 40.0, 30.0]
    assert spread(lay, 2, 0) == [0, 2]
    # then nearest of {0, 2}: 0 10 0 30 (2 -> 1 -> 3 = 25 is nearer): 3, then 1
    assert spread(lay, 4, 0) == [0, 2, 3, 1]


def test_parallel_edges_count_at_their_cheapest():
    """0 and 1 joined twice (costs 50 and 7), 1 -4- 2: from 0, 1 is at 7 and 2 at 11."""
    lay = Layout(make_graph(3, [(0, 1, 50, 50), (0, 1, 7, 7), (1, 2, 4, 4)]))
    for buckets in QUEUES:
        assert distances_from(lay, 0, buckets).tolist() == [0.0, 7.0, 11.0]
    assert spread(lay, 3, 1) == [1, 0, 2]  # 0 at 7, 2 at 4


# ---- against a plain reference ---------------------------------------------------------
@pytest.mark.parametrize("max_cost", [3, 40, 5000])
def test_costs_and_spread_equal_a_plain_dijkstra_on_random_graphs(max_cost):
    rng = np.random.default_rng(max_cost)
    for n in (2, 5, 17, 60):
        graph = random_graph(rng, n, max_cost)
        lay = Layout(graph)
        costs = reference_costs(graph)
        for s in range(n):
            for buckets in QUEUES:
                assert distances_from(lay, s, buckets).tolist() == costs[s]
            assert dijkstra(lay, s) == costs[s]
            assert shortest_path_tree(lay, s)[0].tolist() == costs[s]
        for first in rng.choice(n, size=min(n, 6), replace=False).tolist():
            k = int(rng.integers(1, n + 1))
            expected = reference_spread(costs, first, k)
            for buckets in QUEUES:
                assert farthest_points(lay, first, k, buckets) == expected


def test_a_grid_uses_the_bucket_queue_and_huge_costs_the_heap():
    rows = compressed_rows(Layout(grid(12)))
    assert rows.buckets == 11  # costs 10: buckets 0..10
    assert compressed_rows(Layout(make_graph(3, [(0, 1, 10**6, 1), (1, 2, 1, 1)]))).buckets == 0


def test_spread_on_a_grid_equals_the_plain_rule():
    graph = grid(9)
    lay = Layout(graph)
    costs = reference_costs(graph)
    for first in (0, 4, 40, 80):
        expected = reference_spread(costs, first, 6)
        assert farthest_points(lay, first, 6, True) == expected
        assert farthest_points(lay, first, 6, False) == expected
    # from corner 0: the opposite corner 80 (160 px); then the anti-diagonal r + c = 8 is
    # 80 px from both, lowest id corner 8; then of it, rows >= 4 stay 80 px from all
    # three: (4, 4) = vertex 40
    assert spread(lay, 4, 0) == [0, 80, 8, 40]


# ---- seeding --------------------------------------------------------------------------
def test_same_seed_same_starts():
    a = TopoPatrolEnv(map="office", n_agents=4)
    b = TopoPatrolEnv(map="office", n_agents=4)
    firsts = set()
    for seed in range(12):
        a.reset(seed=seed)
        starts = list(a.sim.position)
        b.reset(seed=seed)
        assert list(b.sim.position) == starts
        a.reset(seed=seed + 100)
        a.reset(seed=seed)
        assert list(a.sim.position) == starts
        # the rule: a seeded first vertex, then the farthest-point placement from it
        assert starts == farthest_points(a.layout, starts[0], 4)
        assert len(set(starts)) == 4
        firsts.add(starts[0])
    assert len(firsts) > 6  # the first vertex does follow the seed


def test_spread_keeps_the_previous_placements():
    """Starts of reset(seed=s), s = 0..3, on a 9 x 9 grid with 4 agents, as the
    pure-Python placement gave them before it was compiled (same seed, same starts)."""
    env = TopoPatrolEnv(map=grid(9), n_agents=4)
    got = []
    for seed in range(4):
        env.reset(seed=seed)
        got.append(list(env.sim.position))
    assert got == [[68, 0, 17, 30], [38, 8, 79, 0], [67, 0, 17, 21], [65, 8, 0, 80]]


def test_spread_needs_a_generator():
    lay = Layout(four_vertex_line())
    with pytest.raises(ValueError, match="seeded generator"):
        start_vertices(lay, 2, "spread", None)


# ---- the per-layout cache ---------------------------------------------------------------
def test_the_cache_is_per_layout():
    """Two maps of the same shape with different costs: each layout's arrays are its own
    (built once, then reused), and each placement follows its own costs."""
    cheap_right = Layout(make_graph(4, [(0, 1, 1, 1), (1, 2, 1, 1), (2, 3, 1, 1), (0, 3, 9, 9)]))
    cheap_left = Layout(make_graph(4, [(0, 1, 9, 9), (1, 2, 1, 1), (2, 3, 1, 1), (0, 3, 1, 1)]))
    rows = compressed_rows(cheap_right)
    assert compressed_rows(cheap_right) is rows
    assert compressed_rows(cheap_left) is not rows
    assert spread(cheap_right, 2, 0) == [0, 3]  # 3 is at 3 (0-1-2-3), 2 at 2
    assert spread(cheap_left, 2, 0) == [0, 1]  # 1 is at 3 (0-3-2-1), 2 at 2
    assert spread(cheap_right, 2, 0) == [0, 3]
    # one graph, two layouts: two caches
    graph = four_vertex_line()
    assert compressed_rows(Layout(graph)) is not compressed_rows(Layout(graph))


def test_the_cache_goes_with_its_layout():
    lay = Layout(cycle_graph())
    spread(lay, 3, 0)
    ref = weakref.ref(lay)
    del lay
    gc.collect()
    assert ref() is None


def test_the_arrays_are_read_only():
    rows = compressed_rows(Layout(cycle_graph()))
    for a in (rows.indptr, rows.indices, rows.weights):
        with pytest.raises(ValueError):
            a[0] = 1


@pytest.mark.parametrize(
    ("first", "k", "match"),
    [
        (-1, 2, "first: expected a vertex id 0..3"),
        (4, 2, "first"),
        (1.5, 2, "first"),
        (0, 0, "k must be an integer 1..4"),
        (0, 5, "k must be"),
        (0, True, "k must be"),
    ],
)
def test_bad_arguments_name_themselves(first, k, match):
    lay = Layout(four_vertex_line())
    with pytest.raises(ValueError, match=match):
        farthest_points(lay, first, k)


def test_distances_from_checks_its_source():
    lay = Layout(four_vertex_line())
    with pytest.raises(ValueError, match=r"source: expected a vertex id 0\.\.3, got 7"):
        distances_from(lay, 7)


@pytest.mark.parametrize(("neighbour", "cost"), [(7, 3), (1, -2)])
def test_a_neighbour_table_the_searches_cannot_trust_is_refused(neighbour, cost):
    graph = make_graph(3, [(0, 1, 4, 4), (1, 2, 4, 4)])
    graph.vertices[2].neighbors.append(Neighbor(neighbour, "S", cost))
    lay = Layout(graph, "patched")
    with pytest.raises(ValueError, match=f"patched: vertex 2 lists neighbour {neighbour} at cost"):
        spread(lay, 2, 0)


def test_warm_covers_the_signatures_of_spread_resets():
    from topo_gym.algorithms import _farthest_points, _lower_from
    from topo_gym.env import TopoPatrolEnv
    from topo_gym.warm import warm

    seconds, _ = warm()
    assert seconds > 0
    kernels = (_lower_from, _farthest_points)
    before = [list(k.signatures) for k in kernels]
    assert all(before)
    for graph in (grid(7), grid(12, cost=3)):  # the bucket queue as well as the heap
        TopoPatrolEnv(graph, n_agents=4).reset(seed=1)
    assert [list(k.signatures) for k in kernels] == before
