"""Shortest paths on a Layout (pixel-step costs), for start placement and strategies."""

from __future__ import annotations

import heapq

from .layout import Layout


def dijkstra(layout: Layout, source: int) -> list[float]:
    """Cost (pixel steps, as listed on the departing side) from ``source`` to every vertex."""
    dist = [float("inf")] * layout.n_vertices
    dist[source] = 0
    heap = [(0, source)]
    nbrs, weights = layout.slot_neighbor, layout.slot_weight
    while heap:
        d, v = heapq.heappop(heap)
        if d > dist[v]:
            continue
        for u, w in zip(nbrs[v], weights[v], strict=True):
            if u >= 0 and d + w < dist[u]:
                dist[u] = d + w
                heapq.heappush(heap, (d + w, u))
    return dist
