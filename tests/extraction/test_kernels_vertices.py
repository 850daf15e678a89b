"""Vertex labelling (kernels.vertices) and the routes to the representatives
(kernels.chains), against numpy and OpenCV oracles and by hand."""

from __future__ import annotations

from itertools import pairwise

import cv2
import numpy as np
from pictures import picture

from extraction.kernels import POPCOUNT, neighbour_codes, walk_chains
from extraction.kernels.chains import to_representatives
from extraction.kernels.vertices import label_vertices


def _oracle(sk):
    """(label, representatives) of the vertices, from whole-image codes and OpenCV."""
    count = POPCOUNT[neighbour_codes(sk)]
    _, lab = cv2.connectedComponents((sk & (count > 2)).astype(np.uint8), connectivity=8)
    lab = lab.ravel().astype(np.int64) - 1
    ends = np.flatnonzero((sk & (count < 2)).ravel())
    lab[ends] = lab.max() + 1 + np.arange(len(ends))
    on = np.flatnonzero(lab >= 0)
    _, first = np.unique(lab[on], return_index=True)
    rank = np.empty(len(first), np.int64)
    rank[np.argsort(first)] = np.arange(len(first))
    lab[on] = rank[lab[on]]
    ids, w = lab[on], sk.shape[1]
    rows, cols = on // w, on % w
    cnt = np.bincount(ids)
    d2 = (rows - (np.bincount(ids, rows) / cnt)[ids]) ** 2
    d2 += (cols - (np.bincount(ids, cols) / cnt)[ids]) ** 2
    order = np.lexsort((on, d2, ids))
    firsts = np.flatnonzero(np.r_[True, ids[order][1:] != ids[order][:-1]])
    return lab.reshape(sk.shape).astype(np.int32), on[order][firsts]


def test_label_vertices_of_a_t_by_hand():
    sk = picture(
        """
        .......
        .#####.
        ...#...
        ...#...
        .......
        """
    )
    label, n, reps, bare = label_vertices(sk)
    # three dead ends; the four pixels with three or more neighbours are one junction,
    # its representative the one nearest their centroid (row 1.25, col 3)
    assert n == 4 and bare.tolist() == []
    assert label[1].tolist() == [-1, 0, 1, 1, 1, 2, -1]
    assert label[2, 3] == 1 and label[3, 3] == 3
    w = sk.shape[1]
    assert reps.tolist() == [1 * w + 1, 1 * w + 3, 1 * w + 5, 3 * w + 3]


def test_label_vertices_of_bare_loops():
    sk = np.zeros((6, 10), bool)
    for c in (1, 5):  # two diamonds, every pixel with two neighbours
        sk[1, c + 1] = sk[2, c] = sk[2, c + 2] = sk[3, c + 1] = True
    label, n, reps, bare = label_vertices(sk)
    assert n == 0 and len(reps) == 0 and (label < 0).all()
    assert bare.tolist() == [1 * 10 + 2, 1 * 10 + 6]


def test_label_vertices_matches_the_oracle():
    rng = np.random.default_rng(5)
    for _ in range(200):
        h, w = rng.integers(3, 50, 2)
        sk = np.zeros((h, w), bool)
        sk[1:-1, 1:-1] = rng.random((h - 2, w - 2)) < rng.uniform(0.05, 0.5)
        label, n, reps, _ = label_vertices(sk)
        expected_label, expected_reps = _oracle(sk)
        np.testing.assert_array_equal(label, expected_label)
        np.testing.assert_array_equal(reps, expected_reps)
        assert n == len(expected_reps)


def test_to_representatives_joins_a_cluster_by_hand():
    sk = picture(
        """
        .......
        .#.....
        ..##...
        ..##...
        ....##.
        .......
        """
    ).astype(np.uint8)
    label, n, reps, _ = label_vertices(sk)
    vertex_flat = np.flatnonzero(label.ravel() >= 0)
    _, _, path, offsets = walk_chains(sk, label, vertex_flat)
    routes, bounds = to_representatives(label, reps, path, offsets)
    w = sk.shape[1]
    cells = [(int(p // w), int(p % w)) for p in routes]
    # the 2x2 block is one junction, its representative (2, 2); the end (1, 1) steps onto
    # it there, the chain to the end (4, 5) leaves it from (3, 3) and is joined to (2, 2)
    assert n == 3 and [(int(p // w), int(p % w)) for p in reps] == [(1, 1), (2, 2), (4, 5)]
    routes_as_cells = [cells[a:b] for a, b in pairwise(bounds)]
    assert routes_as_cells == [[(1, 1), (2, 2)], [(2, 2), (3, 3), (4, 4), (4, 5)]]
