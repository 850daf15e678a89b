"""The extraction's parameters: one dataclass per stage, nested in :class:`Params`.

Every parameter has a dotted name, ``section.field`` (``relocate.near``); the names
documented in docs/extraction.md (EVG-THIN's seven among them) are flat aliases of
some of them (``relocate_junctions`` is ``relocate.enabled``, ``min_distance`` is
``region.min_distance``). A config (YAML file or dict) or keyword arguments may use
either, or give a whole section as a mapping (``relocate: {near: 0.5}``) or as its
dataclass. Lengths named ``*_m`` are metres (converted with the map's resolution);
EVG-THIN's distances are in cells, as in its Table 1.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, fields, is_dataclass, replace

from topo_base.config import did_you_mean

from .config_files import config_chain, preset_names
from .kernels.clusters import MAX_ROUNDS as CLUSTER_ROUNDS
from .params_check import check


@dataclass
class LoadParams:
    """``load``: override the map YAML (bare images use map_server's defaults)."""

    image: str | None = None
    resolution: float | None = None
    origin: list[float] | None = None
    negate: bool | None = None
    occupied_thresh: float | None = None
    free_thresh: float | None = None
    # EVG-THIN: greyscale unknown band (occupied < min_unknown, free > max_unknown)
    min_unknown: int | None = None
    max_unknown: int | None = None


@dataclass
class CleanParams:
    """``clean``: non-free blobs smaller than ``speck_area_m2`` become free, free blobs
    smaller than ``hole_area_m2`` occupied; zero-width gaps closed. Unset (the default),
    the speck area scales with the robot: unknown blobs up to pi x (2 x clearance)^2
    become free and occupied specks stay obstacles (the ``region`` stage keeps the graph
    from looping round the small ones)."""

    speck_area_m2: float | None = None
    hole_area_m2: float = 0.02
    # free cells between two non-free cells that touch only at a corner become occupied
    plug_diagonal_gaps: bool = True


@dataclass
class RobotParams:
    """The robot (EVG-THIN's): its location [x, y] in map metres (the ``region`` stage
    skeletonises the free region there) and ``close`` (the ``robot_close`` stage: it
    must lie in the clearance disc of some skeleton cell)."""

    loc: list[float] | None = None
    close: bool = False


@dataclass
class RegionParams:
    """``region``: obstacles bled by the robot's clearance, ``robot_radius_m`` (or
    EVG-THIN's R, ``min_distance``, in cells, which wins when both are set; neither:
    no bleeding); which free regions to keep: "largest" (the largest that is not the
    free space round a building), "all" or "robot"; obstacles smaller than
    ``speck_loop_m2`` (null: 0.75 x clearance^2) get no loop round them."""

    robot_radius_m: float | None = 0.2
    min_distance: float | None = None
    keep: str = "largest"
    speck_loop_m2: float | None = None

    def clearance_px(self, resolution: float) -> float:
        """The robot's clearance in pixels at ``resolution`` (m/px): ``min_distance``
        (cells) if set, else ``robot_radius_m``, else 0."""
        if self.min_distance is not None:
            return float(self.min_distance)
        return 0.0 if self.robot_radius_m is None else self.robot_radius_m / resolution


@dataclass
class ThinParams:
    """``thin``: "ordered" (distance-ordered, medial anchors) or "zhang-suen" (EVG-THIN's);
    EVG-THIN's S (``max_distance``, cells); the medial anchors' least clearance (px)
    and largest clearance gradient (0.8: walls meeting at a right angle or sharper)."""

    method: str = "ordered"
    max_distance: float | None = None
    anchor_clearance: float = 2.0
    anchor_gradient: float = 0.8
    # open space: virtual posts on a lattice this far apart (m; 0: none) where the
    # clearance exceeds open_space_clearance_m, so that the graph serves a hall
    open_space_m: float = 4.0
    open_space_clearance_m: float = 2.0


@dataclass
class ClusterParams:
    """``clusters``: passes over the skeleton at most (one or two are needed)."""

    max_rounds: int = CLUSTER_ROUNDS


@dataclass
class SpurParams:
    """``spurs``: dead ends shorter than max(min_m, clearance_factor x clearance) are
    pruned, round after round (at most ``max_rounds``); frontiers (dead ends into
    unknown space) are cut back unless ``keep_frontiers``; ``pruning``: EVG-THIN's,
    every dead end that is no exit (grid edge, unknown cell) goes."""

    min_m: float = 1.0
    clearance_factor: float = 1.5
    pruning: bool = False
    max_rounds: int = 20
    # a dead end whose surroundings are mostly unknown (a frontier of the map) is cut
    # back to where they are not; true keeps it
    keep_frontiers: bool = False
    # ... unless the cut would leave this much free space (m^2) farther than
    # frontier_cover_m from the graph
    frontier_cover_m: float = 2.0
    frontier_area_m2: float = 1.0
    # a dead end that alone serves less free space (m^2) within frontier_cover_m goes
    serve_m2: float = 0.5


@dataclass
class NarrowParams:
    """``narrow``: loops through passages whose clearance is below ``clearance_factor``
    x the robot's clearance are dropped where the graph stays connected (0: none)."""

    clearance_factor: float = 1.6


@dataclass
class MergeParams:
    """``merge``: junctions joined by an edge shorter than ``factor`` x their clearance or
    ``length_m`` become one (0: off)."""

    factor: float = 0.0
    length_m: float = 1.0


#: the nearer window (clearances out) tried where the branches' lines do not meet
RELOCATE_FALLBACK = (0.3, 0.8)


@dataclass
class RelocateParams:
    """``relocate``: junctions move to where their branches' centre lines meet; lines
    fitted ``near`` to ``far`` clearances out (else ``fallback`` (near, far)), meeting
    within ``tolerance`` px, a move of at most ``max_shift`` clearances."""

    enabled: bool = True
    near: float = 1.0
    far: float = 3.0
    max_shift: float = 1.5
    tolerance: float = 2.0
    fallback: list[float] | None = field(default_factory=lambda: [*RELOCATE_FALLBACK])

    def line_fits(self) -> dict:
        """The line-fitting constants as keyword arguments of ``relocate_junctions`` and
        ``merge_close_junctions`` (the merge fits its branches the same way)."""
        fallback = None if self.fallback is None else (self.fallback[0], self.fallback[1])
        return {
            "near": self.near,
            "far": self.far,
            "max_shift": self.max_shift,
            "tolerance": self.tolerance,
            "fallback": fallback,
        }


@dataclass
class DeadEndParams:
    """``dead_ends``: each dead end moves up to ``extension_m`` further out along the
    line from the route pixel ``back_px`` steps in to its tip."""

    extension_m: float = 0.0
    back_px: int = 8


@dataclass
class CrowdedParams:
    """``crowded``: a vertex of more than 8 branches gets a twin; its branches are sorted
    by the bearing to their route pixel ``bearing_px`` steps out, and the twin stands
    on a moved branch's route up to ``twin_reach_px`` out."""

    bearing_px: int = 5
    twin_reach_px: int = 3


@dataclass
class SubdivideParams:
    """``subdivide``: edges longer than this get degree-2 vertices (unset: none)."""

    max_edge_length_m: float | None = 10.0


@dataclass
class GraphParams:
    """``graph``: an edge's compass direction is the bearing to its route pixel
    ``direction_m`` along the route (the far end if shorter; unset: the pixel
    ``direction_lookahead`` steps out)."""

    direction_lookahead: int = 5
    direction_m: float | None = 0.5
    # two edges in one octant: "first" come, first served, or "least-error"
    octants: str = "least-error"


@dataclass
class Params:
    """All extraction parameters, one section per stage (see the module docstring)."""

    load: LoadParams = field(default_factory=LoadParams)
    clean: CleanParams = field(default_factory=CleanParams)
    robot: RobotParams = field(default_factory=RobotParams)
    region: RegionParams = field(default_factory=RegionParams)
    thin: ThinParams = field(default_factory=ThinParams)
    clusters: ClusterParams = field(default_factory=ClusterParams)
    narrow: NarrowParams = field(default_factory=NarrowParams)
    spurs: SpurParams = field(default_factory=SpurParams)
    merge: MergeParams = field(default_factory=MergeParams)
    relocate: RelocateParams = field(default_factory=RelocateParams)
    dead_ends: DeadEndParams = field(default_factory=DeadEndParams)
    crowded: CrowdedParams = field(default_factory=CrowdedParams)
    subdivide: SubdivideParams = field(default_factory=SubdivideParams)
    graph: GraphParams = field(default_factory=GraphParams)
    # free-form note kept in configs
    description: str = ""

    @classmethod
    def names(cls) -> list[str]:
        """The documented (flat) parameter names, in the order of docs/extraction.md."""
        return [*FLAT, "description"]

    @classmethod
    def sections(cls) -> list[str]:
        return list(SECTIONS)

    @classmethod
    def dotted_names(cls) -> list[str]:
        """Every parameter's ``section.field`` name."""
        return [f"{name}.{f.name}" for name, section in SECTIONS.items() for f in fields(section)]

    def get(self, name: str):
        """The value of a parameter by its flat or dotted name."""
        dotted = FLAT.get(name, name)
        if dotted == "description":
            return self.description
        section, _, key = dotted.partition(".")
        return getattr(getattr(self, section), key)

    def settings(self) -> dict:
        """Every parameter by its dotted name (and ``description``): a config that makes
        these Params again."""
        out = {name: self.get(name) for name in self.dotted_names()}
        out["description"] = self.description
        return out


#: Params' sections: a stage's name (or "robot") -> its parameters' dataclass
SECTIONS: dict[str, type] = {
    f.name: f.default_factory for f in fields(Params) if f.name != "description"
}
#: the documented names (docs/extraction.md) -> the parameters they set
FLAT: dict[str, str] = {
    "image": "load.image",
    "resolution": "load.resolution",
    "origin": "load.origin",
    "negate": "load.negate",
    "occupied_thresh": "load.occupied_thresh",
    "free_thresh": "load.free_thresh",
    "min_unknown": "load.min_unknown",
    "max_unknown": "load.max_unknown",
    "speck_area_m2": "clean.speck_area_m2",
    "hole_area_m2": "clean.hole_area_m2",
    "plug_diagonal_gaps": "clean.plug_diagonal_gaps",
    "robot_radius_m": "region.robot_radius_m",
    "min_distance": "region.min_distance",
    "max_distance": "thin.max_distance",
    "thinning": "thin.method",
    "pruning": "spurs.pruning",
    "robot_loc": "robot.loc",
    "robot_close": "robot.close",
    "keep": "region.keep",
    "spur_min_m": "spurs.min_m",
    "spur_clearance_factor": "spurs.clearance_factor",
    "junction_merge_factor": "merge.factor",
    "junction_merge_m": "merge.length_m",
    "open_space_m": "thin.open_space_m",
    "relocate_junctions": "relocate.enabled",
    "dead_end_extension_m": "dead_ends.extension_m",
    "max_edge_length_m": "subdivide.max_edge_length_m",
    "direction_lookahead": "graph.direction_lookahead",
    "direction_m": "graph.direction_m",
    "keep_frontiers": "spurs.keep_frontiers",
    "octants": "graph.octants",
}
#: the other way: a parameter's name in messages (its flat alias where it has one)
SHOWN: dict[str, str] = {dotted: flat for flat, dotted in FLAT.items()}


def _unknown_key(key: str, where: str) -> ValueError:
    names = Params.names()
    hint = did_you_mean(key, [*names, *Params.dotted_names(), *Params.sections()])
    return ValueError(
        f"{where}: unknown parameter '{key}'{hint} (known: {', '.join(names)}; "
        "and every stage's section.field, docs/extraction.md)"
    )


def _collect(mapping: dict, where: str, out: dict[str, tuple[object, str, str]]) -> None:
    """Add ``mapping``'s values to ``out`` (dotted name -> (value, where, name as given))."""
    seen: dict[str, str] = {}

    def put(dotted: str, value, given: str) -> None:
        if dotted in seen:
            raise ValueError(
                f"{where}: '{given}' and '{seen[dotted]}' set the same parameter ({dotted})"
            )
        seen[dotted] = given
        out[dotted] = (value, where, given)

    sections = Params.sections()
    dotted_names = set(Params.dotted_names())
    for key, value in mapping.items():
        key = str(key)
        if key in FLAT:
            put(FLAT[key], value, key)
        elif key == "description" or key in dotted_names:
            put(key, value, key)
        elif key in sections:
            if is_dataclass(value) and not isinstance(value, type):
                value = {f.name: getattr(value, f.name) for f in fields(value)}
            if not isinstance(value, dict):
                raise ValueError(
                    f"{where}: '{key}' must be a mapping of its stage's parameters, got {value!r}"
                )
            for sub, sub_value in value.items():
                dotted = f"{key}.{sub}"
                if dotted not in dotted_names:
                    raise _unknown_key(dotted, where)
                put(dotted, sub_value, dotted)
        else:
            raise _unknown_key(key, where)


def make_params(config=None, *, overrides_label: str = "extract()", **overrides) -> Params:
    """Params from a YAML path (or a preset's name), a dict or Params, then keyword
    overrides; checks names and values. A config's ``base: NAME`` (a preset, or a
    config file relative to it) is read first, and the config's own values win.

    An error names where the bad value came from: the config file (or "parameters"
    for a dict) or ``overrides_label`` (the CLI passes "--set"), and the parameter as
    it was given (its flat name, or ``section.field``).
    """
    values: dict[str, tuple[object, str, str]] = {}
    where = "parameters"
    if config is not None:
        if isinstance(config, (str, os.PathLike)):
            where = str(config)
            for mapping, origin in config_chain(config, where):
                _collect(mapping, origin, values)
        elif isinstance(config, dict):
            for mapping, origin in config_chain(config, where):
                _collect(mapping, origin, values)
        elif isinstance(config, Params):  # by the names an error would show
            _collect({SHOWN.get(k, k): v for k, v in config.settings().items()}, where, values)
        else:
            raise ValueError(
                f"config must be a YAML path, a dict or Params, got {type(config).__name__}"
            )
    _collect(overrides, overrides_label, values)
    params = Params()
    by_section: dict[str, dict] = {}
    for dotted, (value, _, _) in values.items():
        if dotted == "description":
            params.description = value
            continue
        section, _, key = dotted.partition(".")
        by_section.setdefault(section, {})[key] = value
    for section, changes in by_section.items():
        setattr(params, section, replace(getattr(params, section), **changes))

    def name(dotted: str) -> str:
        return values[dotted][2] if dotted in values else SHOWN.get(dotted, dotted)

    def source(dotted: str) -> str:
        return values[dotted][1] if dotted in values else where

    check(params, name, source)
    return params


__all__ = [
    "FLAT",
    "ClusterParams",
    "CleanParams",
    "CrowdedParams",
    "DeadEndParams",
    "GraphParams",
    "LoadParams",
    "MergeParams",
    "NarrowParams",
    "Params",
    "RegionParams",
    "RelocateParams",
    "RobotParams",
    "SpurParams",
    "SubdivideParams",
    "ThinParams",
    "make_params",
    "preset_names",
]
