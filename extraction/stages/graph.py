"""Stage ``graph``: the Skeleton as a TopoGraph, with compass directions."""

from __future__ import annotations

from ..branches import Skeleton
from ..graph import MapInfo, TopoGraph, build_graph
from ..params import GraphParams
from ..state import State


def run(state: State) -> None:
    """Sets ``graph``."""
    state.graph = to_graph(state.branches, state.grid.info, state.params.graph.direction_lookahead)


def to_graph(
    sk: Skeleton, map_info: MapInfo, direction_lookahead: int = GraphParams.direction_lookahead
) -> TopoGraph:
    """The TopoGraph of ``sk`` (:func:`extraction.graph.build_graph`)."""
    return build_graph(
        sk.positions,
        [(b.u, b.v, b.path) for b in sk.branches],
        map_info,
        direction_lookahead=direction_lookahead,
    )
