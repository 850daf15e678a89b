"""DTAG: patrolling_sim's greedy Dynamic Task Assignment (``DTAGreedy``).

At a decision a robot without a valid goal picks, over every vertex but its
current one ``c``, the one maximising (params/DTA/DTAGreedy.params)

    U(v) = 1.0 * idl(v) - 0.75 * dijkstra_cost_px(c, v) - 5.0 * euclid_m(start, v)

(idleness in seconds, path cost in raw pixel steps from ``c``, straight-line
distance in metres from the robot's start vertex, patrolling_sim's "distance
from origin", between map positions, ``graph.positions_m()``), announces
it, and follows the shortest path to it one hop per decision, visiting (and so
resetting the idleness of) the vertices on the way. At the goal it chooses
again. Ties are broken uniformly with the policy's seeded generator.

Decisions (the source leaves these to its ROS plumbing):

- *Idleness table.* patrolling_sim's robots start with 100 s for every vertex
  (0 at their own start vertex), reset a vertex to 0 when anyone visits it and
  merge tables by taking the minimum. Here the table is the env's shared
  idleness plus that 100 s for the vertices nobody has visited yet:
  ``idl(v) = (tick - last_visit[v]) * seconds_per_tick + 100 * [v never
  visited]``. The env visits every start vertex at t = 0, so every robot's
  start vertex (its own and, once merged, the others') reads 0 at the start;
  a never-visited vertex reads 100 s + the time elapsed; after its first visit
  the table is the true shared idleness.
- *Announcements.* A goal announced by another robot (still on its way to it)
  reads idleness 0 in this robot's table, so the others avoid it; a robot's
  own goal keeps its real idleness for itself.
- *Conflicts.* At every vertex on the way a robot checks whether another
  robot has announced the same goal; if so it chooses again (with that goal
  now at idleness 0 for it; it may pick the same one if that still wins).
- *Fallback.* When every candidate is announced by another robot, or all
  candidates have the same utility, no goal is preferred: the robot takes the
  best *neighbour* by the same utility (ties seeded random) as a one-hop goal.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from topo_gym.algorithms import adjacency, all_pairs, path_between

from .base import Policy, pick_best


class DynamicTaskAssignment(Policy):
    """DTAG (greedy dynamic task assignment); see the module docstring.

    Parameters: ``w_idleness`` (1.0), ``w_cost`` (0.75, per pixel step),
    ``w_distance`` (5.0, per metre), ``initial_idleness`` (100.0 s).
    """

    name = "DTAG"
    communicates = True

    def __init__(
        self,
        w_idleness: float = 1.0,
        w_cost: float = 0.75,
        w_distance: float = 5.0,
        initial_idleness: float = 100.0,
        **params,
    ):
        super().__init__(**params)
        self.w_idleness = float(w_idleness)
        self.w_cost = float(w_cost)
        self.w_distance = float(w_distance)
        self.initial_idleness = float(initial_idleness)

    def reset(self, env, seed: int | None = None) -> None:
        super().reset(env, seed)
        self.dist, self.pred = all_pairs(self.layout)
        xy = self.layout.graph.positions_m()
        self.euclid = np.sqrt(((xy[:, None, :] - xy[None, :, :]) ** 2).sum(axis=2))
        self.neighbours = adjacency(self.layout)
        k = self.sim.n_agents
        self.start = [int(self.sim.position[a]) for a in range(k)]
        self.goal: list[int | None] = [None] * k
        self.plan: list[deque[int]] = [deque() for _ in range(k)]
        self.n_fallbacks = 0

    # ---- the table and the utility ----------------------------------------------------
    def idleness_table(self, agent: int) -> np.ndarray:
        """Idleness (s) of every vertex as ``agent`` sees it (module docstring)."""
        sim = self.sim
        idl = (sim.tick - np.asarray(sim.last_visit, dtype=float)) * self.env.seconds_per_tick
        idl = idl + self.initial_idleness * (np.asarray(sim.visit_count) == 0)
        for b, g in enumerate(self.goal):
            if b != agent and g is not None:
                idl[g] = 0.0
        return idl

    def utilities(self, agent: int, v: int) -> np.ndarray:
        """U of every vertex for ``agent`` standing at ``v`` (U[v] itself is -inf)."""
        u = (
            self.w_idleness * self.idleness_table(agent)
            - self.w_cost * self.dist[v]
            - self.w_distance * self.euclid[self.start[agent]]
        )
        u[v] = -np.inf
        return u

    def announced_by_others(self, agent: int) -> set[int]:
        return {g for b, g in enumerate(self.goal) if b != agent and g is not None}

    def choose_goal(self, agent: int, v: int) -> int:
        """The goal for ``agent`` at ``v`` (the fallback's neighbour when no goal wins)."""
        u = self.utilities(agent, v)
        candidates = np.array([x for x in range(len(u)) if x != v], dtype=np.int64)
        scores = u[candidates]
        taken = self.announced_by_others(agent)
        if all(int(c) in taken for c in candidates) or np.ptp(scores) <= 1e-12:
            self.n_fallbacks += 1
            nbrs = self.neighbours[v]
            return int(pick_best(self.rng, nbrs, u[nbrs]))
        return int(pick_best(self.rng, candidates, scores))

    # ---- acting ----------------------------------------------------------------------
    def act(self, obs: dict, info: dict) -> int:
        a, v = int(info["agent"]), int(info["vertex"])
        goal = self.goal[a]
        if goal == v:
            goal = None
        if goal is not None and goal in self.announced_by_others(a):
            goal = None  # another robot announced the same goal: recompute
        if goal is None or not self.plan[a] or self.plan[a][0] not in self.neighbours[v]:
            self.goal[a] = None  # our own stale goal must not be "announced" to ourselves
            goal = self.choose_goal(a, v)
            self.goal[a] = goal
            self.plan[a] = deque(path_between(self.pred, v, goal)[1:])
        nxt = self.plan[a].popleft()
        return self.slot_to(v, nxt)
