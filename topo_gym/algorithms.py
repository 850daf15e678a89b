"""Graph algorithms over a :class:`~topo_gym.layout.Layout`, as free functions.

One graph type (the Layout's slot tables; costs are pixel steps as listed on the
departing side) and one tie rule per algorithm, stated in its docstring:

- :func:`distinct_neighbours`, :func:`cheapest_edges`, :func:`adjacency`,
  :func:`slot_to`: a vertex's neighbours, parallel edges collapsed to the cheapest
  (lowest slot on a tie);
- :func:`shortest_path_tree`, :func:`dijkstra`, :func:`all_pairs` (cached),
  :func:`tree_path`, :func:`path_between`: Dijkstra; ties keep the first path found
  (heap order (cost, vertex id));
- :func:`compressed_rows`, :func:`distances_from`: the out-edges in flat (CSR) arrays,
  cached per layout, and the path costs from one vertex by a compiled Dijkstra;
- :func:`farthest_points`: farthest-point placement by path cost (ties: lowest id),
  compiled: each new point's search stops where it no longer comes nearer, so that a
  ``start="spread"`` reset is no O(V) Python work (benchmarks/env.py times it);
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
from typing import NamedTuple

import numpy as np
from numba import njit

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
    return distances_from(layout, source).tolist()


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


class CompressedRows(NamedTuple):
    """A layout's out-edges in flat arrays (CSR): vertex v's are ``indices[indptr[v]:
    indptr[v + 1]]`` at costs ``weights[...]`` (float64 pixel steps as listed on v's side),
    in slot order, parallel edges kept. ``buckets``: the bucket count of the bucket-queue
    Dijkstra (the largest cost + 1) when that queue suits the graph, else 0 (binary heap)."""

    indptr: np.ndarray
    indices: np.ndarray
    weights: np.ndarray
    buckets: int


#: the bucket queue is used when its worst-case scan (V x buckets, one bucket width per
#: vertex settled) is at most this many times the edges and vertices a search relaxes
BUCKET_SCAN_FACTOR = 4


def compressed_rows(layout: Layout) -> CompressedRows:
    """The layout's :class:`CompressedRows`, built once (vectorised) and cached; read-only."""
    cache = layout_cache(layout)
    if "csr" not in cache:
        mask = layout.mask
        indptr = np.zeros(layout.n_vertices + 1, dtype=np.int64)
        np.cumsum(mask.sum(axis=1), out=indptr[1:])
        indices = layout.neighbor_array[mask].astype(np.int64)
        weights = layout.weight_array[mask].astype(np.float64)
        n = layout.n_vertices
        # the compiled searches trust these: check once, here
        bad = np.flatnonzero((indices >= n) | (weights < 0))
        if bad.size:
            e = int(bad[0])
            v = int(np.searchsorted(indptr, e, side="right")) - 1
            raise ValueError(
                f"{layout.name}: vertex {v} lists neighbour {int(indices[e])} at cost "
                f"{weights[e]:g}; neighbours must be vertices 0..{n - 1} at costs >= 0 (fix the "
                "graph's neighbour tables)"
            )
        for a in (indptr, indices, weights):
            a.flags.writeable = False
        width = int(weights.max()) + 1 if weights.size else 1
        fits = n * width <= BUCKET_SCAN_FACTOR * (n + indices.size)
        cache["csr"] = CompressedRows(indptr, indices, weights, width if fits else 0)
    return cache["csr"]


def distances_from(layout: Layout, source: int, buckets: bool | None = None) -> np.ndarray:
    """(V,) float64 cost (px) of a shortest path from ``source`` to every vertex (inf if
    unreachable): the compiled Dijkstra over :func:`compressed_rows`. A fresh array.
    ``buckets`` forces the bucket queue (True) or the binary heap (False); both give the
    same costs (exact: sums of integers)."""
    _check_vertex(layout, source, "source")
    rows = _with_queue(compressed_rows(layout), buckets)
    dist = np.full(layout.n_vertices, np.inf)
    _lower_from(rows.indptr, rows.indices, rows.weights, rows.buckets, int(source), dist)
    return dist


def _with_queue(rows: CompressedRows, buckets: bool | None) -> CompressedRows:
    if buckets is None:
        return rows
    width = int(rows.weights.max()) + 1 if rows.weights.size else 1
    return rows._replace(buckets=width if buckets else 0)


def _check_vertex(layout: Layout, v, name: str) -> None:
    n = layout.n_vertices
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) or not 0 <= v < n:
        raise ValueError(f"{name}: expected a vertex id 0..{n - 1}, got {v!r}")


# The compiled searches (numba, cached on disk beside this file). Each lowers ``dist`` in
# place: it only enters vertices it brings strictly nearer than ``dist`` says, so that
# afterwards ``dist = min(dist, cost from source)``; with ``dist`` all inf that is the plain
# search. The pruning is exact when ``dist`` holds path costs from other sources (triangle
# inequality): a vertex not brought nearer brings none of its successors nearer.
@njit(cache=True)
def _lower_from(indptr, indices, weights, buckets, source, dist):  # pragma: no cover
    """Dijkstra from ``source``: the bucket queue if ``buckets`` else the binary heap."""
    if not dist[source] > 0.0:
        return  # already at cost 0 from another source: nothing comes nearer
    if buckets:
        _lower_buckets(indptr, indices, weights, buckets, source, dist)
    else:
        _lower_heap(indptr, indices, weights, source, dist)


@njit(cache=True)
def _lower_heap(indptr, indices, weights, source, dist):  # pragma: no cover - compiled
    """Binary heap of (cost, vertex) entries; an entry made stale by a cheaper one is
    skipped when popped (at most one entry per improvement: edges + 1)."""
    keys = np.empty(indices.shape[0] + 1, dtype=np.float64)
    vals = np.empty(indices.shape[0] + 1, dtype=np.int64)
    dist[source] = 0.0
    keys[0], vals[0] = 0.0, source
    size = 1
    while size > 0:
        d, v = keys[0], vals[0]
        size -= 1
        if size > 0:  # the last entry to the root, sifted down
            key, val = keys[size], vals[size]
            i = 0
            while True:
                c = 2 * i + 1
                if c >= size:
                    break
                if c + 1 < size and keys[c + 1] < keys[c]:
                    c += 1
                if keys[c] >= key:
                    break
                keys[i], vals[i] = keys[c], vals[c]
                i = c
            keys[i], vals[i] = key, val
        if d > dist[v]:
            continue  # stale: v was reached cheaper since
        for e in range(indptr[v], indptr[v + 1]):
            u = indices[e]
            nd = d + weights[e]
            if nd < dist[u]:
                dist[u] = nd
                i = size  # push, sifted up
                size += 1
                while i > 0:
                    p = (i - 1) // 2
                    if keys[p] <= nd:
                        break
                    keys[i], vals[i] = keys[p], vals[p]
                    i = p
                keys[i], vals[i] = nd, u


@njit(cache=True)
def _lower_buckets(indptr, indices, weights, buckets, source, dist):  # pragma: no cover
    """Dial's bucket queue for integer costs below ``buckets``: a circular array of
    doubly linked lists, bucket ``cost % buckets``; every queued cost lies in [now, now +
    buckets), so the scan to the next one passes fewer than ``buckets`` empty buckets."""
    n = dist.shape[0]
    head = np.full(buckets, -1, dtype=np.int64)
    nxt = np.empty(n, dtype=np.int64)
    prv = np.empty(n, dtype=np.int64)
    queued = np.zeros(n, dtype=np.bool_)
    dist[source] = 0.0
    head[0], nxt[source], prv[source], queued[source] = source, -1, -1, True
    count, now = 1, 0
    while count > 0:
        b = now % buckets
        v = head[b]
        if v < 0:
            now += 1
            continue
        head[b] = nxt[v]  # pop v: it is settled at cost ``now``
        if nxt[v] >= 0:
            prv[nxt[v]] = -1
        queued[v] = False
        count -= 1
        d = dist[v]
        for e in range(indptr[v], indptr[v + 1]):
            u = indices[e]
            nd = d + weights[e]
            if nd < dist[u]:
                if queued[u]:  # unlink u from its old bucket
                    p, q = prv[u], nxt[u]
                    if p >= 0:
                        nxt[p] = q
                    else:
                        head[int(dist[u]) % buckets] = q
                    if q >= 0:
                        prv[q] = p
                else:
                    queued[u] = True
                    count += 1
                dist[u] = nd
                bu = int(nd) % buckets
                nxt[u], prv[u] = head[bu], -1
                if head[bu] >= 0:
                    prv[head[bu]] = u
                head[bu] = u


@njit(cache=True)
def _farthest_points(indptr, indices, weights, buckets, first, k):  # pragma: no cover
    n = indptr.shape[0] - 1
    nearest = np.full(n, np.inf)
    taken = np.zeros(n, dtype=np.bool_)
    chosen = np.empty(k, dtype=np.int64)
    chosen[0] = first
    taken[first] = True
    for i in range(1, k):
        _lower_from(indptr, indices, weights, buckets, chosen[i - 1], nearest)
        best, best_v = -1.0, -1
        for v in range(n):  # the first maximum: ties go to the lowest id
            if not taken[v] and nearest[v] > best:
                best, best_v = nearest[v], v
        chosen[i] = best_v
        taken[best_v] = True
    return chosen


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
def farthest_points(layout: Layout, first: int, k: int, buckets: bool | None = None) -> list[int]:
    """``k`` vertices far apart: ``first``, then repeatedly the vertex whose path cost to
    the nearest one chosen is largest (ties: lowest id). Compiled, O(V + E log V), no
    Python loop over the vertices; ``buckets`` as in :func:`distances_from` (the choice
    is the same either way). ValueError unless 0 <= first < V and 1 <= k <= V."""
    n = layout.n_vertices
    _check_vertex(layout, first, "first")
    if isinstance(k, (bool, np.bool_)) or not isinstance(k, (int, np.integer)) or not 1 <= k <= n:
        raise ValueError(f"farthest_points: k must be an integer 1..{n} (the vertices), got {k!r}")
    rows = _with_queue(compressed_rows(layout), buckets)
    out = _farthest_points(
        rows.indptr, rows.indices, rows.weights, rows.buckets, int(first), int(k)
    )
    return out.tolist()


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
