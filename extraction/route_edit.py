"""Editing a Skeleton's routes round its junctions: fitted branch lines, their meeting
point, and :class:`RouteEditor`, which moves a junction (or merges two) and rejoins its
branches by straight pixel lines while keeping the skeleton 1 pixel thin.

The ``relocate`` and ``merge`` stages are built on it. Each branch is summarised by
the straight line fitted to its route a window of clearances out from its junction
(:func:`fit_branch`); :func:`meeting_point` is the point nearest all the lines; a
move replaces each route's head (junction -> first pixel of the window) by a
straight line, refused unless the lines are free, touch no other route and leave no
2x2 block (:func:`rewire`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .branches import Branch, Skeleton
from .graph import pixel_line
from .kernels.lines import fit_window
from .kernels.rewire import rewire_routes

#: lines whose normal matrix is this ill-conditioned are nearly parallel: no meeting point
MAX_CONDITION = 1e3
#: a junction closer than this (px) to its meeting point stays (a pixel's rounding)
MIN_SHIFT_PX = 1.5
#: a line into an existing vertex may touch that vertex's routes this close to it (px)
END_CLUSTER_GAP_PX = 2
#: the lines out of a merged junction may touch each other this many pixels out of it
MERGE_HUB = 2


def meeting_point(
    lines: list[tuple[np.ndarray, np.ndarray]], tolerance: float
) -> tuple[np.ndarray, float] | None:
    """Least-squares point nearest every (point, unit direction) line and the largest
    distance from it to a line; None if the lines are nearly parallel (the normal
    matrix's condition number above ``MAX_CONDITION``) or do not meet within
    ``tolerance`` px of one point. (2x2 algebra in floats: a junction has few lines.)"""
    a00 = a01 = a11 = r0 = r1 = 0.0
    for p, d in lines:
        dx, dy = float(d[0]), float(d[1])
        px, py = float(p[0]), float(p[1])
        # the projection I - d d^T onto the line's normal
        p00, p01, p11 = 1.0 - dx * dx, -dx * dy, 1.0 - dy * dy
        a00, a01, a11 = a00 + p00, a01 + p01, a11 + p11
        r0, r1 = r0 + p00 * px + p01 * py, r1 + p01 * px + p11 * py
    mean, det = 0.5 * (a00 + a11), a00 * a11 - a01 * a01
    spread = math.sqrt(max(mean * mean - det, 0.0))
    if mean - spread <= 0.0 or (mean + spread) / (mean - spread) > MAX_CONDITION:
        return None
    qx, qy = (a11 * r0 - a01 * r1) / det, (a00 * r1 - a01 * r0) / det
    worst = max(abs((qx - p[0]) * d[1] - (qy - p[1]) * d[0]) for p, d in lines)
    return (np.array([qx, qy]), float(worst)) if worst <= tolerance else None


@dataclass
class Fit:
    """A branch's fitted window: ``line`` is (point, unit direction) of the straight
    line through the route's pixels in the window, ``cut`` the index of the route's
    first pixel in it."""

    route: np.ndarray  # from the junction outwards
    cut: int
    line: tuple[np.ndarray, np.ndarray]


def fit_branch(route: np.ndarray, clear: float, near: float, far: float) -> Fit | None:
    """The line fitted to ``route``'s pixels ``near`` to ``far`` x ``clear`` px along it
    (from its first pixel), or None if fewer than 3 lie there."""
    n, cut, cx, cy, dx, dy = fit_window(route, near * clear, far * clear)
    if n < 3:
        return None
    return Fit(route, cut, (np.array([cx, cy]), np.array([dx, dy])))


class RouteEditor:
    """The skeleton being edited: branches, positions and the route coverage image."""

    def __init__(self, sk: Skeleton, skeleton: np.ndarray, free: np.ndarray, dist: np.ndarray):
        self.positions = list(sk.positions)
        self.branches = list(sk.branches)
        self.pixels = list(sk.vertex_pixels)
        self.skeleton, self.free, self.dist = skeleton, free, dist
        # routes and vertex pixel clusters through every pixel (routes may start at a
        # cluster's representative and leave from another of its pixels)
        every = np.vstack([*(b.path for b in self.branches), *self.pixels, np.zeros((0, 2), int)])
        self.coverage = np.zeros(free.shape, dtype=np.int32)
        np.add.at(self.coverage, (every[:, 1], every[:, 0]), 1)
        self.incident: list[list[int]] = [[] for _ in self.positions]
        for i, b in enumerate(self.branches):
            self.incident[b.u].append(i)
            if b.v != b.u:
                self.incident[b.v].append(i)

    def clearance(self, vid: int) -> float:
        """The clearance (px, at least 1) at ``vid``'s position."""
        c, r = self.positions[vid]
        return max(float(self.dist[r, c]), 1.0)

    def clearances(self) -> np.ndarray:
        """:meth:`clearance` of every vertex, as an array."""
        pos = np.asarray(self.positions, dtype=np.int64).reshape(-1, 2)
        return np.maximum(self.dist[pos[:, 1], pos[:, 0]].astype(float), 1.0)

    def at(self, vid: int) -> list[int]:
        return list(self.incident[vid])

    def route_from(self, i: int, vid: int) -> np.ndarray:
        return self.branches[i].route_from(vid)

    def target(
        self, vid: int, q: np.ndarray, max_shift: float, min_shift_px: float = MIN_SHIFT_PX
    ) -> tuple[int, int] | None:
        """``q`` as a pixel, if it is free, on the map and a move within reach."""
        c0, r0 = self.positions[vid]
        qc, qr = int(np.rint(q[0])), int(np.rint(q[1]))
        h, w = self.free.shape
        shift = np.hypot(qc - c0, qr - r0)
        if shift < min_shift_px or shift > max_shift * self.clearance(vid):
            return None
        if not (0 <= qr < h and 0 <= qc < w) or not self.free[qr, qc]:
            return None
        return qc, qr

    def move(
        self,
        vid: int,
        q: tuple[int, int],
        moved: list[tuple[int, Fit, int]],
        link: tuple[int, int] | None = None,
    ) -> bool:
        """Put ``vid`` at ``q``: each (branch, fit, far end) in ``moved`` leaves ``vid`` by
        a straight line to its cut pixel; ``link`` = (branch, vertex) is redrawn as a
        straight line from ``q`` to that vertex."""
        heads = [f.route[: f.cut + 1] for _, f, _ in moved]
        lines = [pixel_line(q, (int(h[-1, 0]), int(h[-1, 1]))) for h in heads]
        if link is not None:
            heads.append(self.route_from(link[0], vid))
            lines.append(pixel_line(q, self.positions[link[1]]))
        cluster = self.pixels[vid]  # the old pixel cluster goes with the heads
        end_cluster = self.pixels[link[1]] if link is not None else None
        # a junction that takes over a branch has lines 45 degrees apart round it
        hub = 1 if link is None else 2
        if not rewire(
            self.skeleton, self.coverage, self.free, [*heads, cluster], lines, end_cluster, hub
        ):
            return False
        self.coverage[q[1], q[0]] += 1  # q is the vertex's cluster now
        for (i, f, far_end), line in zip(moved, lines, strict=False):
            old = self.branches[i]
            if vid not in (old.u, old.v):  # taken over from a neighbour
                gone = old.u if old.v == far_end else old.v
                self.incident[gone].remove(i)
                self.incident[vid].append(i)
            route = np.vstack([line, f.route[f.cut + 1 :]])
            # keep each branch's direction (u -> v) as it was
            if self.branches[i].v == far_end and self.branches[i].u != far_end:
                self.branches[i] = Branch(vid, far_end, route)
            else:
                self.branches[i] = Branch(far_end, vid, route[::-1])
        if link is not None:
            b = self.branches[link[0]]
            self.branches[link[0]] = (
                Branch(vid, link[1], lines[-1])
                if b.u == vid
                else Branch(link[1], vid, lines[-1][::-1])
            )
            self._drop_loose_cluster(link[1])
        self.positions[vid] = q
        self.pixels[vid] = np.array([q], dtype=np.int64)
        return True

    def _drop_loose_cluster(self, vid: int) -> None:
        """Forget the pixels of ``vid``'s cluster other than its representative; those that
        no route passes through leave the skeleton."""
        rep = np.asarray(self.positions[vid])
        loose = self.pixels[vid][(self.pixels[vid] != rep).any(axis=1)]
        np.subtract.at(self.coverage, (loose[:, 1], loose[:, 0]), 1)
        gone = loose[self.coverage[loose[:, 1], loose[:, 0]] == 0]
        self.skeleton[gone[:, 1], gone[:, 0]] = False
        self.pixels[vid] = rep[None, :].astype(np.int64)

    def other_end(self, i: int, vid: int) -> int:
        return self.branches[i].other_end(vid)

    def merge(
        self, keep: int, gone: int, link: int, q: tuple[int, int], moved: list[tuple[int, Fit, int]]
    ) -> bool:
        """Make junctions ``keep`` and ``gone``, joined by branch ``link``, one vertex
        ``keep`` at ``q``: each (branch, fit, far end) in ``moved`` (the other branches
        of both) leaves ``q`` by a straight line to its cut pixel; the link's route and
        both pixel clusters go. False (nothing changed) if the lines are refused."""
        heads = [f.route[: f.cut + 1] for _, f, _ in moved]
        lines = [pixel_line(q, (int(h[-1, 0]), int(h[-1, 1]))) for h in heads]
        dropped = [self.branches[link].path, self.pixels[keep], self.pixels[gone]]
        if not rewire(
            self.skeleton, self.coverage, self.free, [*heads, *dropped], lines, hub=MERGE_HUB
        ):
            return False
        self.coverage[q[1], q[0]] += 1  # q is the vertex's cluster now
        for (i, f, far_end), line in zip(moved, lines, strict=True):
            old = self.branches[i]
            if gone in (old.u, old.v):
                self.incident[gone].remove(i)
                self.incident[keep].append(i)
            route = np.vstack([line, f.route[f.cut + 1 :]])
            self.branches[i] = (
                Branch(keep, far_end, route)
                if old.v == far_end
                else Branch(far_end, keep, route[::-1])
            )
        self.incident[keep].remove(link)
        self.incident[gone] = []
        self.pixels[gone] = np.zeros((0, 2), dtype=np.int64)  # its cluster went with the link
        self.branches[link] = None
        self.positions[keep] = q
        self.pixels[keep] = np.array([q], dtype=np.int64)
        return True

    def result(self) -> Skeleton:
        """The edited Skeleton (branches removed by :meth:`merge` left out; the merged
        vertices keep their ids, with no branch)."""
        return Skeleton(self.positions, [b for b in self.branches if b is not None], self.pixels)


def rewire(
    skeleton: np.ndarray,
    coverage: np.ndarray,
    free: np.ndarray,
    heads: list[np.ndarray],
    lines: list[np.ndarray],
    end_cluster: np.ndarray | None = None,
    hub: int = 1,
) -> bool:
    """Replace the routes' ``heads`` (junction -> cut pixel) by ``lines`` (new junction ->
    cut pixel) if the lines are free, touch no other route nor each other (beyond their
    ends: ``hub`` pixels out from the new junction, the cut pixel, and with
    ``end_cluster`` the last line's end vertex and its pixel cluster) and keep the
    skeleton 1 pixel thin; else change nothing.

    ``coverage`` counts the routes through every pixel; in the edited window the
    skeleton becomes exactly the covered pixels (the old junction's leftovers go).
    """
    return rewire_routes(
        skeleton, coverage, free, heads, lines, end_cluster, hub, END_CLUSTER_GAP_PX
    )
