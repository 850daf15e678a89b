"""The edge stages' working model: :class:`Branch` and :class:`Skeleton`, and the route
helpers they share.

A Skeleton is the vertices (a pixel and a pixel cluster each) and the branches
between them (vertex ids at both ends and the 8-connected pixel route, in full-map
pixel coordinates). The edge stages take one and return a new one; the ``graph``
stage turns the last into a TopoGraph with compass directions.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .kernels.lines import has_detour, route_length

#: pixels (col, row) are keyed as col * PIXEL_KEY + row: rows and cols are below 2**32
PIXEL_KEY = 1 << 32
#: pixels_in compares every pair when there are at most this many (np.isin sorts)
SMALL_POOL = 4096


@dataclass
class Branch:
    """A route between two vertices (``u == v`` for a loop)."""

    u: int
    v: int
    path: np.ndarray  # (k, 2) int (col, row), from u's pixel to v's pixel

    @cached_property
    def length(self) -> float:
        """The route's metric length (px; computed once: routes are not edited in place)."""
        return route_length(self.path)

    def route_from(self, vid: int) -> np.ndarray:
        """The path leaving ``vid`` (u's side for a loop)."""
        return self.path if self.u == vid else self.path[::-1]

    def other_end(self, vid: int) -> int:
        return self.v if self.u == vid else self.u


@dataclass
class Skeleton:
    """Vertices and branches of a skeleton, in full-map pixel coordinates."""

    positions: list[tuple[int, int]]  # (col, row) per vertex
    branches: list[Branch]
    vertex_pixels: list[np.ndarray]  # per vertex, (k, 2) (col, row) of its pixel cluster

    def copy(self) -> Skeleton:
        """A Skeleton with its own lists (the routes, immutable by convention, are shared)."""
        return Skeleton(list(self.positions), list(self.branches), list(self.vertex_pixels))

    def degrees(self) -> np.ndarray:
        ends = [e for b in self.branches for e in (b.u, b.v)]
        return np.bincount(np.array(ends, dtype=np.int64), minlength=len(self.positions))


def breadth_first(start, neighbours, goal=None) -> tuple[dict, dict]:
    """Where each node reached from ``start`` was reached from (``start``: None) and its
    depth, visiting ``neighbours(node)`` level by level; stops once ``goal`` is reached."""
    came = {start: None}
    depth = {start: 0}
    frontier = [start]
    while frontier and goal not in came:
        nxt = []
        for p in frontier:
            for q in neighbours(p):
                if q not in came:
                    came[q] = p
                    depth[q] = depth[p] + 1
                    nxt.append(q)
        frontier = nxt
    return came, depth


def walk_back(came: dict, node) -> list:
    """The nodes from the search's start to ``node`` (``came`` from :func:`breadth_first`)."""
    path = [node]
    while came[path[-1]] is not None:
        path.append(came[path[-1]])
    return path[::-1]


def pixels_in(pixels: np.ndarray, others: list[np.ndarray]) -> np.ndarray:
    """Bool mask: which of the (k, 2) (col, row) ``pixels`` appear in any of ``others``."""
    pool = np.vstack([*others, np.zeros((0, 2), np.int64)]).astype(np.int64)
    pixels = pixels.astype(np.int64)
    if len(pool) * len(pixels) <= SMALL_POOL:  # a vertex's cluster: compare every pair
        return (pixels[:, None, :] == pool[None, :, :]).all(axis=2).any(axis=1)
    return np.isin(pixels[:, 0] * PIXEL_KEY + pixels[:, 1], pool[:, 0] * PIXEL_KEY + pool[:, 1])


def shortcut(path: np.ndarray) -> np.ndarray:
    """``path`` without detours: pixels revisited (the loop between is cut) and pixels
    whose neighbours on the path already touch (8-adjacent) are dropped; ends kept (a
    closed route, from a vertex back to it, stays closed)."""
    if len(path) > 2 and (path[0] == path[-1]).all():
        return np.vstack([shortcut(path[:-1]), path[:1]]).astype(np.int64)
    if not has_detour(path):
        return path.astype(np.int64)
    out: list[tuple[int, int]] = [(int(path[0, 0]), int(path[0, 1]))]
    where = {out[0]: 0}
    for c, r in path[1:].tolist():
        if (c, r) in where:
            for q in out[where[(c, r)] + 1 :]:
                del where[q]
            del out[where[(c, r)] + 1 :]
            continue
        while len(out) >= 2 and max(abs(out[-2][0] - c), abs(out[-2][1] - r)) <= 1:
            del where[out.pop()]
        where[(c, r)] = len(out)
        out.append((c, r))
    return np.asarray(out, dtype=np.int64)


def join(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """The route ``first`` then ``second`` (which starts where ``first`` ends), without
    detours: routes spliced at a junction's pixel can double back on themselves there."""
    return shortcut(np.vstack([first, second[1:]]))


def merge_through(sk: Skeleton, vid: int, keep: np.ndarray, idx: list[int] | None = None) -> bool:
    """Replace the two branches at degree-2 vertex ``vid`` by one, appended, in place:
    ``sk`` is a working copy its caller owns (``keep[vid]`` is cleared). ``idx``: the
    indices of ``vid``'s branches, ascending, if the caller knows them. Returns whether
    it merged."""
    if idx is None:
        idx = [i for i, b in enumerate(sk.branches) if b.u == vid or b.v == vid]
    if len(idx) != 2 or idx[0] == idx[1]:
        return False
    a, b = sk.branches[idx[0]], sk.branches[idx[1]]
    pa = a.path if a.v == vid else a.path[::-1]  # ... -> vid
    pb = b.route_from(vid)  # vid -> ...
    start = a.u if a.v == vid else a.v
    end = b.other_end(vid)
    if start == end and start != vid:
        # merging would create a self-loop: vid stays as the loop's midway vertex
        return False
    merged = Branch(start, end, join(pa, pb))
    for i in sorted(idx, reverse=True):
        sk.branches.pop(i)
    sk.branches.append(merged)
    keep[vid] = False
    return True


def dead_end_sides(b: Branch, deg: np.ndarray) -> tuple[int, int]:
    """(tip, junction) of dead-end branch ``b``: its end of degree 1 and the other."""
    return (b.u, b.v) if deg[b.u] == 1 else (b.v, b.u)


def spurs_to_drop(sk: Skeleton, by_junction: dict[int, list[int]], deg: np.ndarray) -> list[int]:
    """The dead-end branches to drop, given the candidates grouped by the junction they
    hang from: all of a fork's candidates go together (a corridor end's two corner
    spurs), but a junction keeps at least one branch (its longest candidate)."""
    drop: list[int] = []
    for junction, spurs in by_junction.items():
        if len(spurs) >= deg[junction]:
            spurs = sorted(spurs, key=lambda i: sk.branches[i].length)[:-1]
        drop.extend(spurs)
    return drop


def drop_dead_ends(sk: Skeleton, drop: list[int], deg: np.ndarray, keep: np.ndarray) -> list:
    """Remove the dead-end branches ``drop`` (indices; ``deg`` the degrees before) from
    working copy ``sk`` in place, clear their tips in ``keep``, and merge through each
    junction left with two branches. Returns the removed route pixels, one (k, 2)
    array per branch (a junction's own cluster pixels stay)."""
    removed: list[np.ndarray] = []
    junctions = []
    for i in sorted(drop, reverse=True):
        b = sk.branches.pop(i)
        tip, junction = dead_end_sides(b, deg)
        keep[tip] = False
        removed.append(b.path[~pixels_in(b.path, [sk.vertex_pixels[junction]])])
        junctions.append(junction)
    merge_through_each(sk, set(junctions), keep)
    return removed


def merge_through_each(sk: Skeleton, vertices, keep: np.ndarray) -> None:
    """:func:`merge_through` each of ``vertices`` (in their order) that has degree 2 in
    ``sk`` before the first merge, in place; ``keep`` as there."""
    deg = sk.degrees()
    # each branch's ends, kept in step with the merges (one pass, not one per vertex)
    ends = np.array([(b.u, b.v) for b in sk.branches], dtype=np.int64).reshape(-1, 2)
    for j in vertices:
        if deg[j] != 2:
            continue
        idx = np.flatnonzero((ends == j).any(axis=1)).tolist()
        if merge_through(sk, j, keep, idx):
            merged = sk.branches[-1]
            ends = np.vstack([np.delete(ends, idx, axis=0), [(merged.u, merged.v)]])


def dead_end_branches(sk: Skeleton, deg: np.ndarray):
    """(index, branch, tip, junction) of every branch with exactly one end of degree 1."""
    for i, b in enumerate(sk.branches):
        if (deg[b.u] == 1) != (deg[b.v] == 1):
            yield (i, b, *dead_end_sides(b, deg))


def prune_rounds(sk: Skeleton, candidate, max_rounds: int) -> tuple[Skeleton, np.ndarray, list]:
    """Drop dead-end branches round after round (at most ``max_rounds``, until a round
    drops none): ``candidate(branch, tip, junction)`` says which may go, and
    :func:`spurs_to_drop` and :func:`drop_dead_ends` do the rest. Returns the working
    copy (not renumbered), its ``keep`` flags and the removed route pixels."""
    sk = sk.copy()  # a working copy: its branch list is edited below
    keep = np.ones(len(sk.positions), dtype=bool)
    removed: list[np.ndarray] = []
    for _ in range(max_rounds):
        deg = sk.degrees()
        by_junction: dict[int, list[int]] = {}
        for i, b, tip, junction in dead_end_branches(sk, deg):
            if candidate(b, tip, junction):
                by_junction.setdefault(junction, []).append(i)
        drop = spurs_to_drop(sk, by_junction, deg)
        if not drop:
            break
        removed.extend(drop_dead_ends(sk, drop, deg, keep))
    return sk, keep, removed


def renumber(sk: Skeleton, keep: np.ndarray) -> Skeleton:
    new_id = np.cumsum(keep) - 1
    positions = [p for p, k in zip(sk.positions, keep, strict=True) if k]
    pixels = [p for p, k in zip(sk.vertex_pixels, keep, strict=True) if k]
    branches = [Branch(int(new_id[b.u]), int(new_id[b.v]), b.path) for b in sk.branches]
    return Skeleton(positions, branches, pixels)


def erase(image: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """The bool skeleton ``image`` without the (k, 2) (col, row) ``pixels`` (a copy; the
    image itself if there are none)."""
    if not len(pixels):
        return image
    out = image.copy()
    out[pixels[:, 1], pixels[:, 0]] = False
    return out
