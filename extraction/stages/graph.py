"""Stage ``graph``: the Skeleton as a TopoGraph, with compass directions."""

from __future__ import annotations

import cv2
import numpy as np

from ..branches import Skeleton
from ..graph import MapInfo, TopoGraph, build_graph
from ..params import GraphParams
from ..state import State


def run(state: State) -> None:
    """Sets ``graph``; ``skeleton`` keeps only its 8-connected components that hold a
    vertex (pixels an edit left apart from every route go)."""
    p = state.params.graph
    along = None if p.direction_m is None else state.px(p.direction_m)
    state.graph = to_graph(state.branches, state.grid.info, p.direction_lookahead, along, p.octants)
    state.skeleton = with_vertices_only(state.skeleton, state.branches.positions)


def with_vertices_only(skeleton: np.ndarray, positions: list[tuple[int, int]]) -> np.ndarray:
    """The components of the bool ``skeleton`` image that hold one of the (col, row)
    ``positions`` (the image itself if every component does)."""
    n, labels = cv2.connectedComponents(skeleton.astype(np.uint8), connectivity=8)
    if n <= 1:
        return skeleton
    pos = np.asarray(positions, dtype=np.int64).reshape(-1, 2)
    held = np.zeros(n, dtype=bool)
    held[labels[pos[:, 1], pos[:, 0]]] = True
    held[0] = False
    if held[1:].all():
        return skeleton
    on = np.flatnonzero(skeleton)  # the skeleton is sparse: look up its pixels only
    out = np.zeros(skeleton.shape, dtype=bool)
    out.ravel()[on[held[labels.ravel()[on]]]] = True
    return out


def to_graph(
    sk: Skeleton,
    map_info: MapInfo,
    direction_lookahead: int = GraphParams.direction_lookahead,
    direction_px: float | None = None,
    octants: str = GraphParams.octants,
) -> TopoGraph:
    """The TopoGraph of ``sk`` (:func:`extraction.graph.build_graph`)."""
    return build_graph(
        sk.positions,
        [(b.u, b.v, b.path) for b in sk.branches],
        map_info,
        direction_lookahead=direction_lookahead,
        direction_px=direction_px,
        octants=octants,
    )
