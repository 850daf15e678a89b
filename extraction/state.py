"""What the pipeline's stages pass on: one :class:`State`, read and written by each stage.

A stage is a function ``run(state)`` (docs/extraction.md, "The stages"): it reads the
fields earlier stages set and its own parameters (``state.params.<section>``) and
sets the fields it produces; the work itself is done by pure functions of the
stage's module, which return new arrays and never edit their inputs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .branches import Skeleton
from .graph import TopoGraph
from .load import GridMap
from .params import Params


@dataclass
class Region:
    """The free region the skeleton is computed on, as a crop of the full map."""

    mask: np.ndarray  # bool, cropped, padded by 1 px
    top: int  # full-map row of mask[1, :]
    left: int  # full-map col of mask[:, 1]

    def crop(self, full: np.ndarray) -> np.ndarray:
        """The float32 crop of a full-map image (``full``) under the padded mask (0 on the
        padding)."""
        h, w = self.mask.shape
        out = np.zeros((h, w), dtype=np.float32)
        out[1:-1, 1:-1] = full[self.top : self.top + h - 2, self.left : self.left + w - 2]
        return out

    def uncrop(self, padded: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
        """The full-map bool image of a padded crop."""
        out = np.zeros(shape, dtype=bool)
        h, w = padded.shape
        out[self.top : self.top + h - 2, self.left : self.left + w - 2] = padded[1:-1, 1:-1] > 0
        return out


@dataclass
class State:
    """The extraction so far. Each field says which stage sets it (docs/extraction.md)."""

    source: object  # as given to extract(): a path or an array
    params: Params
    grid: GridMap | None = None  # load: the classes as read, the map's metadata
    classes: np.ndarray | None = None  # clean: the cleaned classes (uint8)
    free: np.ndarray | None = None  # clean: classes == FREE
    dist: np.ndarray | None = None  # region: clearance (px) of every free cell
    robot_px: tuple[int, int] | None = None  # region: robot.loc as (col, row)
    region: Region | None = None  # region: the crop to skeletonise
    thinned: np.ndarray | None = None  # thin, clusters: padded uint8 skeleton of the crop
    vertex_labels: np.ndarray | None = None  # vertices: padded int32, -1 = no vertex
    vertex_reps: np.ndarray | None = None  # vertices: representative flat pixel per vertex
    branches: Skeleton | None = None  # trace and after: vertices and their routes
    skeleton: np.ndarray | None = None  # trace and after: full-map bool image of the routes
    graph: TopoGraph | None = None  # graph
    images: dict[str, np.ndarray] = field(default_factory=dict)  # Extraction.stages

    @property
    def name(self) -> str:
        """The map's name in messages (its path, or ``<array>``)."""
        return self.grid.source if self.grid is not None else str(self.source)

    @property
    def clearance_px(self) -> float:
        """The robot's clearance in pixels (:meth:`RegionParams.clearance_px`), at most
        the map's pixel count."""
        clearance = self.params.region.clearance_px(self.grid.info.resolution)
        return min(clearance, float(self.grid.classes.size))

    @property
    def passable(self) -> np.ndarray:
        """Where a stage may draw a new route line: cells at least the robot's clearance
        (and 1 px) from every non-free cell (every free cell without a clearance)."""
        return self.dist >= max(self.clearance_px, 1.0)

    def area_px(self, square_metres: float) -> float:
        """Square metres to a pixel count at the map's resolution (capped as :meth:`px`)."""
        return self.px(square_metres / self.grid.info.resolution)

    def px(self, metres: float) -> float:
        """Metres to pixels at the map's resolution, at most the map's pixel count (a tiny
        resolution cannot overflow)."""
        return min(metres / self.grid.info.resolution, self.grid.classes.size)


__all__ = ["Region", "State"]
