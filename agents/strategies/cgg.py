"""CGG's route as patrolling_sim builds it: a randomised DFS for a Hamiltonian path.

:func:`cyclic_route` (see :class:`agents.strategies.routes.Cyclic`): with a fixed
seed, a depth-first search in a seeded random neighbour order (Warnsdorff's rule)
looks for a Hamiltonian path; if its ends are adjacent the route is that circuit,
otherwise the path out and back. Without a Hamiltonian path (none exists, e.g.
more than two dead ends, or none found within the search budget) the longest simple
cycle found is used if it has at least N/2 vertices, else the longest simple path
found; the uncovered vertices are added as depth-first detours (out and back) from
the route, and a route that is not closed is appended with its reverse.
"""

from __future__ import annotations

import numpy as np

from topo_gym.algorithms import adjacency, check_closed_walk, layout_cache


def _dfs_search(adj, starts, rng, budget):
    """Randomised DFS for a Hamiltonian path; also the longest cycle and path seen.

    Neighbours are tried in a seeded random order, stably re-sorted by their
    number of unvisited neighbours (Warnsdorff's rule). Returns (hamiltonian
    path or None, best cycle, best path); stops at the first Hamiltonian path
    or after ``budget`` extensions over all starts, moving on to the next start
    after ``budget // 10`` (at least 1000) extensions from the current one.
    """
    n = len(adj)
    best_cycle: list[int] = []
    best_path: list[int] = []
    on_path = [False] * n
    free_deg = [len(a) for a in adj]
    steps = 0
    per_start = max(1000, budget // 10)

    def order(v):
        cand = [u for u in adj[v] if not on_path[u]]
        cand = [cand[i] for i in rng.permutation(len(cand))]
        return iter(sorted(cand, key=lambda u: free_deg[u]))

    def enter(v):
        on_path[v] = True
        for u in adj[v]:
            free_deg[u] -= 1

    def leave(v):
        on_path[v] = False
        for u in adj[v]:
            free_deg[u] += 1

    for s in starts:
        start_steps = steps
        path = [s]
        enter(s)
        stack = [order(s)]
        while stack:
            if len(path) > len(best_path):
                best_path = list(path)
            if len(path) >= 3 and len(path) > len(best_cycle) and path[0] in adj[path[-1]]:
                best_cycle = list(path)
            if len(path) == n:
                for v in path:
                    leave(v)
                return list(path), best_cycle, best_path
            nxt = next(stack[-1], None)
            if nxt is None:
                stack.pop()
                leave(path.pop())
                continue
            if on_path[nxt]:
                continue
            steps += 1
            if steps > budget or steps - start_steps > per_start:
                for v in path:
                    leave(v)
                if steps > budget:
                    return None, best_cycle, best_path
                break
            path.append(nxt)
            enter(nxt)
            stack.append(order(nxt))
    return None, best_cycle, best_path


def _out_and_back(path: list[int]) -> list[int]:
    """The closed walk along ``path`` and back (ends not repeated)."""
    return list(path) + list(path[-2:0:-1])


def _add_detours(adj, base: list[int]) -> list[int]:
    """``base`` with a depth-first excursion (out and back) into every uncovered vertex."""
    covered = set(base)
    out: list[int] = []

    def excursion(v: int) -> None:
        stack = [(v, iter(adj[v]))]
        while stack:
            x, it = stack[-1]
            u = next(it, None)
            if u is None:
                stack.pop()
                if stack:
                    out.append(stack[-1][0])  # step back to the parent
                continue
            if u in covered:
                continue
            covered.add(u)
            out.append(u)
            stack.append((u, iter(adj[u])))

    for b in base:
        out.append(b)
        excursion(b)
    return out


def cyclic_route(layout, seed: int = 0, budget: int = 50_000) -> list[int]:
    """patrolling_sim's CGG route (see the module docstring); deterministic for ``seed``.

    Returns a closed walk (cyclic list) that visits every vertex. Cached per layout.
    """
    cache = layout_cache(layout)
    key = ("cgg", int(seed), int(budget))
    if key in cache:
        return list(cache[key])
    adj = adjacency(layout)
    n = len(adj)
    rng = np.random.default_rng(seed)
    dead_ends = [v for v in range(n) if len(adj[v]) == 1]
    if len(dead_ends) > 2:
        # no Hamiltonian path can exist; still search for a long cycle / path
        starts = [int(v) for v in rng.permutation(n)]
    elif dead_ends:
        starts = dead_ends  # a Hamiltonian path must end at a dead end
    else:
        starts = [int(v) for v in rng.permutation(n)]
    ham, cycle, longest = _dfs_search(adj, starts, rng, budget)
    if ham is not None:
        route = ham if (ham[0] in adj[ham[-1]] and n > 2) else _out_and_back(ham)
    elif len(cycle) >= n / 2:
        route = _add_detours(adj, cycle)
    else:
        route = _out_and_back(_add_detours(adj, longest))
    check_closed_walk(layout, route, "CGG route")
    if set(route) != set(range(n)):  # pragma: no cover - construction guarantees it
        raise AssertionError("CGG route misses vertices")
    cache[key] = tuple(route)
    return route
