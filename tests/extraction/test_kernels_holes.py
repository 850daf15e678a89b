"""kernels.holes: the non-region components of a region, 4-connected, with their content,
border contact and boxes."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from extraction.kernels.holes import label_box, region_holes


def test_region_holes_by_hand():
    region = np.array(
        [
            [0, 0, 0, 0, 0, 0],
            [0, 1, 1, 1, 1, 0],
            [0, 1, 0, 1, 1, 0],
            [0, 1, 1, 0, 1, 0],
            [0, 1, 1, 1, 1, 0],
            [0, 0, 0, 0, 0, 0],
        ],
        bool,
    )
    blocked = ~region
    blocked[3, 3] = False  # a hole pixel the map leaves free (bleeding)
    n, labels, content, outer, boxes = region_holes(region, blocked)
    # the frame, then the two diagonal hole pixels: 4-connected, they are two holes
    assert n == 4
    assert labels[2, 2] == 2 and labels[3, 3] == 3 and labels[0, 0] == 1
    assert content[1:].tolist() == [20, 1, 0]
    assert outer[1:].tolist() == [True, False, False]
    assert boxes[2].tolist() == [2, 3, 2, 3] and boxes[1].tolist() == [0, 6, 0, 6]


def test_region_holes_match_opencv():
    rng = np.random.default_rng(0)
    for _ in range(60):
        h, w = (int(v) for v in rng.integers(1, 90, 2))
        region = rng.random((h, w)) < rng.random()
        blocked = rng.random((h, w)) < 0.5
        n, labels, content, outer, boxes = region_holes(region, blocked)
        n_cv, labels_cv = cv2.connectedComponents((~region).astype(np.uint8), connectivity=4)
        assert n == n_cv
        np.testing.assert_array_equal(labels, labels_cv)
        np.testing.assert_array_equal(
            content, np.bincount(labels_cv[blocked & ~region], minlength=n)
        )
        rim = np.concatenate([labels_cv[0], labels_cv[-1], labels_cv[:, 0], labels_cv[:, -1]])
        assert set(np.flatnonzero(outer)) == set(rim.tolist()) - {0}
        for q in range(1, n):
            rows, cols = np.nonzero(labels_cv == q)
            assert boxes[q].tolist() == [rows.min(), rows.max() + 1, cols.min(), cols.max() + 1]


def test_region_holes_refuses_mismatched_shapes():
    with pytest.raises(ValueError, match="differ"):
        region_holes(np.ones((3, 3), bool), np.ones((3, 4), bool))


def test_label_box_by_hand_and_against_numpy():
    labels = np.zeros((5, 7), np.int32)
    labels[1:3, 2:4] = 2
    labels[4, 6] = 2
    labels[0, 0] = 1
    assert label_box(labels, 2) == (1, 5, 2, 7)
    assert label_box(labels, 1) == (0, 1, 0, 1)
    assert label_box(labels, 3) == (5, 0, 7, 0)  # no such label
    rng = np.random.default_rng(3)
    for _ in range(20):
        labels = rng.integers(0, 4, (int(rng.integers(1, 40)), int(rng.integers(1, 40)))).astype(
            np.int32
        )
        rows, cols = np.nonzero(labels == 3)
        if len(rows):
            assert label_box(labels, 3) == (rows.min(), rows.max() + 1, cols.min(), cols.max() + 1)
