"""patrolling_sim's non-communicating strategies: RAND, CR, HCR and HPCC.

The rules are patrolling_sim's (``algorithms.cpp``), stated in ``docs/agents.md``
("Strategies"). None of these robots communicates: each one scores idleness from its *own* last-visit table
(``sim.own_last_visit[agent]``; a vertex another agent just visited still looks idle).
Edge costs are the raw pixel weights of the layout (``slot_weight``), never metres.
Idleness is compared in ticks; every rule here is invariant to the tick -> seconds
scale (idleness only enters through ratios ``idl / max_idl``).

Decided corner cases (the source leaves them open or they do not arise there):

- *Start state*: at t = 0 every vertex has idleness 0 and ``max_idl`` is 0, so every
  ``idl / max_idl`` term is taken as 0 (as the source does). CR then ties all
  neighbours, HCR prefers the cheapest edge, HPCC the nearest vertex.
- *Neighbours, not edges*: the candidates are the *distinct* neighbour vertices; a
  parallel edge (multi-edge) collapses to its cheapest copy, which is also the edge
  taken (see :func:`topo_gym.algorithms.distinct_neighbours`). In the source a duplicated
  neighbour would count twice in RAND's draw and in a CR tie; here each vertex once.
- *One neighbour*: RAND, CR and HCR return it without drawing from the rng (so a dead
  end does not shift the random stream).
- *Ties*: broken uniformly at random with the policy's seeded generator
  (:func:`agents.strategies.base.pick_best`, tolerance 1e-12 on the scores); same seed -> same
  choices.
- *HCR*: ``max_cost`` and ``max_idl`` are over the current vertex's neighbours; the
  idleness term is 0 when ``max_idl`` is 0. ``max_cost`` is >= 1 (weights are >= 1), so
  the distance term is never 0/0.
- *HPCC*: ``d`` = Dijkstra cost (pixel steps) from the current vertex; ``max_d`` and
  ``max_idl`` are over *all* vertices (the current one included, as in the source), the
  current vertex scores 0 and is never a goal. ``min_cost``/``max_cost`` are over all
  edges of the graph; the ``(cost - min_cost)/(max_cost - min_cost)`` term is 0 when all
  costs are equal (grid: every cost 76), the idleness term is 0 when ``max_idl`` is 0.
  Goal ties: seeded random. *Fallback*: when every other vertex scores the same (e.g. a
  triangle of equal edges at t = 0, or a graph of two vertices), no vertex is a better
  goal than another; the robot then takes the best *neighbour* by HCR's score (cheapest
  edge / most idle, own table; ties seeded random) as a one-hop route.
- *HPCC route*: the Dijkstra path on the re-weighted arcs
  ``w(i->j) = (max_idl - idl[j])/max_idl + (cost - min_cost)/(max_cost - min_cost)``,
  computed once with the idleness known at the decision; weights may be 0 (the most
  idle vertex behind the cheapest edge), which Dijkstra handles. Equal-cost routes are
  resolved deterministically (heap order: lower cost, then lower vertex id, first
  settled). The robot follows the *whole* route, one hop per decision, and chooses
  again only at the goal (state per agent, cleared by ``reset``). Its own table is
  refreshed at every vertex on the way by the simulator.
"""

from __future__ import annotations

import numpy as np

from topo_gym.algorithms import all_pairs, distinct_neighbours, shortest_path_tree, tree_path

from .base import Policy, pick_best


class _Reactive(Policy):
    """Common plumbing: own-table idleness in ticks and the neighbour table."""

    communicates = False

    def reset(self, env, seed: int | None = None) -> None:
        super().reset(env, seed)
        self.neighbours = distinct_neighbours(self.layout)

    def _idleness_ticks(self, agent: int, vertices) -> np.ndarray:
        table = self.sim.last_visit if self.communicates else self.sim.own_last_visit[agent]
        t = self.sim.tick
        return np.array([t - table[v] for v in vertices], dtype=float)

    def choose(self, agent: int, vertex: int) -> int:
        """The neighbour vertex chosen at ``vertex`` (the rule of the subclass)."""
        raise NotImplementedError

    def act(self, obs: dict, info: dict) -> int:
        v = int(info["vertex"])
        u = self.choose(int(info["agent"]), v)
        return self.slot_to(v, u)


class Random(_Reactive):
    """RAND: a uniformly random neighbour (seeded)."""

    name = "RAND"

    def choose(self, agent: int, vertex: int) -> int:
        nbrs = self.neighbours[vertex]
        if len(nbrs) == 1:
            return nbrs[0][0]
        return nbrs[int(self.rng.integers(len(nbrs)))][0]


class ConscientiousReactive(_Reactive):
    """CR: the neighbour with the highest idleness in the agent's own table."""

    name = "CR"

    def choose(self, agent: int, vertex: int) -> int:
        nbrs = self.neighbours[vertex]
        if len(nbrs) == 1:
            return nbrs[0][0]
        cand = [u for u, _, _ in nbrs]
        return pick_best(self.rng, cand, self._idleness_ticks(agent, cand))


def hcr_scores(costs: np.ndarray, idl: np.ndarray) -> np.ndarray:
    """HCR's ``(max_cost - cost)/max_cost + idl/max_idl`` (idleness term 0 if max_idl is 0)."""
    costs = np.asarray(costs, dtype=float)
    idl = np.asarray(idl, dtype=float)
    max_cost = costs.max()
    max_idl = idl.max()
    dist_term = (max_cost - costs) / max_cost
    idl_term = idl / max_idl if max_idl > 0 else np.zeros_like(idl)
    return dist_term + idl_term


class HeuristicConscientiousReactive(_Reactive):
    """HCR: trade edge cost against own idleness over the current neighbours."""

    name = "HCR"

    def scores(self, agent: int, vertex: int) -> dict[int, float]:
        """Neighbour -> HCR score at ``vertex`` for ``agent`` (own table)."""
        nbrs = self.neighbours[vertex]
        cand = [u for u, _, _ in nbrs]
        s = hcr_scores([w for _, _, w in nbrs], self._idleness_ticks(agent, cand))
        return dict(zip(cand, map(float, s), strict=True))

    def choose(self, agent: int, vertex: int) -> int:
        nbrs = self.neighbours[vertex]
        if len(nbrs) == 1:
            return nbrs[0][0]
        s = self.scores(agent, vertex)
        return pick_best(self.rng, list(s), np.array(list(s.values())))


class HeuristicPathfinderCognitive(_Reactive):
    """HPCC: goal = best vertex of the whole graph; route through idle vertices; follow it."""

    name = "HPCC"

    def reset(self, env, seed: int | None = None) -> None:
        super().reset(env, seed)
        lay = self.layout
        self.dist, _ = all_pairs(lay)  # shortest costs, cached per layout
        weights = lay.weight_array[lay.mask]
        self.min_cost, self.max_cost = float(weights.min()), float(weights.max())
        #: remaining vertices of each agent's route (next hop first)
        self.routes: list[list[int]] = [[] for _ in range(self.sim.n_agents)]
        #: each agent's last goal, for inspection
        self.goals: list[int | None] = [None] * self.sim.n_agents

    def scores(self, agent: int, vertex: int) -> np.ndarray:
        """Per vertex ``(max_d - d)/max_d + idl/max_idl`` (own table); current vertex 0."""
        d = self.dist[vertex]
        idl = self.sim.own_idleness_all(agent).astype(float)
        max_d = d.max()
        max_idl = idl.max()
        s = (max_d - d) / max_d
        if max_idl > 0:
            s = s + idl / max_idl
        s[vertex] = 0.0
        return s

    def arc_costs(self, agent: int) -> np.ndarray:
        """Re-weighted cost ``w(i->j)`` of every slot, (N, 8), inf where no edge (own idleness now)."""
        lay = self.layout
        idl = self.sim.own_idleness_all(agent).astype(float)
        max_idl = idl.max()
        nb = lay.neighbor_array
        safe = np.where(lay.mask, nb, 0)
        a = (max_idl - idl[safe]) / max_idl if max_idl > 0 else np.zeros(nb.shape)
        span = self.max_cost - self.min_cost
        b = (lay.weight_array - self.min_cost) / span if span > 0 else np.zeros(nb.shape)
        return np.where(lay.mask, a + b, np.inf)

    def plan(self, agent: int, vertex: int) -> list[int]:
        """A new route from ``vertex`` (goal last, ``vertex`` excluded); sets ``goals``."""
        s = self.scores(agent, vertex)
        others = [v for v in range(self.layout.n_vertices) if v != vertex]
        other_s = s[others]
        if np.allclose(other_s, other_s[0], rtol=0, atol=1e-12):
            # fallback: every other vertex is as good a goal -> best neighbour (HCR score)
            nbrs = self.neighbours[vertex]
            cand = [u for u, _, _ in nbrs]
            if len(cand) == 1:
                goal = cand[0]
            else:
                hs = hcr_scores([w for _, _, w in nbrs], self._idleness_ticks(agent, cand))
                goal = pick_best(self.rng, cand, hs)
            self.goals[agent] = goal
            return [goal]
        goal = pick_best(self.rng, others, other_s)
        self.goals[agent] = goal
        return self._route(vertex, goal, self.arc_costs(agent))

    def _route(self, source: int, goal: int, costs: np.ndarray) -> list[int]:
        _, pred = shortest_path_tree(self.layout, source, costs=costs.tolist(), goal=goal)
        return tree_path(pred, source, goal)[1:]

    def choose(self, agent: int, vertex: int) -> int:
        route = self.routes[agent]
        if not route or route[0] not in self._adjacent(vertex):  # done (or off route)
            route = self.plan(agent, vertex)
        nxt = route.pop(0)
        self.routes[agent] = route
        return nxt

    def _adjacent(self, vertex: int) -> list[int]:
        return [u for u, _, _ in self.neighbours[vertex]]
