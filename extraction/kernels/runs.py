"""Connected components from row runs (numba): the labelling the component kernels share.

A pixel is a member when ``member[image[r, c]]`` is set (a 256-entry uint8 table over
the image's values). Each row's runs of member pixels are joined (union-find) to the
runs of the row above that touch them: sharing a column (4-connected) or, with
``diagonal``, also a corner (8-connected). The work is one read of the image plus the
runs. A component's root is its first run in raster order, so numbering the roots in
run order numbers the components in raster order of their first pixel (as OpenCV
does).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _root(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@njit(cache=True)
def _row_runs(image, member, flagged, diagonal):
    """(n, row, start, end, root, flag): the member runs ([start, end) of ``row``), each
    run's component root (its first run) and whether a pixel of the run is flagged
    (``flagged[image[r, c]]``)."""
    h, w = image.shape
    cap = h * ((w + 1) // 2) + h
    row = np.empty(cap, np.int32)
    start = np.empty(cap, np.int32)
    end = np.empty(cap, np.int32)
    parent = np.empty(cap, np.int64)
    flag = np.empty(cap, np.uint8)
    reach = 1 if diagonal else 0
    n = 0
    above_lo = above_hi = 0
    for r in range(h):
        lo = n
        c = 0
        while c < w:
            if not member[image[r, c]]:
                c += 1
                continue
            s = c
            f = 0
            while c < w and member[image[r, c]]:
                f |= flagged[image[r, c]]
                c += 1
            row[n], start[n], end[n], parent[n], flag[n] = r, s, c, n, f
            n += 1
        # run [s, e) touches run [ps, pe) of the row above when pe + reach > s and
        # ps < e + reach
        j = above_lo
        for i in range(lo, n):
            while j < above_hi and end[j] + reach <= start[i]:
                j += 1
            k = j
            while k < above_hi and start[k] < end[i] + reach:
                a = _root(parent, i)
                b = _root(parent, k)
                if a != b:
                    parent[max(a, b)] = min(a, b)
                k += 1
        above_lo, above_hi = lo, n
    for i in range(n):
        parent[i] = _root(parent, i)
    return n, row[:n], start[:n], end[:n], parent[:n], flag[:n]
