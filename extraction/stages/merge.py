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
    refused: set[int] = set()
    while True:
        link = _shortest_link(ed, factor, length_px, refused)
        if link is None:
            break
        b = ed.branches[link]
        if _merge(ed, b.u, b.v, link, near, far, fallback, tolerance, max_shift):
            keep[b.v] = False
        else:
            refused.add(link)
    return renumber(ed.result(), keep), ed.skeleton


def _shortest_link(
    ed: RouteEditor, factor: float, length_px: float, refused: set[int]
) -> int | None:
    """The shortest branch between two junctions that qualifies for a merge, or None."""
    best, best_len = None, np.inf
    deg = np.array([len(i) for i in ed.incident])
    clear = ed.clearances()
    for i, b in enumerate(ed.branches):
        if b is None or i in refused or b.u == b.v or deg[b.u] < 3 or deg[b.v] < 3:
            continue
        if deg[b.u] + deg[b.v] - 2 > MAX_DEGREE:
            continue
        limit = max(factor * max(clear[b.u], clear[b.v]), length_px)
        if b.length >= limit or b.length >= best_len:
            continue
        best, best_len = i, b.length
    return best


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
