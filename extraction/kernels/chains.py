"""Chain walking (numba): the pixel routes between vertex pixels of a skeleton, and
their extension through the vertex clusters to the vertices' representative pixels.

Arrays are padded by one background pixel (see :mod:`.thinning`); routes are flat
pixel indices, concatenated, with offsets (route k is ``path[offsets[k]:offsets[k+1]]``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .tables import DCOLS, DROWS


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


@njit(cache=True)
def _cluster_route(label, w, start, goal, came, seen, queue, out):
    """Append to ``out``, backwards, a shortest 8-connected route from ``start`` to ``goal``
    through the pixels of their vertex cluster (flat ``label``): breadth first,
    neighbours in raster order, each pixel reached from the first that reaches it.
    ``seen`` (all 0, and left so), ``came`` and ``queue`` are scratch."""
    vid = label[start]
    seen[start] = 1
    came[start] = -1
    head = 0
    tail = 1
    queue[0] = start
    while head < tail and not seen[goal]:
        p = queue[head]
        head += 1
        for dr in range(-1, 2):
            for dc in range(-1, 2):
                q = p + dr * w + dc
                if (dr or dc) and 0 <= q < label.shape[0] and label[q] == vid and not seen[q]:
                    seen[q] = 1
                    came[q] = p
                    queue[tail] = q
                    tail += 1
    reached = seen[goal]
    for i in range(tail):
        seen[queue[i]] = 0
    if not reached:
        raise ValueError("vertex cluster is not 8-connected")
    p = goal
    while p >= 0:
        out.append(p)
        p = came[p]


@njit(cache=True)
def _to_representatives(label, w, reps, path, offsets):
    """The chains (``path``, ``offsets``) lengthened at either end, where they leave a
    vertex cluster from another of its pixels, by a route through the cluster from or
    to its representative (``reps``, flat, per vertex id). Returns (path, offsets)."""
    n = label.shape[0]
    came = np.empty(n, np.int64)
    seen = np.zeros(n, np.uint8)
    queue = np.empty(n, np.int64)
    out = [np.int64(0) for _ in range(0)]
    route = [np.int64(0) for _ in range(0)]
    new_offsets = np.empty(offsets.shape[0], np.int64)
    new_offsets[0] = 0
    for k in range(offsets.shape[0] - 1):
        a = path[offsets[k]]
        b = path[offsets[k + 1] - 1]
        ra = reps[label[a]]
        rb = reps[label[b]]
        if a != ra:
            route.clear()
            _cluster_route(label, w, ra, a, came, seen, queue, route)
            for i in range(len(route) - 1, 0, -1):  # from ra, a itself left out
                out.append(route[i])
        for i in range(offsets[k], offsets[k + 1]):
            out.append(path[i])
        if b != rb:
            route.clear()
            _cluster_route(label, w, b, rb, came, seen, queue, route)
            for i in range(len(route) - 2, -1, -1):  # to rb, b itself left out
                out.append(route[i])
        new_offsets[k + 1] = len(out)
    return np.array(out, dtype=np.int64), new_offsets


def to_representatives(label: np.ndarray, reps: np.ndarray, path: np.ndarray, offsets):
    """Python entry for :func:`_to_representatives` (padded int32 label image, -1 = not
    a vertex)."""
    w = label.shape[1]
    flat = np.ascontiguousarray(label, dtype=np.int32).ravel()
    return _to_representatives(
        flat, w, np.ascontiguousarray(reps, dtype=np.int64), path, offsets.astype(np.int64)
    )


def walk_chains(img: np.ndarray, label: np.ndarray, vertex_pixels: np.ndarray):
    """Python entry for :func:`_walk_chains` (padded uint8 img, int32 label, -1 = not a vertex)."""
    return _walk_chains(img, label, vertex_pixels.astype(np.int64), DROWS, DCOLS)
