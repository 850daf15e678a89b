"""Stage ``dead_ends``: move each dead end a set distance further out.

A thinned skeleton's spur stops about a half-width short of the end of its
corridor or room (the medial axis of a corridor's end lies a half-width from
the end wall, whatever the bleeding); EVG-THIN's Zhang-Suen spurs and
patrolling_sim's graphs reach further in. Each dead end moves up to ``steps``
px along its bearing (the straight line from the route pixel ``back`` steps
in to the tip), through allowed pixels (the pipeline allows the region the
skeleton was thinned in: free pixels farther from obstacles than
``min_distance``) that touch no other skeleton pixel, so the skeleton stays
1 px thin and its components do not change.
"""

from __future__ import annotations

import numpy as np

from ..branches import Branch, Skeleton
from ..graph import pixel_line
from ..params import DeadEndParams
from ..state import State


def run(state: State) -> None:
    """Replaces ``branches`` and ``skeleton`` (when ``dead_end_extension_m`` > 0): each dead
    end may move within the region the skeleton was thinned in."""
    p = state.params.dead_ends
    if p.extension_m > 0:
        room = state.region.uncrop(state.region.mask, state.free.shape)
        state.branches, state.skeleton = extend_dead_ends(
            state.branches,
            state.skeleton,
            room,
            int(round(state.px(p.extension_m))),
            back=p.back_px,
        )


def _growth(
    route: np.ndarray, steps: int, back: int, skeleton: np.ndarray, free: np.ndarray
) -> np.ndarray:
    """Pixels (k <= steps, (col, row)) that continue ``route`` (tip first) straight out."""
    j = min(back, len(route) - 1)
    tip = route[0].astype(float)
    bearing = tip - route[j]
    norm = float(np.hypot(*bearing))
    if j == 0 or norm == 0.0:
        return np.empty((0, 2), dtype=np.int64)
    # a line long enough to give ``steps`` pixels whatever the bearing
    far = np.round(tip + bearing / norm * (2 * steps + 2)).astype(np.int64)
    line = pixel_line((int(route[0][0]), int(route[0][1])), (int(far[0]), int(far[1])))[1:]
    h, w = free.shape
    grown: list[np.ndarray] = []
    previous = route[0]
    for q in line[:steps]:
        c, r = int(q[0]), int(q[1])
        if not (0 < c < w - 1 and 0 < r < h - 1) or not free[r, c]:
            break
        # q may touch the current tip only: no other skeleton pixel near it
        around = skeleton[r - 1 : r + 2, c - 1 : c + 2].copy()
        around[previous[1] - r + 1, previous[0] - c + 1] = False
        if around.any():
            break
        grown.append(q)
        skeleton[r, c] = True
        previous = q
    return np.array(grown, dtype=np.int64).reshape(-1, 2)


def extend_dead_ends(
    sk: Skeleton,
    skeleton: np.ndarray,
    free: np.ndarray,
    steps: int,
    back: int = DeadEndParams.back_px,
) -> tuple[Skeleton, np.ndarray]:
    """Move every dead end up to ``steps`` px further out (see the module docstring).

    ``skeleton`` is the full-map bool image of the routes and ``free`` marks the pixels
    a dead end may move onto. Returns a new Skeleton and a new image with the growth
    drawn (the inputs themselves when ``steps`` is 0); neither input is modified.
    """
    if steps <= 0:
        return sk, skeleton
    skeleton = skeleton.copy()  # _growth draws into it
    positions = list(sk.positions)
    pixels = list(sk.vertex_pixels)
    branches = list(sk.branches)
    deg = sk.degrees()
    for i, b in enumerate(sk.branches):
        for vid in (b.u, b.v):
            if deg[vid] != 1 or b.u == b.v:
                continue
            current = branches[i]
            route = current.route_from(vid)
            grown = _growth(route, steps, back, skeleton, free)
            if len(grown) == 0:
                continue
            route = np.vstack([grown[::-1], route])
            other = current.other_end(vid)
            branches[i] = (
                Branch(vid, other, route) if current.u == vid else Branch(other, vid, route[::-1])
            )
            positions[vid] = (int(grown[-1][0]), int(grown[-1][1]))
            pixels[vid] = grown[-1:].copy()
    return Skeleton(positions, branches, pixels), skeleton
