"""Lower bounds on the worst idleness (WI) any patrol can achieve on a graph.

All costs are pixel steps (``slot_weight``); a cost of c px takes
``c * resolution / speed`` seconds. Idleness is 0 everywhere at t = 0 and a
vertex's idleness never exceeds WI, so after every vertex has been visited
once, every time window of length WI contains a visit of every vertex.

**One agent** (Chevaleyre 2004): take a time t after every vertex has been
visited; let y be the vertex whose first visit after t comes last, at time s
(so the agent visits every vertex in [t, s]), and r < t the visit of y before
that. Between r and s the agent walks a closed walk from y to y through every
vertex, and s - r is one of y's inter-visit gaps, so s - r <= WI. Hence
WI >= the optimal closed tour through every vertex, i.e. the optimal TSP tour
of the shortest-path closure, divided by the speed. :func:`single_agent_bound`
gives it exactly (Held-Karp) for at most 13 vertices; beyond, a *certified*
lower bound: the Held-Karp 1-tree bound max over a few subgradient steps of
``min-1-tree(c_ij + pi_i + pi_j) - 2 sum(pi)`` (every value of pi gives a
valid bound: a tour is a 1-tree and the pi terms add exactly 2 sum(pi) to any
tour), which is also >= the MST of the closure. The closure's costs are
symmetrised by ``min(D[u, v], D[v, u])``, which can only lower a tour.

**k agents**: in any window of length WI the k walks, each at most
``WI * speed`` long, together visit every vertex; the edges they traverse form
a subgraph with at most k components spanning every vertex, so its cost is at
least the minimum spanning forest with k trees (the MST minus its k - 1
heaviest edges; edge cost = the cheaper of the two listed sides). Hence
WI >= MSF_k / (k * speed) (:func:`team_bound`). For k = 1 this is the MST,
weaker than the tour bound; :func:`lower_bound` takes the max of both then.

Both arguments need the run to be long enough: the evaluation compares a
bound with a measured WI only when horizon - warmup >= 2 x the bound (a run
shorter than the bound cannot show a gap that long).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from agents.strategies.tsp import HELD_KARP_MAX, optimal_tour_length, tsp_tour
from topo_gym.algorithms import all_pairs

_SAFETY = 1e-9  # relative slack subtracted from floating-point (subgradient) bounds


class Bound(NamedTuple):
    """A WI lower bound: ``seconds``, its ``kind`` and whether it is the exact optimum."""

    seconds: float
    kind: str
    exact: bool


def _layout(obj):
    """Accept a Layout, an env (wrapped or not) or anything with ``.layout``."""
    inner = getattr(obj, "unwrapped", obj)
    return getattr(inner, "layout", inner)


def _scale(layout, speed: float) -> float:
    if not speed > 0:
        raise ValueError(f"speed must be > 0 m/s, got {speed!r}")
    return float(layout.resolution) / float(speed)


def _sym_closure(layout) -> np.ndarray:
    D, _ = all_pairs(layout)
    D = np.asarray(D, dtype=float)
    return np.minimum(D, D.T)


def _mst(C: np.ndarray) -> tuple[float, list[float]]:
    """Prim's MST of a dense symmetric matrix: (weight, edge weights)."""
    n = len(C)
    if n <= 1:
        return 0.0, []
    in_tree = np.zeros(n, dtype=bool)
    in_tree[0] = True
    best = C[0].astype(float).copy()
    edges = []
    for _ in range(n - 1):
        cand = np.where(in_tree, np.inf, best)
        v = int(np.argmin(cand))
        edges.append(float(cand[v]))
        in_tree[v] = True
        best = np.minimum(best, C[v])
    return float(sum(edges)), edges


def _one_tree(C: np.ndarray) -> tuple[float, np.ndarray]:
    """Min 1-tree (MST on vertices 1.. plus the two cheapest edges at vertex 0): weight, degrees."""
    n = len(C)
    sub = C[1:, 1:]
    m = n - 1
    in_tree = np.zeros(m, dtype=bool)
    in_tree[0] = True
    best = sub[0].copy()
    parent = np.zeros(m, dtype=np.int64)
    deg = np.zeros(n)
    total = 0.0
    for _ in range(m - 1):
        cand = np.where(in_tree, np.inf, best)
        v = int(np.argmin(cand))
        total += cand[v]
        deg[v + 1] += 1
        deg[parent[v] + 1] += 1
        in_tree[v] = True
        closer = sub[v] < best
        best = np.where(closer, sub[v], best)
        parent = np.where(closer, v, parent)
    two = np.argsort(C[0, 1:], kind="stable")[:2] + 1
    total += C[0, two].sum()
    deg[0] += 2
    deg[two] += 1
    return float(total), deg


def held_karp_one_tree_bound(
    C: np.ndarray, upper: float | None = None, iterations: int = 100
) -> float:
    """Max over subgradient steps of the Lagrangian 1-tree bound (a valid TSP lower bound).

    Polyak steps ``t * (upper - L(pi)) / |g|^2`` towards ``upper`` (a known tour
    length; default twice the MST), t halved after 10 steps without progress.
    Every pi gives a valid bound, so the step rule only affects tightness.
    """
    C = np.asarray(C, dtype=float)
    n = len(C)
    if n < 3:
        return float(2 * C[0, 1]) if n == 2 else 0.0
    mst, _ = _mst(C)
    upper = 2.0 * mst if upper is None else float(upper)
    pi = np.zeros(n)
    best, stale, t = -np.inf, 0, 2.0
    for _ in range(iterations):
        w, deg = _one_tree(C + pi[:, None] + pi[None, :])
        value = w - 2.0 * pi.sum()
        if value > best + 1e-9:
            best, stale = value, 0
        else:
            stale += 1
            if stale >= 10:
                t, stale = t / 2.0, 0
        g = deg - 2.0
        norm = float(g @ g)
        if norm == 0:
            break  # the 1-tree is a tour: optimal
        pi = pi + t * max(upper - value, 1e-6 * upper) / norm * g
    return float(best)


def single_agent_bound(layout, speed: float = 1.0) -> tuple[float, bool]:
    """(seconds, exact): one agent's WI >= optimal closed tour time (module docstring).

    Exact (Held-Karp on the directed closure) for at most 13 vertices; otherwise
    the certified max of the closure's MST and the Held-Karp 1-tree bound.
    """
    layout = _layout(layout)
    scale = _scale(layout, speed)
    n = layout.n_vertices
    if n <= HELD_KARP_MAX:
        D, _ = all_pairs(layout)
        return optimal_tour_length(np.asarray(D, dtype=float)) * scale, True
    C = _sym_closure(layout)
    mst, _ = _mst(C)
    hk = held_karp_one_tree_bound(C, upper=tsp_tour(layout).length_px)
    px = max(mst, hk * (1.0 - _SAFETY))
    return px * scale, False


def spanning_forest_weight(layout, k: int) -> float:
    """Cost (px) of the minimum spanning forest with ``k`` trees of the graph."""
    layout = _layout(layout)
    n = layout.n_vertices
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"team size must be an integer >= 1, got {k!r}")
    if k >= n:
        return 0.0
    C = np.full((n, n), np.inf)
    for v, (nbrs, weights) in enumerate(zip(layout.slot_neighbor, layout.slot_weight, strict=True)):
        for u, w in zip(nbrs, weights, strict=True):
            if u >= 0:
                C[v, u] = min(C[v, u], w)
    C = np.minimum(C, C.T)
    total, edges = _mst(C)
    if not np.isfinite(total):
        raise ValueError("spanning forest: the graph is disconnected")
    return float(total - sum(sorted(edges)[n - k :]))


def team_bound(layout, k: int, speed: float = 1.0) -> float:
    """Seconds: k agents' WI >= MSF_k / (k * speed) (module docstring)."""
    layout = _layout(layout)
    return spanning_forest_weight(layout, k) * _scale(layout, speed) / k


def bound_info(layout, k: int, speed: float = 1.0) -> Bound:
    """The best bound this module knows for ``k`` agents, with its kind."""
    layout = _layout(layout)
    team = team_bound(layout, k, speed)
    if k == 1:
        tour, exact = single_agent_bound(layout, speed)
        if tour >= team:
            return Bound(tour, "tour (Held-Karp)" if exact else "tour lower bound (1-tree)", exact)
        return Bound(team, "MST", False)  # pragma: no cover - the tour bound is >= the MST
    return Bound(team, f"spanning forest ({k} trees)", False)


def lower_bound(layout, k: int, speed: float = 1.0) -> float:
    """Seconds: a lower bound on the WI of any ``k``-agent patrol (max of both for k = 1)."""
    return bound_info(layout, k, speed).seconds


__all__ = [
    "Bound",
    "bound_info",
    "held_karp_one_tree_bound",
    "lower_bound",
    "single_agent_bound",
    "spanning_forest_weight",
    "team_bound",
]
