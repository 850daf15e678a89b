"""Stages ``vertices`` and ``trace`` (and ``loops`` on a bare loop): vertex labels and
the routes between them, on hand-drawn skeletons.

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
from pictures import picture, pixels

from extraction.graph import path_length
from extraction.stages.loops import split_loops
from extraction.stages.trace import trace_branches
from extraction.stages.vertices import detect_vertices


# ---- vertices and branches ---------------------------------------------------------------------
def vertices_of(sk: np.ndarray, top: int = 0, left: int = 0):
    """(reps as padded (row, col), label image, Skeleton) of a padded skeleton picture."""
    before = sk.copy()
    label, reps = detect_vertices(sk)
    label_before = label.copy()
    traced = trace_branches(sk, label, reps, top, left)
    assert np.array_equal(sk, before) and np.array_equal(label, label_before)
    w = sk.shape[1]
    return [(int(p // w), int(p % w)) for p in reps], label, traced


def branch_summary(traced) -> list[tuple[int, int, int]]:
    """Sorted (u, v, path pixel count) with u <= v."""
    return sorted((min(b.u, b.v), max(b.u, b.v), len(b.path)) for b in traced.branches)


def test_vertices_of_a_line():
    sk = picture(
        """
        .......
        .#####.
        .......
        """
    )
    reps, label, traced = vertices_of(sk)
    assert reps == [(1, 1), (1, 5)]
    assert pixels(label >= 0) == {(1, 1), (1, 5)}
    assert traced.positions == [(0, 0), (4, 0)]  # map (col, row): padding removed
    assert traced.degrees().tolist() == [1, 1]
    assert branch_summary(traced) == [(0, 1, 5)]
    assert traced.branches[0].path.tolist() == [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]


def test_vertices_of_a_t():
    sk = picture(
        """
        .........
        .#######.
        ....#....
        ....#....
        ....#....
        .........
        """
    )
    reps, label, traced = vertices_of(sk)
    assert reps == [(1, 1), (1, 4), (1, 7), (4, 4)]
    # the junction is the 4 pixels with >= 3 neighbours, one vertex
    assert pixels(label == 1) == {(1, 3), (1, 4), (1, 5), (2, 4)}
    assert traced.positions == [(0, 0), (3, 0), (6, 0), (3, 3)]
    assert traced.degrees().tolist() == [1, 3, 1, 1]
    # routes run representative to representative: 3 steps each
    assert branch_summary(traced) == [(0, 1, 4), (1, 2, 4), (1, 3, 4)]
    assert sum(path_length(b.path)[0] for b in traced.branches) == 9


def test_routes_through_a_wide_junction_stay_8_connected():
    # two branches hang from a line a pixel apart: one junction cluster 5 px wide;
    # the branch to the left leaves it 2 px from its representative
    sk = picture(
        """
        .........
        .#######.
        ...#.#...
        ...#.#...
        .........
        """
    )
    reps, label, traced = vertices_of(sk)
    assert reps == [(1, 1), (1, 4), (1, 7), (3, 3), (3, 5)]
    assert len(traced.vertex_pixels[1]) == 7
    assert sorted(b.path.tolist() for b in traced.branches) == [
        [[0, 0], [1, 0], [2, 0], [3, 0]],  # through the cluster, not a 2 px jump
        [[3, 0], [2, 1], [2, 2]],
        [[3, 0], [4, 0], [5, 0], [6, 0]],
        [[3, 0], [4, 1], [4, 2]],
    ]


def test_vertices_of_an_x():
    sk = picture(
        """
        .........
        .#.....#.
        ..#...#..
        ...#.#...
        ....#....
        ...#.#...
        ..#...#..
        .#.....#.
        .........
        """
    )
    reps, _, traced = vertices_of(sk)
    assert reps == [(1, 1), (1, 7), (4, 4), (7, 1), (7, 7)]
    assert traced.degrees().tolist() == [1, 1, 4, 1, 1]
    assert branch_summary(traced) == [(0, 2, 4), (1, 2, 4), (2, 3, 4), (2, 4, 4)]
    for b in traced.branches:
        steps, length = path_length(b.path)
        assert steps == 3 and length == pytest.approx(3 * math.sqrt(2))


def test_vertices_of_a_bare_loop():
    sk = picture(
        """
        .......
        ..###..
        .#...#.
        .#...#.
        ..###..
        .......
        """
    )
    reps, label, traced = vertices_of(sk)
    assert reps == [(1, 2)]  # first pixel in raster order
    assert pixels(label >= 0) == {(1, 2)}
    assert traced.degrees().tolist() == [2]
    (loop,) = traced.branches
    assert (loop.u, loop.v) == (0, 0)
    assert len(loop.path) == 11  # 10 pixels, back to the start
    assert loop.path[0].tolist() == loop.path[-1].tolist() == [1, 0]
    assert {tuple(p) for p in loop.path.tolist()} == {(c - 1, r - 1) for r, c in pixels(sk)}
    # split_loops gives the loop a midway vertex: no self-loop remains
    split = split_loops(traced)
    assert sorted((b.u, b.v) for b in split.branches) == [(0, 1), (1, 0)]
    assert split.degrees().tolist() == [2, 2]


def test_vertices_of_an_isolated_pixel():
    sk = picture(
        """
        ...
        .#.
        ...
        """
    )
    reps, _, traced = vertices_of(sk, top=5, left=7)
    assert reps == [(1, 1)]
    assert traced.positions == [(7, 5)]  # map pixels: the crop offset is added
    assert traced.branches == []
    assert traced.degrees().tolist() == [0]


def test_vertices_dead_ends_next_to_a_junction_stay_their_own():
    """A 1 px arm's dead end touches the junction but is a vertex of its own."""
    sk = picture(
        """
        .......
        ...#...
        ...#...
        .#####.
        ...#...
        ...#...
        .......
        """
    )
    reps, label, traced = vertices_of(sk)
    assert sorted(reps) == [(1, 3), (3, 1), (3, 3), (3, 5), (5, 3)]
    centre = label[3, 3]
    assert pixels(label == centre) == {(2, 3), (3, 2), (3, 3), (3, 4), (4, 3)}
    deg = traced.degrees()
    assert deg[centre] == 4 and sorted(deg.tolist()) == [1, 1, 1, 1, 4]


def test_vertices_of_a_two_pixel_segment():
    sk = picture(
        """
        ....
        .##.
        ....
        """
    )
    reps, _, traced = vertices_of(sk)
    assert reps == [(1, 1), (1, 2)]
    assert traced.degrees().tolist() == [1, 1]
    assert branch_summary(traced) == [(0, 1, 2)]


def test_vertices_of_several_components_at_once():
    sk = picture(
        """
        ............
        .#####...#..
        .........#..
        .###.....#..
        .........#..
        ............
        """
    )
    reps, _, traced = vertices_of(sk)
    assert len(reps) == 6
    assert branch_summary(traced) == [(0, 1, 5), (2, 5, 4), (3, 4, 3)]
