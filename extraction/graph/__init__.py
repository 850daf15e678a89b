"""The graph model and its I/O, in one place.

- :mod:`.model`: :class:`TopoGraph` (vertices with ordered neighbour tables, edges
  pairing them, map metadata), :func:`build_graph` (from vertex pixels and routes),
  :func:`pair_slots` (edges of a graph read from a file) and the pixel geometry
  (:func:`pixel_line`, :func:`path_length`, compass directions);
- :mod:`.io`: :func:`load_graph` / :func:`save_graph` by suffix, and the two formats'
  description: patrolling_sim's ``.graph`` text (:mod:`.patrolling_sim`) and
  TopoPatrol's JSON (:mod:`.json_file`), sharing :mod:`.text`;
- :mod:`.nx`: the graph as a networkx ``MultiGraph``.

The contract is in docs/design.md, section "Graph".
"""

from .io import graph_text, load_graph, save_graph
from .json_file import read_json, write_json
from .model import (
    DIRECTION_INDEX,
    DIRECTION_STEPS,
    DIRECTIONS,
    MAX_DEGREE,
    Edge,
    MapInfo,
    Neighbor,
    TopoGraph,
    Vertex,
    arc_lengths,
    bearing_angle,
    bearing_octant,
    build_graph,
    pair_slots,
    path_length,
    pixel_line,
)
from .nx import to_networkx
from .patrolling_sim import read_graph_file, write_graph_file
from .text import JSON_FORMAT, JSON_VERSION, MAX_WEIGHT_PX, SUPPORTED_SUFFIXES, GraphFormatError

__all__ = [
    "DIRECTIONS",
    "DIRECTION_INDEX",
    "DIRECTION_STEPS",
    "JSON_FORMAT",
    "JSON_VERSION",
    "MAX_DEGREE",
    "MAX_WEIGHT_PX",
    "SUPPORTED_SUFFIXES",
    "Edge",
    "GraphFormatError",
    "MapInfo",
    "Neighbor",
    "TopoGraph",
    "Vertex",
    "arc_lengths",
    "bearing_angle",
    "bearing_octant",
    "build_graph",
    "graph_text",
    "load_graph",
    "pair_slots",
    "path_length",
    "pixel_line",
    "read_graph_file",
    "read_json",
    "save_graph",
    "to_networkx",
    "write_graph_file",
    "write_json",
]
