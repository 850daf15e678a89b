"""Stage ``merge``: two junctions joined by a short edge become one vertex whose routes
leave it along their own corridors.

A crossing of two corridors thins into two 3-way junctions a few pixels apart,
and a cluttered room into junctions closer than a robot can tell apart. The pair
becomes one vertex at the middle of the short edge (else where the branches'
centre lines meet, else at one of the two); the short edge goes, and each branch
is rejoined to the new vertex by a straight pixel line to where its own corridor
begins (a clearance or so out): each neighbour's direction is then where its route
leaves the vertex, and no two routes share pixels.
"""

from __future__ import annotations

import numpy as np

from ..branches import Skeleton, renumber
from ..graph import MAX_DEGREE
from ..params import RELOCATE_FALLBACK, MergeParams, RelocateParams
from ..route_edit import Fit, RouteEditor, fit_branch, meeting_point
from ..state import State


def run(state: State) -> None:
    """Replaces ``branches`` and ``skeleton``."""
    p: MergeParams = state.params.merge
    length_px = state.px(p.length_m) if p.length_m else 0.0
    if p.factor <= 0 and length_px <= 0:
        return
    state.branches, state.skeleton = merge_close_junctions(
        state.branches,
        state.skeleton,
        state.passable,
        state.dist,
        factor=p.factor,
        length_px=length_px,
        **state.params.relocate.line_fits(),
    )


def merge_close_junctions(
    sk: Skeleton,
    skeleton: np.ndarray,
    free: np.ndarray,
    dist: np.ndarray,
    factor: float,
    length_px: float = 0.0,
    near: float = RelocateParams.near,
    far: float = RelocateParams.far,
    fallback: tuple[float, float] | None = RELOCATE_FALLBACK,
    tolerance: float = RelocateParams.tolerance,
    max_shift: float = RelocateParams.max_shift,
) -> tuple[Skeleton, np.ndarray]:
    """Merge junctions joined by one edge shorter than ``factor`` x their larger clearance
    or ``length_px``, shortest edge first; returns the new Skeleton and skeleton image.

    ``free``: where the new straight lines may run. Branch lines are fitted ``near`` to
    ``far`` clearances out from each old junction (else the ``fallback`` window); the
    merged vertex stands at the short edge's middle if the new lines are accepted
    there, else where the lines meet within ``tolerance`` px (if that is within
    ``max_shift`` clearances of the middle), else at one of the two junctions. A pair
    stays apart if either has a loop, they share another edge, the merged degree would
    exceed 8 (``MAX_DEGREE``), or the new lines would touch other routes or leave the
    free space.
    """
    ed = RouteEditor(sk, skeleton.copy(), free, dist)
    keep = np.ones(len(sk.positions), dtype=bool)
    links = _Links(ed)
    while True:
        link = links.shortest(factor, length_px)
        if link is None:
            break
        b = ed.branches[link]
        if _merge(ed, b.u, b.v, link, near, far, fallback, tolerance, max_shift):
            keep[b.v] = False
            links.merged(ed, b.u, b.v, link)
        else:
            links.open[link] = False
    return renumber(ed.result(), keep), ed.skeleton


class _Links:
    """The merge candidates as arrays, kept in step with a RouteEditor: per branch its
    ends, length and whether it is still open (not merged away nor refused), per vertex
    its degree and clearance."""

    def __init__(self, ed: RouteEditor):
        alive = [b for b in ed.branches if b is not None]
        self.open = np.array([b is not None for b in ed.branches], dtype=bool)
        self.u = np.zeros(len(ed.branches), dtype=np.int64)
        self.v = np.zeros(len(ed.branches), dtype=np.int64)
        self.length = np.full(len(ed.branches), np.inf)
        self.u[self.open] = [b.u for b in alive]
        self.v[self.open] = [b.v for b in alive]
        self.length[self.open] = [b.length for b in alive]
        self.deg = np.array([len(i) for i in ed.incident], dtype=np.int64)
        self.clear = ed.clearances()

    def shortest(self, factor: float, length_px: float) -> int | None:
        """The first of the shortest open branches between two junctions (degree >= 3,
        merged degree at most ``MAX_DEGREE``) shorter than ``factor`` x their larger
        clearance or ``length_px``, or None."""
        du, dv = self.deg[self.u], self.deg[self.v]
        limit = np.maximum(factor * np.maximum(self.clear[self.u], self.clear[self.v]), length_px)
        ok = self.open & (self.u != self.v) & (du >= 3) & (dv >= 3)
        ok &= (du + dv - 2 <= MAX_DEGREE) & (self.length < limit)
        if not ok.any():
            return None
        return int(np.argmin(np.where(ok, self.length, np.inf)))

    def merged(self, ed: RouteEditor, keep: int, gone: int, link: int) -> None:
        """Take in :meth:`RouteEditor.merge` of ``gone`` into ``keep`` over ``link``."""
        self.open[link] = False
        for i in ed.incident[keep]:
            b = ed.branches[i]
            self.u[i], self.v[i], self.length[i] = b.u, b.v, b.length
        self.deg[keep], self.deg[gone] = len(ed.incident[keep]), 0
        self.clear[keep] = ed.clearance(keep)


def _merge(
    ed: RouteEditor,
    u: int,
    v: int,
    link: int,
    near: float,
    far: float,
    fallback: tuple[float, float] | None,
    tolerance: float,
    max_shift: float,
) -> bool:
    others = [(i, u) for i in ed.at(u) if i != link] + [(i, v) for i in ed.at(v) if i != link]
    ends = [ed.other_end(i, at) for i, at in others]
    if any(e in (u, v) for e in ends):  # a loop, or a second edge between the two
        return False
    clear = max(ed.clearance(u), ed.clearance(v))
    path = ed.branches[link].path
    mid = path[len(path) // 2].astype(float)
    ends_at = [np.asarray(ed.positions[u], float), np.asarray(ed.positions[v], float)]
    for lo, hi in ((near, far), *([fallback] if fallback else [])):
        fits: list[Fit | None] = [
            fit_branch(ed.route_from(i, at), clear, lo, hi) for i, at in others
        ]
        if any(f is None for f in fits):
            continue
        met = meeting_point([f.line for f in fits], tolerance)
        moved = [(i, f, e) for (i, _), f, e in zip(others, fits, ends, strict=True)]
        candidates = [met[0]] if met is not None else []
        for q in [mid, *candidates, *ends_at]:
            qc, qr = int(np.rint(q[0])), int(np.rint(q[1]))
            if np.hypot(qc - mid[0], qr - mid[1]) > max_shift * clear:
                continue
            if not (0 <= qr < ed.free.shape[0] and 0 <= qc < ed.free.shape[1]):
                continue
            if ed.free[qr, qc] and ed.merge(u, v, link, (qc, qr), moved):
                return True
    return False
