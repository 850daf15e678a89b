"""3x3 neighbourhood lookup tables, and the code that generates them.

A pixel's neighbourhood code has bit k set when its neighbour in direction
``OFFSETS[k]`` is foreground; the ring runs clockwise from N (the order of
``graph.DIRECTIONS``). Tables are built once at import from first principles
(connected components of the ring), not typed in by hand.
"""

from __future__ import annotations

import numpy as np

# (drow, dcol) of the 8 neighbours, clockwise from N.
OFFSETS: tuple[tuple[int, int], ...] = (
    (-1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
    (1, 0),
    (1, -1),
    (0, -1),
    (-1, -1),
)
FOUR_NEIGHBOURS = (0, 2, 4, 6)


def _components(members: list[int], adjacent) -> list[set[int]]:
    seen: set[int] = set()
    comps: list[set[int]] = []
    for start in members:
        if start in seen:
            continue
        comp, stack = {start}, [start]
        seen.add(start)
        while stack:
            a = stack.pop()
            for b in members:
                if b not in seen and adjacent(a, b):
                    seen.add(b)
                    comp.add(b)
                    stack.append(b)
        comps.append(comp)
    return comps


def _adjacent8(a: int, b: int) -> bool:
    (ra, ca), (rb, cb) = OFFSETS[a], OFFSETS[b]
    return max(abs(ra - rb), abs(ca - cb)) == 1


def _adjacent4(a: int, b: int) -> bool:
    (ra, ca), (rb, cb) = OFFSETS[a], OFFSETS[b]
    return abs(ra - rb) + abs(ca - cb) == 1


def simple_point(code: int) -> bool:
    """True if removing the centre keeps topology: (8, 4) connectivity.

    One 8-component of foreground in the ring and one 4-component of background
    4-adjacent to the centre.
    """
    fg = [k for k in range(8) if code >> k & 1]
    bg = [k for k in range(8) if not code >> k & 1]
    fg_components = _components(fg, _adjacent8)
    bg_components = [c for c in _components(bg, _adjacent4) if c & set(FOUR_NEIGHBOURS)]
    return len(fg_components) == 1 and len(bg_components) == 1


def ring_branches(code: int) -> int:
    """Number of 8-connected foreground groups in the ring (branches leaving the centre)."""
    fg = [k for k in range(8) if code >> k & 1]
    return len(_components(fg, _adjacent8))


SIMPLE = np.array([simple_point(c) for c in range(256)], dtype=np.uint8)
POPCOUNT = np.array([bin(c).count("1") for c in range(256)], dtype=np.uint8)
BRANCHES = np.array([ring_branches(c) for c in range(256)], dtype=np.uint8)
DROWS = np.array([o[0] for o in OFFSETS], dtype=np.int64)
DCOLS = np.array([o[1] for o in OFFSETS], dtype=np.int64)


def neighbour_codes(mask: np.ndarray) -> np.ndarray:
    """uint8 neighbourhood code of every pixel of a bool mask (outside = background)."""
    padded = np.pad(mask.astype(np.uint8), 1)
    h, w = mask.shape
    code = np.zeros((h, w), dtype=np.uint8)
    for k, (dr, dc) in enumerate(OFFSETS):
        code |= padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w] << k
    return code


def zhang_suen_removable(code: int, step: int) -> bool:
    """Zhang-Suen (1984) deletion test of sub-step 1 or 2 on a ring code.

    P2..P9 are N, NE, E, SE, S, SW, W, NW. Delete when 2 <= B <= 6 neighbours,
    exactly one 0->1 transition around the ring, and (step 1) P2*P4*P6 = 0 and
    P4*P6*P8 = 0, or (step 2) P2*P4*P8 = 0 and P2*P6*P8 = 0.
    """
    p = [code >> k & 1 for k in range(8)]  # p[0] = P2 (N), ..., p[7] = P9 (NW)
    n = sum(p)
    transitions = sum(1 for k in range(8) if p[k] == 0 and p[(k + 1) % 8] == 1)
    p2, p4, p6, p8 = p[0], p[2], p[4], p[6]
    if step == 1:
        products = p2 * p4 * p6 == 0 and p4 * p6 * p8 == 0
    else:
        products = p2 * p4 * p8 == 0 and p2 * p6 * p8 == 0
    return 2 <= n <= 6 and transitions == 1 and products


ZHANG_SUEN = np.array(
    [[zhang_suen_removable(c, step) for c in range(256)] for step in (1, 2)], dtype=bool
)
