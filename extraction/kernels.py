"""Compiled inner loops (numba): ordered thinning, cluster removal, chain walking.

The thinning is inherently sequential (each removal changes its neighbours'
simplicity), so it is a compiled loop over a priority order rather than a
whole-frame vectorised pass; see benchmarks/extraction.py for the figures.
All arrays are padded by one background pixel so neighbour access needs no
bounds checks. Images are uint8 0/1, row-major, flattened index = r * w + c.
"""

from __future__ import annotations

import heapq

import numpy as np
from numba import njit

from .tables import DCOLS, DROWS, POPCOUNT, SIMPLE


@njit(cache=True)
def _code(img, r, c, drows, dcols):
    code = 0
    for k in range(8):
        if img[r + drows[k], c + dcols[k]]:
            code |= 1 << k
    return code


@njit(cache=True)
def _thin(img, order, priority, protect, simple, popcount, drows, dcols):
    h, w = img.shape
    done = np.zeros(h * w, dtype=np.uint8)
    queued = np.zeros(h * w, dtype=np.uint8)
    heap = [(np.float32(0.0), np.int64(0))]
    heap.pop()
    i = 0
    n = order.shape[0]
    removed = 0
    while i < n or len(heap) > 0:
        if len(heap) > 0 and (i >= n or heap[0][0] <= priority[order[i]]):
            p = heapq.heappop(heap)[1]
            queued[p] = 0
        else:
            p = order[i]
            i += 1
        done[p] = 1
        r = p // w
        c = p - r * w
        if img[r, c] == 0 or protect[r, c]:
            continue
        code = _code(img, r, c, drows, dcols)
        if popcount[code] < 2 or simple[code] == 0:
            continue
        img[r, c] = 0
        removed += 1
        for k in range(8):
            rr = r + drows[k]
            cc = c + dcols[k]
            q = rr * w + cc
            if img[rr, cc] and done[q] and not queued[q] and not protect[rr, cc]:
                queued[q] = 1
                heapq.heappush(heap, (priority[q], np.int64(q)))
    return removed


def thin_ordered(mask: np.ndarray, priority: np.ndarray, protect: np.ndarray | None = None):
    """Homotopic thinning of a padded mask, removing simple points in priority order.

    A pixel is removed when it is a simple point with at least two foreground
    neighbours (end points stay) and is not protected; when a pixel goes, its
    already visited neighbours are queued again at their own priority
    (Pudney's distance-ordered homotopic thinning). Returns the thinned uint8
    image (a new array) and the number of pixels removed.
    """
    img = mask.astype(np.uint8).copy()
    flat = priority.ravel()
    fg = np.flatnonzero(img.ravel())
    # Stable radix sort on a 16-bit key: fine enough (1/16 px) and linear time.
    key = np.minimum(flat[fg] * 16.0, 65535).astype(np.uint16)
    order = fg[np.argsort(key, kind="stable")].astype(np.int64)
    prot = np.zeros_like(img) if protect is None else protect.astype(np.uint8)
    removed = _thin(img, order, flat.astype(np.float32), prot, SIMPLE, POPCOUNT, DROWS, DCOLS)
    return img, removed


@njit(cache=True)
def _remove_clusters(img, free, priority, simple, popcount, drows, dcols, max_rounds):
    h, w = img.shape
    for _ in range(max_rounds):
        changed = 0
        for r in range(1, h - 2):
            for c in range(1, w - 2):
                if not (img[r, c] and img[r + 1, c] and img[r, c + 1] and img[r + 1, c + 1]):
                    continue
                # Try the block's pixels from lowest clearance up: drop a simple one.
                best_r, best_c, best_p = -1, -1, np.float32(1e30)
                for dr in range(2):
                    for dc in range(2):
                        rr = r + dr
                        cc = c + dc
                        code = _code(img, rr, cc, drows, dcols)
                        if simple[code] and popcount[code] >= 2 and priority[rr, cc] < best_p:
                            best_r, best_c, best_p = rr, cc, priority[rr, cc]
                if best_r >= 0:
                    img[best_r, best_c] = 0
                    changed += 1
                    continue
                # No simple pixel (e.g. four branches leaving the block's corners):
                # move one corner's branch onto a bridging pixel beside the block.
                fixed = False
                for dr in range(2):
                    if fixed:
                        break
                    for dc in range(2):
                        pr = r + dr
                        pc = c + dc
                        sr = -1 if dr == 0 else 1  # outward diagonal from the block
                        sc = -1 if dc == 0 else 1
                        qr = pr + sr
                        qc = pc + sc
                        if not img[qr, qc]:
                            continue
                        # bridges: the two pixels 4-adjacent to both p and q
                        for br, bc in ((pr, qc), (qr, pc)):
                            if img[br, bc] or not free[br, bc]:
                                continue
                            img[pr, pc] = 0
                            img[br, bc] = 1
                            fixed = True
                            break
                        if fixed:
                            break
                if fixed:
                    changed += 1
        if changed == 0:
            return


def remove_clusters(skeleton: np.ndarray, free: np.ndarray, priority: np.ndarray) -> np.ndarray:
    """Remove every 2x2 block of a padded uint8 skeleton without changing connectivity.

    Returns a new array. A block none of whose pixels is simple, with no free
    cell beside it to re-route a branch (two 1-px diagonal corridors crossing),
    stays; it then becomes one junction vertex.
    """
    img = skeleton.astype(np.uint8).copy()
    _remove_clusters(
        img, free.astype(np.uint8), priority.astype(np.float32), SIMPLE, POPCOUNT, DROWS, DCOLS, 50
    )
    return img


@njit(cache=True)
def _walk_chains(img, label, vertex_pixels, drows, dcols):
    """Trace every chain of non-vertex pixels between vertex pixels.

    Every non-vertex skeleton pixel has exactly two skeleton neighbours, so a
    walk is deterministic. Returns (u_pixel, v_pixel, flat path pixels, offsets).
    """
    h, w = img.shape
    visited = np.zeros(h * w, dtype=np.uint8)
    starts = []
    ends = []
    path = []
    offsets = [0]
    for t in range(vertex_pixels.shape[0]):
        q = vertex_pixels[t]
        qr = q // w
        qc = q - qr * w
        for k in range(8):
            nr = qr + drows[k]
            nc = qc + dcols[k]
            n = nr * w + nc
            if not img[nr, nc]:
                continue
            if label[nr, nc] >= 0:
                # direct vertex-to-vertex step: emitted once, from the smaller pixel index
                if label[nr, nc] != label[qr, qc] and q < n:
                    starts.append(q)
                    ends.append(n)
                    path.append(q)
                    path.append(n)
                    offsets.append(len(path))
                continue
            if visited[n]:
                continue
            path.append(q)
            prev = q
            cur = n
            while True:
                path.append(cur)
                visited[cur] = 1
                cr = cur // w
                cc = cur - cr * w
                nxt = -1
                vert = -1
                for j in range(8):
                    mr = cr + drows[j]
                    mc = cc + dcols[j]
                    m = mr * w + mc
                    if not img[mr, mc] or m == prev:
                        continue
                    if label[mr, mc] >= 0:
                        if vert < 0 or j % 2 == 0:
                            vert = m
                    elif not visited[m]:
                        nxt = m
                if nxt >= 0 and vert < 0:
                    prev = cur
                    cur = nxt
                    continue
                if vert < 0:
                    vert = q  # closed on itself (cannot happen on a valid labelling)
                path.append(vert)
                starts.append(q)
                ends.append(vert)
                offsets.append(len(path))
                break
    return (
        np.array(starts, dtype=np.int64),
        np.array(ends, dtype=np.int64),
        np.array(path, dtype=np.int64),
        np.array(offsets, dtype=np.int64),
    )


def walk_chains(img: np.ndarray, label: np.ndarray, vertex_pixels: np.ndarray):
    """Python entry for :func:`_walk_chains` (padded uint8 img, int32 label, -1 = not a vertex)."""
    return _walk_chains(img, label, vertex_pixels.astype(np.int64), DROWS, DCOLS)
