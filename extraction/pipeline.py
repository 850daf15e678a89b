"""``extract()``: grid map -> TopoGraph, chaining the stages and timing each one."""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, fields

import numpy as np

from . import skeleton as sk_stage
from . import topology
from .dead_ends import extend_dead_ends
from .graph import TopoGraph
from .load import FREE, UNKNOWN, GridMap, load_map
from .relocate import relocate_junctions
from .skeleton import ExtractionError
from .yamlio import did_you_mean, finite_xy, is_integer, is_number, read_mapping


@dataclass
class Params:
    """Extraction parameters; EVG-THIN's seven keep their names and meanings.

    Lengths named ``*_m`` are metres (converted with the map's resolution);
    EVG-THIN's distances are in cells, as in its Table 1.
    """

    # Loading (override the map YAML; bare images use map_server's defaults)
    image: str | None = None
    resolution: float | None = None
    origin: list[float] | None = None
    negate: bool | None = None
    occupied_thresh: float | None = None
    free_thresh: float | None = None
    # EVG-THIN: greyscale unknown band (occupied < min_unknown, free > max_unknown)
    min_unknown: int | None = None
    max_unknown: int | None = None
    # Cleaning: blobs smaller than this (m^2) are filled
    speck_area_m2: float = 0.02
    hole_area_m2: float = 0.02
    # Free cells between two non-free cells that touch only at a corner become occupied
    plug_diagonal_gaps: bool = True
    # EVG-THIN: bleed obstacles by R cells / follow walls at S cells in open areas
    min_distance: float = 0.0
    max_distance: float | None = None
    # Thinning: "ordered" (distance-ordered, medial anchors) or "zhang-suen" (EVG-THIN's)
    thinning: str = "ordered"
    # EVG-THIN: keep only branches reaching the grid edge or unknown cells
    pruning: bool = False
    # EVG-THIN: robot location [x, y] in map metres; robot_close: it must lie in
    # the clearance disc of some skeleton cell
    robot_loc: list[float] | None = None
    robot_close: bool = False
    # Which free regions: "largest" (not touching the border), "all", "robot"
    keep: str = "largest"
    # Spur pruning: dead ends shorter than max(spur_min_m, factor x clearance)
    spur_min_m: float = 0.5
    spur_clearance_factor: float = 1.5
    # Junctions joined by an edge shorter than factor x clearance become one vertex
    junction_merge_factor: float = 0.0
    # Junctions move to where their branches' centre lines meet (see relocate.py)
    relocate_junctions: bool = True
    # Dead ends move this much further out along their bearing (dead_ends.py)
    dead_end_extension_m: float = 0.0
    # Optional subdivision of long edges with degree-2 vertices
    max_edge_length_m: float | None = None
    # Bearing of an edge is measured this many pixels along its route
    direction_lookahead: int = 5
    # Free-form note kept in configs
    description: str = ""

    @classmethod
    def names(cls) -> list[str]:
        return [f.name for f in fields(cls)]


KEEP_CHOICES = ("largest", "all", "robot")


def _unknown_key(key: str, where: str) -> ValueError:
    hint = did_you_mean(key, Params.names())
    return ValueError(
        f"{where}: unknown parameter '{key}'{hint} (known: {', '.join(Params.names())})"
    )


def make_params(config=None, *, overrides_label: str = "extract()", **overrides) -> Params:
    """Params from a YAML path or dict, then keyword overrides; checks names and values.

    An error names where the bad value came from: the config file (or
    "parameters" for a dict) or ``overrides_label`` (the CLI passes "--set").
    """
    values: dict = {}
    where = "parameters"
    if config is not None:
        if isinstance(config, (str, os.PathLike)):
            where = str(config)
            doc = read_mapping(config)
            values.update(doc)
        elif isinstance(config, dict):
            values.update(config)
        elif isinstance(config, Params):
            values.update(asdict(config))
        else:
            raise ValueError(
                f"config must be a YAML path, a dict or Params, got {type(config).__name__}"
            )
    for key in values:
        if key not in Params.names():
            raise _unknown_key(key, where)
    for key in overrides:
        if key not in Params.names():
            raise _unknown_key(key, overrides_label)
    values.update(overrides)
    params = Params(**values)
    _check(params, lambda name: overrides_label if name in overrides else where)
    return params


def _check(p: Params, source: Callable[[str], str]) -> None:
    """Check every value; ``source(name)`` says where the value of ``name`` came from."""

    def fail(name: str, must: str) -> ValueError:
        return ValueError(f"{source(name)}: '{name}' must be {must}, got {getattr(p, name)!r}")

    def number(name: str, positive=False, allow_none=False, finite=True) -> None:
        value = getattr(p, name)
        if value is None and allow_none:
            return
        if not is_number(value):
            raise fail(name, "a number")
        try:
            as_float = float(value)
        except OverflowError:  # an int beyond the float range
            raise fail(name, "finite" if finite else "a number of at most 1.8e308") from None
        if math.isnan(as_float):
            raise fail(name, "a number")
        if finite and not math.isfinite(as_float):
            raise fail(name, "finite")
        if value < 0 or (positive and value == 0):
            raise fail(name, "> 0" if positive else ">= 0")

    # areas and the extension become pixel counts: they must be finite; the other
    # lengths and factors may be .inf (all spurs pruned, no subdivision, ...)
    for name in ("speck_area_m2", "hole_area_m2", "dead_end_extension_m"):
        number(name)
    for name in ("min_distance", "spur_min_m", "spur_clearance_factor", "junction_merge_factor"):
        number(name, finite=False)
    number("max_distance", positive=True, allow_none=True, finite=False)
    number("max_edge_length_m", positive=True, allow_none=True, finite=False)
    number("resolution", positive=True, allow_none=True)
    for name in ("occupied_thresh", "free_thresh"):
        number(name, allow_none=True)
        if getattr(p, name) is not None and getattr(p, name) > 1:
            raise fail(name, "between 0 and 1")
    for name in ("min_unknown", "max_unknown"):
        value = getattr(p, name)
        if value is not None and not (is_integer(value) and 1 <= value <= 254):
            raise fail(name, "an integer grey level from 1 to 254")
    if p.min_unknown is not None and p.max_unknown is not None and p.min_unknown > p.max_unknown:
        raise fail("min_unknown", f"<= max_unknown ({p.max_unknown})")
    both_thresholds = p.free_thresh is not None and p.occupied_thresh is not None
    if both_thresholds and p.free_thresh > p.occupied_thresh:
        raise fail("free_thresh", f"<= occupied_thresh ({p.occupied_thresh})")
    if not (is_integer(p.direction_lookahead) and p.direction_lookahead >= 1):
        raise fail("direction_lookahead", "an integer >= 1")
    for name in ("pruning", "robot_close", "relocate_junctions", "plug_diagonal_gaps"):
        if not isinstance(getattr(p, name), (bool, np.bool_)):
            raise fail(name, "true or false")
    if p.negate is not None and not (
        isinstance(p.negate, (bool, np.bool_)) or (is_integer(p.negate) and p.negate in (0, 1))
    ):
        raise fail("negate", "0 or 1 (or true or false)")
    if p.image is not None and not (isinstance(p.image, str) and p.image):
        raise fail("image", "a file name (relative to the map YAML)")
    if p.thinning not in ("ordered", "zhang-suen"):
        raise fail("thinning", "ordered or zhang-suen")
    if p.keep not in KEEP_CHOICES:
        raise fail("keep", f"one of {', '.join(KEEP_CHOICES)}")
    for name in ("robot_loc", "origin"):
        value = getattr(p, name)
        if value is not None and not finite_xy(value, (list, tuple, np.ndarray)):
            raise fail(name, "[x, y] in metres")
    if p.keep == "robot" and p.robot_loc is None:
        raise ValueError(f"{source('keep')}: keep: robot needs robot_loc: [x, y]")


def _px(value_m: float, res: float, cap: float) -> float:
    """Metres to pixels (``res`` m/px), at most ``cap`` (a tiny resolution cannot overflow)."""
    return min(value_m / res, cap)


@dataclass
class Extraction:
    """Result of :func:`extract`: the graph, the final skeleton, each stage's output and time."""

    graph: TopoGraph
    skeleton: np.ndarray  # bool, full map
    grid: GridMap  # cleaned classes and metadata
    params: Params
    timings: dict[str, float] = field(default_factory=dict)
    stages: dict[str, np.ndarray] = field(default_factory=dict)


def extract(source, config=None, **params) -> Extraction:
    """Extract the topological graph of a grid map.

    ``source``: a ROS map YAML, an image path (PGM/PNG/...) or a numpy array
    (uint8 greyscale, or bool with True = free); ``config``: a YAML path or a
    dict of :class:`Params`; keyword arguments override both.
    """
    p = make_params(config, **params)
    timings: dict[str, float] = {}
    stages: dict[str, np.ndarray] = {}
    t0 = time.perf_counter()

    grid = load_map(
        source,
        image=p.image,
        resolution=p.resolution,
        origin=tuple(p.origin) if p.origin is not None else None,
        negate=p.negate,
        occupied_thresh=p.occupied_thresh,
        free_thresh=p.free_thresh,
        min_unknown=p.min_unknown,
        max_unknown=p.max_unknown,
    )
    stages["classes"] = grid.classes
    t1 = time.perf_counter()
    timings["load"] = t1 - t0

    res = grid.info.resolution
    n_px = grid.classes.size
    classes = sk_stage.clean_specks(
        grid.classes,
        int(round(_px(p.speck_area_m2 / res, res, n_px))),
        int(round(_px(p.hole_area_m2 / res, res, n_px))),
    )
    if p.plug_diagonal_gaps:
        classes = sk_stage.plug_diagonal_gaps(classes)
    free = classes == FREE
    if not free.any():
        raise ExtractionError(f"{grid.source}: the map has no free space")
    stages["cleaned"] = classes
    t2 = time.perf_counter()
    timings["clean"] = t2 - t1

    dist = sk_stage.clearance(free)
    robot_px = None
    if p.robot_loc is not None:
        c, r = grid.info.to_pixels(p.robot_loc[0], p.robot_loc[1])
        robot_px = (int(round(float(c))), int(round(float(r))))
    keep = "robot" if (p.robot_loc is not None and p.keep == "largest") else p.keep
    try:
        region = sk_stage.select_region(free, dist, p.min_distance, keep, robot_px)
    except ExtractionError as exc:
        raise ExtractionError(f"{grid.source}: {exc}") from None
    if p.thinning == "zhang-suen":
        thin = sk_stage.thin_zhang_suen(region, dist, p.max_distance)
    else:
        thin = sk_stage.thin(region, dist, p.max_distance)
    if not thin.any():
        raise ExtractionError(
            f"{grid.source}: no skeleton left: max_distance={p.max_distance} cuts out every "
            "free cell (none lies within max_distance + 1.5 px of an obstacle)"
        )
    stages["thinned"] = sk_stage.uncrop(thin, region, free.shape)
    t3 = time.perf_counter()
    timings["skeleton"] = t3 - t2

    thin = sk_stage.remove_clusters(thin, region, dist)
    t4 = time.perf_counter()
    timings["clusters"] = t4 - t3

    label, reps = topology.detect_vertices(thin)
    t5 = time.perf_counter()
    timings["vertices"] = t5 - t4

    skel = topology.trace_branches(thin, label, reps, region.top, region.left)
    skel, empty_loops = topology.drop_empty_loops(skel)
    is_exit = None
    if p.pruning:
        is_exit = _exit_test(classes)
    skel, removed = topology.prune_spurs(
        skel, dist, _px(p.spur_min_m, res, n_px), p.spur_clearance_factor, is_exit=is_exit
    )
    removed = np.vstack([empty_loops, removed])
    skel = topology.merge_close_junctions(skel, dist, p.junction_merge_factor)
    skeleton = sk_stage.uncrop(thin, region, free.shape)
    if len(removed):
        skeleton[removed[:, 1], removed[:, 0]] = False
    if p.relocate_junctions:
        skel = relocate_junctions(skel, skeleton, free, dist)
    if p.dead_end_extension_m > 0:
        # within the (bled) region the skeleton was thinned in
        room = sk_stage.uncrop(region.mask, region, free.shape)
        skel = extend_dead_ends(
            skel, skeleton, room, int(round(_px(p.dead_end_extension_m, res, n_px)))
        )
    skel = topology.split_loops(skel)
    # before subdivision, so that a twin vertex can stand on a route pixel next to its junction
    try:
        skel = topology.split_crowded(skel, free, skeleton)
    except ExtractionError as exc:
        raise ExtractionError(f"{grid.source}: {exc}") from None
    if p.max_edge_length_m is not None:
        skel = topology.subdivide(skel, _px(p.max_edge_length_m, res, n_px))
    graph = topology.to_graph(skel, grid.info, p.direction_lookahead)
    if p.robot_close and robot_px is not None:
        _check_robot_close(skeleton, dist, robot_px, grid.source)
    t6 = time.perf_counter()
    timings["edges"] = t6 - t5
    timings["total"] = t6 - t0
    stages["skeleton"] = skeleton
    grid = GridMap(classes, grid.info, grid.source)
    return Extraction(graph, skeleton, grid, p, timings, stages)


def _exit_test(classes: np.ndarray):
    """EVG-THIN's exits: cells 8-adjacent to the grid edge or to an unknown cell."""
    h, w = classes.shape
    unknown = classes == UNKNOWN

    def is_exit(pixel: tuple[int, int]) -> bool:
        c, r = int(pixel[0]), int(pixel[1])
        if r <= 1 or c <= 1 or r >= h - 2 or c >= w - 2:
            return True
        return bool(unknown[r - 2 : r + 3, c - 2 : c + 3].any())

    return is_exit


def _check_robot_close(skeleton: np.ndarray, dist: np.ndarray, robot_px, source: str) -> None:
    rows, cols = np.nonzero(skeleton)
    d = np.hypot(cols - robot_px[0], rows - robot_px[1])
    if not (d <= dist[rows, cols]).any():
        raise ExtractionError(
            f"{source}: robot_close: the robot at pixel {robot_px} lies in the clearance disc "
            "of no skeleton cell; move robot_loc or turn robot_close off"
        )
