"""Stage ``relocate``: put a junction where its corridors' centre lines meet.

Where a corridor meets an opening wider than itself (a T into a hall, a
corridor passing a wide doorway), the medial axis bends into the opening and
the junction lands off the corridor's centre line, by up to the corridor's
half-width. Patrolling_sim's graphs (and a human) put it on the centre line.
Each branch is summarised by the straight line fitted to its route a little
away from the junction (between ``near`` and ``far`` clearances out); the
junction moves to the point nearest all those lines, and each branch's route
is rejoined to it by a straight pixel line. A move is made only when it stays
in free space, within ``max_shift`` clearances, and leaves the skeleton
1 pixel thin (no 2x2 block) and touching nothing new. Where a branch is too
short for that window, or the lines bend before it, a nearer window is tried.

Where a corridor passes over a wide opening, the medial axis dips into the
opening and one side of the corridor hangs from the junction down there (with
the branches into the room), not from the junction on the corridor. A second
pass lets a junction take over one branch of a neighbouring junction of degree
4 or more when that branch's line meets its own lines: the branch then leaves
the corridor's junction, and the two junctions stay joined by a straight link.
"""

from __future__ import annotations

import numpy as np

from ..branches import Skeleton
from ..params import RELOCATE_FALLBACK, RelocateParams
from ..route_edit import RouteEditor, fit_branch, meeting_point
from ..state import State


def run(state: State) -> None:
    """Replaces ``branches`` and ``skeleton`` (when ``relocate_junctions`` is on). New
    lines stay on free cells; a move is at most ``max_shift`` clearances (holding the
    lines to the robot's clearance too, as the merge does, lowers cumberland's
    figures)."""
    p = state.params.relocate
    if not p.enabled:
        return
    state.branches, state.skeleton = relocate_junctions(
        state.branches, state.skeleton, state.free, state.dist, **p.line_fits()
    )


def relocate_junctions(
    sk: Skeleton,
    skeleton: np.ndarray,
    free: np.ndarray,
    dist: np.ndarray,
    near: float = RelocateParams.near,
    far: float = RelocateParams.far,
    max_shift: float = RelocateParams.max_shift,
    tolerance: float = RelocateParams.tolerance,
    fallback: tuple[float, float] | None = RELOCATE_FALLBACK,
) -> tuple[Skeleton, np.ndarray]:
    """Move junctions (degree >= 3) to where their branches' centre lines meet.

    Returns the new Skeleton and a new ``skeleton`` image (full-map bool image of
    the routes) that follows the new routes; neither input is modified. Distances ``near``, ``far`` and ``max_shift`` are
    in multiples of the junction's clearance; the lines must pass within
    ``tolerance`` px of the meeting point. Where those lines do not meet, or the
    move is refused, the lines fitted ``fallback`` (near, far) clearances out are
    tried (a branch shorter than ``near`` clearances, or bending within ``far``).

    Then a junction may take over a branch of a neighbour of degree >= 4 (see
    the module docstring).
    """
    r = RouteEditor(sk, skeleton.copy(), free, dist)
    deg = sk.degrees()
    junctions = [int(v) for v in np.flatnonzero(deg >= 3)]
    for vid in junctions:
        mine = r.at(vid)
        if any(r.branches[i].u == r.branches[i].v for i in mine):
            continue
        clear = r.clearance(vid)
        for lo, hi in ((near, far), *([fallback] if fallback else [])):
            fits = [fit_branch(r.route_from(i, vid), clear, lo, hi) for i in mine]
            if any(f is None for f in fits):
                continue
            met = meeting_point([f.line for f in fits], tolerance)
            q = r.target(vid, met[0], max_shift) if met else None
            moved = [(i, f, r.other_end(i, vid)) for i, f in zip(mine, fits, strict=True)]
            if q is not None and r.move(vid, q, moved):
                break
    for vid in junctions:
        _take_over(r, vid, near, far, max_shift, tolerance)
    return r.result(), r.skeleton


def _take_over(
    r: RouteEditor, vid: int, near: float, far: float, max_shift: float, tolerance: float
) -> None:
    """Give ``vid`` the branch of a close neighbour (degree >= 4, joined by one short
    link) whose line meets ``vid``'s other lines best, if any meets within tolerance."""
    mine = r.at(vid)
    ends = [r.other_end(i, vid) for i in mine]
    if len(mine) < 2 or len(set(ends)) < len(ends) or vid in ends:
        return
    clear = r.clearance(vid)
    best = None
    for link, j in zip(mine, ends, strict=True):
        theirs = r.at(j)
        if len(theirs) < 4 or r.branches[link].length > far * clear:
            continue
        rest = [i for i in mine if i != link]
        fits = [fit_branch(r.route_from(i, vid), clear, near, far) for i in rest]
        if any(f is None for f in fits):
            continue
        for x in theirs:
            x_end = r.other_end(x, j)
            if x == link or x_end in (j, vid) or x_end in ends:
                continue
            fx = fit_branch(r.route_from(x, j), r.clearance(j), near, far)
            if fx is None:
                continue
            met = meeting_point([f.line for f in fits] + [fx.line], tolerance)
            if met and (best is None or met[1] < best[0]):
                best = (met[1], met[0], link, j, rest, fits, x, fx, x_end)
    if best is None:
        return
    _, q, link, j, rest, fits, x, fx, x_end = best
    target = r.target(vid, q, max_shift, min_shift_px=0.0)
    if target is None:
        return
    moved = [(i, f, r.other_end(i, vid)) for i, f in zip(rest, fits, strict=True)]
    r.move(vid, target, [*moved, (x, fx, x_end)], link=(link, j))
