"""Small 8-connected components from row runs (kernels.components), against OpenCV's
component statistics and by hand."""

from __future__ import annotations

import cv2
import numpy as np

from extraction.kernels.components import fill_small_components


def _oracle(classes, member, flagged, limit_flagged, limit_plain, value):
    inside = np.isin(classes, member).astype(np.uint8)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(inside, connectivity=8)
    has_flag = np.bincount(labels[np.isin(classes, flagged)], minlength=n) > 0
    area = stats[:, cv2.CC_STAT_AREA]
    small = area < np.where(has_flag, limit_flagged, limit_plain)
    small[0] = False
    out = classes.copy()
    out[small[labels]] = value
    return out


def test_fill_small_components_by_hand():
    classes = np.array(
        [
            [0, 0, 0, 0, 0, 0],
            [0, 1, 0, 0, 2, 2],
            [0, 0, 1, 0, 0, 0],
            [0, 0, 0, 0, 0, 1],
        ],
        dtype=np.uint8,
    )
    out = classes.copy()
    # the diagonal pair (area 2, plain) and the lone 1 go; the 2-pair (flagged) stays
    fill_small_components(out, (1, 2), (2,), limit_flagged=2, limit_plain=3, value=0)
    expected = np.zeros_like(classes)
    expected[1, 4:6] = 2
    np.testing.assert_array_equal(out, expected)


def test_fill_small_components_matches_opencv():
    rng = np.random.default_rng(3)
    for _ in range(200):
        h, w = rng.integers(1, 60, 2)
        classes = rng.choice(3, size=(h, w), p=rng.dirichlet([1, 1, 1])).astype(np.uint8)
        limits = rng.integers(0, 20, 2)
        for member, flagged in (((1, 2), (2,)), ((0,), ())):
            out = classes.copy()
            fill_small_components(out, member, flagged, limits[0], limits[1], 7)
            expected = _oracle(classes, member, flagged, limits[0], limits[1], 7)
            np.testing.assert_array_equal(out, expected)
