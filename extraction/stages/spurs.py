"""Stage ``spurs``: short dead-end branches pruned (EVG-THIN's ``pruning``: every dead
end that is no exit)."""

from __future__ import annotations

import numpy as np

from ..branches import Skeleton, erase, merge_through, pixels_in, renumber
from ..load import UNKNOWN
from ..params import SpurParams
from ..state import State

#: EVG-THIN's exits are dead ends next to the grid edge or an unknown cell; a thinned
#: spur stops about a pixel short of what it leads to, so they are looked for this far
EXIT_REACH_PX = 2


def run(state: State) -> None:
    """Replaces ``branches``; the pruned routes' pixels leave ``skeleton``."""
    p = state.params.spurs
    state.branches, removed = prune_spurs(
        state.branches,
        state.dist,
        state.px(p.min_m),
        p.clearance_factor,
        is_exit=exit_test(state.classes) if p.pruning else None,
        max_rounds=p.max_rounds,
    )
    state.skeleton = erase(state.skeleton, removed)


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
    sk = sk.copy()  # a working copy: its branch list is edited below
    keep = np.ones(len(sk.positions), dtype=bool)
    removed: list[np.ndarray] = []
    for _ in range(max_rounds):
        deg = sk.degrees()
        # short dead-end branches, grouped by the junction they hang from
        by_junction: dict[int, list[int]] = {}
        for i, b in enumerate(sk.branches):
            du, dv = deg[b.u], deg[b.v]
            if (du == 1) == (dv == 1):
                continue
            end, junction = (b.u, b.v) if du == 1 else (b.v, b.u)
            c, r = sk.positions[junction]
            limit = max(min_length_px, clearance_factor * float(dist[r, c]))
            short = b.length < limit
            if is_exit is not None:
                short = short or not is_exit(sk.positions[end])
            if short:
                by_junction.setdefault(junction, []).append(i)
        drop: list[int] = []
        for junction, spurs in by_junction.items():
            # all of a fork's short spurs go together (a corridor end's two corner
            # spurs), but a junction keeps at least one branch
            if len(spurs) >= deg[junction]:
                spurs = sorted(spurs, key=lambda i: sk.branches[i].length)[:-1]
            drop.extend(spurs)
        if not drop:
            break
        junctions = []
        for i in sorted(drop, reverse=True):
            b = sk.branches.pop(i)
            end = b.u if deg[b.u] == 1 else b.v
            junction = b.v if end == b.u else b.u
            keep[end] = False
            removed.append(b.path[~pixels_in(b.path, [sk.vertex_pixels[junction]])])
            junctions.append(junction)
        deg = sk.degrees()
        for j in set(junctions):
            if deg[j] == 2:
                merge_through(sk, j, keep)
    # A junction merged away (or pruned) leaves the pixels of its cluster that no route
    # passes through any more.
    gone = np.flatnonzero(~keep)
    if len(gone):
        cluster = np.vstack([sk.vertex_pixels[v] for v in gone])
        removed.append(cluster[~pixels_in(cluster, [b.path for b in sk.branches])])
    return renumber(sk, keep), (np.vstack(removed) if removed else np.zeros((0, 2), np.int64))
