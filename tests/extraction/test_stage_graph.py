"""Stage ``graph``: build_graph's compass directions and weights.

Pure functions: every test also checks that the inputs are left as they were
(docs/design.md, "Pipeline"; docs/extraction.md, "The stages"). Skeleton pictures
use ``#`` for a skeleton (or free) pixel and ``.`` for background; arrays handed to
the kernels and the vertex and trace stages are padded by one background pixel,
as the pipeline hands them over.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from extraction.graph import DIRECTIONS, MapInfo, bearing_octant, build_graph


# ---- graph.build_graph ------------------------------------------------------------------------------
def straight(start: tuple[int, int], step: tuple[int, int], n: int) -> np.ndarray:
    return np.array([(start[0] + k * step[0], start[1] + k * step[1]) for k in range(n + 1)])


def test_build_graph_compass_directions():
    centre = (10, 10)
    info = MapInfo(21, 21, 0.05)
    positions = [centre]
    edges = []
    # (dcol, drow) of N NE E SE S SW W NW in the image frame (N = up = -row)
    steps = [(0, -1), (1, -1), (1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1)]
    for k, step in enumerate(steps):
        path = straight(centre, step, 6)
        positions.append(tuple(path[-1]))
        edges.append((0, k + 1, path))
    g = build_graph(positions, edges, info)
    assert g.problems() == []
    assert [nb.direction for nb in g.vertices[0].neighbors] == list(DIRECTIONS)
    assert [nb.id for nb in g.vertices[0].neighbors] == list(range(1, 9))
    opposite = {d: DIRECTIONS[(i + 4) % 8] for i, d in enumerate(DIRECTIONS)}
    for k, d in enumerate(DIRECTIONS):
        (back,) = g.vertices[k + 1].neighbors
        assert back == (0, opposite[d], 6)
    for e, (_, _, path) in zip(g.edges, edges, strict=True):
        assert e.weight_px == 6
        diagonal = e.path[1, 0] != e.path[0, 0] and e.path[1, 1] != e.path[0, 1]
        assert e.length_px == pytest.approx(6 * math.sqrt(2) if diagonal else 6.0)
        assert np.array_equal(e.path, path)


def test_build_graph_same_octant_gets_the_nearest_free_one():
    centre = (10, 10)
    positions = [centre, (10, 2), (12, 2), (10, 18)]
    north = straight(centre, (0, -1), 8)
    slightly_east_of_north = np.array(
        [(10, 10), (10, 9), (11, 8), (11, 7), (11, 6), (12, 5)] + [(12, r) for r in range(4, 1, -1)]
    )
    south = straight(centre, (0, 1), 8)
    g = build_graph(
        positions,
        [(0, 1, north), (0, 2, slightly_east_of_north), (0, 3, south)],
        MapInfo(21, 21, 0.05),
    )
    assert bearing_octant(2, -5) == 0  # both bearings fall in N
    dirs = [nb.direction for nb in g.vertices[0].neighbors]
    assert dirs == ["N", "NE", "S"]
    assert g.problems() == []


def test_build_graph_ties_go_clockwise():
    centre = (10, 10)
    paths = [straight(centre, (0, -1), 5) for _ in range(3)]
    g = build_graph([centre, (10, 5)], [(0, 1, p) for p in paths], MapInfo(21, 21, 0.05))
    # three edges due N at the centre: N, then NE (45 deg clockwise), then NW
    assert [nb.direction for nb in g.vertices[0].neighbors] == ["N", "NE", "NW"]
    assert [nb.direction for nb in g.vertices[1].neighbors] == ["S", "SW", "SE"]
    assert g.problems() == []  # multi-edges are allowed, told apart by direction


def test_build_graph_direction_lookahead():
    path = np.array([(0, 10), (1, 10), (2, 9), (3, 8), (4, 7), (5, 6), (6, 5)])
    positions = [(0, 10), (6, 5)]
    info = MapInfo(10, 12, 0.05)
    far = build_graph(positions, [(0, 1, path)], info, direction_lookahead=5)
    near = build_graph(positions, [(0, 1, path)], info, direction_lookahead=1)
    assert far.vertices[0].neighbors[0].direction == "NE"  # (5, -4): 51 deg
    assert near.vertices[0].neighbors[0].direction == "E"  # first step is due E
    assert far.edges[0].weight_px == near.edges[0].weight_px == 6


def test_build_graph_refuses_more_than_eight_edges():
    centre = (10, 10)
    paths = [straight(centre, (1, 0), 3) for _ in range(9)]
    with pytest.raises(ValueError, match="at most 8"):
        build_graph([centre, (13, 10)], [(0, 1, p) for p in paths], MapInfo(21, 21, 0.05))


def test_build_graph_does_not_modify_its_inputs():
    positions = [(0, 0), (3, 0)]
    path = straight((0, 0), (1, 0), 3)
    before = path.copy()
    g = build_graph(positions, [(0, 1, path)], MapInfo(5, 5, 0.1))
    assert np.array_equal(path, before)
    assert positions == [(0, 0), (3, 0)]
    assert g.n_vertices == 2 and g.n_edges == 1


@pytest.mark.parametrize(
    ("dcol", "drow", "octant"),
    [(0, -1, 0), (1, -1, 1), (1, 0, 2), (1, 1, 3), (0, 1, 4), (-1, 1, 5), (-1, 0, 6), (-1, -1, 7)]
    + [(math.tan(math.radians(22.4)), -1, 0), (math.tan(math.radians(22.6)), -1, 1)],
)
def test_bearing_octant(dcol, drow, octant):
    assert bearing_octant(dcol, drow) == octant
