"""Closed tours on the shortest-path closure of a patrol graph.

- :func:`solve_tour` - a closed tour through every row of a distance matrix:
  nearest-neighbour starts, then 2-opt and Or-opt (segments of 1-3 vertices,
  both orientations) until neither improves, then a few seeded double-bridge
  kicks (iterated local search) keeping the best local optimum. Deterministic
  for a given ``seed``. The solver works on the symmetrised matrix
  ``(D + D.T) / 2`` (patrolling_sim's graphs are symmetric but for one listing
  oddity); lengths reported by :func:`tsp_tour` are the directed ones of the
  expanded walk.
- :func:`tsp_tour` - the tour of a layout (or of a connected vertex subset) as
  a vertex order and as the expanded closed walk on the graph: each
  consecutive pair replaced by its shortest path (the closure and the paths are
  :func:`topo_gym.algorithms.all_pairs`').
- :func:`optimal_tour_length` - exact optimum by Held-Karp dynamic programming
  (at most :data:`HELD_KARP_MAX` vertices).

Tours are cached per layout object (:func:`topo_gym.algorithms.layout_cache`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from topo_gym.algorithms import all_pairs, layout_cache, path_between, walk_length

HELD_KARP_MAX = 13
_EPS = 1e-9


def expand_tour(order: Sequence[int], P: np.ndarray) -> list[int]:
    """The closed walk of ``order``: each consecutive pair (cyclically) by its shortest path.

    The walk is cyclic: its last vertex is adjacent to its first, which is not repeated.
    """
    order = [int(v) for v in order]
    if len(order) == 1:
        return order
    walk: list[int] = []
    for a, b in zip(order, order[1:] + order[:1], strict=True):
        walk += path_between(P, a, b)[:-1]
    return walk


# ---- tour heuristics ------------------------------------------------------------------
def tour_cost(tour: Sequence[int], dist: np.ndarray) -> float:
    t = np.asarray(tour, dtype=np.int64)
    if len(t) < 2:
        return 0.0
    return float(dist[t, np.roll(t, -1)].sum())


def _nearest_neighbour(S: np.ndarray, start: int) -> np.ndarray:
    n = len(S)
    seen = np.zeros(n, dtype=bool)
    tour = [start]
    seen[start] = True
    for _ in range(n - 1):
        row = np.where(seen, np.inf, S[tour[-1]])
        nxt = int(np.argmin(row))  # ties: lowest index
        tour.append(nxt)
        seen[nxt] = True
    return np.array(tour, dtype=np.int64)


def _two_opt(t: np.ndarray, S: np.ndarray) -> bool:
    """Best-per-position 2-opt moves until none improves; True if the tour changed."""
    n = len(t)
    changed = False
    improved = True
    while improved:
        improved = False
        for i in range(n - 2):
            a, b = t[i], t[i + 1]
            j = np.arange(i + 2, n if i > 0 else n - 1)
            if len(j) == 0:
                continue
            c, d = t[j], t[(j + 1) % n]
            delta = S[a, c] + S[b, d] - S[a, b] - S[c, d]
            k = int(np.argmin(delta))
            if delta[k] < -_EPS:
                jj = int(j[k])
                t[i + 1 : jj + 1] = t[i + 1 : jj + 1][::-1].copy()
                improved = changed = True
    return changed


def _or_opt(t: np.ndarray, S: np.ndarray) -> bool:
    """Move one segment of 1-3 vertices elsewhere (either orientation); True if improved."""
    n = len(t)
    for seg in (1, 2, 3):
        if n < seg + 3:
            break
        for i in range(n):
            r = np.roll(t, -i)  # segment at r[1 : 1 + seg], p = r[0], q = r[seg + 1]
            s0, s1 = r[1], r[seg]
            p, q = r[0], r[seg + 1]
            rest = np.concatenate([r[:1], r[seg + 1 :]])  # p, q, ...
            gain = S[p, s0] + S[s1, q] - S[p, q]
            x, y = rest, np.roll(rest, -1)  # insert between x[m] and y[m], m >= 1
            x, y = x[1:], y[1:]
            fwd = S[x, s0] + S[s1, y] - S[x, y]
            rev = S[x, s1] + S[s0, y] - S[x, y]
            m_f, m_r = int(np.argmin(fwd)), int(np.argmin(rev))
            best, m, flip = (
                (fwd[m_f], m_f, False) if fwd[m_f] <= rev[m_r] else (rev[m_r], m_r, True)
            )
            if best - gain < -_EPS:
                segment = r[1 : 1 + seg][::-1] if flip else r[1 : 1 + seg]
                m += 1  # index into rest
                t[:] = np.concatenate([rest[: m + 1], segment, rest[m + 1 :]])
                return True
    return False


def _local_search(t: np.ndarray, S: np.ndarray) -> np.ndarray:
    while True:
        _two_opt(t, S)
        if not _or_opt(t, S):
            return t


def _double_bridge(t: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    n = len(t)
    a, b, c = sorted(rng.choice(np.arange(1, n), size=3, replace=False))
    return np.concatenate([t[:a], t[c:], t[b:c], t[a:b]])


def solve_tour(
    dist: np.ndarray, seed: int = 0, restarts: int | None = None, kicks: int | None = None
) -> list[int]:
    """A short closed tour through every index of the square matrix ``dist``.

    ``restarts`` nearest-neighbour starts (default min(n, 8); vertex 0 first,
    the others seeded), each improved by 2-opt + Or-opt to a local optimum;
    then ``kicks`` double-bridge perturbations of the best (default 30, or 0
    for n < 8) each re-optimised and kept if strictly shorter. The returned
    tour is rotated to start at index 0.
    """
    D = np.asarray(dist, dtype=float)
    n = len(D)
    if D.shape != (n, n):
        raise ValueError(f"distance matrix must be square, got shape {D.shape}")
    if n == 0:
        return []
    if not np.isfinite(D).all():
        raise ValueError("distance matrix has unreachable pairs (inf): the graph is disconnected")
    if n <= 3:
        return list(range(n))
    S = (D + D.T) / 2.0
    rng = np.random.default_rng(seed)
    restarts = min(n, 8) if restarts is None else max(1, int(restarts))
    kicks = (30 if n >= 8 else 0) if kicks is None else int(kicks)
    starts = [0] + [int(v) for v in rng.permutation(np.arange(1, n))[: restarts - 1]]
    best, best_cost = None, np.inf
    for s in starts:
        t = _local_search(_nearest_neighbour(S, s), S)
        c = tour_cost(t, S)
        if c < best_cost - _EPS:
            best, best_cost = t.copy(), c
    if n >= 8:
        for _ in range(kicks):
            t = _local_search(_double_bridge(best, rng), S)
            c = tour_cost(t, S)
            if c < best_cost - _EPS:
                best, best_cost = t.copy(), c
    k = int(np.flatnonzero(best == 0)[0])
    tour = np.roll(best, -k)
    # of the two orientations keep the cheaper under the directed costs
    back = np.concatenate([tour[:1], tour[1:][::-1]])
    if tour_cost(back, D) < tour_cost(tour, D) - _EPS:
        tour = back
    return [int(v) for v in tour]


# ---- exact optimum ---------------------------------------------------------------------
def optimal_tour_length(dist: np.ndarray) -> float:
    """Length of an optimal closed tour through every index of ``dist`` (Held-Karp DP).

    Works for asymmetric matrices. At most :data:`HELD_KARP_MAX` vertices
    (2^(n-1) x (n-1) states); raises ValueError beyond.
    """
    D = np.asarray(dist, dtype=float)
    n = len(D)
    if D.shape != (n, n):
        raise ValueError(f"distance matrix must be square, got shape {D.shape}")
    if n > HELD_KARP_MAX:
        raise ValueError(f"Held-Karp is limited to {HELD_KARP_MAX} vertices, got {n}")
    if n <= 1:
        return 0.0
    if n == 2:
        return float(D[0, 1] + D[1, 0])
    m = n - 1  # vertices 1..n-1 -> bits 0..m-1; the tour starts and ends at vertex 0
    full = 1 << m
    dp = np.full((full, m), np.inf)
    for j in range(m):
        dp[1 << j, j] = D[0, j + 1]
    inner = D[1:, 1:]  # inner[k, j] = D[k+1, j+1]
    for mask in range(1, full):
        if mask & (mask - 1) == 0:
            continue  # singletons are initialised
        js = [j for j in range(m) if mask >> j & 1]
        prev = dp[[mask ^ (1 << j) for j in js]]  # (len(js), m), row r = mask without js[r]
        dp[mask, js] = (prev + inner[:, js].T).min(axis=1)
    return float((dp[full - 1] + D[1:, 0]).min())


# ---- tours of a layout -----------------------------------------------------------------
@dataclass(frozen=True)
class Tour:
    """A closed tour: ``order`` (each vertex once), ``walk`` (the closed walk on the graph,
    cyclic, first vertex not repeated at the end) and its cost ``length_px``."""

    order: tuple[int, ...]
    walk: tuple[int, ...]
    length_px: int


def tsp_tour(layout, vertices: Iterable[int] | None = None, seed: int = 0) -> Tour:
    """A 2-opt/Or-opt tour of the layout's shortest-path closure (or of ``vertices``).

    With ``vertices`` the closure is that of the subgraph induced by them (paths
    stay inside; the subset must be connected). Cached per (layout, subset, seed).
    A single vertex yields a one-vertex walk (callers must step out and back).
    """
    subset = None if vertices is None else sorted({int(v) for v in vertices})
    key = ("tour", None if subset is None else tuple(subset), int(seed))
    cache = layout_cache(layout)
    if key in cache:
        return cache[key]
    D, P = all_pairs(layout, subset)
    ids = list(range(layout.n_vertices)) if subset is None else subset
    sub = D[np.ix_(ids, ids)]
    if not np.isfinite(sub).all():
        raise ValueError("tsp_tour: the vertex subset is not connected by paths inside it")
    order = [ids[i] for i in solve_tour(sub, seed=seed)]
    walk = expand_tour(order, P)
    length = walk_length(layout, walk) if len(walk) > 1 else 0
    tour = Tour(tuple(order), tuple(walk), int(length))
    cache[key] = tour
    return tour
