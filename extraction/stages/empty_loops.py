"""Stage ``empty_loops``: loops from a vertex back to itself round no pixel (leftovers of
cluster removal) dropped."""

from __future__ import annotations

import cv2
import numpy as np

from ..branches import Skeleton, erase, pixels_in
from ..state import State


def run(state: State) -> None:
    """Replaces ``branches``; the loops' pixels leave ``skeleton``."""
    state.branches, removed = drop_empty_loops(state.branches)
    state.skeleton = erase(state.skeleton, removed)


def _encloses_nothing(path: np.ndarray) -> bool:
    """True if the closed pixel route ``path`` surrounds no pixel (4-connected)."""
    lo = path.min(axis=0) - 1
    h, w = (path.max(axis=0) - lo + 2)[::-1]
    drawn = np.zeros((h, w), np.uint8)
    drawn[path[:, 1] - lo[1], path[:, 0] - lo[0]] = 1
    n, _ = cv2.connectedComponents(1 - drawn, connectivity=4)
    return n - 1 == 1  # only the outside


def drop_empty_loops(sk: Skeleton) -> tuple[Skeleton, np.ndarray]:
    """Remove branches that leave a vertex and return to it round nothing.

    Cluster removal can leave a skeleton pixel whose two neighbours both belong to
    one junction cluster; traced, it is a loop from that vertex to itself that
    encloses no pixel, and would become two parallel edges 2-3 px long. Every real
    loop of a skeleton goes round an obstacle. Returns the skeleton and the pixels
    removed (those of the loops not in their vertex's cluster), (k, 2).
    """
    empty = [b.u == b.v and _encloses_nothing(b.path) for b in sk.branches]
    if not any(empty):
        return sk, np.zeros((0, 2), np.int64)
    keep = [b for b, e in zip(sk.branches, empty, strict=True) if not e]
    dropped = np.vstack([b.path for b, e in zip(sk.branches, empty, strict=True) if e])
    # a pixel stays if a kept route or a vertex cluster still uses it
    gone = ~pixels_in(dropped, [b.path for b in keep] + list(sk.vertex_pixels))
    return Skeleton(list(sk.positions), keep, list(sk.vertex_pixels)), dropped[gone]
