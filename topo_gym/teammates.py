"""The ``observation="teammates"`` field: how soon a teammate could reach each neighbour.

``teammate_time`` (8,) is, per direction slot of the deciding agent's vertex, the
least time any other agent needs to reach the neighbour there: the rest of its current
edge, then a shortest path from the vertex it is heading for (standing agents: from
where they stand), in units of ``idleness_scale`` and clipped at 1. A slot without an
edge, and every slot of a team of one, reads 1. Its bounds are the same for every map
and team, so a model trained with it plays any. Per step the work is O(team x 8): the
shortest-path costs between all vertices are computed once per graph
(:func:`distance_matrix`).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from .algorithms import distances_from, layout_cache
from .layout import N_SLOTS, Layout

FIELD = "teammate_time"

__all__ = ["FIELD", "TeammateTimes", "distance_matrix", "teammate_time"]


class TeammateTimes:
    """The field as an env's extra observation (:mod:`topo_gym.observations`)."""

    fields = (FIELD,)

    def __init__(self, layout: Layout, bound: float):
        self.neighbours, self.distances = layout.neighbor_array, distance_matrix(layout)
        self.spaces = {FIELD: spaces.Box(0.0, 1.0, (N_SLOTS,), np.float32)}

    def read(self, sim, agent: int, v: int, k: float) -> dict[str, np.ndarray]:
        return {FIELD: teammate_time(self.distances, self.neighbours[v], agent, sim, k)}


def distance_matrix(layout: Layout) -> np.ndarray:
    """(V, V) shortest-path cost in ticks (pixel steps) between every pair of vertices,
    cached per layout; read-only."""
    cache = layout_cache(layout)
    if "distance_matrix" not in cache:
        n = layout.n_vertices
        D = np.vstack([distances_from(layout, s) for s in range(n)]) if n else np.zeros((0, 0))
        D.flags.writeable = False
        cache["distance_matrix"] = D
    return cache["distance_matrix"]


def teammate_time(
    D: np.ndarray, neighbours: np.ndarray, agent: int, sim, tick_to_obs: float
) -> np.ndarray:
    """The field for ``agent`` at a vertex whose slots lead to ``neighbours`` (-1: no
    edge), the team as the simulator ``sim`` (a :class:`~topo_gym.sim.PatrolSim`) has it:
    each agent's ``destination`` and ``arrival`` tick, at ``sim.tick``."""
    out = np.ones(N_SLOTS, dtype=np.float32)
    others = [j for j in range(len(sim.destination)) if j != agent]
    if not others:
        return out
    dest = np.array([sim.destination[j] for j in others])
    arrival = np.array([sim.arrival[j] for j in others], dtype=np.float64)
    rest = np.maximum(arrival - sim.tick, 0.0)
    present = neighbours >= 0
    targets = neighbours[present]
    soonest = (rest[:, None] + D[np.ix_(dest, targets)]).min(axis=0)
    out[present] = np.minimum(soonest * tick_to_obs, 1.0)
    return out
