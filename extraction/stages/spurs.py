"""Stage ``spurs``: dead ends into unknown space (frontiers) cut back, short dead-end
branches pruned (EVG-THIN's ``pruning``: every dead end that is no exit)."""

from __future__ import annotations

import cv2
import numpy as np

from ..branches import (
    Branch,
    Skeleton,
    dead_end_branches,
    dead_end_sides,
    drop_dead_ends,
    erase,
    pixels_in,
    prune_rounds,
    renumber,
)
from ..kernels.cover import add_within, served_alone, served_once
from ..kernels.cover import reach as ball_reach
from ..load import OCCUPIED, UNKNOWN
from ..params import SpurParams
from ..state import State

#: EVG-THIN's exits are dead ends next to the grid edge or an unknown cell; a thinned
#: spur stops about a pixel short of what it leads to, so they are looked for this far
EXIT_REACH_PX = 2


def run(state: State) -> None:
    """Replaces ``branches``; the pruned routes' pixels leave ``skeleton``."""
    p = state.params.spurs
    frontier = None if p.keep_frontiers else frontier_test(state.classes, state.dist)
    guard = coverage_guard(
        state.free,
        state.px(p.frontier_cover_m),
        state.area_px(p.frontier_area_m2),
    )
    # cutting a frontier back can leave a short spur, pruning one a new frontier
    for _ in range(2 if frontier is not None else 1):
        if frontier is not None:
            state.branches, removed = trim_frontiers(state.branches, frontier, guard)
            state.skeleton = erase(state.skeleton, removed)
        state.branches, removed = prune_spurs(
            state.branches,
            state.dist,
            state.px(p.min_m),
            p.clearance_factor,
            is_exit=exit_test(state.classes) if p.pruning else None,
            max_rounds=p.max_rounds,
        )
        state.skeleton = erase(state.skeleton, removed)
    if p.serve_m2 > 0:
        state.branches, removed = drop_unserving_dead_ends(
            state.branches,
            state.free,
            state.px(p.frontier_cover_m),
            state.area_px(p.serve_m2),
        )
        state.skeleton = erase(state.skeleton, removed)


def drop_unserving_dead_ends(
    sk: Skeleton, free: np.ndarray, cover_px: float, max_area_px: float
) -> tuple[Skeleton, np.ndarray]:
    """Drop the dead-end branches that alone serve fewer than ``max_area_px`` free cells
    within ``cover_px`` (every other route is farther from them), least serving first,
    each judged again against the routes left by the drops before it. A junction keeps
    two branches. Returns the skeleton and the pixels removed."""
    sk = sk.copy()
    pad = ball_reach(cover_px)  # a window round a route that holds its whole cover
    count = np.zeros(free.shape, dtype=np.int32)  # routes within cover_px of each cell

    def add(branches, sign: int) -> None:
        for b in branches:
            lo, hi = _window(b.path, pad, free.shape)
            add_within(count, b.path, lo, hi, cover_px, sign)

    def served(b: Branch) -> int:
        lo, hi = _window(b.path, pad, free.shape)
        return served_once(count, free, b.path, lo, hi, cover_px)

    add(sk.branches, 1)
    deg = sk.degrees()
    order = sorted(
        (served(b), k, b)
        for k, (_, b, _, junction) in enumerate(dead_end_branches(sk, deg))
        if deg[junction] >= 3
    )
    keep = np.ones(len(sk.positions), dtype=bool)
    removed: list[np.ndarray] = []
    for area, _, b in order:
        if area >= max_area_px:
            break
        i = next((k for k, o in enumerate(sk.branches) if o is b), None)
        if i is None:  # merged into a longer branch by an earlier drop
            continue
        deg = sk.degrees()
        tip, junction = dead_end_sides(b, deg)
        if deg[tip] != 1 or deg[junction] < 3 or served(b) >= max_area_px:
            continue
        before = {id(o): o for o in sk.branches}
        removed.extend(drop_dead_ends(sk, [i], deg, keep))
        after = {id(o): o for o in sk.branches}
        add([o for k, o in before.items() if k not in after], -1)  # dropped, merged
        add([o for k, o in after.items() if k not in before], 1)  # merged through
    if not removed:
        return sk, np.zeros((0, 2), np.int64)
    return renumber(sk, keep), np.vstack(removed)


#: a pixel's surroundings are the square of half-side (its clearance + this, px): they
#: reach the nearest non-free cells
FRONTIER_REACH_PX = 2


def frontier_test(classes: np.ndarray, dist: np.ndarray):
    """A test of (k, 2) (col, row) route pixels: True where the non-free cells round the
    pixel (a square reaching ``FRONTIER_REACH_PX`` past its clearance) are mostly
    unknown rather than occupied: the map's edge, not a wall."""
    h, w = classes.shape
    unknown = cv2.integral((classes == UNKNOWN).astype(np.uint8))
    occupied = cv2.integral((classes == OCCUPIED).astype(np.uint8))

    def count(table: np.ndarray, r0, c0, r1, c1) -> np.ndarray:
        return table[r1, c1] - table[r0, c1] - table[r1, c0] + table[r0, c0]

    def is_frontier(pixels: np.ndarray) -> np.ndarray:
        c, r = pixels[:, 0], pixels[:, 1]
        k = np.ceil(dist[r, c]).astype(np.int64) + FRONTIER_REACH_PX
        r0, c0 = np.clip(r - k, 0, h), np.clip(c - k, 0, w)
        r1, c1 = np.clip(r + k + 1, 0, h), np.clip(c + k + 1, 0, w)
        return count(unknown, r0, c0, r1, c1) > count(occupied, r0, c0, r1, c1)

    return is_frontier


def _window(pixels: np.ndarray, pad: int, shape: tuple[int, int]):
    """(lo, hi): the (col, row) corners of the bounding box of the (k, 2) ``pixels``
    grown by ``pad``, clipped to an image of ``shape`` (``hi`` excluded)."""
    lo = np.maximum(pixels.min(axis=0) - pad, 0)
    hi = np.minimum(pixels.max(axis=0) + pad + 1, (shape[1], shape[0]))
    return lo, hi


def coverage_guard(free: np.ndarray, cover_px: float, max_area_px: float):
    """A test of a cut: ``guard(removed, kept)`` is True if the free cells within
    ``cover_px`` of the ``removed`` route pixels but farther from every ``kept`` pixel
    are fewer than ``max_area_px`` (the cut leaves little free space unserved)."""

    def allowed(removed: np.ndarray, kept: np.ndarray) -> bool:
        return served_alone(free, cover_px, removed, kept) < max_area_px

    return allowed


def trim_frontiers(sk: Skeleton, is_frontier, allowed=None) -> tuple[Skeleton, np.ndarray]:
    """Cut every dead-end branch back from its tip to its first pixel that is no
    frontier (``is_frontier`` on (k, 2) route pixels); a branch that is frontier all
    along goes, and its junction, left with two branches, is merged through. A whole
    component (both ends dead ends) stays. Returns the skeleton and the pixels removed."""
    sk = sk.copy()
    deg = sk.degrees()
    keep = np.ones(len(sk.positions), dtype=bool)
    removed: list[np.ndarray] = []
    whole: list[int] = []
    ends = list(dead_end_branches(sk, deg))
    routes = [b.route_from(tip) for _, b, tip, _ in ends]  # tip -> junction
    # one test over every route's pixels, split back per route
    flags = (
        np.split(is_frontier(np.vstack(routes)), np.cumsum([len(r) for r in routes])[:-1])
        if routes
        else []
    )
    for (i, _, tip, junction), route, frontier in zip(ends, routes, flags, strict=True):
        inland = np.flatnonzero(~frontier)
        cut = int(inland[0]) if len(inland) else len(route)
        if cut == 0:
            continue
        kept = route[cut:] if cut < len(route) else sk.vertex_pixels[junction]
        if allowed is not None and not allowed(route[:cut], kept):
            continue  # the frontier serves free space nothing else reaches
        if cut == len(route):
            whole.append(i)
            continue
        removed.append(route[:cut])
        rest = route[cut:]
        sk.positions[tip] = (int(rest[0, 0]), int(rest[0, 1]))
        sk.vertex_pixels[tip] = rest[:1]
        sk.branches[i] = Branch(tip, junction, rest)
    removed.extend(drop_dead_ends(sk, whole, deg, keep))
    if not removed:
        return sk, np.zeros((0, 2), np.int64)
    return renumber(sk, keep), np.vstack(removed)


def exit_test(classes: np.ndarray):
    """EVG-THIN's exits: a test of (col, row) pixels, True within ``EXIT_REACH_PX`` of the
    grid edge or of an unknown cell."""
    h, w = classes.shape
    unknown = classes == UNKNOWN
    reach = EXIT_REACH_PX

    def is_exit(pixel: tuple[int, int]) -> bool:
        c, r = int(pixel[0]), int(pixel[1])
        if r < reach or c < reach or r >= h - reach or c >= w - reach:
            return True
        return bool(unknown[r - reach : r + reach + 1, c - reach : c + reach + 1].any())

    return is_exit


def prune_spurs(
    sk: Skeleton,
    dist: np.ndarray,
    min_length_px: float,
    clearance_factor: float,
    is_exit=None,
    max_rounds: int = SpurParams.max_rounds,
) -> tuple[Skeleton, np.ndarray]:
    """Remove dead-end branches shorter than max(min_length_px, factor x clearance).

    Clearance is the distance to the nearest obstacle at the branch's junction
    end. A branch whose both ends are dead ends (a whole component) is kept.
    With ``is_exit`` (callable on a (col, row) pixel), dead ends that are not
    exits are removed whatever their length (EVG-THIN's ``pruning``). Pruning
    repeats (a junction left with one branch is a dead end then) up to
    ``max_rounds`` times. Returns the new skeleton and the pixels removed (k, 2).
    """
    positions = sk.positions

    def short(b, end: int, junction: int) -> bool:
        c, r = positions[junction]
        limit = max(min_length_px, clearance_factor * float(dist[r, c]))
        return b.length < limit or (is_exit is not None and not is_exit(positions[end]))

    sk, keep, removed = prune_rounds(sk, short, max_rounds)
    # A junction merged away (or pruned) leaves the pixels of its cluster that no route
    # passes through any more.
    gone = np.flatnonzero(~keep)
    if len(gone):
        cluster = np.vstack([sk.vertex_pixels[v] for v in gone])
        removed.append(cluster[~pixels_in(cluster, [b.path for b in sk.branches])])
    return renumber(sk, keep), (np.vstack(removed) if removed else np.zeros((0, 2), np.int64))
