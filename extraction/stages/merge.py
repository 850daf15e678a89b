"""Stage ``merge``: junctions joined by an edge shorter than ``junction_merge_factor`` x
their clearance become one vertex."""

from __future__ import annotations

import numpy as np

from ..branches import Branch, Skeleton, join, renumber
from ..graph import MAX_DEGREE
from ..state import State


def run(state: State) -> None:
    """Replaces ``branches`` (routes are joined through the merged vertex: no new pixel)."""
    state.branches = merge_close_junctions(state.branches, state.dist, state.params.merge.factor)


def merge_close_junctions(sk: Skeleton, dist: np.ndarray, factor: float) -> Skeleton:
    """Contract edges between two junctions shorter than ``factor`` x their clearance.

    A crossing of two corridors thins into two 3-way junctions a few pixels
    apart; this makes it one 4-way vertex at the middle of the short edge. Pairs
    joined by more than one edge, or whose merged degree would exceed 8 (``MAX_DEGREE``),
    stay.
    """
    if factor <= 0:
        return sk
    positions = list(sk.positions)
    pixels = list(sk.vertex_pixels)
    branches = list(sk.branches)
    keep = np.ones(len(positions), dtype=bool)
    while True:
        deg = np.zeros(len(positions), dtype=np.int64)
        pair_count: dict[tuple[int, int], int] = {}
        for b in branches:
            deg[b.u] += 1
            deg[b.v] += 1
            key = (min(b.u, b.v), max(b.u, b.v))
            pair_count[key] = pair_count.get(key, 0) + 1
        best, best_len = -1, np.inf
        for i, b in enumerate(branches):
            if b.u == b.v or deg[b.u] < 3 or deg[b.v] < 3 or deg[b.u] + deg[b.v] - 2 > MAX_DEGREE:
                continue
            if pair_count[(min(b.u, b.v), max(b.u, b.v))] > 1:
                continue
            (cu, ru), (cv, rv) = positions[b.u], positions[b.v]
            limit = factor * max(float(dist[ru, cu]), float(dist[rv, cv]))
            if b.length < limit and b.length < best_len:
                best, best_len = i, b.length
        if best < 0:
            break
        b = branches.pop(best)
        mid = len(b.path) // 2
        m_px = (int(b.path[mid, 0]), int(b.path[mid, 1]))
        to_u = b.path[: mid + 1][::-1]  # mid -> u
        to_v = b.path[mid:]  # mid -> v
        u, v = b.u, b.v
        for i, o in enumerate(branches):
            path = o.path
            if o.u in (u, v):
                path = join(to_u if o.u == u else to_v, path)
            if o.v in (u, v):
                path = join(path, (to_u if o.v == u else to_v)[::-1])
            branches[i] = Branch(u if o.u in (u, v) else o.u, u if o.v in (u, v) else o.v, path)
        positions[u] = m_px
        pixels[u] = np.vstack([pixels[u], pixels[v], b.path])
        keep[v] = False
    return renumber(Skeleton(positions, branches, pixels), keep)
