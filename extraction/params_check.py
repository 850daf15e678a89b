"""The checks of every parameter's value (:func:`check`), for :func:`.params.make_params`."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from topo_base.config import finite_xy, is_integer, is_number

KEEP_CHOICES = ("largest", "all", "robot")
THINNING_CHOICES = ("ordered", "zhang-suen")
OCTANT_CHOICES = ("first", "least-error")


#: the largest round count or pixel reach a stage constant may be: beyond any map's
#: (a million), and small enough for the numba kernels' machine integers and the loops
MAX_STAGE_INTEGER = 10**6


def check(p, name: Callable[[str], str], source: Callable[[str], str]) -> None:
    """Check every value of Params ``p``; ``name(dotted)`` is the parameter's name as the
    user gave it (its flat alias by default) and ``source(dotted)`` where its value came
    from (a file, "parameters", "extract()" or "--set")."""

    def value(dotted: str):
        return p.get(dotted)

    def fail(dotted: str, must: str) -> ValueError:
        return ValueError(
            f"{source(dotted)}: '{name(dotted)}' must be {must}, got {value(dotted)!r}"
        )

    def number(dotted: str, positive=False, allow_none=False, finite=True) -> None:
        v = value(dotted)
        if v is None and allow_none:
            return
        if not is_number(v):
            raise fail(dotted, "a number")
        try:
            as_float = float(v)
        except OverflowError:  # an int beyond the float range
            raise fail(dotted, "finite" if finite else "a number of at most 1.8e308") from None
        if math.isnan(as_float):
            raise fail(dotted, "a number")
        if finite and not math.isfinite(as_float):
            raise fail(dotted, "finite")
        if v < 0 or (positive and v == 0):
            raise fail(dotted, "> 0" if positive else ">= 0")

    def integer(dotted: str, least: int) -> None:
        v = value(dotted)
        if not (is_integer(v) and least <= v <= MAX_STAGE_INTEGER):
            raise fail(dotted, f"an integer from {least} to {MAX_STAGE_INTEGER}")

    def flag(dotted: str) -> None:
        if not isinstance(value(dotted), (bool, np.bool_)):
            raise fail(dotted, "true or false")

    # areas and the extension become pixel counts: they must be finite; the other
    # lengths and factors may be .inf (all spurs pruned, no subdivision, ...)
    for dotted in (
        "clean.hole_area_m2",
        "dead_ends.extension_m",
        "spurs.frontier_cover_m",
        "spurs.frontier_area_m2",
        "spurs.serve_m2",
        "thin.open_space_m",
        "thin.open_space_clearance_m",
    ):
        number(dotted)
    for dotted in (
        "clean.speck_area_m2",
        "region.speck_loop_m2",
        "graph.direction_m",
        "region.robot_radius_m",
    ):
        number(dotted, allow_none=True)
    number("region.min_distance", allow_none=True, finite=False)
    for dotted in (
        "spurs.min_m",
        "spurs.clearance_factor",
        "merge.factor",
        "merge.length_m",
        "narrow.clearance_factor",
    ):
        number(dotted, finite=False)
    number("thin.max_distance", positive=True, allow_none=True, finite=False)
    number("subdivide.max_edge_length_m", positive=True, allow_none=True, finite=False)
    _check_grey(p, value, fail, number)
    integer("graph.direction_lookahead", 1)
    for dotted in (
        "spurs.pruning",
        "spurs.keep_frontiers",
        "robot.close",
        "relocate.enabled",
        "clean.plug_diagonal_gaps",
    ):
        flag(dotted)
    negate = p.load.negate
    if negate is not None and not (
        isinstance(negate, (bool, np.bool_)) or (is_integer(negate) and negate in (0, 1))
    ):
        raise fail("load.negate", "0 or 1 (or true or false)")
    image = p.load.image
    if image is not None and not (isinstance(image, str) and image):
        raise fail("load.image", "a file name (relative to the map YAML)")
    if p.graph.octants not in OCTANT_CHOICES:
        raise fail("graph.octants", " or ".join(OCTANT_CHOICES))
    if p.thin.method not in THINNING_CHOICES:
        raise fail("thin.method", " or ".join(THINNING_CHOICES))
    if p.region.keep not in KEEP_CHOICES:
        raise fail("region.keep", f"one of {', '.join(KEEP_CHOICES)}")
    for dotted in ("robot.loc", "load.origin"):
        if value(dotted) is not None and not finite_xy(value(dotted), (list, tuple, np.ndarray)):
            raise fail(dotted, "[x, y] in metres")
    if p.region.keep == "robot" and p.robot.loc is None:
        raise ValueError(
            f"{source('region.keep')}: {name('region.keep')}: robot needs "
            f"{name('robot.loc')}: [x, y]"
        )
    # the stages' constants (not among the documented names)
    for dotted in (
        "thin.anchor_clearance",
        "thin.anchor_gradient",
        "relocate.near",
        "relocate.far",
        "relocate.max_shift",
        "relocate.tolerance",
    ):
        number(dotted, finite=False)
    integer("clusters.max_rounds", 1)
    integer("spurs.max_rounds", 0)
    integer("dead_ends.back_px", 1)
    integer("crowded.bearing_px", 1)
    integer("crowded.twin_reach_px", 1)
    fallback = p.relocate.fallback
    if fallback is not None and not (
        isinstance(fallback, (list, tuple))
        and len(fallback) == 2
        and all(is_number(x) and not math.isnan(x) and x >= 0 for x in fallback)
    ):
        raise fail("relocate.fallback", "[near, far] (clearances) or null")


def _check_grey(p, value, fail, number) -> None:
    """The map YAML's overrides that classify the grey levels."""
    number("load.resolution", positive=True, allow_none=True)
    for dotted in ("load.occupied_thresh", "load.free_thresh"):
        number(dotted, allow_none=True)
        if value(dotted) is not None and value(dotted) > 1:
            raise fail(dotted, "between 0 and 1")
    for dotted in ("load.min_unknown", "load.max_unknown"):
        v = value(dotted)
        if v is not None and not (is_integer(v) and 1 <= v <= 254):
            raise fail(dotted, "an integer grey level from 1 to 254")
    lo, hi = p.load.min_unknown, p.load.max_unknown
    if lo is not None and hi is not None and lo > hi:
        raise fail("load.min_unknown", f"<= max_unknown ({hi})")
    free, occupied = p.load.free_thresh, p.load.occupied_thresh
    if free is not None and occupied is not None and free > occupied:
        raise fail("load.free_thresh", f"<= occupied_thresh ({occupied})")
