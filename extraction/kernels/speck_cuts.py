"""Where to cut from each small hole of a region (numba): the narrowest crossing of the
boundary between the hole's share of the region and another component's.

Each region pixel is given its nearest non-region ("rim") pixel by a labelled distance
transform; two 4-adjacent region pixels whose nearest rim pixels lie in different
components straddle the boundary between those components' shares, and the gap
between the two rim pixels is how wide the region is there. For each small hole the
pair with the smallest gap is the cut (the first in scan order among equal gaps: pairs
to the right before pairs below, the hole's side first, then raster order).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _trusted(r, c, dist, open_sides):
    """Whether pixel (r, c)'s ball of its distance + 3 px lies inside the open sides."""
    need = dist[r, c] + 3.0
    h, w = dist.shape
    if open_sides[0] and r < need:
        return False
    if open_sides[1] and h - 1 - r < need:
        return False
    if open_sides[2] and c < need:
        return False
    return not (open_sides[3] and w - 1 - c < need)


@njit(cache=True)
def _narrowest_cuts(out, nearest, where, zr, zc, rim_comp, small, dist, open_sides):
    """Per component: (rim index on the hole's side, rim index on the other side) of
    its narrowest cut, -1 where it is no small hole or has no candidate.

    ``out``: the region (bool; the last row and column are not looked at, a pair
    needing the pixel right or below); ``nearest``: the
    label of each pixel's nearest rim pixel; ``where[label]``: that pixel's index into
    (``zr``, ``zc``), the rim pixels' rows and columns; ``rim_comp``: each rim pixel's
    component; ``small``: per component, whether it is a small hole.

    ``dist`` (the transform's distances) and ``open_sides`` (top, bottom, left, right:
    whether the image goes on past that side, in a crop of it) leave out the pixels a
    crop may have labelled wrongly: those whose ball of their distance + 3 px (the
    transform's reach) does not fit between the open sides.
    """
    n = small.shape[0]
    side = np.full(n, -1, np.int64)
    other = np.full(n, -1, np.int64)
    gap = np.full(n, np.inf)
    key = np.full(n, np.iinfo(np.int64).max, np.int64)
    h, w = out.shape
    total = h * w
    for d in range(2):
        dr, dc = (0, 1) if d == 0 else (1, 0)
        for r in range(h - 1):
            for c in range(w - 1):
                if not out[r, c] or not out[r + dr, c + dc]:
                    continue
                if not (
                    _trusted(r, c, dist, open_sides) and _trusted(r + dr, c + dc, dist, open_sides)
                ):
                    continue
                ia = where[nearest[r, c]]
                ib = where[nearest[r + dr, c + dc]]
                ca, cb = rim_comp[ia], rim_comp[ib]
                if ca == cb or not (small[ca] or small[cb]):
                    continue
                g = math.hypot(zr[ia] - zr[ib], zc[ia] - zc[ib])
                for s in range(2):
                    mine, theirs = (ia, ib) if s == 0 else (ib, ia)
                    hole = rim_comp[mine]
                    if not small[hole]:
                        continue
                    k = (2 * d + s) * total + r * w + c
                    if g < gap[hole] or (g == gap[hole] and k < key[hole]):
                        gap[hole], key[hole] = g, k
                        side[hole], other[hole] = mine, theirs
    return side, other


def narrowest_cuts(out, nearest, where, zr, zc, rim_comp, small, dist, open_sides=(False,) * 4):
    """(hole-side, other-side) rim indices of every small hole's cut, holes ascending
    (see :func:`_narrowest_cuts`)."""
    side, other = _narrowest_cuts(
        np.ascontiguousarray(out, dtype=np.bool_),
        np.ascontiguousarray(nearest, dtype=np.int32),
        np.ascontiguousarray(where, dtype=np.int32),
        np.ascontiguousarray(zr, dtype=np.int64),
        np.ascontiguousarray(zc, dtype=np.int64),
        np.ascontiguousarray(rim_comp, dtype=np.int32),
        np.ascontiguousarray(small, dtype=np.bool_),
        np.ascontiguousarray(dist, dtype=np.float32),
        np.array(open_sides, dtype=np.bool_),
    )
    holes = np.flatnonzero(side >= 0)
    return side[holes], other[holes]
