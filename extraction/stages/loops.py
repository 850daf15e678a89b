"""Stage ``loops``: a vertex midway along every branch that returns to its own vertex
(the graph has no self-loops)."""

from __future__ import annotations

from ..branches import Branch, Skeleton
from ..state import State


def run(state: State) -> None:
    """Replaces ``branches``."""
    state.branches = split_loops(state.branches)


def split_loops(sk: Skeleton) -> Skeleton:
    """Insert a vertex midway along every branch that returns to its own vertex."""
    out: list[Branch] = []
    positions = list(sk.positions)
    pixels = list(sk.vertex_pixels)
    for b in sk.branches:
        if b.u != b.v:
            out.append(b)
            continue
        mid = len(b.path) // 2
        m = len(positions)
        positions.append((int(b.path[mid, 0]), int(b.path[mid, 1])))
        pixels.append(b.path[mid : mid + 1])
        out.append(Branch(b.u, m, b.path[: mid + 1]))
        out.append(Branch(m, b.v, b.path[mid:]))
    return Skeleton(positions, out, pixels)
