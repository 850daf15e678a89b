"""The non-region components of a region mask (numba), 4-connected, with what the speck
cuts ask of each: how many map-blocked pixels it holds, whether it reaches the image's
border, and its bounding box; and the box of one label of a label image (the chosen
region's).

Each row's runs of non-region pixels are joined (union-find) to the runs of the row
above that share a column with them; labels 1.. go to the components in raster order
of their first pixel (the region's pixels are 0), as OpenCV's labelling numbers them.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .components import _root


@njit(cache=True)
def _holes(region, blocked):
    h, w = region.shape
    cap = h * ((w + 1) // 2) + h
    row = np.empty(cap, np.int32)
    start = np.empty(cap, np.int32)
    end = np.empty(cap, np.int32)
    parent = np.empty(cap, np.int64)
    n = 0
    above_lo = above_hi = 0
    for r in range(h):
        lo = n
        c = 0
        while c < w:
            if region[r, c]:
                c += 1
                continue
            s = c
            while c < w and not region[r, c]:
                c += 1
            row[n], start[n], end[n], parent[n] = r, s, c, n
            n += 1
        # 4-connected: runs [s, e) and [ps, pe) of adjacent rows share a column
        j = above_lo
        for i in range(lo, n):
            while j < above_hi and end[j] <= start[i]:
                j += 1
            k = j
            while k < above_hi and start[k] < end[i]:
                a = _root(parent, i)
                b = _root(parent, k)
                if a != b:
                    parent[max(a, b)] = min(a, b)
                k += 1
        above_lo, above_hi = lo, n
    # roots are each component's first run, so runs in order number them in raster order
    label = np.zeros(n, np.int32)
    count = 1
    for i in range(n):
        a = _root(parent, i)
        if a == i:
            label[i] = count
            count += 1
        else:
            label[i] = label[a]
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
        np.ascontiguousarray(region, dtype=np.bool_), np.ascontiguousarray(blocked, dtype=np.bool_)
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
