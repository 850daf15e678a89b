"""patrolling_sim's ``.graph`` format: reader and writer (format in :mod:`extraction.graph.io`)."""

from __future__ import annotations

import numbers
import os
import warnings
from typing import Any

from topo_base.atomic import atomic_write_text
from topo_base.paths import path_arg

from .model import DIRECTIONS, MapInfo, Neighbor, TopoGraph, Vertex, pair_slots
from .text import (
    DIRECTION_LIST,
    HEADER_FIELDS,
    MAX_WEIGHT_PX,
    GraphFormatError,
    file_y_to_row,
    format_number,
    graph_arg,
    parse_int,
    parse_number,
    read_text,
    row_to_file_y,
)

# ---------------------------------------------------------------------------
# patrolling_sim .graph
# ---------------------------------------------------------------------------
# No number or direction of a graph file is longer (a float's repr is at most 24 characters).
_MAX_TOKEN_CHARS = 1000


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
        for token, line in self.tokens:
            if len(token) > _MAX_TOKEN_CHARS:  # int() refuses over 4300 digits, slowly
                raise self.error(
                    f"token {token[:20]!r}... ({len(token)} characters) is too long for a "
                    "number or a direction",
                    line,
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
        costs = [
            (
                e.u,
                e.v,
                vertices[e.u].neighbors[e.slot_u].weight_px,
                vertices[e.v].neighbors[e.slot_v].weight_px,
            )
            for e in edges
        ]
        uneven = [c for c in costs if c[2] != c[3]]
        if uneven:
            u, v, a, b = uneven[0]
            warnings.warn(
                f"{self.name}: {len(uneven)} edge(s) list different costs at their two ends "
                f"(first: vertex {u} -> {v} costs {a}, {v} -> {u} costs {b}); TopoPatrol-v0 "
                "travels each way at its own cost, edge weights (totals, bounds) take the "
                "first end's",
                stacklevel=4,
            )
        return TopoGraph(vertices, edges, map_info)

    def parse_header(self) -> tuple[Any, ...]:
        values: list[Any] = []
        for field in HEADER_FIELDS:
            try:
                token, line = self.take("", None)
            except _Stop:
                raise self.error(
                    f"header: file ends before field {field!r} (the header is "
                    "'N WIDTH_PX HEIGHT_PX RESOLUTION OFFSET_X OFFSET_Y')"
                ) from None
            if field in ("N", "width", "height"):
                value = parse_int(token)
                if value is None:
                    raise self.error(f"header: {field} {token!r} is not an integer", line)
                if field == "N" and value < 0:
                    raise self.error(f"header: N (vertex count) {value} is negative", line)
                if field != "N" and value < 1:
                    raise self.error(f"header: {field} {value} is not a positive pixel count", line)
            else:
                value = parse_number(token)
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
        vid = parse_int(token)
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
            value = parse_number(token)
            if value is None:
                raise _Stop(f"{at}: {field} {token!r} is not a number (line {line})", k)
            coords.append(value)
        token, line = self.take(f"{at}: file ends before field 'degree' (truncated file?)", k)
        degree = parse_int(token)
        if degree is None:
            raise _Stop(f"{at}: degree {token!r} is not an integer (line {line})", k)
        if degree < 0:
            raise _Stop(f"{at}: degree {degree} is negative (line {line})", k)
        neighbors: list[Neighbor] = []
        for j in range(degree):
            entry = f"neighbour {j + 1} of {degree}"
            ends = f"{at}: file ends before the {{}} of {entry} (truncated file?)"
            token, line = self.take(ends.format("neighbour id"), k)
            nid = parse_int(token)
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
                if parse_number(token) is not None:
                    hint = f"; a number here suggests degree {degree} is too large"
                raise _Stop(
                    f"{at}: neighbour {nid} direction {token!r} is not one of "
                    f"{DIRECTION_LIST} (line {line}){hint}",
                    k,
                )
            direction = token
            token, line = self.take(ends.format("cost"), k)
            cost = parse_int(token)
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
            if cost > MAX_WEIGHT_PX:
                raise _Stop(
                    f"{at}: neighbour {nid} cost {cost} is above the largest supported cost "
                    f"{MAX_WEIGHT_PX} px (line {line})",
                    k,
                )
            neighbors.append(Neighbor(nid, direction, cost))
        x, y = coords
        return Vertex(k, x, file_y_to_row(y, height), neighbors)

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
            or len(self.blocks[0]) != len(HEADER_FIELDS)
        ):
            return None
        for k in range(min(upto, len(self.blocks) - 2) + 1):
            block = self.blocks[k + 1]
            if len(block) < 4 or parse_int(self.tokens[block[0]][0]) != k:
                return None
            degree_token, line = self.tokens[block[3]]
            degree = parse_int(degree_token)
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
    path = path_arg(path, "path", "read_graph_file()")
    return _GraphFileParser(str(path), read_text(path)).parse()


def graph_file_text(graph: TopoGraph, name: str) -> str:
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
    lines.append(format_number(m.resolution, f"{name}: map resolution"))
    lines.append(format_number(m.origin[0], f"{name}: map origin x"))
    lines.append(format_number(m.origin[1], f"{name}: map origin y"))
    lines.append("")
    for k, v in enumerate(graph.vertices):
        at = f"{name}: vertex {k}"
        if v.id != k:
            raise ValueError(f"{at}: has id {v.id}; vertex i must have id i")
        lines.append(str(k))
        lines.append(format_number(v.col, f"{at}: col"))
        format_number(v.row, f"{at}: row")  # validates
        lines.append(format_number(row_to_file_y(v.row, height), f"{at}: y"))
        lines.append(str(v.degree))
        for nb in v.neighbors:
            nid, direction, cost = nb
            if isinstance(nid, bool) or not isinstance(nid, numbers.Integral) or not 0 <= nid < n:
                raise ValueError(f"{at}: neighbour id {nid!r} is not in 0..{n - 1}")
            if direction not in DIRECTIONS:
                raise ValueError(
                    f"{at}: neighbour {nid} direction {direction!r} is not one of {DIRECTION_LIST}"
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
    graph_arg(graph, "write_graph_file()")
    path = path_arg(path, "path", "write_graph_file()")
    atomic_write_text(path, graph_file_text(graph, str(path)))
