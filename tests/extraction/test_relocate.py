"""Junction relocation (extraction.stages.relocate): hand-drawn cases with exact answers."""

from __future__ import annotations

import numpy as np
import pytest
from graphs import drawn, route
from test_invariants import check_invariants

from extraction import extract
from extraction.branches import Branch, Skeleton
from extraction.graph import pixel_line
from extraction.stages.relocate import relocate_junctions


def t_junction_map() -> np.ndarray:
    """A 9 px corridor (centre row 14) meeting a 25 px wide stem (centre col 52)."""
    img = np.zeros((80, 120), np.uint8)
    img[10:19, 5:115] = 255
    img[19:75, 40:65] = 255
    return img


def junctions(graph) -> list[tuple[int, int, int]]:
    return [(int(v.col), int(v.row), v.degree) for v in graph.vertices if v.degree >= 3]


def test_t_junction_moves_onto_the_corridor_centre_line():
    ex = extract(t_junction_map(), "plan", resolution=0.05, spur_min_m=0.2)
    assert junctions(ex.graph) == [(52, 14, 3)]
    check_invariants(ex)
    # the routes are straight: the stem's weight is its length from the centre line
    weights = sorted(e.weight_px for e in ex.graph.edges)
    ends = sorted((int(v.col), int(v.row)) for v in ex.graph.vertices if v.degree == 1)
    assert ends == [(9, 14), (52, 62), (110, 14)]
    assert weights == [52 - 9, 62 - 14, 110 - 52]


def test_without_relocation_the_junction_bends_into_the_stem():
    ex = extract(
        t_junction_map(), "plan", resolution=0.05, spur_min_m=0.2, relocate_junctions=False
    )
    ((col, row, degree),) = junctions(ex.graph)
    assert (col, degree) == (52, 3) and row >= 14 + 4


def test_symmetric_crossing_stays_where_it_is():
    img = np.zeros((61, 61), np.uint8)
    img[26:35, 3:58] = 255
    img[3:58, 26:35] = 255
    for relocate in (True, False):
        g = extract(img, "plan", resolution=0.05, spur_min_m=0.2, relocate_junctions=relocate).graph
        assert junctions(g) == [(30, 30, 4)]


def assert_routes_join_their_vertices(sk: Skeleton) -> None:
    """Every route runs from its u's pixel to its v's pixel, 8-connected."""
    for b in sk.branches:
        assert tuple(b.path[0]) == sk.positions[b.u] and tuple(b.path[-1]) == sk.positions[b.v]
        assert (np.abs(np.diff(b.path, axis=0)).max(axis=1) == 1).all()


def hand_skeleton() -> tuple[Skeleton, np.ndarray]:
    """Three branches whose far parts meet at (20, 10); the junction sits at (20, 16)."""
    j = (20, 16)
    positions = [j, (0, 10), (40, 10), (20, 39)]
    branches = [
        Branch(0, 1, route(j, (14, 10), (0, 10))),
        Branch(0, 2, route(j, (26, 10), (40, 10))),
        Branch(3, 0, route((20, 39), j)),
    ]
    pixels = [np.array([p]) for p in positions]
    return Skeleton(positions, branches, pixels), drawn(branches, (40, 41))


def test_relocate_on_a_hand_built_skeleton():
    sk, image = hand_skeleton()
    before = [b.path.copy() for b in sk.branches]
    free = np.ones(image.shape, dtype=bool)
    dist = np.full(image.shape, 8.0, dtype=np.float32)
    original = image.copy()
    out, moved = relocate_junctions(sk, image, free, dist)
    assert out.positions[0] == (20, 10)
    assert out.positions[1:] == sk.positions[1:]
    assert_routes_join_their_vertices(out)
    # the new skeleton image is exactly the new routes; the input image is not modified
    assert np.array_equal(moved, drawn(out.branches, image.shape))
    assert np.array_equal(image, original)
    # the input skeleton's routes are not modified
    assert all(np.array_equal(a, b.path) for a, b in zip(before, sk.branches, strict=True))


@pytest.mark.parametrize("blocked", [(20, 10), (20, 13)])
def test_relocation_refused_through_an_obstacle(blocked):
    sk, image = hand_skeleton()
    original = image.copy()
    free = np.ones(image.shape, dtype=bool)
    free[blocked[1], blocked[0]] = False
    out, kept = relocate_junctions(sk, image, free, np.full(image.shape, 8.0, dtype=np.float32))
    assert out.positions == sk.positions
    assert np.array_equal(kept, original)
    assert np.array_equal(image, original)


def test_relocation_refused_beyond_max_shift():
    sk, image = hand_skeleton()
    dist = np.full(image.shape, 8.0, dtype=np.float32)
    out, kept = relocate_junctions(sk, image, np.ones(image.shape, bool), dist, max_shift=0.5)
    assert out.positions == sk.positions
    assert np.array_equal(kept, image)


@pytest.mark.parametrize("b", [(0, 0), (5, 0), (0, -4), (7, 3), (-6, 11), (2, -9)])
def test_pixel_line(b):
    line = pixel_line((0, 0), b)
    assert tuple(line[0]) == (0, 0) and tuple(line[-1]) == b
    assert len(line) == max(abs(b[0]), abs(b[1])) + 1
    if len(line) > 1:
        assert (np.abs(np.diff(line, axis=0)).max(axis=1) == 1).all()


def dip_skeleton() -> tuple[Skeleton, np.ndarray]:
    """A corridor (row 20) passing over a wide opening: its left part hangs from the
    junction J2 = (20, 28) below it, where a loop's two sides (cols 14 and 26) start;
    J1 = (28, 20) on the corridor has the right part, a branch up and the link to J2."""
    j1, j2 = (28, 20), (20, 28)
    positions = [j1, j2, (0, 20), (28, 0), (60, 20), (14, 60), (26, 60)]
    branches = [
        Branch(0, 3, route(j1, (28, 0))),
        Branch(0, 4, route(j1, (60, 20))),
        Branch(0, 1, route(j1, j2)),
        Branch(1, 2, route(j2, (12, 20), (0, 20))),
        Branch(1, 5, route(j2, (14, 34), (14, 60))),
        Branch(1, 6, route(j2, (26, 34), (26, 60))),
    ]
    pixels = [np.array([p]) for p in positions]
    return Skeleton(positions, branches, pixels), drawn(branches, (61, 61))


def test_junction_on_the_corridor_takes_over_the_corridor_branch():
    sk, image = dip_skeleton()
    dist = np.full(image.shape, 12.0, dtype=np.float32)
    original = image.copy()
    out, moved = relocate_junctions(sk, image, np.ones(image.shape, bool), dist)
    assert out.positions == sk.positions  # nobody moves: J1 is where its lines meet
    assert out.degrees().tolist() == [4, 3, 1, 1, 1, 1, 1]
    (left,) = [b for b in out.branches if 2 in (b.u, b.v)]
    assert {left.u, left.v} == {0, 2}
    assert set(left.path[:, 1].tolist()) == {20}  # straight along the corridor
    assert len(left.path) == 29
    assert_routes_join_their_vertices(out)
    assert np.array_equal(moved, drawn(out.branches, image.shape))
    assert np.array_equal(image, original)


def test_take_over_refused_when_the_new_route_would_cross_an_obstacle():
    sk, image = dip_skeleton()
    free = np.ones(image.shape, dtype=bool)
    free[20, 18] = False  # on the straight corridor line the left branch would take
    out, _ = relocate_junctions(sk, image, free, np.full(image.shape, 12.0, dtype=np.float32))
    assert out.degrees().tolist() == [3, 4, 1, 1, 1, 1, 1]


def test_ids_stay_python_ints():
    g = extract(t_junction_map(), "plan", resolution=0.05, spur_min_m=0.2).graph
    assert all(type(nb.id) is int for v in g.vertices for nb in v.neighbors)
    assert all(type(e.u) is int and type(e.v) is int for e in g.edges)


def short_stem_skeleton() -> tuple[Skeleton, np.ndarray]:
    """A corridor (row 10) whose junction sits at (20, 12), 2 px below it, on a stem
    only 5 px long: too short for the lines fitted 1-3 clearances out."""
    j = (20, 12)
    positions = [j, (0, 10), (40, 10), (20, 17)]
    branches = [
        Branch(0, 1, route(j, (18, 10), (0, 10))),
        Branch(0, 2, route(j, (22, 10), (40, 10))),
        Branch(0, 3, route(j, (20, 17))),
    ]
    pixels = [np.array([p]) for p in positions]
    return Skeleton(positions, branches, pixels), drawn(branches, (30, 41))


@pytest.mark.parametrize("fallback, where", [((0.3, 0.8), (20, 10)), (None, (20, 12))])
def test_a_short_branch_uses_the_nearer_lines(fallback, where):
    sk, image = short_stem_skeleton()
    dist = np.full(image.shape, 8.0, dtype=np.float32)
    original = image.copy()
    out, moved = relocate_junctions(sk, image, np.ones(image.shape, bool), dist, fallback=fallback)
    assert out.positions[0] == where
    assert out.positions[1:] == sk.positions[1:]
    assert_routes_join_their_vertices(out)
    assert np.array_equal(moved, drawn(out.branches, image.shape))
    assert np.array_equal(image, original)
