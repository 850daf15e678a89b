"""Helpers shared by the graph readers and writers (numbers, text, errors, constants)."""

from __future__ import annotations

import errno
import math
import numbers
import re
from pathlib import Path
from typing import Any

import numpy as np

from topo_base.paths import path_problem

from .model import DIRECTIONS, TopoGraph

JSON_FORMAT = "topopatrol-graph"
JSON_VERSION = 1
SUPPORTED_SUFFIXES = (".graph", ".json")
# The largest edge cost read (px): the env's clock and sums of costs are 64-bit integers.
MAX_WEIGHT_PX = 2**31 - 1

DIRECTION_LIST = " ".join(DIRECTIONS)
_INT_RE = re.compile(r"[+-]?[0-9]+\Z")
_FLOAT_RE = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")
HEADER_FIELDS = ("N", "width", "height", "resolution", "offset_x", "offset_y")


class GraphFormatError(ValueError):
    """A graph file (``.graph`` or JSON) that cannot be read; the message names file and field."""


def graph_arg(graph: Any, where: str) -> TopoGraph:
    """``graph`` if it is a TopoGraph, else a ValueError naming ``where`` (the function)."""
    if not isinstance(graph, TopoGraph):
        got = "None" if graph is None else type(graph).__name__
        # ValueError, not TypeError: bad input to the public API (docs/design.md, "Pipeline")
        raise ValueError(f"{where}: graph must be a TopoGraph, got {got}")  # noqa: TRY004
    return graph


# ---------------------------------------------------------------------------
# helpers shared by the readers
# ---------------------------------------------------------------------------
def read_text(path: Path) -> str:
    try:
        data = path.read_bytes()
    except FileNotFoundError as exc:
        raise GraphFormatError(f"{path}: no such file") from exc
    except IsADirectoryError as exc:
        raise GraphFormatError(f"{path}: is a directory, not a graph file") from exc
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise GraphFormatError(path_problem(path, exc, "graph file")) from exc
        raise GraphFormatError(f"{path}: cannot read file ({exc.strerror or exc})") from exc
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise GraphFormatError(
            f"{path}: not a text file (byte {exc.start} is not valid UTF-8)"
        ) from exc


def parse_int(token: str) -> int | None:
    return int(token) if _INT_RE.match(token) else None


def parse_number(token: str) -> int | float | None:
    if _INT_RE.match(token):
        return int(token)
    if _FLOAT_RE.match(token):
        value = float(token)
        if math.isfinite(value):
            return value
    return None


def format_number(value: Any, what: str) -> str:
    """Integers as integers, floats with repr (exact); anything else is a ValueError."""
    if isinstance(value, bool | np.bool_):
        # ValueError, not TypeError: a graph the format cannot hold is bad input (docs/design.md, "Pipeline").
        raise ValueError(f"{what} is a bool ({value!r}), expected a number")  # noqa: TRY004
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        f = float(value)
        if not math.isfinite(f):
            raise ValueError(f"{what} is {f!r}, expected a finite number")
        return repr(f)
    raise ValueError(f"{what} is {value!r}, expected a number")


def plain_number(value: Any, what: str) -> int | float:
    """A JSON-ready int or float (numpy scalars converted), checked finite."""
    format_number(value, what)  # validates
    return int(value) if isinstance(value, numbers.Integral) else float(value)


def row_to_file_y(row: float, height: int) -> int | float:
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


def file_y_to_row(y: float, height: int) -> int | float:
    return (int(height) - 1) - y
