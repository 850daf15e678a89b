"""How usable an extracted graph is on its map: the figures a robot operator checks.

:func:`graph_quality` measures an :class:`~extraction.pipeline.Extraction` against
its map (docs/extraction.md, "Graph quality"): isolated vertices and components,
short dead ends, junctions crowded together, free space left far from the graph,
neighbour directions that disagree with where their routes go, and the routes'
clearance from obstacles. Every length is in metres.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import cv2
import numpy as np

from .graph import DIRECTION_INDEX, TopoGraph, arc_lengths
from .graph.model import bearing_angle, octant_gap
from .load import FREE, OCCUPIED


@dataclass(frozen=True)
class Quality:
    """One graph's figures (see :func:`graph_quality` for each one's definition)."""

    vertices: int
    edges: int
    components: int
    isolated: int
    short_dead_end_share: float  # dead-end edges shorter than short_m / edges
    junctions: int
    close_junction_share: float  # junction pairs closer than close_m / junctions
    uncovered_share: float  # region free cells farther than cover_m from the graph
    direction_worst_deg: float  # largest direction error over all neighbour slots
    direction_good_share: float  # slots whose error is within 22.5 degrees
    min_clearance_m: float  # least distance of an edge pixel to an obstacle
    robot_clearance_m: float  # the clearance the extraction kept (its robot's)
    border_vertices: int  # vertices on the image's outermost row or column
    outside_vertices: int  # vertices on no free cell of the chosen free space

    def as_dict(self) -> dict:
        return asdict(self)


def direction_errors(graph: TopoGraph, along_px: float) -> np.ndarray:
    """Per neighbour slot, the angle (degrees) between its listed compass direction and
    the bearing from the vertex to its route's pixel ``along_px`` along the route (the
    far end if the route is shorter). Slots of edges without a path are skipped."""
    errors: list[float] = []
    for e in graph.edges:
        if e.path is None or len(e.path) < 2:
            continue
        for vid, slot, route in ((e.u, e.slot_u, e.path), (e.v, e.slot_v, e.path[::-1])):
            v = graph.vertices[vid]
            arc = arc_lengths(route)
            k = min(int(np.searchsorted(arc, along_px)), len(route) - 1)
            dc, dr = float(route[k, 0]) - v.col, float(route[k, 1]) - v.row
            if dc == 0 and dr == 0:
                continue
            listed = DIRECTION_INDEX[v.neighbors[slot].direction]
            errors.append(octant_gap(listed, bearing_angle(dc, dr)))
    return np.asarray(errors, dtype=float)


def graph_pixels(graph: TopoGraph, shape: tuple[int, int]) -> np.ndarray:
    """Bool image of every edge route pixel and vertex position."""
    on = np.zeros(shape, dtype=bool)
    for e in graph.edges:
        if e.path is not None:
            on[e.path[:, 1], e.path[:, 0]] = True
    pos = np.rint(graph.positions_px()).astype(np.int64)
    if len(pos):
        on[np.clip(pos[:, 1], 0, shape[0] - 1), np.clip(pos[:, 0], 0, shape[1] - 1)] = True
    return on


def _distance_to(zero: np.ndarray) -> np.ndarray:
    """Euclidean distance (px) of every pixel to the nearest True pixel of ``zero``."""
    if not zero.any():
        return np.full(zero.shape, np.inf, dtype=np.float32)
    return cv2.distanceTransform((~zero).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)


def chosen_free_space(
    free: np.ndarray, on_graph: np.ndarray, reachable: np.ndarray | None = None, reach_px: float = 0
) -> np.ndarray:
    """The 8-connected free regions of ``free`` that hold a graph pixel; with
    ``reachable`` (where the robot's centre may go, e.g. the region the extraction
    chose), only their free cells within ``reach_px`` of it (what the robot's body
    reaches: not the inside of a box seen through 1-cell gaps)."""
    n, labels = cv2.connectedComponents(free.astype(np.uint8), connectivity=8)
    hit = np.unique(labels[on_graph & free])
    chosen = np.zeros(n, dtype=bool)
    chosen[hit[hit > 0]] = True
    out = chosen[labels]
    if reachable is not None:
        out &= _distance_to(reachable & free) <= reach_px
    return out


def graph_quality(
    extraction,
    raw_classes: np.ndarray | None = None,
    *,
    short_m: float = 1.0,
    close_m: float = 1.0,
    cover_m: float = 2.0,
    along_m: float = 0.5,
) -> Quality:
    """The figures of one extraction.

    Obstacles are the cleaned map's non-free cells and, if ``raw_classes`` (the map as
    loaded) is given, its occupied cells too (a cleaned-away speck still counts). The
    chosen free space is the cleaned free regions the graph lies in, as far as the
    robot reaches: within its clearance (+1 px) of the region the extraction chose. ``short_m``: a
    dead-end edge (one end of degree 1) shorter than this is short; ``close_m``: two
    junctions (degree >= 3) closer than this (straight line) are a close pair;
    ``cover_m``: a free cell farther than this (straight line) from every route pixel
    and vertex is uncovered; ``along_m``: where along a route its bearing is read.
    """
    graph = extraction.graph
    classes = extraction.grid.classes
    res = graph.map.resolution
    free = classes == FREE
    blocked = ~free
    if raw_classes is not None:
        blocked = blocked | (raw_classes == OCCUPIED)
    on = graph_pixels(graph, classes.shape)
    robot_px = extraction.params.region.clearance_px(res)
    reach = robot_px + 1.0
    region = chosen_free_space(free, on, extraction.stages.get("region"), reach)

    deg = graph.degrees()
    lengths = np.array([e.length_px * res for e in graph.edges], dtype=float)
    dead = np.array([(deg[e.u] == 1) != (deg[e.v] == 1) for e in graph.edges], dtype=bool)
    short_dead = int(np.sum(dead & (lengths < short_m))) if len(lengths) else 0

    junction_pos = graph.positions_px()[deg >= 3] * res
    close_pairs = 0
    if len(junction_pos) > 1:
        gap = np.hypot(*(junction_pos[:, None, :] - junction_pos[None, :, :]).transpose(2, 0, 1))
        close_pairs = int(np.sum(np.triu(gap < close_m, k=1)))

    far = _distance_to(on) * res > cover_m
    n_region = int(region.sum())
    uncovered = float(np.sum(far & region)) / n_region if n_region else 0.0

    errors = direction_errors(graph, along_m / res)
    clearance = _distance_to(blocked)
    route_clearance = [clearance[e.path[:, 1], e.path[:, 0]].min() for e in graph.edges]
    pos = np.rint(graph.positions_px()).astype(np.int64).reshape(-1, 2)
    h, w = classes.shape
    border = (pos[:, 0] <= 0) | (pos[:, 1] <= 0) | (pos[:, 0] >= w - 1) | (pos[:, 1] >= h - 1)
    inside = (pos[:, 0] >= 0) & (pos[:, 1] >= 0) & (pos[:, 0] < w) & (pos[:, 1] < h)
    outside = int(np.sum(~inside)) + int(
        np.sum(~region[pos[inside, 1], pos[inside, 0]]) if inside.any() else 0
    )
    n_junctions = int(np.sum(deg >= 3))
    return Quality(
        vertices=graph.n_vertices,
        edges=graph.n_edges,
        components=graph.n_components(),
        isolated=int(np.sum(deg == 0)),
        short_dead_end_share=short_dead / graph.n_edges if graph.n_edges else 0.0,
        junctions=n_junctions,
        close_junction_share=close_pairs / n_junctions if n_junctions else 0.0,
        uncovered_share=uncovered,
        direction_worst_deg=float(errors.max()) if len(errors) else 0.0,
        direction_good_share=float(np.mean(errors <= 22.5)) if len(errors) else 1.0,
        min_clearance_m=float(min(route_clearance)) * res if route_clearance else math.inf,
        robot_clearance_m=robot_px * res,
        border_vertices=int(np.sum(border)),
        outside_vertices=outside,
    )


__all__ = ["Quality", "chosen_free_space", "direction_errors", "graph_pixels", "graph_quality"]
