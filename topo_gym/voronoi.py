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
bounds are the same for every map and team. Per step one compiled pass
(:func:`_fields_kernel`, numba) of O(team x V) over the cached all-pairs costs of
:func:`topo_gym.teammates.distance_matrix` reads every field but ``region_share`` (a
table's row); :func:`cell_of`,
:func:`voronoi_fields` and :func:`topo_gym.regions.region_fields` are the numpy
statement of the same rules that the tests hold it to.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from numba import njit

from .layout import N_SLOTS, Layout
from .regions import FIELDS as REGION_FIELDS
from .regions import Regions, RegionTables, clipped, slot_stats
from .teammates import distance_matrix

OWN_FIELDS = ("voronoi_idleness", "voronoi_max", "voronoi_share")
FIELDS = REGION_FIELDS + OWN_FIELDS

__all__ = [
    "FIELDS",
    "KERNEL_ROWS",
    "OWN_FIELDS",
    "Voronoi",
    "cell_of",
    "team_state",
    "voronoi_fields",
]


def team_state(sim, agent: int, v: int) -> tuple[np.ndarray, np.ndarray]:
    """Every agent's destination (intp) and the ticks left to it (float64) in the
    simulator ``sim`` (each agent's ``destination`` and ``arrival`` tick at ``sim.tick``),
    with ``agent`` standing at ``v``: 0 ticks left. New arrays."""
    dest = np.array(sim.destination, dtype=np.intp)
    rest = np.maximum(np.asarray(sim.arrival, dtype=np.float64) - sim.tick, 0.0)
    dest[agent], rest[agent] = v, 0.0
    return dest, rest


def cell_of(D: np.ndarray, agent: int, v: int, sim) -> np.ndarray:
    """(V,) bool: the vertices ``agent``, standing at ``v``, reaches before any teammate
    of the simulator ``sim`` (:func:`team_state`); ``D`` the all-pairs shortest-path
    costs in ticks."""
    dest, rest = team_state(sim, agent, v)
    times = rest[:, None] + D[dest]  # (team, V)
    return np.argmin(times, axis=0) == agent  # lowest index on a tie


def voronoi_fields(
    tables: RegionTables, v: int, idleness: np.ndarray, mine: np.ndarray, bound: float
) -> dict[str, np.ndarray]:
    """The three own fields at vertex ``v``: ``idleness`` (V,) every vertex's idleness in
    observation units, ``mine`` (V,) bool the agent's vertices (:func:`cell_of`)."""
    held = mine.astype(np.float64)
    mean, high = slot_stats(tables, v, np.stack((idleness * held, held)))
    return {
        "voronoi_idleness": clipped(mean[0], bound),
        "voronoi_max": clipped(high[0], bound),
        "voronoi_share": mean[1].astype(np.float32),
    }


#: the rows of :func:`_fields_kernel`'s result, in order
KERNEL_ROWS = ("region_idleness", "region_max", "region_agents") + OWN_FIELDS


@njit(cache=True)
def _fields_kernel(idle, D, slot_row, v, agent, dest, rest, team, bound):  # pragma: no cover
    """(6, 8) float64, the rows of ``KERNEL_ROWS`` at vertex ``v`` for ``agent``:
    ``idle`` (V,) the idleness in observation units, ``slot_row`` (V,) the region of each
    vertex seen from v (``OUTSIDE``: none), ``dest`` and ``rest`` every agent's
    destination and ticks left to it (:func:`team_state`; the agent's own entries are
    not read), ``team`` = 1
    / team size. A vertex is the agent's unless a teammate's time to it is lower, or equal
    with a lower index (:func:`cell_of`)."""
    out = np.zeros((6, N_SLOTS))
    count = np.zeros(N_SLOTS)
    n_agents = dest.shape[0]
    for u in range(idle.shape[0]):
        s = slot_row[u]
        if s >= N_SLOTS:
            continue
        x = idle[u]
        count[s] += 1.0
        out[0, s] += x
        if x > out[1, s]:
            out[1, s] = x
        mine = D[v, u]
        held = True
        for j in range(n_agents):
            if j != agent:
                t = rest[j] + D[dest[j], u]
                if t < mine or (t == mine and j < agent):
                    held = False
                    break
        if held:
            out[3, s] += x
            out[5, s] += 1.0
            if x > out[4, s]:
                out[4, s] = x
    for j in range(n_agents):
        if j != agent and slot_row[dest[j]] < N_SLOTS:
            out[2, slot_row[dest[j]]] += team
    for s in range(N_SLOTS):
        if count[s] > 0.0:
            out[0, s] /= count[s]
            out[3, s] /= count[s]
            out[5, s] /= count[s]
        for r in (0, 1, 3, 4):
            out[r, s] = min(out[r, s], bound)
    return out


class Voronoi(Regions):
    """The regions' fields and the agent's cell in each, as an env's extra observation
    (:mod:`topo_gym.observations`): one compiled pass per step."""

    fields = FIELDS

    def __init__(self, layout: Layout, bound: float):
        super().__init__(layout, bound)
        self.distances = distance_matrix(layout)
        idle = spaces.Box(0.0, bound, (N_SLOTS,), np.float32)
        unit = spaces.Box(0.0, 1.0, (N_SLOTS,), np.float32)
        self.spaces.update(zip(OWN_FIELDS, (idle, idle, unit), strict=True))

    def read(self, sim, agent: int, v: int, k: float) -> dict[str, np.ndarray]:
        dest, rest = team_state(sim, agent, v)
        rows = _fields_kernel(
            sim.idleness_all() * k,
            self.distances,
            self.tables.slot[v],
            v,
            agent,
            dest,
            rest,
            1.0 / len(dest),
            self.bound,
        ).astype(np.float32)
        out = dict(zip(KERNEL_ROWS, rows, strict=True))
        out["region_share"] = self.tables.share[v].copy()
        return out
