"""Reading and writing TopoGraphs: patrolling_sim ``.graph`` files and JSON.

Public functions
----------------
``read_graph_file(path)`` / ``write_graph_file(graph, path)``
    patrolling_sim's ``.graph`` format.
``read_json(path)`` / ``write_json(graph, path)``
    TopoPatrol's JSON format (schema below).
``load_graph(path)`` / ``save_graph(graph, path)``
    Either of the two, chosen by the suffix ``.graph`` or ``.json``.

Malformed input raises :class:`GraphFormatError` (a ``ValueError``) whose message
starts with the file name and names the vertex and the field at fault. Every
writer is atomic (see :mod:`extraction.atomic`): on failure no half-written file
is left and an existing file is untouched.

patrolling_sim ``.graph``
-------------------------
Whitespace separated tokens. Header ``N WIDTH_PX HEIGHT_PX RESOLUTION OFFSET_X
OFFSET_Y``; then, for each vertex in id order ``0..N-1``, ``id x y degree``
followed by ``degree`` triples ``neighbour_id direction cost``. ``direction`` is
one of ``N NE E SE S SW W NW``; ``cost`` is a positive integer (pixel steps).
In the file ``x = col`` and ``y = HEIGHT_PX - 1 - row`` (y grows upwards), so
``Vertex.col = x`` and ``Vertex.row = HEIGHT_PX - 1 - y``; metres are
``px * RESOLUTION + OFFSET``. The reader keeps the file exactly as written: the
order of the neighbour tables, repeated directions, costs that differ on the
two sides of an edge and negative coordinates (all found in move_base_arena).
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
            {"id": int, "direction": "N"|"NE"|...|"NW", "weight_px": int >= 1}
          ]
        }
      ],
      "edges": [                   # each neighbour slot belongs to exactly one edge
        {
          "u": int, "v": int,
          "slot_u": int,           # index in vertices[u].neighbors (its id is v)
          "slot_v": int,           # index in vertices[v].neighbors (its id is u)
          "weight_px": int,        # pixel steps, >= 1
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

import json
import math
import numbers
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from .atomic import atomic_write_text
from .graph import DIRECTIONS, Edge, MapInfo, Neighbor, TopoGraph, Vertex, pair_slots

__all__ = [
    "JSON_FORMAT",
    "JSON_VERSION",
    "SUPPORTED_SUFFIXES",
    "GraphFormatError",
    "load_graph",
    "read_graph_file",
    "read_json",
    "save_graph",
    "write_graph_file",
    "write_json",
]

JSON_FORMAT = "topopatrol-graph"
JSON_VERSION = 1
SUPPORTED_SUFFIXES = (".graph", ".json")

_DIRECTION_LIST = " ".join(DIRECTIONS)
_INT_RE = re.compile(r"[+-]?[0-9]+\Z")
_FLOAT_RE = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")
_HEADER_FIELDS = ("N", "width", "height", "resolution", "offset_x", "offset_y")


class GraphFormatError(ValueError):
    """A graph file (``.graph`` or JSON) that cannot be read; the message names file and field."""


# ---------------------------------------------------------------------------
# helpers shared by the readers
# ---------------------------------------------------------------------------
def _read_text(path: Path) -> str:
    try:
        data = path.read_bytes()
    except FileNotFoundError as exc:
        raise GraphFormatError(f"{path}: no such file") from exc
    except IsADirectoryError as exc:
        raise GraphFormatError(f"{path}: is a directory, not a graph file") from exc
    except OSError as exc:
        raise GraphFormatError(f"{path}: cannot read file ({exc.strerror or exc})") from exc
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise GraphFormatError(
            f"{path}: not a text file (byte {exc.start} is not valid UTF-8)"
        ) from exc


def _parse_int(token: str) -> int | None:
    return int(token) if _INT_RE.match(token) else None


def _parse_number(token: str) -> int | float | None:
    if _INT_RE.match(token):
        return int(token)
    if _FLOAT_RE.match(token):
        value = float(token)
        if math.isfinite(value):
            return value
    return None


def _format_number(value: Any, what: str) -> str:
    """Integers as integers, floats with repr (exact); anything else is a ValueError."""
    if isinstance(value, bool | np.bool_):
        # ValueError, not TypeError: a graph the format cannot hold is bad input (DESIGN).
        raise ValueError(f"{what} is a bool ({value!r}), expected a number")  # noqa: TRY004
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        f = float(value)
        if not math.isfinite(f):
            raise ValueError(f"{what} is {f!r}, expected a finite number")
        return repr(f)
    raise ValueError(f"{what} is {value!r}, expected a number")


def _plain_number(value: Any, what: str) -> int | float:
    """A JSON-ready int or float (numpy scalars converted), checked finite."""
    _format_number(value, what)  # validates
    return int(value) if isinstance(value, numbers.Integral) else float(value)


def _row_to_file_y(row: float, height: int) -> int | float:
    """patrolling_sim's y (up from the bottom row) of a pixel row.

    Integers stay exact. For floats, the shortest decimal ``y`` with
    ``height - 1 - y == row`` is used, so the file reads back to the same row.
    """
    top = int(height) - 1
    if isinstance(row, numbers.Integral):
        return top - int(row)
    row = float(row)
    y = top - row
    for digits in range(1, 18):
        candidate = float(f"{y:.{digits}g}")
        if top - candidate == row:
            return candidate
    return y


def _file_y_to_row(y: float, height: int) -> int | float:
    return (int(height) - 1) - y


# ---------------------------------------------------------------------------
# patrolling_sim .graph
# ---------------------------------------------------------------------------
class _Stop(Exception):
    """Internal: a streaming parse error at a vertex (before block diagnosis)."""

    def __init__(self, message: str, vertex: int | None, eof: bool = False):
        super().__init__(message)
        self.message = message
        self.vertex = vertex
        self.eof = eof


class _GraphFileParser:
    def __init__(self, name: str, text: str):
        self.name = name
        self.tokens: list[tuple[str, int]] = []
        self.blocks: list[list[int]] = []  # token indices of blank-line separated groups
        current: list[int] = []
        for lineno, line in enumerate(text.splitlines(), start=1):
            parts = line.split()
            if not parts:
                if current:
                    self.blocks.append(current)
                    current = []
                continue
            for part in parts:
                current.append(len(self.tokens))
                self.tokens.append((part, lineno))
        if current:
            self.blocks.append(current)
        self.pos = 0

    # -- errors ---------------------------------------------------------------
    def error(self, message: str, line: int | None = None) -> GraphFormatError:
        where = f" (line {line})" if line is not None else ""
        return GraphFormatError(f"{self.name}: {message}{where}")

    def take(self, missing: str, vertex: int | None) -> tuple[str, int]:
        if self.pos >= len(self.tokens):
            raise _Stop(missing, vertex, eof=True)
        token = self.tokens[self.pos]
        self.pos += 1
        return token

    # -- parsing --------------------------------------------------------------
    def parse(self) -> TopoGraph:
        if not self.tokens:
            raise self.error(
                "file is empty (expected the header "
                "'N WIDTH_PX HEIGHT_PX RESOLUTION OFFSET_X OFFSET_Y')"
            )
        header = self.parse_header()
        n, width, height, resolution, off_x, off_y = header
        map_info = MapInfo(width, height, resolution, origin=(off_x, off_y))
        vertices: list[Vertex] = []
        try:
            for k in range(n):
                vertices.append(self.parse_vertex(k, n, height))
            if self.pos < len(self.tokens):
                token, line = self.tokens[self.pos]
                left = len(self.tokens) - self.pos
                where = f"vertex {n - 1}" if n else "header"
                after = "the last vertex" if n else "the header"
                raise _Stop(
                    f"{where}: {left} token(s) left over after {after}, starting "
                    f"with {token!r} at line {line}: the header says N={n} vertices, or a "
                    "degree is smaller than its neighbour list",
                    n - 1 if n else None,
                )
        except _Stop as stop:
            # A file ending inside a vertex is reported as truncated unless an earlier
            # vertex's block already disagrees with its degree.
            upto = stop.vertex
            if stop.eof and upto is not None:
                upto -= 1
            diagnosis = self.diagnose_degree(upto)
            raise self.error(diagnosis or stop.message) from None
        try:
            edges = pair_slots(vertices)
        except ValueError as exc:
            raise self.error(str(exc)) from None
        return TopoGraph(vertices, edges, map_info)

    def parse_header(self) -> tuple[Any, ...]:
        values: list[Any] = []
        for field in _HEADER_FIELDS:
            try:
                token, line = self.take("", None)
            except _Stop:
                raise self.error(
                    f"header: file ends before field {field!r} (the header is "
                    "'N WIDTH_PX HEIGHT_PX RESOLUTION OFFSET_X OFFSET_Y')"
                ) from None
            if field in ("N", "width", "height"):
                value = _parse_int(token)
                if value is None:
                    raise self.error(f"header: {field} {token!r} is not an integer", line)
                if field == "N" and value < 0:
                    raise self.error(f"header: N (vertex count) {value} is negative", line)
                if field != "N" and value < 1:
                    raise self.error(f"header: {field} {value} is not a positive pixel count", line)
            else:
                value = _parse_number(token)
                if value is None:
                    raise self.error(f"header: {field} {token!r} is not a number", line)
                if field == "resolution" and value <= 0:
                    raise self.error(f"header: resolution {value!r} is not positive", line)
            values.append(value)
        return tuple(values)

    def parse_vertex(self, k: int, n: int, height: int) -> Vertex:
        at = f"vertex {k}"
        token, line = self.take(
            f"{at}: file ends before vertex {k} (the header says N={n} vertices; truncated file?)",
            k,
        )
        vid = _parse_int(token)
        if vid is None:
            raise _Stop(f"{at}: id {token!r} is not an integer (line {line})", k)
        if vid != k:
            raise _Stop(
                f"{at}: id is {vid}, expected {k}: vertex ids must be 0..N-1 in order "
                f"(line {line})" + (f"; or vertex {k - 1}'s degree is wrong" if k else ""),
                k,
            )
        coords = []
        for field in ("x", "y"):
            token, line = self.take(f"{at}: file ends before field {field!r} (truncated file?)", k)
            value = _parse_number(token)
            if value is None:
                raise _Stop(f"{at}: {field} {token!r} is not a number (line {line})", k)
            coords.append(value)
        token, line = self.take(f"{at}: file ends before field 'degree' (truncated file?)", k)
        degree = _parse_int(token)
        if degree is None:
            raise _Stop(f"{at}: degree {token!r} is not an integer (line {line})", k)
        if degree < 0:
            raise _Stop(f"{at}: degree {degree} is negative (line {line})", k)
        neighbors: list[Neighbor] = []
        for j in range(degree):
            entry = f"neighbour {j + 1} of {degree}"
            ends = f"{at}: file ends before the {{}} of {entry} (truncated file?)"
            token, line = self.take(ends.format("neighbour id"), k)
            nid = _parse_int(token)
            if nid is None:
                raise _Stop(
                    f"{at}: neighbour id {token!r} ({entry}) is not an integer (line {line})", k
                )
            if not 0 <= nid < n:
                raise _Stop(
                    f"{at}: neighbour id {nid} ({entry}) is out of range 0..{n - 1} "
                    f"(dangling neighbour) (line {line})",
                    k,
                )
            token, line = self.take(ends.format("direction"), k)
            if token not in DIRECTIONS:
                hint = ""
                if _parse_number(token) is not None:
                    hint = f"; a number here suggests degree {degree} is too large"
                raise _Stop(
                    f"{at}: neighbour {nid} direction {token!r} is not one of "
                    f"{_DIRECTION_LIST} (line {line}){hint}",
                    k,
                )
            direction = token
            token, line = self.take(ends.format("cost"), k)
            cost = _parse_int(token)
            if cost is None:
                raise _Stop(
                    f"{at}: neighbour {nid} cost {token!r} is not an integer (line {line})", k
                )
            if cost <= 0:
                raise _Stop(
                    f"{at}: neighbour {nid} cost {cost} is not positive (costs count pixel "
                    f"steps, >= 1) (line {line})",
                    k,
                )
            neighbors.append(Neighbor(nid, direction, cost))
        x, y = coords
        return Vertex(k, x, _file_y_to_row(y, height), neighbors)

    def diagnose_degree(self, upto: int | None) -> str | None:
        """A degree that disagrees with its blank-line separated block, at or before ``upto``.

        patrolling_sim writes one vertex per block; when the token stream goes wrong, a
        block whose length disagrees with its degree is the likely cause and gives a
        clearer message than the misaligned token that broke the parse.
        """
        if (
            upto is None
            or upto < 0
            or len(self.blocks) < 2
            or len(self.blocks[0]) != len(_HEADER_FIELDS)
        ):
            return None
        for k in range(min(upto, len(self.blocks) - 2) + 1):
            block = self.blocks[k + 1]
            if len(block) < 4 or _parse_int(self.tokens[block[0]][0]) != k:
                return None
            degree_token, line = self.tokens[block[3]]
            degree = _parse_int(degree_token)
            if degree is None or degree < 0:
                return None
            listed = len(block) - 4
            if listed != 3 * degree:
                if listed % 3 == 0:
                    found = f"lists {listed // 3} 'neighbour_id direction cost' triple(s)"
                else:
                    found = (
                        f"holds {listed} token(s) after the degree, not whole "
                        "'neighbour_id direction cost' triples"
                    )
                return (
                    f"vertex {k}: degree {degree} does not match its neighbour list: its "
                    f"block {found} (line {line})"
                )
        return None


def read_graph_file(path: str | os.PathLike[str]) -> TopoGraph:
    """Read a patrolling_sim ``.graph`` file, exactly as written (see the module docstring)."""
    path = Path(path)
    return _GraphFileParser(str(path), _read_text(path)).parse()


def _graph_file_text(graph: TopoGraph, name: str) -> str:
    m = graph.map
    lines: list[str] = []
    n = graph.n_vertices
    height = m.height
    if isinstance(height, bool) or not isinstance(height, numbers.Integral) or height < 1:
        raise ValueError(f"{name}: map height {height!r} is not a positive integer")
    if isinstance(m.width, bool) or not isinstance(m.width, numbers.Integral) or m.width < 1:
        raise ValueError(f"{name}: map width {m.width!r} is not a positive integer")
    if len(m.origin) != 2:
        raise ValueError(f"{name}: map origin {m.origin!r} is not (x, y)")
    lines.append(str(n))
    lines.append(str(int(m.width)))
    lines.append(str(int(height)))
    lines.append(_format_number(m.resolution, f"{name}: map resolution"))
    lines.append(_format_number(m.origin[0], f"{name}: map origin x"))
    lines.append(_format_number(m.origin[1], f"{name}: map origin y"))
    lines.append("")
    for k, v in enumerate(graph.vertices):
        at = f"{name}: vertex {k}"
        if v.id != k:
            raise ValueError(f"{at}: has id {v.id}; vertex i must have id i")
        lines.append(str(k))
        lines.append(_format_number(v.col, f"{at}: col"))
        _format_number(v.row, f"{at}: row")  # validates
        lines.append(_format_number(_row_to_file_y(v.row, height), f"{at}: y"))
        lines.append(str(v.degree))
        for nb in v.neighbors:
            nid, direction, cost = nb
            if isinstance(nid, bool) or not isinstance(nid, numbers.Integral) or not 0 <= nid < n:
                raise ValueError(f"{at}: neighbour id {nid!r} is not in 0..{n - 1}")
            if direction not in DIRECTIONS:
                raise ValueError(
                    f"{at}: neighbour {nid} direction {direction!r} is not one of {_DIRECTION_LIST}"
                )
            if isinstance(cost, bool) or not isinstance(cost, numbers.Integral) or cost < 1:
                raise ValueError(f"{at}: neighbour {nid} weight_px {cost!r} is not an integer >= 1")
            lines.extend((str(int(nid)), direction, str(int(cost))))
        lines.append("")
    try:
        pair_slots(graph.vertices)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None
    return "\n".join(lines) + "\n"


def write_graph_file(graph: TopoGraph, path: str | os.PathLike[str]) -> None:
    """Write ``graph`` as a patrolling_sim ``.graph`` file (atomic; neighbour tables as is).

    Raises ValueError (before touching the file) for a graph the format cannot hold:
    ids not ``0..N-1``, unknown directions, non-integer or non-positive weights, or
    neighbour tables that do not list each other back. Edge paths are not stored.
    """
    path = Path(path)
    atomic_write_text(path, _graph_file_text(graph, str(path)))


# ---------------------------------------------------------------------------
# JSON
# ---------------------------------------------------------------------------
def _graph_to_json_dict(graph: TopoGraph, name: str) -> dict[str, Any]:
    m = graph.map
    if len(m.origin) != 2:
        raise ValueError(f"{name}: map origin {m.origin!r} is not (x, y)")
    map_obj = {
        "width": _json_int(m.width, f"{name}: map width"),
        "height": _json_int(m.height, f"{name}: map height"),
        "resolution": _plain_number(m.resolution, f"{name}: map resolution"),
        "origin": [
            _plain_number(m.origin[0], f"{name}: map origin x"),
            _plain_number(m.origin[1], f"{name}: map origin y"),
        ],
        "image": None if m.image is None else str(m.image),
    }
    vertices = []
    for k, v in enumerate(graph.vertices):
        at = f"{name}: vertex {k}"
        if v.id != k:
            raise ValueError(f"{at}: has id {v.id}; vertex i must have id i")
        neighbors = []
        for nb in v.neighbors:
            if nb.direction not in DIRECTIONS:
                raise ValueError(
                    f"{at}: neighbour {nb.id} direction {nb.direction!r} is not one of "
                    f"{_DIRECTION_LIST}"
                )
            neighbors.append(
                {
                    "id": _json_int(nb.id, f"{at}: neighbour id"),
                    "direction": nb.direction,
                    "weight_px": _json_int(nb.weight_px, f"{at}: neighbour {nb.id} weight_px"),
                }
            )
        vertices.append(
            {
                "id": k,
                "col": _plain_number(v.col, f"{at}: col"),
                "row": _plain_number(v.row, f"{at}: row"),
                "x": None,  # filled below, once every position is known to be a number
                "y": None,
                "degree": v.degree,
                "neighbors": neighbors,
            }
        )
    if vertices:
        xy = graph.positions_m()
        for k, vert in enumerate(vertices):
            vert["x"], vert["y"] = float(xy[k, 0]), float(xy[k, 1])
    edges = []
    for i, e in enumerate(graph.edges):
        at = f"{name}: edge {i} ({e.u}-{e.v})"
        edges.append(
            {
                "u": _json_int(e.u, f"{at}: u"),
                "v": _json_int(e.v, f"{at}: v"),
                "slot_u": _json_int(e.slot_u, f"{at}: slot_u"),
                "slot_v": _json_int(e.slot_v, f"{at}: slot_v"),
                "weight_px": _json_int(e.weight_px, f"{at}: weight_px"),
                "length_px": float(_plain_number(e.length_px, f"{at}: length_px")),
                "path": _path_to_json(e.path, at),
            }
        )
    return {
        "format": JSON_FORMAT,
        "version": JSON_VERSION,
        "map": map_obj,
        "vertices": vertices,
        "edges": edges,
    }


def _json_int(value: Any, what: str) -> int:
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{what} is {value!r}, expected an integer")  # noqa: TRY004
    return int(value)


def _path_to_json(path: np.ndarray | None, at: str) -> list[list[int]] | None:
    if path is None:
        return None
    arr = np.asarray(path)
    if arr.size == 0:
        return []
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"{at}: path has shape {arr.shape}, expected (k, 2)")
    if not np.issubdtype(arr.dtype, np.integer):
        if not (np.issubdtype(arr.dtype, np.floating) and np.all(arr == np.round(arr))):
            raise ValueError(f"{at}: path holds non-integer pixels (dtype {arr.dtype})")
        arr = arr.astype(np.int64)
    return arr.astype(np.int64).tolist()


def _graph_json_text(graph: TopoGraph, name: str) -> str:
    """JSON text: one line per vertex and per edge, so files stay readable and diffable."""
    obj = _graph_to_json_dict(graph, name)
    # Never write a file the reader would reject (slots that do not pair, bad weights...).
    try:
        _JsonReader(name).parse(obj)
    except GraphFormatError as exc:
        raise ValueError(f"cannot write {exc}") from None

    def dump(value: Any) -> str:
        return json.dumps(value, allow_nan=False, ensure_ascii=False)

    def array(items: list[Any]) -> str:
        if not items:
            return "[]"
        return "[\n" + ",\n".join("  " + dump(item) for item in items) + "\n ]"

    try:
        return (
            "{\n"
            f' "format": {dump(obj["format"])},\n'
            f' "version": {dump(obj["version"])},\n'
            f' "map": {dump(obj["map"])},\n'
            f' "vertices": {array(obj["vertices"])},\n'
            f' "edges": {array(obj["edges"])}\n'
            "}\n"
        )
    except ValueError as exc:  # NaN / infinity
        raise ValueError(f"{name}: {exc}") from None


def write_json(graph: TopoGraph, path: str | os.PathLike[str]) -> None:
    """Write ``graph`` as TopoPatrol JSON (schema in the module docstring; atomic)."""
    path = Path(path)
    atomic_write_text(path, _graph_json_text(graph, str(path)))


class _JsonReader:
    def __init__(self, name: str):
        self.name = name

    def error(self, where: str, message: str) -> GraphFormatError:
        return GraphFormatError(f"{self.name}: {where}: {message}")

    def field(self, obj: Any, key: str, where: str) -> Any:
        if not isinstance(obj, dict):
            raise self.error(where, f"expected an object, got {_kind(obj)}")
        if key not in obj:
            raise self.error(where, f"missing field {key!r}")
        return obj[key]

    def integer(self, obj: Any, key: str, where: str, minimum: int | None = None) -> int:
        value = self.field(obj, key, where)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(where, f"field {key!r} is {_kind(value)}, expected an integer")
        if minimum is not None and value < minimum:
            raise self.error(where, f"field {key!r} is {value}, expected >= {minimum}")
        return value

    def number(self, obj: Any, key: str, where: str) -> int | float:
        value = self.field(obj, key, where)
        return self.as_number(value, f"field {key!r}", where)

    def as_number(self, value: Any, what: str, where: str) -> int | float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(where, f"{what} is {_kind(value)}, expected a number")
        if isinstance(value, float) and not math.isfinite(value):
            raise self.error(where, f"{what} is {value!r}, expected a finite number")
        return value

    def array(self, obj: Any, key: str, where: str) -> list[Any]:
        value = self.field(obj, key, where)
        if not isinstance(value, list):
            raise self.error(where, f"field {key!r} is {_kind(value)}, expected an array")
        return value

    # -- document ---------------------------------------------------------
    def parse(self, doc: Any) -> TopoGraph:
        if not isinstance(doc, dict):
            raise self.error("top level", f"expected an object, got {_kind(doc)}")
        fmt = self.field(doc, "format", "top level")
        if fmt != JSON_FORMAT:
            raise self.error("top level", f"field 'format' is {fmt!r}, expected {JSON_FORMAT!r}")
        version = self.integer(doc, "version", "top level")
        if version != JSON_VERSION:
            raise self.error(
                "top level", f"field 'version' is {version}, this reader supports {JSON_VERSION}"
            )
        map_info = self.parse_map(self.field(doc, "map", "top level"))
        raw_vertices = self.array(doc, "vertices", "top level")
        n = len(raw_vertices)
        vertices = [self.parse_vertex(raw, k, n) for k, raw in enumerate(raw_vertices)]
        raw_edges = doc.get("edges")
        if raw_edges is None:
            try:
                edges = pair_slots(vertices)
            except ValueError as exc:
                raise GraphFormatError(f"{self.name}: {exc}") from None
        else:
            if not isinstance(raw_edges, list):
                raise self.error(
                    "top level", f"field 'edges' is {_kind(raw_edges)}, expected an array"
                )
            edges = self.parse_edges(raw_edges, vertices)
        return TopoGraph(vertices, edges, map_info)

    def parse_map(self, raw: Any) -> MapInfo:
        where = "map"
        width = self.integer(raw, "width", where, minimum=1)
        height = self.integer(raw, "height", where, minimum=1)
        resolution = self.number(raw, "resolution", where)
        if resolution <= 0:
            raise self.error(where, f"field 'resolution' is {resolution!r}, expected > 0")
        origin = self.array(raw, "origin", where)
        if len(origin) != 2:
            raise self.error(where, f"field 'origin' has {len(origin)} items, expected [x, y]")
        ox = self.as_number(origin[0], "field 'origin' x", where)
        oy = self.as_number(origin[1], "field 'origin' y", where)
        image = raw.get("image")
        if image is not None and not isinstance(image, str):
            raise self.error(where, f"field 'image' is {_kind(image)}, expected a string or null")
        return MapInfo(width, height, resolution, origin=(ox, oy), image=image)

    def parse_vertex(self, raw: Any, k: int, n: int) -> Vertex:
        where = f"vertex {k}"
        vid = self.integer(raw, "id", where)
        if vid != k:
            raise self.error(
                where, f"field 'id' is {vid}, expected {k} (ids must be 0..N-1 in order)"
            )
        col = self.number(raw, "col", where)
        row = self.number(raw, "row", where)
        raw_neighbors = self.array(raw, "neighbors", where)
        neighbors: list[Neighbor] = []
        for j, nb in enumerate(raw_neighbors):
            at = f"{where}: neighbors[{j}]"
            nid = self.integer(nb, "id", at)
            if not 0 <= nid < n:
                raise self.error(at, f"field 'id' {nid} is out of range 0..{n - 1}")
            direction = self.field(nb, "direction", at)
            if direction not in DIRECTIONS:
                raise self.error(
                    at, f"field 'direction' {direction!r} is not one of {_DIRECTION_LIST}"
                )
            weight = self.integer(nb, "weight_px", at, minimum=1)
            neighbors.append(Neighbor(nid, direction, weight))
        if "degree" in raw:
            degree = self.integer(raw, "degree", where)
            if degree != len(neighbors):
                raise self.error(
                    where, f"field 'degree' is {degree} but 'neighbors' lists {len(neighbors)}"
                )
        return Vertex(k, col, row, neighbors)

    def parse_edges(self, raw_edges: list[Any], vertices: list[Vertex]) -> list[Edge]:
        n = len(vertices)
        owner: dict[tuple[int, int], int] = {}
        edges: list[Edge] = []
        for i, raw in enumerate(raw_edges):
            where = f"edge {i}"
            u = self.integer(raw, "u", where)
            v = self.integer(raw, "v", where)
            for key, value in (("u", u), ("v", v)):
                if not 0 <= value < n:
                    raise self.error(where, f"field {key!r} {value} is out of range 0..{n - 1}")
            slots = []
            for key, end, other in (("slot_u", u, v), ("slot_v", v, u)):
                slot = self.integer(raw, key, where)
                table = vertices[end].neighbors
                if not 0 <= slot < len(table):
                    raise self.error(
                        where,
                        f"field {key!r} {slot} is out of range: vertex {end} has "
                        f"{len(table)} neighbours",
                    )
                if table[slot].id != other:
                    raise self.error(
                        where,
                        f"field {key!r} {slot}: vertex {end}'s neighbour {slot} is "
                        f"{table[slot].id}, not {other}",
                    )
                if (end, slot) in owner:
                    raise self.error(
                        where,
                        f"field {key!r}: slot {slot} of vertex {end} already belongs to "
                        f"edge {owner[(end, slot)]}",
                    )
                owner[(end, slot)] = i
                slots.append(slot)
            weight = self.integer(raw, "weight_px", where, minimum=1)
            length = float(self.number(raw, "length_px", where))
            if length < 0:
                raise self.error(where, f"field 'length_px' is {length!r}, expected >= 0")
            path = self.parse_path(self.field(raw, "path", where), where)
            edges.append(Edge(u, v, weight, length, slots[0], slots[1], path))
        for vert in vertices:
            for slot, nb in enumerate(vert.neighbors):
                if (vert.id, slot) not in owner:
                    raise self.error(
                        f"vertex {vert.id}",
                        f"neighbors[{slot}] (-> {nb.id} {nb.direction}) belongs to no edge "
                        "in 'edges'",
                    )
        return edges

    def parse_path(self, raw: Any, where: str) -> np.ndarray | None:
        if raw is None:
            return None
        if not isinstance(raw, list):
            raise self.error(where, f"field 'path' is {_kind(raw)}, expected an array or null")
        for j, point in enumerate(raw):
            if (
                not isinstance(point, list)
                or len(point) != 2
                or any(isinstance(c, bool) or not isinstance(c, int) for c in point)
            ):
                raise self.error(
                    where, f"field 'path' item {j} is {point!r}, expected [col, row] integers"
                )
        try:
            return np.array(raw, dtype=np.int64).reshape(-1, 2)
        except OverflowError:
            raise self.error(where, "field 'path' holds a pixel outside the int64 range") from None


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, int | float):
        return f"a number ({value!r})"
    if isinstance(value, str):
        return f"a string ({value!r})"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__


def read_json(path: str | os.PathLike[str]) -> TopoGraph:
    """Read a TopoPatrol JSON graph (schema in the module docstring)."""
    path = Path(path)
    text = _read_text(path)
    if not text.strip():
        raise GraphFormatError(f"{path}: file is empty (expected a {JSON_FORMAT} JSON object)")
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise GraphFormatError(
            f"{path}: not valid JSON: {exc.msg} (line {exc.lineno}, column {exc.colno})"
        ) from None
    except RecursionError:
        raise GraphFormatError(f"{path}: not valid JSON: nested too deeply") from None
    return _JsonReader(str(path)).parse(doc)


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
    path = Path(path)
    if _suffix(path) == ".graph":
        return read_graph_file(path)
    return read_json(path)


def save_graph(graph: TopoGraph, path: str | os.PathLike[str]) -> None:
    """Write ``graph`` as ``.graph`` (patrolling_sim) or ``.json`` (TopoPatrol), atomically."""
    path = Path(path)
    if _suffix(path) == ".graph":
        write_graph_file(graph, path)
    else:
        write_json(graph, path)
