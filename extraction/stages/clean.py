"""Stage ``clean``: specks filled, small holes closed, zero-width gaps plugged."""

from __future__ import annotations

import numpy as np

from ..errors import ExtractionError
from ..kernels.components import fill_small_components
from ..kernels.gaps import plug_gaps
from ..load import FREE, OCCUPIED, UNKNOWN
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
        classes = plug_diagonal_gaps(classes, copy=False)  # clean_specks's own array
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
    out = np.array(classes, dtype=np.uint8, order="C", copy=True)
    if max(speck_area_px, unknown_speck_px) > 0:
        fill_small_components(
            out,
            member=(UNKNOWN, OCCUPIED),
            flagged=(OCCUPIED,),
            limit_flagged=speck_area_px,
            limit_plain=max(speck_area_px, unknown_speck_px),
            value=FREE,
        )
    if hole_area_px > 0:
        fill_small_components(
            out,
            member=(FREE,),
            flagged=(),
            limit_flagged=0,
            limit_plain=hole_area_px,
            value=OCCUPIED,
        )
    return out


def plug_diagonal_gaps(classes: np.ndarray, copy: bool = True) -> np.ndarray:
    """Close zero-width gaps: where two non-free cells touch only at a corner (a 2x2
    window, non-free on one diagonal, free on the other), both free cells become
    OCCUPIED, pass after pass until none is left. Returns a new array (with
    ``copy=False``, ``classes`` itself, changed in place: it must be C-contiguous uint8).

    Obstacles are 8-connected here (as speck cleaning counts them), so the free
    space, which the skeleton treats as 8-connected, must not slip between two
    cells of one obstacle: a ragged SLAM wall would otherwise sprout a loop round
    every pixel that touches it at a corner, and a 1-px wall drawn diagonally
    would let the graph through. No robot fits such a gap. The first pass looks at
    every window, the next ones only at the windows round the cells just plugged
    (:mod:`..kernels.gaps`).
    """
    out = np.array(classes, dtype=np.uint8, order="C", copy=True) if copy else classes
    plug_gaps(out, FREE, OCCUPIED)
    return out
