"""Stage ``graph``: the Skeleton as a TopoGraph, with compass directions."""

from __future__ import annotations

from ..branches import Skeleton
from ..graph import MapInfo, TopoGraph, build_graph
from ..params import GraphParams
from ..state import State


def run(state: State) -> None:
    """Sets ``graph``."""
    p = state.params.graph
    along = None if p.direction_m is None else state.px(p.direction_m)
    state.graph = to_graph(state.branches, state.grid.info, p.direction_lookahead, along, p.octants)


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
