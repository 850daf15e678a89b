"""Occupancy-grid map -> topological graph (Portugal & Rocha, EVG-THIN based).

Public surface: :func:`extract` (a :class:`Pipeline` of named :class:`Stage` run over
one state, with :class:`Params`), :func:`load_graph`, :func:`save_graph`,
:class:`TopoGraph`. The layout: docs/extraction.md and docs/design.md ("Pipeline").
"""

from .errors import ExtractionError, MapLoadError
from .graph import (
    DIRECTIONS,
    Edge,
    GraphFormatError,
    MapInfo,
    Neighbor,
    TopoGraph,
    Vertex,
    load_graph,
    save_graph,
)
from .load import load_map
from .params import Params, make_params
from .pipeline import STAGES, Extraction, Pipeline, Stage, extract
from .state import State

__all__ = [
    "DIRECTIONS",
    "STAGES",
    "Edge",
    "Extraction",
    "ExtractionError",
    "GraphFormatError",
    "MapInfo",
    "MapLoadError",
    "Neighbor",
    "Params",
    "Pipeline",
    "Stage",
    "State",
    "TopoGraph",
    "Vertex",
    "extract",
    "load_graph",
    "load_map",
    "make_params",
    "save_graph",
]
