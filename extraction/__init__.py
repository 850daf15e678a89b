"""Occupancy-grid map -> topological graph (Portugal & Rocha, EVG-THIN based).

Public surface: :func:`extract`, :func:`load_graph`, :func:`save_graph`,
:class:`TopoGraph`.
"""

from .graph import DIRECTIONS, Edge, MapInfo, Neighbor, TopoGraph, Vertex
from .graph_io import GraphFormatError, load_graph, save_graph
from .load import MapLoadError, load_map
from .pipeline import Extraction, Params, extract, make_params
from .skeleton import ExtractionError

__all__ = [
    "DIRECTIONS",
    "Edge",
    "Extraction",
    "ExtractionError",
    "GraphFormatError",
    "MapInfo",
    "MapLoadError",
    "Neighbor",
    "Params",
    "TopoGraph",
    "Vertex",
    "extract",
    "load_graph",
    "load_map",
    "make_params",
    "save_graph",
]
