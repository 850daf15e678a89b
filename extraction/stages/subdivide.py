"""Stage ``subdivide``: edges longer than ``max_edge_length_m`` split into equal parts by
degree-2 vertices."""

from __future__ import annotations

import numpy as np

from ..branches import Branch, Skeleton
from ..graph import arc_lengths
from ..state import State

#: a bound on a route step's length (routes are 8-connected: sqrt(2) px, with room for
#: rounding)
STEP_BOUND_PX = 1.5


def run(state: State) -> None:
    """Replaces ``branches`` (when ``max_edge_length_m`` is set)."""
    limit = state.params.subdivide.max_edge_length_m
    if limit is not None:
        state.branches = subdivide(state.branches, state.px(limit))


def subdivide(sk: Skeleton, max_edge_length_px: float) -> Skeleton:
    """Split branches longer than ``max_edge_length_px`` into equal parts (degree-2 vertices)."""
    out: list[Branch] = []
    positions = list(sk.positions)
    pixels = list(sk.vertex_pixels)
    for b in sk.branches:
        if STEP_BOUND_PX * (len(b.path) - 1) <= max_edge_length_px:
            out.append(b)  # no longer than the limit: a step is at most sqrt(2) px
            continue
        length = b.length
        parts = int(np.ceil(length / max_edge_length_px)) if length > max_edge_length_px else 1
        parts = min(parts, max(1, len(b.path) - 1))
        if parts == 1:
            out.append(b)
            continue
        cum = arc_lengths(b.path)
        cuts = [int(np.argmin(np.abs(cum - length * k / parts))) for k in range(1, parts)]
        prev_vertex, prev_idx = b.u, 0
        for cut in cuts:
            if cut <= prev_idx or cut >= len(b.path) - 1:
                continue
            m = len(positions)
            positions.append((int(b.path[cut, 0]), int(b.path[cut, 1])))
            pixels.append(b.path[cut : cut + 1])
            out.append(Branch(prev_vertex, m, b.path[prev_idx : cut + 1]))
            prev_vertex, prev_idx = m, cut
        out.append(Branch(prev_vertex, b.v, b.path[prev_idx:]))
    return Skeleton(positions, out, pixels)
