"""``extract()``: grid map -> TopoGraph, as a list of named stages run over one state.

:data:`STAGES` is the default list (docs/extraction.md, "The stages"); a
:class:`Pipeline` holds a list of :class:`Stage` that may be replaced, removed or
extended, and runs them in order over one :class:`~extraction.state.State`,
timing each: ``Extraction.timings`` has one entry per stage name and ``"total"``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

from topo_base.config import did_you_mean

from .errors import ExtractionError
from .graph import TopoGraph
from .load import GridMap
from .params import Params, make_params
from .stages import (
    clean,
    clusters,
    crowded,
    dead_ends,
    empty_loops,
    load,
    loops,
    merge,
    narrow,
    region,
    relocate,
    robot_close,
    spurs,
    subdivide,
    thin,
    trace,
    vertices,
)
from .stages import graph as graph_stage
from .state import State


@dataclass(frozen=True)
class Stage:
    """A named step of the pipeline: ``run(state)`` reads and sets fields of the State."""

    name: str
    run: Callable[[State], None]


#: the default stages, in order
STAGES: tuple[Stage, ...] = (
    Stage("load", load.run),
    Stage("clean", clean.run),
    Stage("region", region.run),
    Stage("thin", thin.run),
    Stage("clusters", clusters.run),
    Stage("vertices", vertices.run),
    Stage("trace", trace.run),
    Stage("empty_loops", empty_loops.run),
    Stage("narrow", narrow.run),
    Stage("spurs", spurs.run),
    Stage("merge", merge.run),
    Stage("relocate", relocate.run),
    Stage("merge_moved", merge.run),  # pairs the relocation brought closer
    Stage("dead_ends", dead_ends.run),
    Stage("loops", loops.run),
    Stage("crowded", crowded.run),
    Stage("subdivide", subdivide.run),
    Stage("graph", graph_stage.run),
    Stage("robot_close", robot_close.run),
)


@dataclass
class Extraction:
    """Result of :func:`extract`: the graph, the final skeleton, each stage's output and time."""

    graph: TopoGraph
    skeleton: np.ndarray  # bool, full map
    grid: GridMap  # cleaned classes and metadata
    params: Params
    timings: dict[str, float] = field(default_factory=dict)
    stages: dict[str, np.ndarray] = field(default_factory=dict)


class Pipeline:
    """Named stages run in order over one State; ``stages`` is a plain list.

    ``Pipeline().replace("relocate", my_run)`` swaps one stage's function,
    ``.without("subdivide")`` drops one, ``.insert_after("spurs", Stage(...))`` adds
    one; each returns a new Pipeline. ``run(source, config, **params)`` extracts.
    """

    def __init__(self, stages: Iterable[Stage] = STAGES):
        self.stages: list[Stage] = list(stages)
        names = self.names()
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f"pipeline: stage names must differ, {', '.join(twice)} repeated")

    def names(self) -> list[str]:
        return [s.name for s in self.stages]

    def index(self, name: str) -> int:
        """Position of stage ``name``; ValueError with a did-you-mean if there is none."""
        names = self.names()
        if name not in names:
            hint = did_you_mean(name, names)
            raise ValueError(f"pipeline: no stage '{name}'{hint} (stages: {', '.join(names)})")
        return names.index(name)

    def replace(self, name: str, run: Callable[[State], None]) -> Pipeline:
        """A copy whose stage ``name`` runs ``run`` instead."""
        stages = list(self.stages)
        stages[self.index(name)] = Stage(name, run)
        return Pipeline(stages)

    def without(self, name: str) -> Pipeline:
        """A copy without stage ``name``."""
        stages = list(self.stages)
        del stages[self.index(name)]
        return Pipeline(stages)

    def insert_after(self, name: str, stage: Stage) -> Pipeline:
        """A copy with ``stage`` run right after stage ``name``."""
        stages = list(self.stages)
        stages.insert(self.index(name) + 1, stage)
        return Pipeline(stages)

    def run(self, source, config=None, **params) -> Extraction:
        """Extract the graph of ``source`` (see :func:`extract`)."""
        state = State(source, make_params(config, **params))
        timings: dict[str, float] = {}
        start = time.perf_counter()
        for stage in self.stages:
            t = time.perf_counter()
            stage.run(state)
            timings[stage.name] = time.perf_counter() - t
        timings["total"] = time.perf_counter() - start
        if state.graph is None or state.skeleton is None or state.classes is None:
            raise ExtractionError(
                f"{state.name}: the pipeline's stages ({', '.join(self.names())}) left no "
                "graph, skeleton or cleaned classes"
            )
        state.images["skeleton"] = state.skeleton
        grid = GridMap(state.classes, state.grid.info, state.grid.source)
        return Extraction(state.graph, state.skeleton, grid, state.params, timings, state.images)


def extract(
    source, config=None, *, stages: Pipeline | Iterable[Stage] | None = None, **params
) -> Extraction:
    """Extract the topological graph of a grid map; returns an :class:`Extraction`.

    ``source``: a ROS map YAML, an image path (PGM/PNG/...) or a numpy array
    (uint8 greyscale, or bool with True = free); ``config``: a YAML path, a preset's
    name (``"plan"``: a clean drawn plan; the defaults serve robot maps), a dict
    or :class:`Params`; keyword arguments override both (flat names such as
    ``min_distance=2``, or a section: ``relocate={"near": 0.5}``). ``stages``: a
    :class:`Pipeline` or a list of :class:`Stage` to run instead of :data:`STAGES`.
    """
    pipeline = (
        stages if isinstance(stages, Pipeline) else Pipeline(STAGES if stages is None else stages)
    )
    return pipeline.run(source, config, **params)


__all__ = ["STAGES", "Extraction", "Pipeline", "Stage", "extract"]
