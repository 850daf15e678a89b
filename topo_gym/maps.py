"""Resolve the env's ``map`` argument: a bundled name or a path to a map or a graph."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from extraction import TopoGraph, extract, load_graph
from extraction.bundled import DEFAULT_MAP, bundled_graph, bundled_map, bundled_names
from extraction.load import IMAGE_SUFFIXES, load_map
from topo_base.config import did_you_mean

GRAPH_SUFFIXES = (".graph", ".json")
MAP_SUFFIXES = (".yaml", ".yml", *IMAGE_SUFFIXES)


@dataclass
class MapSource:
    """A graph to patrol and, when known, the grid classes to draw under it."""

    name: str
    graph: TopoGraph
    classes: np.ndarray | None


def reads_as_file(text: str, other_suffixes: tuple[str, ...] = ()) -> bool:
    """Whether a map argument reads as a file's path, not a map's name: it has a folder
    in it, or a map or graph file suffix (or one of ``other_suffixes``)."""
    suffix = Path(text).suffix.lower()
    return os.sep in text or suffix in (*GRAPH_SUFFIXES, *MAP_SUFFIXES, *other_suffixes)


def reads_as_name(text: str, other_suffixes: tuple[str, ...] = ()) -> bool:
    """Whether a map argument reads as a name: a bundled map's, or no file's path
    (:func:`reads_as_file`; a misspelt name then gets the env's did-you-mean)."""
    return text in bundled_names() or not reads_as_file(text, other_suffixes)


def resolve(map_arg: str | os.PathLike | TopoGraph | MapSource | None = None) -> MapSource:
    """Load ``map_arg``: None (the bundled default), a bundled name, a ROS YAML or image
    (extracted on the fly), a ``.graph``/``.json`` file, a TopoGraph, or a MapSource
    already resolved (returned as it is: resolve a map once, make many envs of it)."""
    if map_arg is None:
        map_arg = DEFAULT_MAP
    if isinstance(map_arg, MapSource):
        return map_arg
    if isinstance(map_arg, TopoGraph):
        return MapSource("graph", map_arg, None)
    if not isinstance(map_arg, (str, os.PathLike)):
        raise ValueError(f"map: expected a bundled name or a path, got {type(map_arg).__name__}")
    text = os.fspath(map_arg)
    names = bundled_names()
    if text in names and not Path(text).exists():
        # the JSON copy carries the edges' pixel routes (nicer pictures); same graph
        json_path = bundled_graph(text).with_suffix(".json")
        graph = load_graph(json_path if json_path.is_file() else bundled_graph(text))
        classes = load_map(bundled_map(text)).classes
        return MapSource(text, graph, classes)
    path = Path(text)
    suffix = path.suffix.lower()
    if not path.exists():
        if reads_as_file(text):
            raise ValueError(f"map: {path}: no such file")
        hint = did_you_mean(text, names)
        raise ValueError(f"map: unknown map '{text}'{hint} (bundled maps: {', '.join(names)})")
    if suffix in GRAPH_SUFFIXES:
        graph = load_graph(path)
        classes = _classes_beside(path, graph)
        return MapSource(path.stem, graph, classes)
    if suffix in MAP_SUFFIXES:
        ex = extract(path)
        return MapSource(path.stem, ex.graph, ex.grid.classes)
    raise ValueError(
        f"map: {path}: unsupported file type '{suffix}' (use a ROS .yaml, an image, "
        ".graph or .json)"
    )


def _classes_beside(path: Path, graph: TopoGraph) -> np.ndarray | None:
    """The map image next to a graph file (same stem, .yaml), if its size matches."""
    yaml_path = path.with_suffix(".yaml")
    if not yaml_path.is_file():
        return None
    try:
        classes = load_map(yaml_path).classes
    except ValueError:
        return None
    if classes.shape != (graph.map.height, graph.map.width):
        return None
    return classes
