"""Graph algorithms over a :class:`~topo_gym.layout.Layout`, as free functions.

One graph type (the Layout's slot tables; costs are pixel steps as listed on the
departing side) and one tie rule per algorithm, stated in its docstring:

- :func:`distinct_neighbours`, :func:`cheapest_edges`, :func:`adjacency`,
  :func:`slot_to`: a vertex's neighbours, parallel edges collapsed to the cheapest
  (lowest slot on a tie);
- :func:`shortest_path_tree`, :func:`dijkstra`, :func:`all_pairs` (cached),
  :func:`tree_path`, :func:`path_between`: Dijkstra; ties keep the first path found
  (heap order (cost, vertex id));
- :func:`farthest_points`: farthest-point placement by path cost (ties: lowest id);
- :func:`is_connected`, :func:`check_closed_walk`, :func:`walk_length`.

:func:`layout_cache` holds the results of the expensive ones per layout object
(weakly: they go with the layout). The slot tables themselves, and the nearest free
slot to a bearing that builds them (ties clockwise), are :mod:`topo_gym.layout`'s.
"""

from __future__ import annotations

import heapq
import weakref
from collections import deque
from collections.abc import Iterable, Sequence

import numpy as np

from .layout import Layout

_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def layout_cache(layout: Layout) -> dict:
    """A dict kept per layout object for results computed from it (empty for an object
    that cannot be weakly referenced: no caching then)."""
    try:
        return _CACHE.setdefault(layout, {})
    except TypeError:
        return {}


# ---- neighbours ------------------------------------------------------------------------
def distinct_neighbours(layout: Layout) -> list[list[tuple[int, int, int]]]:
    """Per vertex, its distinct neighbours as ``(neighbour, slot, cost_px)``, in slot order.

    Parallel edges to the same neighbour collapse to the cheapest one (lowest slot on a
    tie): the strategies choose a vertex, then take the cheapest edge to it. O(edges).
    """
    table = []
    for nbrs, weights in zip(layout.slot_neighbor, layout.slot_weight, strict=True):
        best: dict[int, tuple[int, int]] = {}
        for k, (u, w) in enumerate(zip(nbrs, weights, strict=True)):
            if u >= 0 and (u not in best or w < best[u][1]):
                best[u] = (k, int(w))
        table.append(sorted(((u, k, w) for u, (k, w) in best.items()), key=lambda e: e[1]))
    return table


def cheapest_edges(layout: Layout) -> list[dict[int, int]]:
    """Per vertex: neighbour -> cheapest cost (px) of an edge leaving towards it."""
    return [{u: w for u, _, w in row} for row in distinct_neighbours(layout)]


def adjacency(layout: Layout) -> list[list[int]]:
    """Per vertex, its distinct neighbours in increasing id order."""
    return [sorted(d) for d in cheapest_edges(layout)]


def slot_to(layout: Layout, v: int, u: int) -> int:
    """The slot of the cheapest edge v -> u (lowest slot on a tie); -1 if there is none."""
    best, best_w = -1, None
    for k, (n, w) in enumerate(zip(layout.slot_neighbor[v], layout.slot_weight[v], strict=True)):
        if n == u and (best_w is None or w < best_w):
            best, best_w = k, w
    return best


# ---- shortest paths ----------------------------------------------------------------------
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


def all_pairs(
    layout: Layout, allowed: Iterable[int] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(D, P): ``D[s, v]`` cost (px) of a shortest path s -> v, ``P[s, v]`` its last-but-one vertex.

    Row s is :func:`shortest_path_tree` from s. With ``allowed``, paths stay inside that
    subset (rows/columns of other vertices are inf / -1). Cached per layout; read-only.
    """
    key = ("apsp", None if allowed is None else frozenset(int(v) for v in allowed))
    cache = layout_cache(layout)
    if key in cache:
        return cache[key]
    n = layout.n_vertices
    subset = key[1]
    D = np.full((n, n), np.inf)
    P = np.full((n, n), -1, dtype=np.int64)
    sources = range(n) if subset is None else sorted(subset)
    for s in sources:
        D[s], P[s] = shortest_path_tree(layout, s, allowed=subset)
    D.flags.writeable = False
    P.flags.writeable = False
    cache[key] = (D, P)
    return D, P


def tree_path(pred: Sequence[int], source: int, target: int) -> list[int]:
    """Vertices of the path source -> target (both included) in a shortest-path tree."""
    if source == target:
        return [source]
    out = [target]
    while out[-1] != source:
        p = int(pred[out[-1]])
        if p < 0:
            raise ValueError(f"no path from vertex {source} to {target}")
        out.append(p)
    return out[::-1]


def path_between(P: np.ndarray, s: int, v: int) -> list[int]:
    """Vertices of the shortest path s -> v (both included) from :func:`all_pairs`' P."""
    return tree_path(P[s], s, v)


# ---- placement, connectivity, walks --------------------------------------------------------
def farthest_points(layout: Layout, first: int, k: int) -> list[int]:
    """``k`` vertices far apart: ``first``, then repeatedly the vertex whose path cost to
    the nearest one chosen is largest (ties: lowest id)."""
    chosen = [first]
    nearest = np.asarray(dijkstra(layout, first), dtype=float)
    while len(chosen) < k:
        masked = nearest.copy()
        masked[chosen] = -1.0
        nxt = int(np.argmax(masked))
        chosen.append(nxt)
        nearest = np.minimum(nearest, dijkstra(layout, nxt))
    return chosen


def is_connected(adj: Sequence[Sequence[int]], members: set[int]) -> bool:
    """Whether ``members`` (not empty) induce a connected subgraph of the adjacency lists
    ``adj`` (as :func:`adjacency` gives them)."""
    if not members:
        return False
    first = next(iter(members))
    seen = {first}
    queue = deque([first])
    while queue:
        v = queue.popleft()
        for u in adj[v]:
            if u in members and u not in seen:
                seen.add(u)
                queue.append(u)
    return len(seen) == len(members)


def check_closed_walk(layout: Layout, walk: Sequence[int], what: str = "route") -> None:
    """ValueError (naming ``what``) unless ``walk`` is a closed walk of ``layout``: at least
    2 vertices, consecutive ones adjacent, the last adjacent to the first."""
    n = layout.n_vertices
    if len(walk) < 2:
        raise ValueError(f"{what}: a closed route needs at least 2 vertices, got {list(walk)}")
    cheap = cheapest_edges(layout)
    for i, v in enumerate(walk):
        if not 0 <= v < n:
            raise ValueError(f"{what}: vertex {v} out of range 0..{n - 1}")
        u = walk[(i + 1) % len(walk)]
        if u not in cheap[v]:
            raise ValueError(f"{what}: hop {v} -> {u} (position {i}) is not an edge")


def walk_length(layout: Layout, walk: Sequence[int]) -> int:
    """Cost (px) of the closed walk (cheapest edge for every hop, last -> first included)."""
    cheap = cheapest_edges(layout)
    total = 0
    for a, b in zip(walk, list(walk[1:]) + list(walk[:1]), strict=True):
        if b not in cheap[a]:
            raise ValueError(f"walk hop {a} -> {b} is not an edge")
        total += cheap[a][b]
    return total
