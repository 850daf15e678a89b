"""Distance-ordered homotopic thinning (numba), and the ring code the kernels share.

The thinning is inherently sequential (each removal changes its neighbours'
simplicity), so it is a compiled loop over a priority order rather than a
whole-frame vectorised pass; see benchmarks/extraction_speed.py for the figures.
All arrays are padded by one background pixel so neighbour access needs no
bounds checks. Images are uint8 0/1, row-major, flattened index = r * w + c.
"""

from __future__ import annotations

import heapq

import numpy as np
from numba import njit

from .tables import DCOLS, DROWS, POPCOUNT, SIMPLE

#: the priority order is a stable radix sort on a 16-bit key: priorities (clearances, px)
#: are told apart to 1/16 px, up to 65535 / 16 = 4096 px, in linear time
PRIORITY_STEPS_PER_PX = 16.0
MAX_PRIORITY_KEY = 65535


@njit(cache=True)
def ring_code(img, r, c, drows, dcols):
    """Neighbourhood code of pixel (r, c): bit k set when its neighbour k is set."""
    code = 0
    for k in range(8):
        if img[r + drows[k], c + dcols[k]]:
            code |= 1 << k
    return code


#: the bits of a pixel's state in the thinning loop: one byte read per neighbour
FG, PROTECTED, DONE, QUEUED = 1, 2, 4, 8


@njit(cache=True)
def _thin(img, order, priority, protect, simple, popcount, drows, dcols):
    h, w = img.shape
    state = np.empty((h, w), dtype=np.uint8)
    for r in range(h):
        for c in range(w):
            state[r, c] = (FG if img[r, c] else 0) | (PROTECTED if protect[r, c] else 0)
    heap = [(np.float32(0.0), np.int64(0))]
    heap.pop()
    i = 0
    n = order.shape[0]
    removed = 0
    while i < n or len(heap) > 0:
        if len(heap) > 0 and (i >= n or heap[0][0] <= priority[order[i]]):
            p = heapq.heappop(heap)[1]
            r = p // w
            c = p - r * w
            state[r, c] &= ~QUEUED
        else:
            p = order[i]
            i += 1
            r = p // w
            c = p - r * w
        s = state[r, c] | DONE
        state[r, c] = s
        if not (s & FG) or s & PROTECTED:
            continue
        code = 0
        for k in range(8):
            if state[r + drows[k], c + dcols[k]] & FG:
                code |= 1 << k
        if popcount[code] < 2 or simple[code] == 0:
            continue
        state[r, c] = s & ~FG
        removed += 1
        for k in range(8):
            rr = r + drows[k]
            cc = c + dcols[k]
            t = state[rr, cc]
            if t & FG and t & DONE and not (t & QUEUED) and not (t & PROTECTED):
                state[rr, cc] = t | QUEUED
                heapq.heappush(heap, (priority[rr * w + cc], np.int64(rr * w + cc)))
    for r in range(h):
        for c in range(w):
            img[r, c] = state[r, c] & FG
    return removed


@njit(cache=True)
def _priority_order(img, priority, steps, max_key):
    """The flat indices of ``img``'s set pixels by ascending key min(priority x steps,
    max_key) truncated to an integer, raster order among equal keys: a counting sort."""
    n = img.shape[0]
    start = np.zeros(max_key + 2, np.int64)
    for p in range(n):
        if img[p]:
            start[int(min(priority[p] * steps, max_key)) + 1] += 1
    for k in range(1, max_key + 2):
        start[k] += start[k - 1]
    order = np.empty(start[max_key + 1], np.int64)
    for p in range(n):
        if img[p]:
            k = int(min(priority[p] * steps, max_key))
            order[start[k]] = p
            start[k] += 1
    return order


def thin_ordered(mask: np.ndarray, priority: np.ndarray, protect: np.ndarray | None = None):
    """Homotopic thinning of a padded mask, removing simple points in priority order.

    A pixel is removed when it is a simple point with at least two foreground
    neighbours (end points stay) and is not protected; when a pixel goes, its
    already visited neighbours are queued again at their own priority
    (Pudney's distance-ordered homotopic thinning). Returns the thinned uint8
    image (a new array) and the number of pixels removed.
    """
    img = mask.astype(np.uint8)  # a new array
    flat = priority.ravel()
    order = _priority_order(img.ravel(), flat, PRIORITY_STEPS_PER_PX, MAX_PRIORITY_KEY)
    prot = np.zeros_like(img) if protect is None else protect.astype(np.uint8)
    weights = flat.astype(np.float32, copy=False)
    removed = _thin(img, order, weights, prot, SIMPLE, POPCOUNT, DROWS, DCOLS)
    return img, removed
