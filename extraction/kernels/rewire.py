"""Replacing the heads of routes round a junction by straight lines, if the lines fit
(numba): the check and the edit of :func:`extraction.route_edit.rewire`.

Pixels are (col, row) int64; a list of routes is one (k, 2) array of their pixels and
the offsets where each starts (``starts``, one more entry than routes: the end).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _touches(blocked, r, c):
    """Whether the 3x3 block round window pixel (r, c) holds a blocked pixel."""
    h, w = blocked.shape
    for dr in range(-1, 2):
        for dc in range(-1, 2):
            rr, cc = r + dr, c + dc
            if 0 <= rr < h and 0 <= cc < w and blocked[rr, cc]:
                return True
    return False


@njit(cache=True)
def _rewire(skeleton, coverage, free, heads, lines, starts, end_cluster, hub, end_gap):
    # the window: every head and line pixel, 2 px round them (3 past the far side)
    hh, ww = skeleton.shape
    c0 = min(heads[:, 0].min(), lines[:, 0].min())
    r0 = min(heads[:, 1].min(), lines[:, 1].min())
    c1 = max(heads[:, 0].max(), lines[:, 0].max())
    r1 = max(heads[:, 1].max(), lines[:, 1].max())
    c0, r0 = max(c0 - 2, 0), max(r0 - 2, 0)
    c1, r1 = min(c1 + 3, ww), min(r1 + 3, hh)
    for k in range(lines.shape[0]):
        if not free[lines[k, 1], lines[k, 0]]:
            return False
    cover = coverage[r0:r1, c0:c1]
    window = skeleton[r0:r1, c0:c1]
    saved_cover = cover.copy()
    saved_window = window.copy()
    for k in range(heads.shape[0]):
        cover[heads[k, 1] - r0, heads[k, 0] - c0] -= 1
    h, w = r1 - r0, c1 - c0
    rest = np.zeros((h, w), np.bool_)
    for r in range(h):
        for c in range(w):
            rest[r, c] = cover[r, c] > 0
    # which line's pixels (beyond its hub) each pixel is: -1 none, -2 several
    owner = np.full((h, w), -1, np.int64)
    n = starts.shape[0] - 1
    for k in range(n):
        for i in range(starts[k] + 1 + hub, starts[k + 1]):
            r, c = lines[i, 1] - r0, lines[i, 0] - c0
            owner[r, c] = k if owner[r, c] in (-1, k) else -2
    ok = True
    blocked = np.empty((h, w), np.bool_)
    for k in range(n):
        for r in range(h):
            for c in range(w):
                blocked[r, c] = rest[r, c] or (owner[r, c] != -1 and owner[r, c] != k)
        for i in range(starts[k] + hub, starts[k + 1] - 1):
            pc, pr = lines[i, 0], lines[i, 1]
            if k == n - 1 and end_cluster.shape[0] > 0:
                # a line into an existing vertex meets that vertex's routes next to it
                gap = np.iinfo(np.int64).max
                for j in range(end_cluster.shape[0]):
                    d = max(abs(pc - end_cluster[j, 0]), abs(pr - end_cluster[j, 1]))
                    gap = min(gap, d)
                if gap <= end_gap:
                    continue
            if _touches(blocked, pr - r0, pc - c0):
                ok = False
                break
        if not ok:
            break
    if ok:
        for k in range(lines.shape[0]):
            cover[lines[k, 1] - r0, lines[k, 0] - c0] += 1
        for r in range(h):
            for c in range(w):
                window[r, c] = cover[r, c] > 0
        for r in range(h - 1):
            for c in range(w - 1):
                if window[r, c] and window[r + 1, c] and window[r, c + 1] and window[r + 1, c + 1]:
                    ok = False
    if not ok:
        cover[:, :] = saved_cover
        window[:, :] = saved_window
    return ok


def rewire_routes(skeleton, coverage, free, heads, lines, end_cluster, hub, end_gap) -> bool:
    """:func:`_rewire` on lists of (k, 2) routes: ``heads`` and ``lines`` (non-empty
    lists), ``end_cluster`` a (k, 2) array or None."""
    starts = np.cumsum([0] + [len(line) for line in lines]).astype(np.int64)
    cluster = np.zeros((0, 2), np.int64) if end_cluster is None else end_cluster
    return bool(
        _rewire(
            skeleton,
            coverage,
            free,
            np.ascontiguousarray(np.vstack(heads), dtype=np.int64),
            np.ascontiguousarray(np.vstack(lines), dtype=np.int64),
            starts,
            np.ascontiguousarray(cluster, dtype=np.int64).reshape(-1, 2),
            int(hub),
            int(end_gap),
        )
    )
