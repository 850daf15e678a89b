"""Vertex labelling (numba): dead ends, junction clusters and their representatives,
found from the skeleton pixels alone.

The skeleton is a uint8 image (nonzero = skeleton; outside the image = background).
A pixel's degree is its number of 8-neighbours on the skeleton. A dead end (degree
0 or 1) is a vertex of its own; 8-adjacent junction pixels (degree 3 or more) form
one vertex. Vertices are numbered in raster order of their first pixel. A vertex's
representative is its pixel nearest its pixels' centroid (the first in raster
order on a tie).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .tables import DCOLS, DROWS


@njit(cache=True)
def _degree(img, r, c, drows, dcols):
    """Number of skeleton 8-neighbours of (r, c)."""
    h, w = img.shape
    n = 0
    for k in range(8):
        nr = r + drows[k]
        nc = c + dcols[k]
        if 0 <= nr < h and 0 <= nc < w and img[nr, nc]:
            n += 1
    return n


@njit(cache=True)
def _flood(img, start, mark, value, junctions_only, label, stack, drows, dcols):
    """Depth-first from flat pixel ``start`` (already marked) over the skeleton pixels
    not yet marked (``mark`` < 0; with ``junctions_only``, of degree 3 or more only),
    marking each with ``value``; returns whether a pixel reached has a vertex label."""
    h, w = img.shape
    has_vertex = False
    top = 0
    stack[0] = start
    while top >= 0:
        q = stack[top]
        top -= 1
        qr = q // w
        qc = q - qr * w
        has_vertex |= label[qr, qc] >= 0
        for k in range(8):
            nr = qr + drows[k]
            nc = qc + dcols[k]
            if not (0 <= nr < h and 0 <= nc < w) or not img[nr, nc] or mark[nr, nc] >= 0:
                continue
            if junctions_only and _degree(img, nr, nc, drows, dcols) <= 2:
                continue
            mark[nr, nc] = value
            top += 1
            stack[top] = nr * w + nc
    return has_vertex


@njit(cache=True)
def _label_vertices(img, drows, dcols):
    """(label image int32, -1 = not a vertex; vertex count; representative flat pixel
    per vertex; first pixel, in raster order, of every skeleton component without a
    vertex pixel)."""
    h, w = img.shape
    n = 0
    for r in range(h):
        for c in range(w):
            if img[r, c]:
                n += 1
    px = np.empty(n, np.int64)
    n = 0
    for r in range(h):
        for c in range(w):
            if img[r, c]:
                px[n] = r * w + c
                n += 1
    label = np.full((h, w), -1, np.int32)
    stack = np.empty(n, np.int64)
    n_vertices = 0
    for i in range(n):
        r = px[i] // w
        c = px[i] - r * w
        if label[r, c] >= 0:
            continue
        d = _degree(img, r, c, drows, dcols)
        if d == 2:
            continue
        label[r, c] = n_vertices
        if d > 2:  # flood the junction cluster
            _flood(img, px[i], label, n_vertices, True, label, stack, drows, dcols)
        n_vertices += 1
    # skeleton components without a vertex pixel (bare loops)
    seen = np.full((h, w), -1, np.int32)
    bare = []
    for i in range(n):
        r = px[i] // w
        c = px[i] - r * w
        if seen[r, c] >= 0:
            continue
        seen[r, c] = 0
        if not _flood(img, px[i], seen, 0, False, label, stack, drows, dcols):
            bare.append(px[i])
    # representatives: nearest the centroid, the first in raster order on a tie
    count = np.zeros(n_vertices, np.int64)
    sum_r = np.zeros(n_vertices, np.float64)
    sum_c = np.zeros(n_vertices, np.float64)
    for i in range(n):
        r = px[i] // w
        c = px[i] - r * w
        v = label[r, c]
        if v >= 0:
            count[v] += 1
            sum_r[v] += r
            sum_c[v] += c
    reps = np.full(n_vertices, -1, np.int64)
    best = np.empty(n_vertices, np.float64)
    for i in range(n):
        r = px[i] // w
        c = px[i] - r * w
        v = label[r, c]
        if v < 0:
            continue
        dr = r - sum_r[v] / count[v]
        dc = c - sum_c[v] / count[v]
        d2 = dr * dr + dc * dc
        if reps[v] < 0 or d2 < best[v]:
            reps[v] = px[i]
            best[v] = d2
    return label, n_vertices, reps, np.array(bare, dtype=np.int64)


def label_vertices(skeleton: np.ndarray):
    """Python entry for :func:`_label_vertices` (``skeleton``: > 0 = skeleton)."""
    if skeleton.dtype == bool:
        img = skeleton.view(np.uint8)
    elif skeleton.dtype == np.uint8:
        img = skeleton
    else:
        img = (skeleton > 0).view(np.uint8)
    return _label_vertices(np.ascontiguousarray(img), DROWS, DCOLS)
