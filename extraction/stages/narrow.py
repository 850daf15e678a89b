"""Stage ``narrow``: loops through passages a robot barely fits dropped, where the graph
stays connected without them (rows of desks, gaps between racks, clutter), and dead ends
that stop in such a passage."""

from __future__ import annotations

import numpy as np

from ..branches import Skeleton, erase, merge_through, pixels_in, renumber
from ..state import State


def run(state: State) -> None:
    """Replaces ``branches``; the dropped routes' pixels leave ``skeleton``."""
    limit = state.params.narrow.clearance_factor * state.clearance_px
    state.branches, removed = drop_narrow_loops(state.branches, state.dist, limit)
    state.skeleton = erase(state.skeleton, removed)
    state.branches, removed = drop_narrow_dead_ends(state.branches, state.dist, limit)
    state.skeleton = erase(state.skeleton, removed)


def _connected_without(n: int, ends: list[tuple[int, int]], skip: int) -> bool:
    """True if the ends of branch ``skip`` are still joined by the other branches."""
    adjacency: list[list[int]] = [[] for _ in range(n)]
    for i, (u, v) in enumerate(ends):
        if i != skip and u != v:
            adjacency[u].append(v)
            adjacency[v].append(u)
    start, goal = ends[skip]
    seen, stack = {start}, [start]
    while stack:
        for q in adjacency[stack.pop()]:
            if q == goal:
                return True
            if q not in seen:
                seen.add(q)
                stack.append(q)
    return start == goal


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
    narrowest = [float(dist[b.path[:, 1], b.path[:, 0]].min()) for b in sk.branches]
    order = [i for i in np.argsort(narrowest, kind="stable") if narrowest[i] < max_clearance_px]
    dropped: list[int] = []
    ends = [(b.u, b.v) for b in sk.branches]
    for i in order:
        if _connected_without(len(sk.positions), ends, int(i)):
            dropped.append(int(i))
            ends[int(i)] = (ends[int(i)][0], ends[int(i)][0])  # gone: a loop joins nothing
    if not dropped:
        return sk, np.zeros((0, 2), np.int64)
    gone = set(dropped)
    removed_paths = [sk.branches[i].path for i in dropped]
    touched = {v for i in dropped for v in (sk.branches[i].u, sk.branches[i].v)}
    sk.branches = [b for i, b in enumerate(sk.branches) if i not in gone]
    keep = np.ones(len(sk.positions), dtype=bool)
    deg = sk.degrees()
    for v in sorted(touched):
        if deg[v] == 2:
            merge_through(sk, v, keep)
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
    sk = sk.copy()
    keep = np.ones(len(sk.positions), dtype=bool)
    removed: list[np.ndarray] = []
    for _ in range(max_rounds):
        deg = sk.degrees()
        by_junction: dict[int, list[int]] = {}
        for i, b in enumerate(sk.branches):
            if (deg[b.u] == 1) == (deg[b.v] == 1):
                continue
            if np.median(dist[b.path[:, 1], b.path[:, 0]]) < max_clearance_px:
                by_junction.setdefault(b.v if deg[b.u] == 1 else b.u, []).append(i)
        drop = []
        for junction, spurs in by_junction.items():
            if len(spurs) >= deg[junction]:
                spurs = sorted(spurs, key=lambda i: sk.branches[i].length)[:-1]
            drop.extend(spurs)
        if not drop:
            break
        junctions = set()
        for i in sorted(drop, reverse=True):
            b = sk.branches.pop(i)
            tip, other = (b.u, b.v) if deg[b.u] == 1 else (b.v, b.u)
            keep[tip] = False
            removed.append(b.path[~pixels_in(b.path, [sk.vertex_pixels[other]])])
            junctions.add(other)
        deg = sk.degrees()
        for j in sorted(junctions):
            if deg[j] == 2:
                merge_through(sk, j, keep)
    if not removed:
        return sk, np.zeros((0, 2), np.int64)
    return renumber(sk, keep), np.vstack(removed)
