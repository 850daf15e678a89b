"""Reading and writing TopoGraphs: patrolling_sim ``.graph`` files and JSON.

Public functions
----------------
``read_graph_file(path)`` / ``write_graph_file(graph, path)``
    patrolling_sim's ``.graph`` format.
``read_json(path)`` / ``write_json(graph, path)``
    TopoPatrol's JSON format (schema in ``docs/graph-files.md``).
``load_graph(path)`` / ``save_graph(graph, path)``
    Either of the two, chosen by the suffix ``.graph`` or ``.json``.
``TopoGraph.to_networkx()``
    A ``networkx.MultiGraph`` (:mod:`extraction.graph.nx`).

Malformed input raises :class:`GraphFormatError` (a ``ValueError``) whose message
starts with the file name and names the vertex and the field at fault. Every
writer is atomic (see :mod:`topo_base.atomic`): on failure no half-written file
is left and an existing file is untouched.

File formats
------------
patrolling_sim's ``.graph`` and TopoPatrol's JSON (its schema, version 1) are
described in ``docs/graph-files.md``, with what ``to_networkx()`` carries.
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
