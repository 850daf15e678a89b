"""Reading and writing TopoGraphs: patrolling_sim ``.graph`` files and JSON.

Public functions
----------------
``read_graph_file(path)`` / ``write_graph_file(graph, path)``
    patrolling_sim's ``.graph`` format.
``read_json(path)`` / ``write_json(graph, path)``
    TopoPatrol's JSON format (schema below).
``load_graph(path)`` / ``save_graph(graph, path)``
    Either of the two, chosen by the suffix ``.graph`` or ``.json``.
``TopoGraph.to_networkx()``
    A ``networkx.MultiGraph`` (:mod:`extraction.graph.nx`).

Malformed input raises :class:`GraphFormatError` (a ``ValueError``) whose message
starts with the file name and names the vertex and the field at fault. Every
writer is atomic (see :mod:`topo_base.atomic`): on failure no half-written file
is left and an existing file is untouched.

patrolling_sim ``.graph``
-------------------------
Whitespace separated tokens. Header ``N WIDTH_PX HEIGHT_PX RESOLUTION OFFSET_X
OFFSET_Y``; then, for each vertex in id order ``0..N-1``, ``id x y degree``
followed by ``degree`` triples ``neighbour_id direction cost``. ``direction`` is
one of ``N NE E SE S SW W NW``; ``cost`` is an integer from 1 to 2**31 - 1 (pixel
steps). A vertex listing itself (a self-loop) is refused.
In the file ``x = col`` and ``y = HEIGHT_PX - 1 - row`` (y grows upwards), so
``Vertex.col = x`` and ``Vertex.row = HEIGHT_PX - 1 - y``; metres are
``px * RESOLUTION + OFFSET``. The reader keeps the file exactly as written: the
order of the neighbour tables, repeated directions, costs that differ on the
two sides of an edge and negative coordinates (all found in move_base_arena);
uneven costs get a ``UserWarning`` (the env travels each way at its own cost,
``Edge.weight_px`` is the first end's).
Tokens that are integers are read as ``int``, the others as ``float``, and the
writer prints ``int`` as an integer and ``float`` with ``repr``, so reading and
writing back gives the same numbers. Edges are rebuilt with
:func:`extraction.graph.pair_slots` (no pixel paths). The writer uses
patrolling_sim's layout: one token per line, a blank line after the header and
after every vertex. Float rows are converted to ``y`` with the shortest decimal
that converts back to the same row, so ``write -> read`` keeps the graph's
numbers whenever ``HEIGHT_PX - 1 - y`` is representable (always for integers).

JSON schema (``format`` ``"topopatrol-graph"``, ``version`` 1)
------------------------------------------------------------
::

    {
      "format": "topopatrol-graph",
      "version": 1,
      "map": {
        "width": int,              # px
        "height": int,             # px
        "resolution": number,      # metres per px, > 0
        "origin": [number, number],  # metres, map frame, of the bottom-left pixel
        "image": str | null        # the map image, as given in the ROS YAML
      },
      "vertices": [                # vertex i at index i, "id" == i
        {
          "id": int,
          "col": number, "row": number,  # pixel, top-left origin, row grows down
          "x": number, "y": number,      # metres, map frame (MapInfo.to_metres);
                                         # informative, ignored when reading
          "degree": int,                 # == len(neighbors) (optional when reading)
          "neighbors": [                 # the ordered neighbour table
            {"id": int, "direction": "N"|"NE"|...|"NW", "weight_px": 1..2**31-1}
          ]
        }
      ],
      "edges": [                   # each neighbour slot belongs to exactly one edge
        {
          "u": int, "v": int,
          "slot_u": int,           # index in vertices[u].neighbors (its id is v)
          "slot_v": int,           # index in vertices[v].neighbors (its id is u)
          "weight_px": int,        # pixel steps: vertices[u].neighbors[slot_u]'s
          "length_px": number,     # 1 per straight step, sqrt 2 per diagonal one
          "path": [[col, row], ...] | null   # integer pixels from u to v
        }
      ]
    }

Integers stay integers and floats are written with ``repr``, so everything
round-trips exactly; paths come back as ``(k, 2)`` ``int64`` arrays. A file
without ``"edges"`` (or with ``"edges": null``) gets its edges from
``pair_slots``, as a ``.graph`` file does.
"""

from __future__ import annotations

import os
from pathlib import Path

from topo_base.atomic import atomic_write_text
from topo_base.paths import path_arg

from .json_file import graph_json_text, read_json, write_json
from .model import TopoGraph
from .patrolling_sim import graph_file_text, read_graph_file, write_graph_file
from .text import (
    JSON_FORMAT,
    JSON_VERSION,
    SUPPORTED_SUFFIXES,
    GraphFormatError,
    graph_arg,
)

__all__ = [
    "JSON_FORMAT",
    "JSON_VERSION",
    "SUPPORTED_SUFFIXES",
    "GraphFormatError",
    "load_graph",
    "read_graph_file",
    "read_json",
    "graph_text",
    "save_graph",
    "write_graph_file",
    "write_json",
]


# ---------------------------------------------------------------------------
# by suffix
# ---------------------------------------------------------------------------
def _suffix(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in SUPPORTED_SUFFIXES:
        raise ValueError(
            f"{path}: unsupported graph file suffix {path.suffix!r}; "
            f"supported suffixes: {', '.join(SUPPORTED_SUFFIXES)}"
        )
    return suffix


def load_graph(path: str | os.PathLike[str]) -> TopoGraph:
    """Read a ``.graph`` (patrolling_sim) or ``.json`` (TopoPatrol) graph file."""
    path = path_arg(path, "path", "load_graph()")
    if _suffix(path) == ".graph":
        return read_graph_file(path)
    return read_json(path)


def graph_text(graph: TopoGraph, path: str | os.PathLike[str]) -> str:
    """The text :func:`save_graph` writes to ``path`` (format by suffix)."""
    return _text(graph, path, "graph_text()")


def _text(graph: TopoGraph, path: str | os.PathLike[str], where: str) -> str:
    graph_arg(graph, where)
    path = path_arg(path, "path", where)
    if _suffix(path) == ".graph":
        return graph_file_text(graph, str(path))
    return graph_json_text(graph, str(path))


def save_graph(graph: TopoGraph, path: str | os.PathLike[str]) -> None:
    """Write ``graph`` as ``.graph`` (patrolling_sim) or ``.json`` (TopoPatrol), atomically."""
    atomic_write_text(path, _text(graph, path, "save_graph()"))
