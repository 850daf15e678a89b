"""Small 8-connected components (numba), found from the image's row runs.

A component is a maximal 8-connected set of pixels whose class is a member
(``member[class]`` true, a 256-entry uint8 table over the class values). Its area is
its pixel count; it is *flagged* when one of its pixels has a flagged class. Each
row's runs of member pixels are joined (union-find) to the runs of the row above
that touch them, so the work is one read of the image plus the runs, and only the
pixels of small components are written.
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
def _fill_small(classes, member, flagged, limit_flagged, limit_plain, value):
    """Set to ``value`` every component with area below ``limit_flagged`` (flagged)
    or ``limit_plain`` (not flagged); in place."""
    h, w = classes.shape
    cap = h * ((w + 1) // 2)
    row = np.empty(cap, np.int32)
    start = np.empty(cap, np.int32)
    end = np.empty(cap, np.int32)
    parent = np.empty(cap, np.int64)
    flag = np.empty(cap, np.uint8)
    n = 0
    above_lo = above_hi = 0
    for r in range(h):
        lo = n
        c = 0
        while c < w:
            if not member[classes[r, c]]:
                c += 1
                continue
            s = c
            f = 0
            while c < w and member[classes[r, c]]:
                f |= flagged[classes[r, c]]
                c += 1
            row[n] = r
            start[n] = s
            end[n] = c
            parent[n] = n
            flag[n] = f
            n += 1
        # a run [s, e) touches a run [ps, pe) of the row above when pe >= s and ps <= e
        j = above_lo
        for i in range(lo, n):
            while j < above_hi and end[j] < start[i]:
                j += 1
            k = j
            while k < above_hi and start[k] <= end[i]:
                a = _root(parent, i)
                b = _root(parent, k)
                if a != b:
                    parent[max(a, b)] = min(a, b)
                k += 1
        above_lo, above_hi = lo, n
    area = np.zeros(n, np.int64)
    flagged_root = np.zeros(n, np.uint8)
    for i in range(n):
        a = _root(parent, i)
        parent[i] = a
        area[a] += end[i] - start[i]
        flagged_root[a] |= flag[i]
    for i in range(n):
        a = parent[i]
        limit = limit_flagged if flagged_root[a] else limit_plain
        if area[a] < limit:
            classes[row[i], start[i] : end[i]] = value


def fill_small_components(
    classes: np.ndarray,
    member: tuple[int, ...],
    flagged: tuple[int, ...],
    limit_flagged: int,
    limit_plain: int,
    value: int,
) -> None:
    """Set ``value``, in the C-contiguous uint8 ``classes``, on every component of the
    pixels whose class is in ``member`` that is smaller than ``limit_flagged`` px if it
    has a pixel whose class is in ``flagged``, else smaller than ``limit_plain`` px."""
    tables = np.zeros((2, 256), np.uint8)
    tables[0, list(member)] = 1
    tables[1, list(flagged)] = 1
    _fill_small(classes, tables[0], tables[1], int(limit_flagged), int(limit_plain), int(value))
