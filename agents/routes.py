"""Route-following strategies: CGG (cyclic), MSP (partition + cycles) and TSP (one shared tour).

Every robot follows a fixed closed walk on the graph (a *route*: a cyclic list of
vertices, consecutive ones adjacent, last adjacent to first). None of them
communicates. They join their route *where they stand* (patrolling_sim's rule):
a robot whose start vertex is on its route starts from that vertex's position
on it (its first occurrence); otherwise it first goes by the shortest path to
the route vertex nearest to it (path cost; ties: earliest on the route), then
follows the route from there. Each hop takes the cheapest edge to the next
route vertex.

- :class:`Cyclic` (CGG): one closed route shared by all robots. ``route=
  "patrolling_sim"`` (default) builds it as the package does (see
  :func:`cyclic_route`): a randomised DFS with a fixed seed looks for a
  Hamiltonian path; if its ends are adjacent the route is that circuit,
  otherwise the path out and back. Without a Hamiltonian path (none exists,
  e.g. more than two dead ends, or none found within the search budget) the
  longest simple cycle found is used if it has at least N/2 vertices, else the
  longest simple path found; the uncovered vertices are added as depth-first
  detours (out and back) from the route, and a route that is not closed is
  appended with its reverse. ``route="tsp"`` uses the 2-opt/Or-opt tour of
  :mod:`agents.tsp` instead.
- :class:`MultilevelSubgraph` (MSP): the graph is cut into as many connected
  parts as robots (:func:`partition`); each robot cycles the TSP tour of its
  part (paths restricted to the part). Parts are assigned to robots so that
  the longest (then the total) approach is smallest. ``route_dir=`` reads
  patrolling_sim's precomputed route files ``<route_dir>/<name>_<team>_<id>``
  instead (robot i takes file i), validated by :func:`load_msp_route`.
- :class:`SharedTour` (TSP): one shared 2-opt/Or-opt tour of the shortest-path
  closure. ``join="stand"`` (default): every robot joins where it stands, so
  the robots' spacing along the tour is whatever the start positions give (the
  default ``start="spread"`` places them far apart, which spaces them roughly
  but not evenly). ``join="spaced"``: robot 0 joins where it stands; the
  others are given, in their cyclic order along the tour, the phases ``j *
  T / k`` behind it (T = tour time) and each joins at the tour position whose
  phase, corrected for its approach time, is nearest to its target - so once
  every robot is on the tour they are evenly spaced in time up to the
  granularity of the tour's vertices (no robot can wait on this graph).
"""

from __future__ import annotations

import itertools
import os
from collections import deque
from pathlib import Path

import numpy as np

from .base import Policy
from .tsp import Tour, _cache, all_pairs, cheapest_edges, path_between, tsp_tour, walk_length

ROUTE_KINDS = ("patrolling_sim", "tsp")
JOIN_MODES = ("stand", "spaced")


# ---- route checks ----------------------------------------------------------------------
def check_route(layout, route, what: str = "route") -> None:
    """Raise ValueError unless ``route`` is a closed walk of ``layout`` (cyclic, >= 2 vertices)."""
    n = layout.n_vertices
    if len(route) < 2:
        raise ValueError(f"{what}: a closed route needs at least 2 vertices, got {list(route)}")
    cheap = cheapest_edges(layout)
    for i, v in enumerate(route):
        if not 0 <= v < n:
            raise ValueError(f"{what}: vertex {v} out of range 0..{n - 1}")
        u = route[(i + 1) % len(route)]
        if u not in cheap[v]:
            raise ValueError(f"{what}: hop {v} -> {u} (position {i}) is not an edge")


def _adjacency(layout) -> list[list[int]]:
    return [sorted(d) for d in cheapest_edges(layout)]


# ---- CGG: patrolling_sim's cyclic route --------------------------------------------------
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
    cache = _cache(layout)
    key = ("cgg", int(seed), int(budget))
    if key in cache:
        return list(cache[key])
    adj = _adjacency(layout)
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
    check_route(layout, route, "CGG route")
    if set(route) != set(range(n)):  # pragma: no cover - construction guarantees it
        raise AssertionError("CGG route misses vertices")
    cache[key] = tuple(route)
    return route


# ---- MSP: partition and route files -----------------------------------------------------
def vertex_loads(layout) -> np.ndarray:
    """Half the cost of every edge at each of its ends (sums to the total edge cost)."""
    loads = np.zeros(layout.n_vertices)
    for e in layout.graph.edges:
        loads[e.u] += e.weight_px / 2.0
        loads[e.v] += e.weight_px / 2.0
    return loads


def _connected(adj, members: set[int]) -> bool:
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


def partition(layout, k: int, balance: str = "weight") -> list[list[int]]:
    """Cut the graph into ``k`` connected parts covering every vertex, balanced.

    Loads: ``balance="weight"`` (default) gives each vertex half the cost of its
    edges (so a part's load is about its edge cost), ``"count"`` one per vertex.
    Seeds are far apart (farthest-point by path cost, from a peripheral vertex:
    the one farthest from vertex 0). Parts grow one vertex at a time: the
    lightest part that can still grow takes its frontier vertex nearest (path
    cost) to its seed. A fix-up then moves boundary vertices from the heaviest
    part to a lighter neighbouring part while that lowers the pair's maximum
    and keeps the donor connected (each move lowers the sum of squared loads,
    so it stops). Deterministic; ties go to the lowest ids. Parts are sorted by
    their smallest vertex.
    """
    n = layout.n_vertices
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 1 <= k <= n:
        raise ValueError(f"partition: k must be an integer in 1..{n}, got {k!r}")
    if balance == "weight":
        load_v = vertex_loads(layout)
    elif balance == "count":
        load_v = np.ones(n)
    else:
        raise ValueError(f"partition: balance={balance!r}: expected 'weight' or 'count'")
    adj = _adjacency(layout)
    D, _ = all_pairs(layout)
    seeds = [int(np.argmax(D[0]))]
    nearest = D[seeds[0]].copy()
    while len(seeds) < k:
        masked = nearest.copy()
        masked[seeds] = -1.0
        s = int(np.argmax(masked))
        seeds.append(s)
        nearest = np.minimum(nearest, D[s])
    part = np.full(n, -1, dtype=np.int64)
    load = np.zeros(k)
    for i, s in enumerate(seeds):
        part[s] = i
        load[i] = load_v[s]
    remaining = n - k
    while remaining:
        for i in np.argsort(load, kind="stable"):
            frontier = {u for v in np.flatnonzero(part == i) for u in adj[v] if part[u] < 0}
            if frontier:
                u = min(frontier, key=lambda x, s=seeds[i]: (D[s, x], x))
                part[u] = i
                load[i] += load_v[u]
                remaining -= 1
                break
        else:  # pragma: no cover - a connected graph always has a frontier
            raise AssertionError("partition: no part can grow")
    members = [set(np.flatnonzero(part == i).tolist()) for i in range(k)]
    for _ in range(10 * n * k):
        p = int(np.argmax(load))
        best = None
        for u in sorted(members[p]) if len(members[p]) > 1 else []:
            donor_ok = None  # is the donor still connected without u? (computed once, lazily)
            for q in sorted({int(part[x]) for x in adj[u]} - {p}):
                new_max = max(load[p] - load_v[u], load[q] + load_v[u])
                if load[q] + load_v[u] >= load[p] - 1e-9 or (
                    best is not None and new_max >= best[0]
                ):
                    continue
                if donor_ok is None:
                    donor_ok = _connected(adj, members[p] - {u})
                if donor_ok:
                    best = (new_max, u, q)
        if best is None:
            break
        _, u, q = best
        members[p].discard(u)
        members[q].add(u)
        part[u] = q
        load[p] -= load_v[u]
        load[q] += load_v[u]
    parts = [sorted(m) for m in members]
    return sorted(parts, key=lambda m: m[0])


def part_route(layout, members, seed: int = 0) -> list[int]:
    """A closed route of one part: its TSP tour with paths inside the part.

    A one-vertex part steps out to its cheapest neighbour and back.
    """
    members = sorted(int(v) for v in members)
    if len(members) == 1:
        v = members[0]
        cheap = cheapest_edges(layout)[v]
        u = min(cheap, key=lambda x: (cheap[x], x))
        return [v, u]
    return list(tsp_tour(layout, members, seed=seed).walk)


def load_msp_route(path: str | os.PathLike, layout) -> list[int]:
    """Read and validate one of patrolling_sim's MSP route files.

    Format: whitespace-separated integers, the first the number of vertex ids
    that follow, then the route (it ends where it starts, or next to it).
    Refused with a ValueError naming the file and the problem: unreadable or
    non-integer tokens, a length header that does not match, fewer than 2
    ids, ids out of range, consecutive ids that are not neighbours, a route
    that does not return to its start. Returns the closed walk (cyclic, the
    repeated start dropped).
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"MSP route file {path}: no such file")
    try:
        text = path.read_text()
    except OSError as exc:
        raise ValueError(f"MSP route file {path}: cannot read ({exc.strerror or exc})") from None
    tokens = text.split()
    if not tokens:
        raise ValueError(f"MSP route file {path}: empty")
    try:
        numbers = [int(t) for t in tokens]
    except ValueError:
        bad = next(t for t in tokens if not t.lstrip("-").isdigit())
        raise ValueError(f"MSP route file {path}: '{bad}' is not an integer") from None
    header, ids = numbers[0], numbers[1:]
    if header != len(ids):
        raise ValueError(
            f"MSP route file {path}: length header says {header} vertices but {len(ids)} follow"
        )
    if len(ids) < 2:
        raise ValueError(f"MSP route file {path}: a route needs at least 2 vertices")
    n = layout.n_vertices
    out_of_range = [v for v in ids if not 0 <= v < n]
    if out_of_range:
        raise ValueError(
            f"MSP route file {path}: vertex {out_of_range[0]} out of range (the graph has "
            f"vertices 0..{n - 1}; {len(out_of_range)} ids out of range)"
        )
    cheap = cheapest_edges(layout)
    for i, (a, b) in enumerate(itertools.pairwise(ids)):
        if b not in cheap[a]:
            raise ValueError(
                f"MSP route file {path}: vertices {a} and {b} (positions {i + 1}, {i + 2}) "
                "are not neighbours in the graph"
            )
    route = ids[:-1] if ids[-1] == ids[0] else ids
    if len(route) < 2 or route[0] not in cheap[route[-1]]:
        raise ValueError(
            f"MSP route file {path}: the route does not return to its start vertex {ids[0]}"
        )
    return route


def msp_route_files(route_dir: str | os.PathLike, name: str, k: int) -> list[Path]:
    """``<route_dir>/<name>_<k>_<i>`` for i in 0..k-1 (ValueError if any is missing)."""
    route_dir = Path(route_dir)
    files = [route_dir / f"{name}_{k}_{i}" for i in range(k)]
    missing = [f for f in files if not f.is_file()]
    if missing:
        raise ValueError(
            f"MSP route file {missing[0]}: no such file (routes for a team of {k} are "
            f"{name}_{k}_0..{name}_{k}_{k - 1} in {route_dir})"
        )
    return files


# ---- the followers ---------------------------------------------------------------------
class _RouteFollower(Policy):
    """Follow a closed route per agent, joining it where the agent stands."""

    communicates = False

    def __init__(self, route_seed: int = 0, **params):
        super().__init__(**params)
        self.route_seed = int(route_seed)

    def build_routes(self, starts: list[int]) -> list[list[int]]:
        """One closed route per agent (may be the same list for every agent)."""
        raise NotImplementedError

    def reset(self, env, seed: int | None = None) -> None:
        super().reset(env, seed)
        self.dist, self.pred = all_pairs(self.layout)
        starts = [int(v) for v in self.sim.position]
        self.routes = self.build_routes(starts)
        self.index: list[int] = []
        self.approach: list[deque[int]] = []
        for a, s in enumerate(starts):
            i, path = self.join_point(a, s)
            self.index.append(i)
            self.approach.append(deque(path[1:]))

    def join_point(self, agent: int, v: int) -> tuple[int, list[int]]:
        """(route index to join at, shortest path from ``v`` to it) - where it stands."""
        route = self.routes[agent]
        if v in route:
            return route.index(v), [v]
        costs = self.dist[v, route]
        i = int(np.argmin(costs))  # ties: earliest on the route
        return i, path_between(self.pred, v, route[i])

    def act(self, obs: dict, info: dict) -> int:
        a, v = int(info["agent"]), int(info["vertex"])
        route, queue = self.routes[a], self.approach[a]
        if not queue and route[self.index[a]] != v:  # off the plan (not expected): rejoin
            self.index[a], path = self.join_point(a, v)
            queue.extend(path[1:])
        if queue:
            nxt = queue.popleft()
        else:
            self.index[a] = (self.index[a] + 1) % len(route)
            nxt = route[self.index[a]]
        return self.slot_to(v, nxt)


class Cyclic(_RouteFollower):
    """CGG: one closed route shared by every robot, each joining it where it stands.

    Parameters: ``route`` = ``"patrolling_sim"`` (default; :func:`cyclic_route`:
    randomised DFS for a Hamiltonian path with the fixed seed ``route_seed``,
    circuit or out-and-back, else long cycle/path + detours) or ``"tsp"`` (the
    2-opt/Or-opt tour of :func:`agents.tsp.tsp_tour`); ``route_seed`` (0);
    ``budget`` (DFS extensions, 50000).
    """

    name = "CGG"

    def __init__(
        self, route: str = "patrolling_sim", route_seed: int = 0, budget: int = 50_000, **params
    ):
        super().__init__(route_seed=route_seed, **params)
        if route not in ROUTE_KINDS:
            raise ValueError(f"CGG: route={route!r}: expected one of {', '.join(ROUTE_KINDS)}")
        self.route_kind = route
        self.budget = int(budget)

    def build_routes(self, starts):
        if self.route_kind == "tsp":
            shared = list(tsp_tour(self.layout, seed=self.route_seed).walk)
        else:
            shared = cyclic_route(self.layout, seed=self.route_seed, budget=self.budget)
        self.route = shared
        return [shared] * len(starts)


class MultilevelSubgraph(_RouteFollower):
    """MSP: one connected part per robot, each robot cycling a route of its part.

    Parameters: ``route_dir`` (None: partition with :func:`partition` and cycle
    each part's TSP tour; else read patrolling_sim's route files
    ``<route_dir>/<route_name>_<team>_<robot>``, validated by
    :func:`load_msp_route`), ``route_name`` (default: the directory's name, e.g.
    ``grid`` for ``MSP/grid``), ``balance`` ("weight" or "count"),
    ``route_seed`` (the tour solver's seed).
    """

    name = "MSP"

    def __init__(
        self,
        route_dir: str | os.PathLike | None = None,
        route_name: str | None = None,
        balance: str = "weight",
        route_seed: int = 0,
        **params,
    ):
        super().__init__(route_seed=route_seed, **params)
        if balance not in ("weight", "count"):
            raise ValueError(f"MSP: balance={balance!r}: expected 'weight' or 'count'")
        self.route_dir = None if route_dir is None else Path(route_dir)
        if self.route_dir is not None and not self.route_dir.is_dir():
            raise ValueError(f"MSP: route_dir {self.route_dir}: no such directory")
        self.route_name = route_name
        self.balance = balance
        self.parts: list[list[int]] = []

    def build_routes(self, starts):
        k = len(starts)
        if self.route_dir is not None:
            name = self.route_name or self.route_dir.name
            files = msp_route_files(self.route_dir, name, k)
            routes = [load_msp_route(f, self.layout) for f in files]
            self.parts = [sorted(set(r)) for r in routes]
            return routes
        self.parts = partition(self.layout, k, self.balance)
        routes = [part_route(self.layout, p, self.route_seed) for p in self.parts]
        # robots -> parts: smallest longest approach, then smallest total (exhaustive to 8)
        cost = np.array([[self.dist[s, r].min() for r in routes] for s in starts])
        if k <= 8:
            perms = np.array(list(itertools.permutations(range(k))), dtype=np.int64)
            c = cost[np.arange(k)[None, :], perms]
            key = np.lexsort((c.sum(axis=1), c.max(axis=1)))
            assign = perms[key[0]]
        else:  # greedy: robots in order take the nearest free part
            free, assign = set(range(k)), np.zeros(k, dtype=np.int64)
            for a in range(k):
                j = min(free, key=lambda p, a=a: (cost[a, p], p))
                assign[a] = j
                free.discard(j)
        self.assignment = [int(j) for j in assign]
        return [routes[j] for j in assign]


class SharedTour(_RouteFollower):
    """TSP: one shared 2-opt/Or-opt tour of the shortest-path closure.

    Parameters: ``join`` = ``"stand"`` (default: join where standing) or
    ``"spaced"`` (even phases in time, see the module docstring);
    ``route_seed`` (the solver's seed).
    """

    name = "TSP"

    def __init__(self, join: str = "stand", route_seed: int = 0, **params):
        super().__init__(route_seed=route_seed, **params)
        if join not in JOIN_MODES:
            raise ValueError(f"TSP: join={join!r}: expected one of {', '.join(JOIN_MODES)}")
        self.join = join

    def build_routes(self, starts):
        self.tour: Tour = tsp_tour(self.layout, seed=self.route_seed)
        shared = list(self.tour.walk)
        self.route = shared
        self._targets = None
        if self.join == "spaced" and len(starts) > 1:
            self._targets = self._spaced_targets(shared, starts)
        return [shared] * len(starts)

    def _spaced_targets(self, walk, starts):
        cheap = cheapest_edges(self.layout)
        hops = [cheap[a][b] for a, b in zip(walk, walk[1:] + walk[:1], strict=True)]
        arc = np.concatenate([[0.0], np.cumsum(hops)[:-1]])  # arc position of walk index i
        total = float(sum(hops))
        k = len(starts)
        # stand-phase of every agent (its nearest tour position), relative to agent 0's
        stand = []
        for s in starts:
            i = walk.index(s) if s in walk else int(np.argmin(self.dist[s, walk]))
            stand.append(arc[i] - self.dist[s, walk[i]])
        ref = stand[0]
        order = sorted(range(1, k), key=lambda a: ((ref - stand[a]) % total, a))
        targets = {0: (walk.index(starts[0]) if starts[0] in walk else None)}
        for rank, a in enumerate(order, start=1):
            want = (ref - rank * total / k) % total  # phase behind agent 0
            # joining index i at time dist(s, walk[i]) gives phase arc[i] - dist
            phase = (arc - self.dist[starts[a], walk]) % total
            err = np.abs((phase - want + total / 2) % total - total / 2)
            targets[a] = int(np.lexsort((self.dist[starts[a], walk], err))[0])
        return targets

    def join_point(self, agent, v):
        targets = getattr(self, "_targets", None)
        if targets is None or targets.get(agent) is None or self.sim.tick > 0:
            return super().join_point(agent, v)
        i = targets[agent]
        return i, path_between(self.pred, v, self.routes[agent][i])


def route_period_seconds(layout, route, speed: float = 1.0) -> float:
    """Time (s) to run once around a closed route at ``speed``."""
    return walk_length(layout, route) * layout.resolution / speed


__all__ = [
    "Cyclic",
    "MultilevelSubgraph",
    "SharedTour",
    "check_route",
    "cyclic_route",
    "load_msp_route",
    "msp_route_files",
    "part_route",
    "partition",
    "route_period_seconds",
    "vertex_loads",
]
