"""The ``observation="voronoi"`` fields: the regions' fields, and per exit what of its
region the deciding agent would reach before any teammate.

A vertex u is the deciding agent's (its cell of a dynamic Voronoi partition of the graph)
when no teammate can reach u sooner: the agent, standing at v, needs the shortest-path
cost from v to u; a teammate the rest of its current edge, then the shortest-path cost
from the vertex it is heading for (a standing teammate: from where it stands). Ties go to
the lowest agent index, so two agents on one vertex never both hold it. With the regions
of :mod:`topo_gym.regions` (seen from v), per slot of v the observation adds to the
``"regions"`` fields:

- ``voronoi_idleness`` (8,): the idleness of the region's vertices that are the agent's,
  summed and divided by the number of the region's vertices (the others count 0);
- ``voronoi_max`` (8,): the highest idleness among the region's vertices that are the
  agent's (0 when none is), both in units of ``idleness_scale`` and clipped at
  ``IDLENESS_BOUND``;
- ``voronoi_share`` (8,): the fraction of the region's vertices that are the agent's.

A team of one holds every vertex: the fields then repeat ``region_idleness``,
``region_max`` and 1 for every non-empty region. Slots without a region read 0. The
bounds are the same for every map and team. Per step the work is O(team x V) numpy (the
costs are the cached all-pairs table of :func:`topo_gym.teammates.distance_matrix`), no
Python loop over vertices.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from .layout import N_SLOTS, Layout
from .regions import FIELDS as REGION_FIELDS
from .regions import Regions, RegionTables
from .teammates import distance_matrix

OWN_FIELDS = ("voronoi_idleness", "voronoi_max", "voronoi_share")
FIELDS = REGION_FIELDS + OWN_FIELDS

__all__ = ["FIELDS", "OWN_FIELDS", "Voronoi", "cell_of", "voronoi_fields"]


def cell_of(D: np.ndarray, agent: int, v: int, sim) -> np.ndarray:
    """(V,) bool: the vertices ``agent``, standing at ``v``, reaches before any teammate
    of the simulator ``sim`` (each agent's ``destination`` and ``arrival`` tick at
    ``sim.tick``); ``D`` the all-pairs shortest-path costs in ticks."""
    dest = np.asarray(sim.destination, dtype=np.intp)
    rest = np.maximum(np.asarray(sim.arrival, dtype=np.float64) - sim.tick, 0.0)
    dest[agent], rest[agent] = v, 0.0
    times = rest[:, None] + D[dest]  # (team, V)
    return np.argmin(times, axis=0) == agent  # lowest index on a tie


def voronoi_fields(
    tables: RegionTables, v: int, idleness: np.ndarray, mine: np.ndarray, bound: float
) -> dict[str, np.ndarray]:
    """The three own fields at vertex ``v``: ``idleness`` (V,) every vertex's idleness in
    observation units, ``mine`` (V,) bool the agent's vertices (:func:`cell_of`)."""
    mean = np.zeros(N_SLOTS, dtype=np.float32)
    high = np.zeros(N_SLOTS, dtype=np.float32)
    share = np.zeros(N_SLOTS, dtype=np.float32)
    slots = tables.slots[v]
    if slots.size:
        order, starts = tables.order[v], tables.starts[v]
        held = mine[order].astype(np.float64)
        values = idleness[order] * held
        sizes = np.diff(np.append(starts, values.size))
        mean[slots] = np.minimum(np.add.reduceat(values, starts) / sizes, bound)
        high[slots] = np.minimum(np.maximum.reduceat(values, starts), bound)
        share[slots] = np.add.reduceat(held, starts) / sizes
    return {"voronoi_idleness": mean, "voronoi_max": high, "voronoi_share": share}


class Voronoi(Regions):
    """The regions' fields and the agent's cell in each, as an env's extra observation
    (:mod:`topo_gym.observations`)."""

    fields = FIELDS

    def __init__(self, layout: Layout, bound: float):
        super().__init__(layout, bound)
        self.distances = distance_matrix(layout)
        idle = spaces.Box(0.0, bound, (N_SLOTS,), np.float32)
        unit = spaces.Box(0.0, 1.0, (N_SLOTS,), np.float32)
        self.spaces.update(zip(OWN_FIELDS, (idle, idle, unit), strict=True))

    def read(self, sim, agent: int, v: int, k: float) -> dict[str, np.ndarray]:
        out = super().read(sim, agent, v, k)
        mine = cell_of(self.distances, agent, v, sim)
        out.update(voronoi_fields(self.tables, v, sim.idleness_all() * k, mine, self.bound))
        return out
