"""A TopoGraph as the env sees it: eight compass slots per vertex, in flat tables.

Slot ``k`` of a vertex is the edge leaving it in direction ``DIRECTIONS[k]``
(N NE E SE S SW W NW). Everything a step needs is looked up here, so a step
never walks the graph.
"""

from __future__ import annotations

import operator
import warnings

import numpy as np

from extraction.graph import DIRECTION_INDEX, DIRECTIONS, TopoGraph, bearing_angle
from extraction.graph.model import nearest_free_octant

N_SLOTS = len(DIRECTIONS)
#: what an action must be, for error messages
ACTION_RULE = "an integer direction index 0..7 (N NE E SE S SW W NW)"


def action_index(action) -> int | None:
    """``action`` as an int (numpy integers too), or None if it is no integer (a bool,
    a float, a string). The range and legality are the caller's to check."""
    if isinstance(action, (bool, np.bool_)):
        return None
    try:
        return operator.index(action)
    except TypeError:
        return None


class LayoutError(ValueError):
    """A graph the env cannot patrol (disconnected, isolated vertex, ...)."""


class Layout:
    """Slot tables of a connected TopoGraph.

    ``slot_neighbor[v][k]`` is the vertex reached through slot k (-1 if none),
    ``slot_weight[v][k]`` the cost in pixel steps as listed on v's side,
    ``nearest_legal[v][k]`` the legal slot nearest in angle to k (:func:`~extraction.graph.model.nearest_free_octant`).
    """

    def __init__(self, graph: TopoGraph, name: str = "graph"):
        self.graph = graph
        self.name = name
        n = graph.n_vertices
        if n < 2:
            raise LayoutError(f"{name}: a patrol graph needs at least 2 vertices, got {n}")
        isolated = [v.id for v in graph.vertices if v.degree == 0]
        if isolated:
            raise LayoutError(
                f"{name}: vertex {isolated[0]} has no edge ({len(isolated)} isolated vertices); "
                "every vertex must be reachable"
            )
        components = graph.n_components()
        if components != 1:
            raise LayoutError(
                f"{name}: the graph has {components} connected components; TopoPatrol needs one "
                "(extract with keep='largest', or pass one component's graph)"
            )
        self.n_vertices = n
        self.resolution = float(graph.map.resolution)
        self.slot_neighbor: list[list[int]] = []
        self.slot_weight: list[list[int]] = []
        self.rederived: list[int] = []
        for v in graph.vertices:
            neighbors = [-1] * N_SLOTS
            weights = [0] * N_SLOTS
            slots = [DIRECTION_INDEX.get(nb.direction, -1) for nb in v.neighbors]
            if len(set(slots)) != len(slots) or -1 in slots or v.degree > N_SLOTS:
                slots = self._rederive(graph, v.id)
            for nb, k in zip(v.neighbors, slots, strict=True):
                neighbors[k] = nb.id
                weights[k] = int(nb.weight_px)
            self.slot_neighbor.append(neighbors)
            self.slot_weight.append(weights)
        if self.rederived:
            warnings.warn(
                f"{name}: vertices {self.rederived} list a direction twice; their slots were "
                "re-derived from the neighbours' bearings",
                stacklevel=3,
            )
        self.neighbor_array = np.array(self.slot_neighbor, dtype=np.int64)
        self.weight_array = np.array(self.slot_weight, dtype=np.int64)
        self.mask = self.neighbor_array >= 0
        self.degrees = self.mask.sum(axis=1)
        pos = graph.positions_px()
        width, height = max(graph.map.width, 1), max(graph.map.height, 1)
        self.positions = pos
        # normalise over the map and the vertices: some graphs (move_base_arena) place
        # vertices outside the map rectangle, and the observation must stay in [0, 1]
        lo = np.minimum(pos.min(axis=0), 0.0)
        hi = np.maximum(pos.max(axis=0), (width, height))
        self.positions_norm = np.clip((pos - lo) / (hi - lo), 0.0, 1.0)
        self.nearest_legal = self._nearest_table(self.mask)
        self.total_weight = int(sum(e.weight_px for e in graph.edges))

    def _rederive(self, graph: TopoGraph, vid: int) -> list[int]:
        """Slots from the bearings to the neighbours, first come: each takes the free slot
        nearest its bearing (:func:`~extraction.graph.model.nearest_free_octant`)."""
        self.rederived.append(vid)
        v = graph.vertices[vid]
        taken: set[int] = set()
        out = []
        for nb in v.neighbors:
            w = graph.vertices[nb.id]
            angle = bearing_angle(w.col - v.col, w.row - v.row)
            if w.col == v.col and w.row == v.row:
                angle = DIRECTION_INDEX.get(nb.direction, 0) * 45.0
            k = nearest_free_octant(angle, taken)
            if k is None:
                raise LayoutError(f"{self.name}: vertex {vid} has more than 8 edges")
            taken.add(k)
            out.append(k)
        return out

    @staticmethod
    def _nearest_table(mask: np.ndarray) -> np.ndarray:
        """(N, 8) legal slot nearest in angle to each slot (:func:`~extraction.graph.model.nearest_free_octant`)."""
        bits = (mask.astype(np.int64) << np.arange(N_SLOTS)).sum(axis=1)
        return _NEAREST_BY_MASK[bits]


def _nearest_by_mask() -> np.ndarray:
    """(256, 8): for each set of legal slots (bit k = slot k), the legal slot nearest each
    slot (-1 for the empty set)."""
    table = np.full((1 << N_SLOTS, N_SLOTS), -1, dtype=np.int64)
    for bits in range(1, 1 << N_SLOTS):
        illegal = {k for k in range(N_SLOTS) if not bits >> k & 1}
        table[bits] = [nearest_free_octant(k * 45.0, illegal) for k in range(N_SLOTS)]
    return table


_NEAREST_BY_MASK = _nearest_by_mask()
