"""Junction relocation: put a junction where its corridors' centre lines meet.

Where a corridor meets an opening wider than itself (a T into a hall, a
corridor passing a wide doorway), the medial axis bends into the opening and
the junction lands off the corridor's centre line, by up to the corridor's
half-width. Patrolling_sim's graphs (and a human) put it on the centre line.
Each branch is summarised by the straight line fitted to its route a little
away from the junction (between ``near`` and ``far`` clearances out); the
junction moves to the point nearest all those lines, and each branch's route
is rejoined to it by a straight pixel line. A move is made only when it stays
in free space, within ``max_shift`` clearances, and leaves the skeleton
1 pixel thin (no 2x2 block) and touching nothing new.
"""

from __future__ import annotations

import numpy as np

from .graph import pixel_line
from .topology import Branch, Skeleton


def _arc_length(path: np.ndarray) -> np.ndarray:
    steps = np.abs(np.diff(path, axis=0))
    seg = np.where(steps.min(axis=1) > 0, np.sqrt(2.0), 1.0)
    return np.r_[0.0, np.cumsum(seg)]


def _meeting_point(
    lines: list[tuple[np.ndarray, np.ndarray]], tolerance: float
) -> np.ndarray | None:
    """Least-squares point nearest every (point, unit direction) line; None if the lines
    are nearly parallel or do not meet within ``tolerance`` px of one point."""
    a = np.zeros((2, 2))
    rhs = np.zeros(2)
    for p, d in lines:
        proj = np.eye(2) - np.outer(d, d)
        a += proj
        rhs += proj @ p
    if np.linalg.cond(a) > 1e3:
        return None
    q = np.linalg.solve(a, rhs)
    for p, d in lines:
        off = q - p
        if abs(off[0] * d[1] - off[1] * d[0]) > tolerance:
            return None
    return q


def _fit_line(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    centre = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centre, full_matrices=False)
    return centre, vt[0]


def relocate_junctions(
    sk: Skeleton,
    skeleton: np.ndarray,
    free: np.ndarray,
    dist: np.ndarray,
    near: float = 1.0,
    far: float = 3.0,
    max_shift: float = 1.5,
    tolerance: float = 2.0,
) -> Skeleton:
    """Move junctions (degree >= 3) to where their branches' centre lines meet.

    ``skeleton`` (full-map bool image of the routes) is edited in place to
    follow the new routes. Distances ``near``, ``far`` and ``max_shift`` are
    in multiples of the junction's clearance; the lines must pass within
    ``tolerance`` px of the meeting point.
    """
    positions = list(sk.positions)
    branches = list(sk.branches)
    pixels = list(sk.vertex_pixels)
    h, w = free.shape
    deg = sk.degrees()
    coverage = np.zeros(free.shape, dtype=np.int32)
    for b in branches:
        np.add.at(coverage, (b.path[:, 1], b.path[:, 0]), 1)
    for vid in np.flatnonzero(deg >= 3):
        c0, r0 = positions[vid]
        clear = max(float(dist[r0, c0]), 1.0)
        mine = [i for i, b in enumerate(branches) if vid in (b.u, b.v)]
        if any(branches[i].u == branches[i].v for i in mine):
            continue
        routes, lines, cuts = [], [], []
        for i in mine:
            b = branches[i]
            route = b.path if b.u == vid else b.path[::-1]
            s = _arc_length(route)
            window = (s >= near * clear) & (s <= far * clear)
            if window.sum() < 3:
                break
            routes.append(route)
            lines.append(_fit_line(route[window].astype(float)))
            cuts.append(int(np.argmax(window)))
        else:
            q = _meeting_point(lines, tolerance)
            if q is None:
                continue
            qc, qr = int(np.rint(q[0])), int(np.rint(q[1]))
            shift = np.hypot(qc - c0, qr - r0)
            if shift < 1.5 or shift > max_shift * clear:
                continue
            if not (0 <= qr < h and 0 <= qc < w) or not free[qr, qc]:
                continue
            heads = [route[: cut + 1] for route, cut in zip(routes, cuts, strict=True)]
            lines = [pixel_line((qc, qr), (int(hd[-1, 0]), int(hd[-1, 1]))) for hd in heads]
            if not _rewire(skeleton, coverage, free, heads, lines):
                continue
            for i, route, line, cut in zip(mine, routes, lines, cuts, strict=True):
                b = branches[i]
                new = np.vstack([line, route[cut + 1 :]])
                branches[i] = Branch(b.u, b.v, new if b.u == vid else new[::-1])
            positions[vid] = (qc, qr)
            pixels[vid] = np.array([[qc, qr]], dtype=np.int64)
    return Skeleton(positions, branches, pixels)


def _rewire(
    skeleton: np.ndarray,
    coverage: np.ndarray,
    free: np.ndarray,
    heads: list[np.ndarray],
    lines: list[np.ndarray],
) -> bool:
    """Replace the routes' ``heads`` (junction -> cut pixel) by ``lines`` (new junction ->
    cut pixel) if the lines are free, touch no other route (beyond their own two ends)
    and keep the skeleton 1 pixel thin; else change nothing.

    ``coverage`` counts the routes through every pixel; in the edited window the
    skeleton becomes exactly the covered pixels (the old junction's leftovers go).
    """
    every = np.vstack([*heads, *lines])
    lo = np.maximum(every.min(axis=0) - 2, 0)
    hi = np.minimum(every.max(axis=0) + 3, (skeleton.shape[1], skeleton.shape[0]))
    cover = coverage[lo[1] : hi[1], lo[0] : hi[0]]
    window = skeleton[lo[1] : hi[1], lo[0] : hi[0]]
    saved = cover.copy(), window.copy()
    for hd in heads:
        np.subtract.at(cover, (hd[:, 1] - lo[1], hd[:, 0] - lo[0]), 1)
    rest = cover > 0
    ok = True
    for k, line in enumerate(lines):
        if not free[line[:, 1], line[:, 0]].all():
            ok = False
            break
        blocked = rest.copy()
        for j, other in enumerate(lines):
            if j != k:
                blocked[other[2:, 1] - lo[1], other[2:, 0] - lo[0]] = True
        inner = line[1:-1] - lo
        if len(inner) and _touches(blocked, inner[:, 0], inner[:, 1]):
            ok = False
            break
    if ok:
        for line in lines:
            np.add.at(cover, (line[:, 1] - lo[1], line[:, 0] - lo[0]), 1)
        window[...] = cover > 0
        block = window[:-1, :-1] & window[1:, :-1] & window[:-1, 1:] & window[1:, 1:]
        ok = not block.any()
    if not ok:
        cover[...], window[...] = saved
    return ok


def _touches(mask: np.ndarray, cols: np.ndarray, rows: np.ndarray) -> bool:
    """Whether any of the pixels (cols, rows) has a set pixel of ``mask`` in its 3x3 block."""
    padded = np.pad(mask, 1)
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            if padded[rows + 1 + dr, cols + 1 + dc].any():
                return True
    return False
