"""Dead-end extension (extraction.stages.dead_ends): hand-drawn cases with exact answers."""

from __future__ import annotations

import numpy as np
import pytest
from graphs import drawn, route
from test_invariants import check_invariants
from test_relocate import t_junction_map

from extraction import extract
from extraction.branches import Branch, Skeleton
from extraction.stages.dead_ends import extend_dead_ends


def segment(a: tuple[int, int], b: tuple[int, int]) -> Skeleton:
    """One branch from ``a`` to ``b``: two dead ends."""
    return Skeleton([a, b], [Branch(0, 1, route(a, b))], [np.array([a]), np.array([b])])


def test_both_ends_of_a_segment_move_out_along_its_line():
    sk = segment((8, 5), (16, 5))
    free = np.ones((11, 30), dtype=bool)
    image = drawn(sk.branches, free.shape)
    original = image.copy()
    out, grown = extend_dead_ends(sk, image, free, steps=3)
    assert out.positions == [(5, 5), (19, 5)]
    (b,) = out.branches
    assert b.u == 0 and b.v == 1
    assert b.path.tolist() == route((5, 5), (19, 5)).tolist()
    assert [p.tolist() for p in out.vertex_pixels] == [[[5, 5]], [[19, 5]]]
    assert (grown == drawn(out.branches, free.shape)).all()
    # the input Skeleton and image are not modified
    assert (image == original).all()
    assert sk.positions == [(8, 5), (16, 5)] and len(sk.branches[0].path) == 9


def test_a_diagonal_end_moves_diagonally():
    sk = segment((4, 12), (10, 6))
    free = np.ones((20, 20), dtype=bool)
    out, _ = extend_dead_ends(sk, drawn(sk.branches, free.shape), free, steps=2)
    assert out.positions == [(2, 14), (12, 4)]


def test_growth_stops_at_an_obstacle_and_at_the_map_edge():
    sk = segment((8, 5), (16, 5))
    free = np.ones((11, 30), dtype=bool)
    free[5, 18] = False
    out, _ = extend_dead_ends(sk, drawn(sk.branches, free.shape), free, steps=3)
    assert out.positions[1] == (17, 5)
    sk = segment((3, 5), (16, 5))
    out, _ = extend_dead_ends(sk, drawn(sk.branches, free.shape), np.ones_like(free), steps=3)
    assert out.positions[0] == (1, 5)  # the outermost ring is never skeleton


def test_growth_touches_no_other_skeleton_pixel():
    sk = segment((8, 5), (16, 5))
    free = np.ones((11, 30), dtype=bool)
    image = drawn(sk.branches, free.shape)
    image[7, 19] = True  # 2 rows below the growth: out of reach
    out, _ = extend_dead_ends(sk, image, free, steps=3)
    assert out.positions[1] == (19, 5)
    image = drawn(sk.branches, free.shape)
    image[6, 20] = True  # 8-adjacent to (19, 5): growth stops at (18, 5)
    out, grown = extend_dead_ends(sk, image, free, steps=3)
    assert out.positions[1] == (18, 5)
    assert grown.sum() == 9 + 3 + 2 + 1  # route, left growth, right growth, the other pixel
    assert image.sum() == 9 + 1


def test_junctions_stay_and_zero_steps_is_a_no_op():
    # a T: junction 0 at (10, 5), dead ends at (2, 5), (18, 5), (10, 12)
    pos = [(10, 5), (2, 5), (18, 5), (10, 12)]
    branches = [Branch(0, k, route(pos[0], pos[k])) for k in (1, 2, 3)]
    sk = Skeleton(pos, branches, [np.array([p]) for p in pos])
    free = np.ones((20, 24), dtype=bool)
    out, _ = extend_dead_ends(sk, drawn(branches, free.shape), free, steps=2)
    assert out.positions == [(10, 5), (1, 5), (20, 5), (10, 14)]  # (0, 5) is the edge
    image = drawn(branches, free.shape)
    same, same_image = extend_dead_ends(sk, image, free, steps=0)
    assert same is sk and same_image is image


@pytest.mark.parametrize(
    "min_distance, extension_m, ends",
    [
        (0, 0.0, [(9, 14), (52, 62), (110, 14)]),
        (0, 0.1, [(7, 14), (52, 64), (112, 14)]),
        # up to 10 px, but no closer to the end walls (cols 4, 115) than the bleeding
        (0, 0.5, [(5, 14), (52, 72), (114, 14)]),
        (2, 0.5, [(7, 14), (52, 72), (112, 14)]),
    ],
)
def test_extract_moves_the_ends_and_keeps_the_invariants(min_distance, extension_m, ends):
    ex = extract(
        t_junction_map(),
        "plan",
        resolution=0.05,
        spur_min_m=0.2,
        min_distance=min_distance,
        dead_end_extension_m=extension_m,
    )
    check_invariants(ex)
    assert sorted((int(v.col), int(v.row)) for v in ex.graph.vertices if v.degree == 1) == ends
