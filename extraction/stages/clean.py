"""Stage ``clean``: specks filled, small holes closed, zero-width gaps plugged."""

from __future__ import annotations

import cv2
import numpy as np

from ..errors import ExtractionError
from ..load import FREE, OCCUPIED
from ..state import State


def run(state: State) -> None:
    """Sets ``classes`` (cleaned), ``free`` and the image ``cleaned``; ExtractionError if
    no free cell is left."""
    p = state.params.clean
    hole_px = int(round(state.area_px(p.hole_area_m2)))
    if p.speck_area_m2 is None:
        unknown_px = int(round(np.pi * (2.0 * state.clearance_px) ** 2))
        classes = clean_specks(state.grid.classes, 0, hole_px, unknown_speck_px=unknown_px)
    else:
        speck_px = int(round(state.area_px(p.speck_area_m2)))
        classes = clean_specks(state.grid.classes, speck_px, hole_px)
    if p.plug_diagonal_gaps:
        classes = plug_diagonal_gaps(classes)
    state.free = classes == FREE
    if not state.free.any():
        raise ExtractionError(f"{state.name}: the map has no free space")
    state.classes = classes
    state.images["cleaned"] = classes


def clean_specks(
    classes: np.ndarray, speck_area_px: int, hole_area_px: int, unknown_speck_px: int = 0
) -> np.ndarray:
    """Fill non-free specks and free holes smaller than the given areas (8-connected).

    Specks (occupied or unknown blobs smaller than ``speck_area_px``, and blobs of
    unknown cells only smaller than ``unknown_speck_px``) become FREE; free holes
    smaller than ``hole_area_px`` become OCCUPIED. Returns a new array.
    """
    out = classes.copy()
    if max(speck_area_px, unknown_speck_px) > 0:
        blocked = (classes != FREE).astype(np.uint8)
        n, labels, stats, _ = cv2.connectedComponentsWithStats(blocked, connectivity=8)
        area = stats[:, cv2.CC_STAT_AREA]
        occupied = np.bincount(labels[classes == OCCUPIED], minlength=n) > 0
        small = (area < speck_area_px) | (~occupied & (area < unknown_speck_px))
        small[0] = False
        out[small[labels]] = FREE
    if hole_area_px > 0:
        free = (out == FREE).astype(np.uint8)
        n, labels, stats, _ = cv2.connectedComponentsWithStats(free, connectivity=8)
        small = np.zeros(n, dtype=bool)
        small[1:] = stats[1:, cv2.CC_STAT_AREA] < hole_area_px
        out[small[labels]] = OCCUPIED
    return out


def _corner_contacts(a, b, c, d) -> tuple[np.ndarray, np.ndarray]:
    """For 2x2 windows of free flags (a b / c d): free on the main diagonal only, and
    free on the other diagonal only."""
    return a & d & ~b & ~c, b & c & ~a & ~d


def plug_diagonal_gaps(classes: np.ndarray) -> np.ndarray:
    """Close zero-width gaps: where two non-free cells touch only at a corner (a 2x2
    window, non-free on one diagonal, free on the other), both free cells become
    OCCUPIED, pass after pass until none is left. Returns a new array.

    Obstacles are 8-connected here (as speck cleaning counts them), so the free
    space, which the skeleton treats as 8-connected, must not slip between two
    cells of one obstacle: a ragged SLAM wall would otherwise sprout a loop round
    every pixel that touches it at a corner, and a 1-px wall drawn diagonally
    would let the graph through. No robot fits such a gap. The first pass looks at
    every window, the next ones only at the windows round the cells just plugged,
    so the work is the image once plus the plugged cells.
    """
    out = classes.copy()
    free = out == FREE
    h, w = free.shape
    if h < 2 or w < 2:
        return out
    main, anti = _corner_contacts(free[:-1, :-1], free[:-1, 1:], free[1:, :-1], free[1:, 1:])
    rows, cols = np.nonzero(main | anti)  # window top-left
    while len(rows):
        main, anti = _corner_contacts(
            free[rows, cols], free[rows, cols + 1], free[rows + 1, cols], free[rows + 1, cols + 1]
        )
        plug_r = np.concatenate([rows[main], rows[main] + 1, rows[anti], rows[anti] + 1])
        plug_c = np.concatenate([cols[main], cols[main] + 1, cols[anti] + 1, cols[anti]])
        if not len(plug_r):
            break
        free[plug_r, plug_c] = False
        out[plug_r, plug_c] = OCCUPIED
        # the windows that hold a plugged cell are the only ones that changed
        near_r = (plug_r[:, None] + np.array([-1, -1, 0, 0])).ravel()
        near_c = (plug_c[:, None] + np.array([-1, 0, -1, 0])).ravel()
        inside = (near_r >= 0) & (near_r < h - 1) & (near_c >= 0) & (near_c < w - 1)
        flat = np.unique(near_r[inside] * (w - 1) + near_c[inside])
        rows, cols = flat // (w - 1), flat % (w - 1)
    return out
