"""The ``observation="regions"`` fields: what lies beyond each exit of a vertex.

Seen from a vertex v, each neighbour belongs to the *region* of the slot of its edge
(of parallel edges, the cheapest; lowest slot on a tie), and every other vertex u to the
region of the slot a shortest path from v to u leaves by: the slot k minimising
``weight[v, k] + cost(neighbour_k, u)`` (lowest slot on a tie). Per slot of the deciding agent's vertex, the observation adds:

- ``region_idleness`` (8,): the mean shared idleness of the region's vertices;
- ``region_max`` (8,): the highest idleness among them (both in units of
  ``idleness_scale`` and clipped at ``IDLENESS_BOUND``, as ``neighbor_idleness``);
- ``region_share`` (8,): the region's fraction of the map's vertices;
- ``region_agents`` (8,): the fraction of the team whose destination lies in the region
  (other agents only; a standing agent's destination is where it stands).

A slot without an edge reads 0 in every field, as does a parallel edge's that is not the
cheapest to its neighbour (its region is empty). The bounds are
the same for every map and team, so a model trained with them plays any. The regions of
every vertex are worked out once per graph (:func:`region_tables`, O(8 V^2) numpy work
and V^2 bytes); per step the work is a few numpy reductions over V values and no Python
loop over vertices.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from gymnasium import spaces

from .algorithms import distinct_neighbours, layout_cache
from .layout import N_SLOTS, Layout
from .teammates import distance_matrix

FIELDS = ("region_idleness", "region_max", "region_share", "region_agents")
OUTSIDE = N_SLOTS  #: the region index of the vertex itself (and of unreachable vertices)

__all__ = [
    "FIELDS",
    "OUTSIDE",
    "RegionTables",
    "Regions",
    "clipped",
    "region_fields",
    "region_of",
    "region_tables",
    "slot_stats",
]


class RegionTables(NamedTuple):
    """Per vertex v: ``slot[v]`` (V,) int8, the region of every vertex seen from v
    (``OUTSIDE`` for v itself and unreachable ones); ``order[v]`` the vertices of the
    non-empty regions grouped by slot, ``starts[v]`` where each group begins in it,
    ``sizes[v]`` (float64) each group's length, ``slots[v]`` the group's slot and ``share[v]``
    (8,) float32 each slot's fraction of the map's vertices."""

    slot: np.ndarray
    order: list[np.ndarray]
    starts: list[np.ndarray]
    sizes: list[np.ndarray]
    slots: list[np.ndarray]
    share: np.ndarray


def region_of(layout: Layout) -> np.ndarray:
    """(V, V) int8: entry [v, u] is the slot of v whose region holds u (the rule above),
    ``OUTSIDE`` on the diagonal and for vertices v cannot reach. Read-only, cached."""
    cache = layout_cache(layout)
    if "region_of" not in cache:
        n = layout.n_vertices
        D = distance_matrix(layout)
        nb = layout.neighbor_array
        present = nb >= 0
        weights = np.where(present, layout.weight_array, np.inf).astype(np.float64)
        safe = np.where(present, nb, 0)
        edges = distinct_neighbours(layout)
        table = np.full((n, n), OUTSIDE, dtype=np.int8)
        for v in range(n):  # once per graph; each row is vectorised over slots and vertices
            cost = weights[v][:, None] + D[safe[v]]  # (8, V): leave by slot k, then shortest
            best = np.argmin(cost, axis=0)  # lowest slot on a tie
            reach = np.isfinite(cost[best, np.arange(n)])
            table[v, reach] = best[reach]
            for u, k, _ in edges[v]:
                table[v, u] = k
            table[v, v] = OUTSIDE
        table.flags.writeable = False
        cache["region_of"] = table
    return cache["region_of"]


def region_tables(layout: Layout) -> RegionTables:
    """The per-vertex tables the fields are read from, cached per layout."""
    cache = layout_cache(layout)
    if "region_tables" not in cache:
        table = region_of(layout)
        n = layout.n_vertices
        order, starts, sizes, slots = [], [], [], []
        share = np.zeros((n, N_SLOTS), dtype=np.float32)
        for v in range(n):  # once per graph
            row = table[v]
            inside = np.flatnonzero(row != OUTSIDE)
            grouped = inside[np.argsort(row[inside], kind="stable")]
            counts = np.bincount(row[inside], minlength=N_SLOTS)[:N_SLOTS]
            nonempty = np.flatnonzero(counts)
            order.append(grouped)
            starts.append(np.concatenate(([0], np.cumsum(counts[nonempty])[:-1])).astype(np.intp))
            sizes.append(counts[nonempty].astype(np.float64))
            slots.append(nonempty)
            share[v] = counts / max(n, 1)
        cache["region_tables"] = RegionTables(table, order, starts, sizes, slots, share)
    return cache["region_tables"]


def slot_stats(tables: RegionTables, v: int, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per slot of vertex ``v``: the mean and the highest of each row of ``rows`` (r, V)
    over the slot's region, each (r, 8) float64, 0 for a slot without one. One pair of
    ``reduceat`` calls for all the rows."""
    mean = np.zeros((rows.shape[0], N_SLOTS))
    high = np.zeros((rows.shape[0], N_SLOTS))
    slots = tables.slots[v]
    if slots.size:
        values, starts = rows[:, tables.order[v]], tables.starts[v]
        mean[:, slots] = np.add.reduceat(values, starts, axis=1) / tables.sizes[v]
        high[:, slots] = np.maximum.reduceat(values, starts, axis=1)
    return mean, high


def clipped(values: np.ndarray, bound: float) -> np.ndarray:
    """``values`` clipped at ``bound``, as float32 (the observed idleness)."""
    return np.minimum(values, bound).astype(np.float32)


def region_fields(
    tables: RegionTables,
    v: int,
    idleness: np.ndarray,
    destinations,
    team: float,
    bound: float,
) -> dict[str, np.ndarray]:
    """The four fields at vertex ``v``: ``idleness`` (V,) every vertex's idleness in
    observation units, ``destinations`` the other agents' destination vertices, ``team``
    = 1 / team size."""
    mean, high = slot_stats(tables, v, idleness[None])
    agents = np.zeros(N_SLOTS, dtype=np.float32)
    if len(destinations):
        counts = np.bincount(tables.slot[v][destinations], minlength=N_SLOTS + 1)
        agents[:] = counts[:N_SLOTS] * team
    return {
        "region_idleness": clipped(mean[0], bound),
        "region_max": clipped(high[0], bound),
        "region_share": tables.share[v].copy(),
        "region_agents": agents,
    }


class Regions:
    """The fields as an env's extra observation (:mod:`topo_gym.observations`)."""

    fields = FIELDS

    def __init__(self, layout: Layout, bound: float):
        self.tables, self.bound = region_tables(layout), bound
        idle = spaces.Box(0.0, bound, (N_SLOTS,), np.float32)
        unit = spaces.Box(0.0, 1.0, (N_SLOTS,), np.float32)
        self.spaces = dict(zip(FIELDS, (idle, idle, unit, unit), strict=True))

    def read(self, sim, agent: int, v: int, k: float) -> dict[str, np.ndarray]:
        others = sim.destination[:agent] + sim.destination[agent + 1 :]
        team = 1.0 / len(sim.destination)
        return region_fields(self.tables, v, sim.idleness_all() * k, others, team, self.bound)
