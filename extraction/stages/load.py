"""Stage ``load``: the map file (or array) read into cell classes (:mod:`extraction.load`)."""

from __future__ import annotations

from ..load import load_map
from ..state import State


def run(state: State) -> None:
    """Sets ``grid`` (classes as read, map metadata) and the image ``classes``."""
    p = state.params.load
    state.grid = load_map(
        state.source,
        image=p.image,
        resolution=p.resolution,
        origin=tuple(p.origin) if p.origin is not None else None,
        negate=p.negate,
        occupied_thresh=p.occupied_thresh,
        free_thresh=p.free_thresh,
        min_unknown=p.min_unknown,
        max_unknown=p.max_unknown,
    )
    state.images["classes"] = state.grid.classes
