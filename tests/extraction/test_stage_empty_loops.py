"""Stage ``empty_loops``, and the route joints of extraction.branches.

Pure functions: every test also checks that the inputs are left as they were
(docs/design.md, "Pipeline"; docs/extraction.md, "The stages"). Skeleton pictures
use ``#`` for a skeleton (or free) pixel and ``.`` for background; arrays handed to
the kernels and the vertex and trace stages are padded by one background pixel,
as the pipeline hands them over.
"""

from __future__ import annotations

import numpy as np
from fidelity import empty_cycles

from extraction import extract
from extraction.branches import Branch, Skeleton, join, shortcut
from extraction.floorplan import draw_floor
from extraction.load import FREE
from extraction.stages.empty_loops import drop_empty_loops


def test_joined_routes_lose_their_detour_at_the_joint():
    # two routes spliced at a dissolved junction's pixel (2, 1) that both left elsewhere
    first = np.array([[0, 0], [1, 0], [2, 0], [2, 1]])
    second = np.array([[2, 1], [2, 0], [3, 0], [4, 0]])
    assert join(first, second).tolist() == [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]
    # a corner whose ends already touch is cut; the ends stay
    corner = np.array([[0, 0], [1, 0], [1, 1], [2, 2]])
    assert shortcut(corner).tolist() == [[0, 0], [1, 1], [2, 2]]
    # a closed route (a loop back to its vertex) stays closed
    ring = np.array([[0, 0], [1, 0], [2, 1], [1, 2], [0, 2], [-1, 1], [0, 0]])
    assert np.array_equal(shortcut(ring), ring)
    assert np.array_equal(join(ring[:4], ring[3:]), ring)
    # a route with no detour is left as it is
    long = np.array([[c, 0] for c in range(12)] + [[12, 1], [13, 2], [13, 3]])
    assert np.array_equal(join(long[:7], long[6:]), long)


def test_drop_empty_loops_keeps_loops_round_a_pixel():
    """A loop out and back round nothing goes (its pixels no other route uses with it);
    a diamond round one pixel stays."""

    def px(*pts):
        return np.array(pts, dtype=np.int64)

    sk = Skeleton(
        positions=[(5, 5), (1, 1), (10, 9)],
        branches=[
            Branch(1, 0, px((1, 1), (2, 2), (3, 3), (4, 4), (5, 5))),
            Branch(0, 0, px((5, 5), (4, 4), (3, 3), (4, 3), (4, 4), (5, 5))),
            Branch(2, 2, px((10, 9), (11, 10), (10, 11), (9, 10), (10, 9))),
            Branch(0, 2, px((5, 5), (6, 6), (7, 7), (8, 8), (9, 9), (10, 9))),
        ],
        vertex_pixels=[px((5, 5)), px((1, 1)), px((10, 9))],
    )
    out, removed = drop_empty_loops(sk)
    assert [(b.u, b.v) for b in out.branches] == [(1, 0), (2, 2), (0, 2)]
    assert removed.tolist() == [[4, 3]]
    assert len(sk.branches) == 4  # the input is not modified
    same, none = drop_empty_loops(out)
    assert same is out and none.shape == (0, 2)


def test_a_rotated_generated_office_has_no_loop_round_nothing():
    """Office seed 2, turned a quarter: cluster removal left a pixel between two pixels
    of one junction cluster, which was traced as a loop round nothing (two parallel
    edges of 2 and 3 px); every loop now goes round an obstacle."""
    image = np.ascontiguousarray(np.rot90(draw_floor(2, style="office")))
    ex = extract(image, "plan", resolution=0.05)
    g = ex.graph
    pairs = [tuple(sorted((e.u, e.v))) for e in g.edges]
    assert len(pairs) == len(set(pairs))
    assert empty_cycles(g, ex.grid.classes != FREE, min_area_m2=0) == []
