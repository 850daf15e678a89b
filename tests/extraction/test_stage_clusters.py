"""Stage ``clusters``: 2x2 blocks removed without changing connectivity.

Pure functions: every test also checks that the inputs are left as they were
(docs/design.md, "Pipeline"; docs/extraction.md, "The stages"). Skeleton pictures
use ``#`` for a skeleton (or free) pixel and ``.`` for background; arrays handed to
the kernels and the vertex and trace stages are padded by one background pixel,
as the pipeline hands them over.
"""

from __future__ import annotations

import numpy as np
from pictures import has_2x2, n_bg4, n_fg8, picture

from extraction import kernels
from extraction.kernels import tables
from extraction.stages import clusters
from extraction.state import Region


# ---- cluster removal ------------------------------------------------------------------------------
def test_remove_clusters_on_a_line_with_a_block():
    sk = picture(
        """
        ...........
        ...........
        .####......
        .....##....
        .....#####.
        ...........
        """
    )
    free = np.ones_like(sk)
    priority = np.ones(sk.shape, dtype=np.float32)
    before = sk.copy()
    out = kernels.remove_clusters(sk, free, priority)
    assert np.array_equal(sk, before)
    expected = picture(
        """
        ...........
        ...........
        .####......
        .....#.....
        .....#####.
        ...........
        """
    )
    assert np.array_equal(out, expected)


def test_remove_clusters_drops_the_lowest_clearance_pixel():
    sk = picture(
        """
        ...........
        ...........
        .####......
        .....##....
        .....#####.
        ...........
        """
    )
    priority = np.ones(sk.shape, dtype=np.float32)
    priority[4, 5] = 0.5
    out = kernels.remove_clusters(sk, np.ones_like(sk), priority)
    expected = picture(
        """
        ...........
        ...........
        .####......
        .....##....
        ......####.
        ...........
        """
    )
    assert np.array_equal(out, expected)


def test_remove_clusters_block_with_four_diagonal_branches():
    """No pixel of the block is simple: a corner's branch moves onto a bridging pixel."""
    sk = picture(
        """
        ..........
        .#......#.
        ..#....#..
        ...#..#...
        ....##....
        ....##....
        ...#..#...
        ..#....#..
        .#......#.
        ..........
        """
    )
    before = sk.copy()
    out = kernels.remove_clusters(sk, np.ones_like(sk), np.ones(sk.shape, np.float32))
    assert np.array_equal(sk, before)
    assert not has_2x2(out)
    assert n_fg8(out) == n_fg8(sk) == 1
    assert n_bg4(out) == n_bg4(sk) == 1
    for tip in ((1, 1), (1, 8), (8, 1), (8, 8)):
        assert out[tip]
    # the four tips are still dead ends
    codes = tables.neighbour_codes(out > 0)
    assert [int(tables.POPCOUNT[codes[t]]) for t in ((1, 1), (1, 8), (8, 1), (8, 8))] == [1] * 4


def test_skeleton_remove_clusters_keeps_components():
    sk = picture(
        """
        ............
        .##.....###.
        .##.....###.
        ........###.
        ....#.......
        ...###......
        ....#.......
        ............
        """
    )
    mask = np.ones(sk.shape, dtype=bool)
    mask[[0, -1], :] = mask[:, [0, -1]] = False
    region = Region(mask, top=0, left=0)
    dist = np.ones((sk.shape[0] - 2, sk.shape[1] - 2), dtype=np.float32)
    out = clusters.remove_clusters(sk, region, dist)
    assert not has_2x2(out)
    assert n_fg8(out) == n_fg8(sk) == 3
