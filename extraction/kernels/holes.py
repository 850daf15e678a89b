"""The non-region components of a region mask (numba), 4-connected, with what the speck
cuts ask of each: how many map-blocked pixels it holds, whether it reaches the image's
border, and its bounding box; and the box of one label of a label image (the chosen
region's).

The components come from the shared row-run labelling (:mod:`.runs`), 4-connected;
labels 1.. go to them in raster order of their first pixel (the region's pixels are
0), as OpenCV's labelling numbers them.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .runs import _row_runs

#: the runs of a bool region image that are its holes: the pixels that are not in it
NOT_REGION = np.array([1] + [0] * 255, np.uint8)
NO_FLAG = np.zeros(256, np.uint8)


@njit(cache=True)
def _holes(region, blocked, not_region, no_flag):
    h, w = region.shape
    n, row, start, end, root, _ = _row_runs(region.view(np.uint8), not_region, no_flag, False)
    # roots are each component's first run: numbering them in run order is raster order
    label = np.zeros(n, np.int32)
    count = 1
    for i in range(n):
        if root[i] == i:
            label[i] = count
            count += 1
        else:
            label[i] = label[root[i]]
    comp = np.zeros((h, w), np.int32)
    content = np.zeros(count, np.int64)
    outer = np.zeros(count, np.bool_)
    top = np.full(count, h, np.int64)
    bottom = np.zeros(count, np.int64)
    left = np.full(count, w, np.int64)
    right = np.zeros(count, np.int64)
    for i in range(n):
        q = label[i]
        r, s, e = row[i], start[i], end[i]
        for c in range(s, e):
            comp[r, c] = q
            if blocked[r, c]:
                content[q] += 1
        if r == 0 or r == h - 1 or s == 0 or e == w:
            outer[q] = True
        top[q] = min(top[q], r)
        bottom[q] = max(bottom[q], r + 1)
        left[q] = min(left[q], s)
        right[q] = max(right[q], e)
    return count, comp, content, outer, np.stack((top, bottom, left, right), axis=1)


def region_holes(region: np.ndarray, blocked: np.ndarray):
    """(n, labels, content, outer, boxes) of the 4-connected components of the pixels
    not in the bool ``region``: ``n`` labels (0: the region), the int32 label image,
    per label the count of ``blocked`` pixels in it, whether it has a pixel on the
    image's border, and its (top, bottom, left, right) box, bottom and right excluded
    (label 0's entries are unused)."""
    if region.shape != blocked.shape:
        raise ValueError(f"region_holes: region {region.shape} and blocked {blocked.shape} differ")
    return _holes(
        np.ascontiguousarray(region, dtype=np.bool_),
        np.ascontiguousarray(blocked, dtype=np.bool_),
        NOT_REGION,
        NO_FLAG,
    )


@njit(cache=True)
def _label_box(labels, label):
    h, w = labels.shape
    top, bottom, left, right = h, 0, w, 0
    for r in range(h):
        for c in range(w):
            if labels[r, c] == label:
                top = min(top, r)
                bottom = r + 1
                left = min(left, c)
                right = max(right, c + 1)
    return top, bottom, left, right


def label_box(labels: np.ndarray, label: int) -> tuple[int, int, int, int]:
    """(top, bottom, left, right) of the pixels of ``labels`` equal to ``label``, bottom
    and right excluded; (h, 0, w, 0) if there are none."""
    top, bottom, left, right = _label_box(np.ascontiguousarray(labels), int(label))
    return int(top), int(bottom), int(left), int(right)
