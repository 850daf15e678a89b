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
  :func:`agents.strategies.cgg.cyclic_route`): a randomised DFS with a fixed seed looks for a
  Hamiltonian path; if its ends are adjacent the route is that circuit,
  otherwise the path out and back. Without a Hamiltonian path (none exists,
  e.g. more than two dead ends, or none found within the search budget) the
  longest simple cycle found is used if it has at least N/2 vertices, else the
  longest simple path found; the uncovered vertices are added as depth-first
  detours (out and back) from the route, and a route that is not closed is
  appended with its reverse. ``route="tsp"`` uses the 2-opt/Or-opt tour of
  :mod:`agents.strategies.tsp` instead.
- :class:`MultilevelSubgraph` (MSP): the graph is cut into as many connected
  parts as robots (:func:`agents.strategies.msp.partition`); each robot cycles the TSP tour of its
  part (paths restricted to the part). Parts are assigned to robots so that
  the longest (then the total) approach is smallest. ``route_dir=`` reads
  patrolling_sim's precomputed route files ``<route_dir>/<name>_<team>_<id>``
  instead (robot i takes file i), validated by
  :func:`agents.strategies.msp.load_msp_route`.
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

from topo_gym.algorithms import all_pairs, cheapest_edges, path_between

from .base import Policy
from .cgg import cyclic_route
from .msp import load_msp_route, msp_route_files, part_route, partition
from .tsp import Tour, tsp_tour

ROUTE_KINDS = ("patrolling_sim", "tsp")
JOIN_MODES = ("stand", "spaced")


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
    2-opt/Or-opt tour of :func:`agents.strategies.tsp.tsp_tour`); ``route_seed`` (0);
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


__all__ = [
    "Cyclic",
    "MultilevelSubgraph",
    "SharedTour",
]
