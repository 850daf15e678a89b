"""TopoPatrol's JSON graph format: reader and writer (schema in ``docs/graph-files.md``)."""

from __future__ import annotations

import json
import math
import numbers
import os
from typing import Any

import numpy as np

from topo_base.atomic import atomic_write_text
from topo_base.paths import path_arg

from .model import DIRECTIONS, Edge, MapInfo, Neighbor, TopoGraph, Vertex, pair_slots
from .text import (
    DIRECTION_LIST,
    JSON_FORMAT,
    JSON_VERSION,
    MAX_WEIGHT_PX,
    GraphFormatError,
    graph_arg,
    plain_number,
    read_text,
)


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
        "resolution": plain_number(m.resolution, f"{name}: map resolution"),
        "origin": [
            plain_number(m.origin[0], f"{name}: map origin x"),
            plain_number(m.origin[1], f"{name}: map origin y"),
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
                    f"{DIRECTION_LIST}"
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
                "col": plain_number(v.col, f"{at}: col"),
                "row": plain_number(v.row, f"{at}: row"),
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
                "length_px": float(plain_number(e.length_px, f"{at}: length_px")),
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


def graph_json_text(graph: TopoGraph, name: str) -> str:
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
    graph_arg(graph, "write_json()")
    path = path_arg(path, "path", "write_json()")
    atomic_write_text(path, graph_json_text(graph, str(path)))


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

    def integer(
        self, obj: Any, key: str, where: str, minimum: int | None = None, maximum: int | None = None
    ) -> int:
        value = self.field(obj, key, where)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(where, f"field {key!r} is {_kind(value)}, expected an integer")
        if minimum is not None and value < minimum:
            raise self.error(where, f"field {key!r} is {value}, expected >= {minimum}")
        if maximum is not None and value > maximum:
            raise self.error(where, f"field {key!r} is {value}, expected <= {maximum}")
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
                    at, f"field 'direction' {direction!r} is not one of {DIRECTION_LIST}"
                )
            weight = self.integer(nb, "weight_px", at, minimum=1, maximum=MAX_WEIGHT_PX)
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
            weight = self.integer(raw, "weight_px", where, minimum=1, maximum=MAX_WEIGHT_PX)
            listed = vertices[u].neighbors[slots[0]].weight_px
            if weight != listed:
                raise self.error(
                    where,
                    f"field 'weight_px' is {weight}, but vertex {u} lists it at {listed} "
                    "(an edge weighs what its first end's neighbour table says)",
                )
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
    path = path_arg(path, "path", "read_json()")
    text = read_text(path)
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
    except ValueError as exc:  # Python's limit on the digits of an int
        reason = str(exc).split(";")[0]
        raise GraphFormatError(f"{path}: holds a number too long to read ({reason})") from None
    return _JsonReader(str(path)).parse(doc)
