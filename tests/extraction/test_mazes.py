"""Tests of the ground-truth maze generator and its contraction/matching helpers."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
import yaml
from mazes import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    PlainGraph,
    contract_degree2,
    graph_from_topograph,
    greedy_pairs,
    make_maze,
    match_graphs,
    maze_to_files,
)

SEEDS = range(12)


def _cycle_rank(graph: PlainGraph) -> int:
    """E - V + C of a multigraph."""
    parent = list(range(graph.n_vertices))

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for u, v, _ in graph.edges:
        parent[find(u)] = find(v)
    components = len({find(i) for i in range(graph.n_vertices)})
    return len(graph.edges) - graph.n_vertices + components


def _holes(image: np.ndarray) -> int:
    """Number of non-free regions (8-connected) enclosed by free space."""
    n, _ = cv2.connectedComponents((image != FREE).astype(np.uint8), connectivity=8)
    return n - 2  # minus the background label and the outside (border wall + unknown)


# ---- the generator ---------------------------------------------------------------------------
@pytest.mark.parametrize("seed", [0, 7])
def test_deterministic_per_seed(seed):
    a, b = make_maze(seed), make_maze(seed)
    assert np.array_equal(a.image, b.image)
    assert np.array_equal(a.truth_vertices, b.truth_vertices)
    assert np.array_equal(a.truth_degrees, b.truth_degrees)
    assert a.truth_edges == b.truth_edges
    c = make_maze(seed + 1)
    assert c.image.shape != a.image.shape or not np.array_equal(c.image, a.image)


def test_noise_does_not_change_the_layout():
    noisy = make_maze(3)
    clean = make_maze(3, specks=False, bumps=False)
    assert noisy.image.shape == clean.image.shape
    assert np.array_equal(noisy.truth_vertices, clean.truth_vertices)
    assert noisy.truth_edges == clean.truth_edges


@pytest.mark.parametrize("seed", SEEDS)
def test_image_format_and_border(seed):
    maze = make_maze(seed)
    img = maze.image
    assert img.dtype == np.uint8 and img.ndim == 2
    assert max(img.shape) <= 800
    assert set(np.unique(img).tolist()) <= {FREE, OCCUPIED, UNKNOWN}
    assert maze.resolution == 0.05
    # Unknown margin on the image border, then a wall border all around the building.
    assert (img[0, :] == UNKNOWN).all() and (img[-1, :] == UNKNOWN).all()
    assert (img[:, 0] == UNKNOWN).all() and (img[:, -1] == UNKNOWN).all()
    known = np.argwhere(img != UNKNOWN)
    (r0, c0), (r1, c1) = known.min(axis=0), known.max(axis=0)
    building = img[r0 : r1 + 1, c0 : c1 + 1]
    assert (building != UNKNOWN).all()
    assert (building[0, :] == OCCUPIED).all() and (building[-1, :] == OCCUPIED).all()
    assert (building[:, 0] == OCCUPIED).all() and (building[:, -1] == OCCUPIED).all()
    # No free pixel touches the unknown margin.
    near_free = cv2.dilate((img == FREE).astype(np.uint8), np.ones((3, 3), np.uint8))
    assert not (near_free.astype(bool) & (img == UNKNOWN)).any()


def test_no_unknown_margin():
    img = make_maze(1, unknown_margin_px=0).image
    assert not (img == UNKNOWN).any()
    assert (img[0, :] == OCCUPIED).all() and (img[:, -1] == OCCUPIED).all()


@pytest.mark.parametrize("seed", SEEDS)
def test_truth_degrees_match_edge_list(seed):
    maze = make_maze(seed)
    k = len(maze.truth_vertices)
    assert maze.truth_vertices.shape == (k, 2) and maze.truth_degrees.shape == (k,)
    deg = np.zeros(k, dtype=np.int64)
    for u, v, length in maze.truth_edges:
        assert 0 <= u < k and 0 <= v < k and length > 0
        deg[u] += 1
        deg[v] += 1
    assert np.array_equal(deg, maze.truth_degrees)
    assert set(deg.tolist()) <= {1, 3, 4}
    assert (deg == 1).any() and (deg >= 3).any()


@pytest.mark.parametrize("seed", SEEDS)
def test_truth_vertices_are_free_pixels(seed):
    maze = make_maze(seed)
    for c, r in maze.truth_vertices:
        for rr in {math.floor(r), math.ceil(r)}:
            for cc in {math.floor(c), math.ceil(c)}:
                assert maze.image[rr, cc] == FREE, (c, r)


@pytest.mark.parametrize("seed", SEEDS)
def test_truth_lengths_are_centreline_lengths(seed):
    maze = make_maze(seed)
    s, w = maze.lattice_spacing_px, maze.corridor_width_px
    raw = maze.raw
    for _, _, length in raw.edges:
        assert length == s or s // 2 <= length <= s - 2 * w
    for u, v, length in raw.edges:  # centres lie on one axis-aligned line, length apart
        du, dv = raw.vertices[u], raw.vertices[v]
        assert (du[0] == dv[0]) != (du[1] == dv[1])
        assert np.abs(du - dv).sum() == length
    total = sum(length for _, _, length in maze.truth_edges)
    assert total == pytest.approx(sum(length for _, _, length in raw.edges))


@pytest.mark.parametrize("seed", SEEDS)
def test_dead_end_vertex_is_half_a_width_inside_the_end_wall(seed):
    maze = make_maze(seed, specks=False, bumps=False)
    w = maze.corridor_width_px
    raw = maze.raw
    deg = raw.degrees
    for u, v, _ in raw.edges:
        for end, other in ((u, v), (v, u)):
            if deg[end] != 1:
                continue
            p = raw.vertices[end]
            step = np.sign(p - raw.vertices[other])  # away from the corridor
            inside = p + step * (w / 2 - 0.5)  # last free pixel centre
            outside = p + step * (w / 2 + 0.5)  # first wall pixel centre
            lateral = np.array([step[1], step[0]]) * (w / 2 - 0.5)
            for q, value in (
                (inside, FREE),
                (outside, OCCUPIED),
                (p + lateral, FREE),
                (p - lateral, FREE),
            ):
                c, r = (int(x) for x in np.rint(q))
                assert maze.image[r, c] == value, (p, q)
            c, r = (int(x) for x in np.rint(p + np.array([step[1], step[0]]) * (w / 2 + 0.5)))
            assert maze.image[r, c] == OCCUPIED


@pytest.mark.parametrize("seed", range(40))
def test_free_space_topology_matches_truth(seed):
    maze = make_maze(seed, specks=False)  # bumps and dents do not change the topology
    n, _ = cv2.connectedComponents((maze.image == FREE).astype(np.uint8), connectivity=4)
    assert n == 2
    assert _holes(maze.image) == _cycle_rank(maze.truth) == _cycle_rank(maze.raw)


def test_loops_and_dead_ends_switches():
    for seed in SEEDS:
        tree = make_maze(seed, loops=False, specks=False)
        assert _cycle_rank(tree.truth) == 0 and _holes(tree.image) == 0
        looped = make_maze(seed, specks=False)
        assert _cycle_rank(looped.truth) >= 1
        plain = make_maze(seed, dead_ends=False)
        assert all(length == plain.lattice_spacing_px for _, _, length in plain.raw.edges)
        stubbed = make_maze(seed)
        assert any(length < stubbed.lattice_spacing_px for _, _, length in stubbed.raw.edges)


@pytest.mark.parametrize("n_junctions", [1, 4, 10, 40])
def test_junction_count_and_size_limit(n_junctions):
    maze = make_maze(5, n_junctions=n_junctions)
    assert max(maze.image.shape) <= 800
    assert maze.truth_degrees.max() <= 4
    if n_junctions <= 10:
        assert (maze.truth_degrees >= 3).sum() >= n_junctions


@pytest.mark.parametrize("width", [8, 12, 13])
def test_other_corridor_widths(width):
    maze = make_maze(2, corridor_width_px=width, lattice_spacing_px=max(80, 6 * width))
    assert maze.corridor_width_px == width
    free_rows = (maze.image == FREE).sum(axis=0)
    assert free_rows.max() > 0
    c, r = (int(x) for x in np.rint(maze.truth_vertices[0]))
    assert maze.image[r, c] == FREE


def test_bad_parameters():
    with pytest.raises(ValueError, match="lattice_spacing_px"):
        make_maze(0, corridor_width_px=20, lattice_spacing_px=80)
    with pytest.raises(ValueError, match="n_junctions"):
        make_maze(0, n_junctions=0)
    with pytest.raises(ValueError, match="corridor_width_px"):
        make_maze(0, corridor_width_px=2)


@pytest.mark.parametrize("seed", range(40))
def test_bumps_are_small_and_away_from_nodes(seed):
    clean = make_maze(seed, specks=False, bumps=False)
    bumpy = make_maze(seed, specks=False, bumps=True)
    w = clean.corridor_width_px
    diff = np.argwhere(clean.image != bumpy.image)  # (row, col)
    if len(diff) == 0:
        return
    centres = clean.raw.vertices  # (col, row)
    d = np.hypot(
        diff[:, None, 1] - centres[None, :, 0], diff[:, None, 0] - centres[None, :, 1]
    ).min(axis=1)
    assert d.min() >= 2 * w
    free = (clean.image == FREE).astype(np.uint8)
    depth_in = cv2.distanceTransform(free, cv2.DIST_C, 3)  # steps to the nearest wall
    depth_out = cv2.distanceTransform(1 - free, cv2.DIST_C, 3)  # steps to the nearest free
    for r, c in diff:
        if clean.image[r, c] == FREE:  # a bump
            assert bumpy.image[r, c] == OCCUPIED and depth_in[r, c] <= w // 4
        else:  # a dent
            assert bumpy.image[r, c] == FREE and depth_out[r, c] <= w // 4
    # Each bump or dent is a separate solid rectangle of at most 3 x 3 px.
    changed = (clean.image != bumpy.image).astype(np.uint8)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(changed, connectivity=8)
    for k in range(1, n):
        x, y, bw, bh, area = stats[k]
        assert bw <= 3 and bh <= 3 and area == bw * bh
        assert len(np.unique(clean.image[labels == k])) == 1


@pytest.mark.parametrize("seed", SEEDS)
def test_specks_and_holes_are_small_and_isolated(seed):
    clean = make_maze(seed, specks=False, bumps=False)
    noisy = make_maze(seed, specks=True, bumps=False)
    specks = (clean.image == FREE) & (noisy.image == OCCUPIED)
    holes = (clean.image == OCCUPIED) & (noisy.image == FREE)
    assert specks.any() and holes.any()
    assert not ((clean.image != noisy.image) & ~specks & ~holes).any()
    for mask in (specks, holes):
        n, _, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
        assert (stats[1:, cv2.CC_STAT_WIDTH] <= 2).all()
        assert (stats[1:, cv2.CC_STAT_HEIGHT] <= 2).all()
    # >= 2 px of free around a speck, >= 2 px of wall around a hole.
    wall = (noisy.image == OCCUPIED).astype(np.uint8)
    ring = cv2.dilate(specks.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool) & ~specks
    assert (noisy.image[ring] == FREE).all()
    ring = cv2.dilate(holes.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool) & ~holes
    assert (wall.astype(bool)[ring]).all()


def test_maze_to_files(tmp_path):
    maze = make_maze(4)
    path = maze_to_files(maze, tmp_path / "sub", "m4")
    assert path == tmp_path / "sub" / "m4.yaml"
    meta = yaml.safe_load(path.read_text())
    assert meta == {
        "image": "m4.pgm",
        "resolution": 0.05,
        "origin": [0.0, 0.0, 0.0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    }
    raw = (tmp_path / "sub" / "m4.pgm").read_bytes()
    assert raw.startswith(b"P5")
    back = cv2.imread(str(tmp_path / "sub" / "m4.pgm"), cv2.IMREAD_UNCHANGED)
    assert np.array_equal(back, maze.image)


# ---- contraction -----------------------------------------------------------------------------
def _g(points, edges) -> PlainGraph:
    return PlainGraph(np.array(points, dtype=float), edges)


def _edge_set(graph: PlainGraph) -> list[tuple[int, int, float]]:
    return sorted((min(u, v), max(u, v), length) for u, v, length in graph.edges)


def test_contract_path_and_corner():
    # 0 - 1 - 2 - 3 with a corner at 2: one edge, lengths summed.
    g = _g([(0, 0), (10, 0), (20, 0), (20, 5)], [(0, 1, 10.0), (1, 2, 10.0), (2, 3, 5.0)])
    c = contract_degree2(g)
    assert c.vertices.tolist() == [[0, 0], [20, 5]]
    assert _edge_set(c) == [(0, 1, 25.0)]
    assert c.degrees.tolist() == [1, 1]


def test_contract_star_keeps_junction():
    g = _g(
        [(0, 0), (5, 0), (10, 0), (0, 5), (0, 9), (-3, 0)],
        [(0, 1, 5.0), (1, 2, 5.0), (0, 3, 5.0), (3, 4, 4.0), (0, 5, 3.0)],
    )
    c = contract_degree2(g)
    assert c.vertices.tolist() == [[0, 0], [10, 0], [0, 9], [-3, 0]]
    assert _edge_set(c) == [(0, 1, 10.0), (0, 2, 9.0), (0, 3, 3.0)]
    assert c.degrees.tolist() == [3, 1, 1, 1]


def test_contract_parallel_paths_give_a_multi_edge():
    # A square 0-1-2-3 with tails at 0 and 2: two parallel 0-2 edges.
    g = _g(
        [(0, 0), (1, 0), (1, 1), (0, 1), (-1, 0), (2, 1)],
        [(0, 1, 1.0), (1, 2, 1.0), (2, 3, 1.5), (3, 0, 1.5), (0, 4, 1.0), (2, 5, 1.0)],
    )
    c = contract_degree2(g)
    assert len(c.vertices) == 4
    assert _edge_set(c) == [(0, 1, 2.0), (0, 1, 3.0), (0, 2, 1.0), (1, 3, 1.0)]
    assert c.degrees.tolist() == [3, 3, 1, 1]


def test_contract_cycle_through_one_junction_is_a_self_loop():
    g = _g(
        [(0, 0), (1, 0), (1, 1), (0, 1), (-1, 0)],
        [(0, 1, 1.0), (1, 2, 1.0), (2, 3, 1.0), (3, 0, 1.0), (0, 4, 2.0)],
    )
    c = contract_degree2(g)
    assert _edge_set(c) == [(0, 0, 4.0), (0, 1, 2.0)]
    assert c.degrees.tolist() == [3, 1]


def test_contract_pure_cycle_and_existing_self_loop():
    ring = _g([(0, 0), (1, 0), (1, 1)], [(1, 2, 1.0), (2, 0, 1.0), (0, 1, 1.0)])
    c = contract_degree2(ring)
    assert c.vertices.tolist() == [[1, 0]]
    assert _edge_set(c) == [(0, 0, 3.0)]
    loop = _g([(0, 0), (3, 0)], [(0, 0, 7.0), (0, 1, 3.0)])
    c = contract_degree2(loop)
    assert _edge_set(c) == [(0, 0, 7.0), (0, 1, 3.0)]
    assert c.degrees.tolist() == [3, 1]


def test_contract_is_idempotent_on_mazes():
    maze = make_maze(9)
    again = contract_degree2(maze.truth)
    assert np.array_equal(again.vertices, maze.truth_vertices)
    assert _edge_set(again) == _edge_set(maze.truth)


def test_graph_from_topograph_duck_typed():
    class V:
        def __init__(self, col, row):
            self.col, self.row = col, row

    class E:
        def __init__(self, u, v, length_px):
            self.u, self.v, self.length_px = u, v, length_px

    class G:
        vertices = [V(1.0, 2.0), V(3.0, 4.0)]
        edges = [E(0, 1, 2.5)]

    g = graph_from_topograph(G())
    assert g.vertices.tolist() == [[1.0, 2.0], [3.0, 4.0]]
    assert g.edges == [(0, 1, 2.5)]


# ---- matching --------------------------------------------------------------------------------
TRUTH = _g(
    [(0, 0), (100, 0), (100, 80), (200, 0)],
    [(0, 1, 100.0), (1, 2, 80.0), (1, 3, 100.0)],
)


def test_greedy_pairs_nearest_first():
    a = np.array([(0, 0), (10, 0)], dtype=float)
    b = np.array([(9, 0), (30, 0), (1, 0)], dtype=float)
    assert greedy_pairs(a, b, max_dist=12) == {0: 2, 1: 0}
    # Nearest first: (1, 0) at 1 px takes b0 before a0 (9 px) could.
    assert greedy_pairs(np.array([(0, 0), (8, 0)], float), np.array([(9, 0)], float), 12) == {1: 0}
    assert greedy_pairs(a, b, max_dist=0.5) == {}


def test_match_identical_and_relabelled():
    assert match_graphs(TRUTH, TRUTH, max_dist=12).ok
    # Found graph: vertices permuted, moved a few px, lengths within 15%.
    found = _g(
        [(201, 2), (98, 3), (3, -1), (100, 84)],
        [(2, 1, 92.0), (0, 1, 110.0), (1, 3, 75.0)],
    )
    report = match_graphs(TRUTH, found, max_dist=12)
    assert report.ok, report.summary()
    assert report.pairs == {0: 2, 1: 1, 2: 3, 3: 0}


def test_match_reports_far_vertex_and_extra_vertex():
    far = _g(TRUTH.vertices + np.array([[0, 0], [0, 0], [0, 20], [0, 0]]), TRUTH.edges)
    report = match_graphs(TRUTH, far, max_dist=12)
    assert not report.ok and any("no found vertex" in p for p in report.problems)
    extra = _g(
        np.vstack([TRUTH.vertices, [(100, 40)]]),
        [(0, 1, 100.0), (1, 4, 40.0), (4, 2, 40.0), (1, 3, 100.0)],
    )
    report = match_graphs(TRUTH, extra, max_dist=12)
    assert not report.ok and any("5 vertices found" in p for p in report.problems)
    # ...which contraction repairs.
    assert match_graphs(TRUTH, contract_degree2(extra), max_dist=12).ok


def test_match_reports_degree_edges_and_lengths():
    rewired = _g(TRUTH.vertices, [(0, 1, 100.0), (1, 2, 80.0), (2, 3, 100.0)])
    report = match_graphs(TRUTH, rewired, max_dist=12)
    assert any("degree" in p for p in report.problems)
    assert any("expected" in p and "found" in p for p in report.problems)
    long = _g(TRUTH.vertices, [(0, 1, 100.0), (1, 2, 95.0), (1, 3, 100.0)])
    report = match_graphs(TRUTH, long, max_dist=12)
    assert report.problems == ["truth edge 1-2: length 95.0 found, 80.0 expected (+19%)"]
    assert match_graphs(TRUTH, long, max_dist=12, dead_end_slack_px=4).ok
    doubled = _g(TRUTH.vertices, [*TRUTH.edges, (1, 3, 100.0)])
    report = match_graphs(TRUTH, doubled, max_dist=12)
    assert any("1 expected, 2 found" in p for p in report.problems)


def test_match_parallel_edges_pair_by_length():
    truth = _g([(0, 0), (50, 0)], [(0, 1, 50.0), (0, 1, 90.0), (0, 1, 70.0)])
    found = _g([(0, 0), (50, 0)], [(1, 0, 88.0), (0, 1, 52.0), (0, 1, 71.0)])
    assert match_graphs(truth, found, max_dist=5).ok


def test_maze_truth_matches_itself_after_jitter():
    maze = make_maze(11)
    rng = np.random.default_rng(0)
    jitter = maze.truth_vertices + rng.uniform(-3, 3, size=maze.truth_vertices.shape)
    found = _g(jitter, [(v, u, length * 1.05) for u, v, length in maze.truth_edges])
    report = match_graphs(maze.truth, found, max_dist=maze.corridor_width_px)
    assert report.ok, report.summary()
