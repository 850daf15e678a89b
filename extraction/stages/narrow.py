"""Stage ``narrow``: loops through passages a robot barely fits dropped, where the graph
stays connected without them (rows of desks, gaps between racks, clutter), and dead ends
that stop in such a passage."""

from __future__ import annotations

import numpy as np

from ..branches import Skeleton, erase, merge_through_each, pixels_in, prune_rounds, renumber
from ..kernels.lines import median_along
from ..state import State


def run(state: State) -> None:
    """Replaces ``branches``; the dropped routes' pixels leave ``skeleton``."""
    limit = state.params.narrow.clearance_factor * state.clearance_px
    state.branches, removed = drop_narrow_loops(state.branches, state.dist, limit)
    state.skeleton = erase(state.skeleton, removed)
    state.branches, removed = drop_narrow_dead_ends(state.branches, state.dist, limit)
    state.skeleton = erase(state.skeleton, removed)


def _root(parent: list[int], v: int) -> int:
    while parent[v] != v:
        parent[v] = parent[parent[v]]
        v = parent[v]
    return v


def drop_narrow_loops(
    sk: Skeleton, dist: np.ndarray, max_clearance_px: float
) -> tuple[Skeleton, np.ndarray]:
    """Remove branches whose least clearance is below ``max_clearance_px`` and whose ends
    stay joined without them, narrowest first; a vertex left with two branches is
    merged through. Bridges (a door that is a room's only way in) always stay.
    Returns the new skeleton and the pixels removed (k, 2)."""
    if max_clearance_px <= 0 or not sk.branches:
        return sk, np.zeros((0, 2), np.int64)
    sk = sk.copy()
    # every route's least clearance, from one gather over all their pixels
    routes = np.vstack([b.path for b in sk.branches])
    starts = np.cumsum([0] + [len(b.path) for b in sk.branches[:-1]])
    narrowest = np.minimum.reduceat(dist[routes[:, 1], routes[:, 0]], starts).tolist()
    order = [i for i in np.argsort(narrowest, kind="stable") if narrowest[i] < max_clearance_px]
    # Dropping the narrowest first while the ends stay joined is reverse-delete: it keeps
    # what Kruskal keeps going the other way (union-find, widest first, the other
    # branches joined before any of them): a branch goes if its ends are joined already.
    candidate = set(map(int, order))
    parent = list(range(len(sk.positions)))
    for k, b in enumerate(sk.branches):
        if k not in candidate:
            parent[_root(parent, b.u)] = _root(parent, b.v)
    dropped: list[int] = []
    for i in map(int, reversed(order)):
        b = sk.branches[i]
        ru, rv = _root(parent, b.u), _root(parent, b.v)
        if ru == rv:
            dropped.append(i)
        else:
            parent[ru] = rv
    gone = set(dropped)
    if not dropped:
        return sk, np.zeros((0, 2), np.int64)
    removed_paths = [sk.branches[i].path for i in dropped]
    touched = {v for i in dropped for v in (sk.branches[i].u, sk.branches[i].v)}
    sk.branches = [b for i, b in enumerate(sk.branches) if i not in gone]
    keep = np.ones(len(sk.positions), dtype=bool)
    merge_through_each(sk, sorted(touched), keep)
    removed = np.vstack(removed_paths)
    still = pixels_in(
        removed, [b.path for b in sk.branches] + [sk.vertex_pixels[v] for v in np.flatnonzero(keep)]
    )
    return renumber(sk, keep), removed[~still]


def drop_narrow_dead_ends(
    sk: Skeleton, dist: np.ndarray, max_clearance_px: float, max_rounds: int = 20
) -> tuple[Skeleton, np.ndarray]:
    """Remove dead-end branches whose median clearance is below ``max_clearance_px`` (a
    spur into a gap between desks; a room behind a narrow door is wide along most of
    its route), round after round; a junction keeps at least one branch (its longest),
    one left with two is merged through, and a whole component (both ends dead ends)
    stays. Returns the skeleton and the pixels removed."""
    if max_clearance_px <= 0:
        return sk, np.zeros((0, 2), np.int64)

    def narrow(b, tip: int, junction: int) -> bool:
        return bool(median_along(dist, b.path) < max_clearance_px)

    sk, keep, removed = prune_rounds(sk, narrow, max_rounds)
    if not removed:
        return sk, np.zeros((0, 2), np.int64)
    return renumber(sk, keep), np.vstack(removed)
