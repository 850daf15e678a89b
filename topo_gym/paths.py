"""Shortest paths on a Layout (pixel-step costs), for start placement and strategies."""

from __future__ import annotations

import heapq

import numpy as np

from .layout import Layout


def shortest_path_tree(
    layout: Layout,
    source: int,
    costs=None,
    allowed: set[int] | frozenset[int] | None = None,
    goal: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Dijkstra from ``source``: (dist, pred), ``pred[v]`` the previous vertex (-1 if none).

    ``costs[v][k]`` replaces the slot weights (default: pixel steps as listed on
    the departing side); with ``allowed`` only vertices of that set are entered;
    with ``goal`` the search stops once the goal is settled (its path is final).
    Ties keep the first path found (heap order (cost, vertex id)): deterministic.
    """
    n = layout.n_vertices
    dist = np.full(n, np.inf)
    pred = np.full(n, -1, dtype=np.int64)
    dist[source] = 0.0
    heap = [(0.0, source)]
    nbrs = layout.slot_neighbor
    weights = layout.slot_weight if costs is None else costs
    done = [False] * n
    while heap:
        d, v = heapq.heappop(heap)
        if done[v]:
            continue
        done[v] = True
        if v == goal:
            break
        for u, w in zip(nbrs[v], weights[v], strict=True):
            if u < 0 or done[u] or (allowed is not None and u not in allowed):
                continue
            nd = d + w
            if nd < dist[u]:
                dist[u] = nd
                pred[u] = v
                heapq.heappush(heap, (nd, u))
    return dist, pred


def dijkstra(layout: Layout, source: int) -> list[float]:
    """Cost (pixel steps, as listed on the departing side) from ``source`` to every vertex."""
    return shortest_path_tree(layout, source)[0].tolist()
