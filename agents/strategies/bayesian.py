"""patrolling_sim's communicating Bayesian strategies: GBS, SEBS and CBLS.

The rules are patrolling_sim's (``algorithms.cpp``, ``GBS_Agent.cpp``,
``SEBS_Agent.cpp``, ``CBLS_Agent.cpp``), stated in ``docs/agents.md`` ("Strategies").
These robots communicate:
a visit by any robot resets the vertex for everyone, so idleness is read from the
simulator's *shared* table (``sim.last_visit``), in seconds
(ticks x ``seconds_per_tick``); edge costs are raw pixel weights. A robot's announced
next vertex is its destination while it moves (``sim.moving`` / ``sim.destination``,
counted per vertex by ``sim.heading``); the deciding robot stands at a vertex, so it
never counts itself.

GBS: ``gain = idl / max(cost, edge_min)``; ``P = G1 * exp(ln(1/G1) / G2 * gain)`` if
``gain < G2`` else 1; the highest P wins. G1 = 0.1, G2 = 100, edge_min = 1 unless set.
P increases with the gain, so below G2 GBS is the greedy choice of the highest
``idl / max(cost, edge_min)`` (G1 and G2 only matter once gains saturate). GBS announces
nothing (``GBS_Agent.cpp`` broadcasts arrivals only), so a robot reaching the vertex a
teammate has just left sees the table the teammate saw, bar that vertex, and follows it:
on a graph without patrolling_sim's physical interference (robots within 2 m stop for
3 s) such convoys last, and GBS teams scale poorly (docs/baselines-notes.md).
With ``map_table=True`` (default) and the env's ``map_name`` one of grid / example /
cumberland, G2 comes from patrolling_sim's per-map, per-team-size table (other team
sizes keep 100) and edge_min from the per-map column (1 / 20 / 50 px, for every team
size, as ``GBS_Agent.cpp`` sets it). Those constants were tuned with idleness in seconds
of robot motion at patrolling_sim's speed: they are tied to 1 m/s and to the shipped
graphs' pixel costs, and are applied unchanged (a warning is issued when the env's speed
is not 1 m/s). Explicit ``g2=`` / ``edge_min=`` override the table.

SEBS: GBS's P, then multiplied by ``2^(R - count) / (2^R - 1)`` for a neighbour that
``count > 0`` other robots are heading to (R = team size). G2 fixed at 100 and
edge_min 1 (``map_table=False`` by default; ``map_table=True`` applies GBS's table, as a
later patrolling_sim version of ``SEBS_Agent.cpp`` does).

CBLS: per robot, ``node_count[v]``, ``avg_idl[v]`` (running mean of the idleness seen at
each visit) and one weight per arc (directed neighbour pair), all weights 1.0 at start;
likelihood of an arc = its weight / sum of the robot's weights over all arcs. See
:class:`ConcurrentBayesianLearning` for the decision and the learning update. Checked
against ``CBLS_Agent.cpp`` and ``algorithms.cpp`` (``learning_algorithm``,
``update_likelihood_new``): idleness in seconds, the learning step after the arrival
has reset the chosen vertex, ``+-(1 - H)`` with H normalised by log2(#candidates),
weights clamped to [0.5, 2]. The prior is ``cur_avg``, which weighs the current
idleness ``1 / (node_count + 1)``: as visits accumulate it follows each vertex's past
mean, not its present idleness, and AGI grows with the episode's length (the source's
rule; ``prior="idleness"`` uses the shared idleness instead, not patrolling_sim's,
docs/baselines-notes.md).

Decided corner cases:

- *Start state*: every vertex has idleness 0; GBS/SEBS then give every neighbour
  ``P = G1`` (a seeded tie); CBLS's priors sum to <= 0.001, so they are uniform, the
  posterior is uniform, H = 1 and the first update is 0.
- *Neighbours, not edges*: candidates are distinct neighbour vertices; a multi-edge
  collapses to its cheapest copy (its cost is the cost used, its slot the one taken).
  CBLS keeps one arc per directed neighbour pair.
- *One neighbour*: GBS and SEBS return it (no rng draw); CBLS returns a single candidate
  without scoring it and learns nothing from that decision (as the source).
- *Ties*: GBS/SEBS: uniform among the highest P (seeded; tolerance 1e-12). CBLS: ties on
  the posterior (relative tolerance 1e-9) go to the shortest edge; a tie there too is
  broken with the seeded generator (the source takes the last one in neighbour order).
- *CBLS all neighbours announced*: the candidates are all neighbours (the source would
  wait in place; a graph env cannot). A second-layer neighbour is "free" when no other
  robot heads to it; the current vertex may be one of them (as in the source).
- *CBLS 0 log 0* = 0 in the entropy; the entropy is divided by log2(#candidates) and
  capped at 1.
- *CBLS learning*: applied at the robot's next decision, i.e. when it has arrived at the
  chosen vertex, with the shared idleness at that moment (the vertex just reached has
  idleness 0). Among the previous decision's candidates, those with the highest
  idleness get ``+(1 - H)`` on the arc from the previous vertex, those with the lowest
  ``-(1 - H)``; the source assigns the minus after the plus, so when all candidates have
  equal idleness all of them are punished. Weights are clamped to [0.5, 2.0]. Idleness
  is compared in exact ticks.
- *CBLS visit counts*: every visit in the simulator's log counts, the robot's own and the
  others' (all broadcast), including every robot's start vertex at t = 0 (the env treats
  a start as a visit; the source only counted its own start). ``avg_idl`` uses the exact
  shared idleness just before each visit (``sim.arrival_idleness``). Since every visit is
  broadcast, ``node_count``/``avg_idl`` are the same for all robots and kept once; arc
  weights are per robot. The log is read incrementally (O(new visits) per decision).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from topo_gym.algorithms import distinct_neighbours

from .base import Policy, pick_best

#: patrolling_sim's hard-coded GBS constants: map -> ({team size: G2}, edge_min px)
MAP_TABLE: dict[str, tuple[dict[int, float], float]] = {
    "grid": ({1: 20.54, 2: 17.70, 4: 11.15, 6: 10.71, 8: 10.29, 12: 9.13}, 1.0),
    "example": ({1: 220.0, 2: 180.5, 4: 159.3, 6: 137.15, 8: 126.1, 12: 126.1}, 20.0),
    "cumberland": ({1: 152.0, 2: 100.4, 4: 80.74, 6: 77.0, 8: 63.5, 12: 63.5}, 50.0),
}
DEFAULT_G1 = 0.1
DEFAULT_G2 = 100.0
DEFAULT_EDGE_MIN = 1.0


def gbs_probability(idl_s, cost_px, g1: float, g2: float, edge_min: float) -> np.ndarray:
    """GBS's P for idleness ``idl_s`` (seconds) over edges of ``cost_px`` (pixels)."""
    idl_s = np.asarray(idl_s, dtype=float)
    gain = idl_s / np.maximum(np.asarray(cost_px, dtype=float), edge_min)
    p = g1 * np.exp(math.log(1.0 / g1) / g2 * gain)
    return np.where(gain < g2, p, 1.0)


def _positive(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise ValueError(f"{name} must be a number > 0, got {value!r}")
    return float(value)


class GreedyBayesian(Policy):
    """GBS: the neighbour with the highest P(move | gain), gain = idleness / edge cost."""

    name = "GBS"
    communicates = True
    _default_map_table = True

    def __init__(
        self,
        g1: float = DEFAULT_G1,
        g2: float | None = None,
        edge_min: float | None = None,
        map_table: bool | None = None,
        **params,
    ):
        super().__init__(**params)
        self.g1 = _positive("g1", g1)
        if not self.g1 < 1:
            raise ValueError(f"{self.name}: g1 must be in (0, 1), got {g1!r}")
        self._g2 = None if g2 is None else _positive("g2", g2)
        self._edge_min = None if edge_min is None else _positive("edge_min", edge_min)
        self.map_table = self._default_map_table if map_table is None else bool(map_table)
        self.g2 = self._g2 if self._g2 is not None else DEFAULT_G2
        self.edge_min = self._edge_min if self._edge_min is not None else DEFAULT_EDGE_MIN

    def reset(self, env, seed: int | None = None) -> None:
        super().reset(env, seed)
        self.neighbours = distinct_neighbours(self.layout)
        g2, edge_min = DEFAULT_G2, DEFAULT_EDGE_MIN
        entry = MAP_TABLE.get(getattr(self.env, "map_name", None)) if self.map_table else None
        if entry is not None:
            g2 = entry[0].get(self.sim.n_agents, DEFAULT_G2)
            edge_min = entry[1]
            if self.env.speed != 1.0:
                warnings.warn(
                    f"{self.name}: patrolling_sim's {self.env.map_name} constants (G2={g2}, "
                    f"edge_min={edge_min}) are tuned for 1 m/s; the env runs at "
                    f"{self.env.speed} m/s",
                    stacklevel=2,
                )
        self.g2 = self._g2 if self._g2 is not None else g2
        self.edge_min = self._edge_min if self._edge_min is not None else edge_min

    def _where(self, agent: int | None, vertex: int | None) -> tuple[int, int]:
        if agent is None:
            agent = self.sim.current()
        if vertex is None:
            vertex = self.sim.position[agent]
        return int(agent), int(vertex)

    def probabilities(
        self, agent: int | None = None, vertex: int | None = None
    ) -> dict[int, float]:
        """Neighbour -> P at ``vertex`` (default: the deciding agent's), shared idleness."""
        agent, vertex = self._where(agent, vertex)
        nbrs = self.neighbours[vertex]
        cand = [u for u, _, _ in nbrs]
        t, lv = self.sim.tick, self.sim.last_visit
        idl = np.array([t - lv[u] for u in cand], dtype=float) * self.env.seconds_per_tick
        p = gbs_probability(idl, [w for _, _, w in nbrs], self.g1, self.g2, self.edge_min)
        return dict(zip(cand, map(float, self._adjust(cand, p)), strict=True))

    def _adjust(self, cand: list[int], p: np.ndarray) -> np.ndarray:
        return p

    def act(self, obs: dict, info: dict) -> int:
        agent, vertex = int(info["agent"]), int(info["vertex"])
        nbrs = self.neighbours[vertex]
        if len(nbrs) == 1:
            return nbrs[0][1]
        probs = self.probabilities(agent, vertex)
        u = pick_best(self.rng, list(probs), list(probs.values()))
        return self.slot_to(vertex, u)


class StateExchangeBayesian(GreedyBayesian):
    """SEBS: GBS's P times ``2^(R-count)/(2^R-1)`` for neighbours other robots head to."""

    name = "SEBS"
    _default_map_table = False

    def _adjust(self, cand: list[int], p: np.ndarray) -> np.ndarray:
        r = self.sim.n_agents
        heading = self.sim.heading
        counts = np.array([heading[u] for u in cand], dtype=float)
        factor = np.where(counts > 0, 2.0 ** (r - counts) / (2.0**r - 1.0), 1.0)
        return p * factor


class ConcurrentBayesianLearning(Policy):
    """CBLS: Bayesian decision (idleness prior x learned arc likelihood) with learning.

    Decision at vertex c: candidates = neighbours no other robot heads to (all if none is
    free). One candidate: take it. Otherwise, for each candidate v,
    ``cur_avg[x] = (avg_idl[x] * node_count[x] + idl[x]) / (node_count[x] + 1)``;
    ``second`` = max of ``cur_avg`` over v's free neighbours (0 if v has degree 1);
    ``prior = cur_avg[v]`` if ``second <= 0.001`` else ``0.75 cur_avg[v] + 0.25 second``,
    normalised (uniform when the sum is <= 0.001); posterior = prior x likelihood of arc
    c->v; best posterior wins (ties: shorter edge, then seeded); the entropy of the
    normalised posterior over log2(#candidates), capped at 1, sets the size of the
    learning step applied on arrival (see the module docstring).

    ``prior="average"`` (default) is patrolling_sim's ``cur_avg`` as above;
    ``prior="idleness"`` uses the shared idleness now for ``cur_avg`` (first and second
    layer), a variant that is not patrolling_sim's.
    """

    name = "CBLS"
    communicates = True
    W_FIRST = 0.75
    W_MIN, W_MAX = 0.5, 2.0
    EPS = 0.001
    #: what the prior reads: patrolling_sim's ``cur_avg`` ("average", the default) or the
    #: shared instantaneous idleness ("idleness"; a variant, not patrolling_sim's)
    PRIORS = ("average", "idleness")

    def __init__(self, prior: str = "average", **params):
        super().__init__(**params)
        if prior not in self.PRIORS:
            raise ValueError(
                f"{self.name}: prior={prior!r}: expected one of {', '.join(self.PRIORS)}"
            )
        self.prior = prior

    def reset(self, env, seed: int | None = None) -> None:
        super().reset(env, seed)
        if not self.env.keep_log:
            raise ValueError(
                "CBLS learns from the visit log: make the env with keep_log=True (the default)"
            )
        lay = self.layout
        n = lay.n_vertices
        self.neighbours = distinct_neighbours(lay)
        self.arc_index: dict[tuple[int, int], int] = {}
        for v in range(n):
            for u, _, _ in self.neighbours[v]:
                self.arc_index[(v, u)] = len(self.arc_index)
        n_agents = self.sim.n_agents
        self.weights = np.ones((n_agents, len(self.arc_index)))
        self.node_count = np.zeros(n, dtype=np.int64)
        self.avg_idl = np.zeros(n)
        self._log_pos = 0
        #: per agent, the decision awaiting its learning update: (c, chosen, candidates, H)
        self.pending: list[tuple[int, int, list[int], float] | None] = [None] * n_agents
        #: per agent, the last decision table (see :meth:`decision_table`)
        self.last_decision: list[dict | None] = [None] * n_agents
        self._sync()

    # ---- state -------------------------------------------------------------------
    def _sync(self) -> None:
        """Count the visits logged since the last call (own and broadcast)."""
        sim = self.sim
        log, before = sim.log, sim.arrival_idleness
        spt = self.env.seconds_per_tick
        count, avg = self.node_count, self.avg_idl
        for i in range(self._log_pos, len(log)):
            v = log[i][1]
            count[v] += 1
            avg[v] = (avg[v] * (count[v] - 1) + before[i] * spt) / count[v]
        self._log_pos = len(log)

    def cur_avg_idl(self, v: int) -> float:
        """``(avg_idl * count + idleness now) / (count + 1)`` (seconds, shared idleness);
        with ``prior="idleness"``, the idleness now."""
        idl = (self.sim.tick - self.sim.last_visit[v]) * self.env.seconds_per_tick
        if self.prior == "idleness":
            return float(idl)
        c = float(self.node_count[v])
        return (self.avg_idl[v] * c + idl) / (c + 1.0)

    def arc_weights(self, agent: int) -> dict[tuple[int, int], float]:
        """Arc (u, v) -> weight for ``agent``."""
        w = self.weights[agent]
        return {arc: float(w[i]) for arc, i in self.arc_index.items()}

    def likelihood(self, agent: int, u: int, v: int) -> float:
        return float(self.weights[agent, self.arc_index[(u, v)]] / self.weights[agent].sum())

    # ---- decision ------------------------------------------------------------------
    def candidates(self, vertex: int) -> list[int]:
        heading = self.sim.heading
        nbrs = [u for u, _, _ in self.neighbours[vertex]]
        free = [u for u in nbrs if heading[u] == 0]
        return free or nbrs

    def decision_table(self, agent: int | None = None, vertex: int | None = None) -> dict:
        """The decision's numbers at ``vertex`` (default: the deciding agent's), no side effect.

        Keys: ``candidates``, and for >= 2 candidates ``cur_avg``, ``second``, ``prior``
        (normalised), ``likelihood``, ``posterior`` (normalised) and ``entropy``
        (normalised, capped at 1), each a list aligned with ``candidates``.
        """
        if agent is None:
            agent = self.sim.current()
        if vertex is None:
            vertex = self.sim.position[agent]
        self._sync()
        cand = self.candidates(vertex)
        table: dict = {"candidates": cand}
        if len(cand) < 2:
            return table
        heading = self.sim.heading
        degrees = self.layout.degrees
        cur = [self.cur_avg_idl(v) for v in cand]
        second, prior = [], []
        for v, cv in zip(cand, cur, strict=True):
            s = 0.0
            if degrees[v] > 1:
                for j, _, _ in self.neighbours[v]:
                    if heading[j] == 0:
                        s = max(s, self.cur_avg_idl(j))
            second.append(s)
            prior.append(cv if s <= self.EPS else self.W_FIRST * cv + (1 - self.W_FIRST) * s)
        prior = np.array(prior)
        total = prior.sum()
        prior = np.full(len(cand), 1.0 / len(cand)) if total <= self.EPS else prior / total
        w = self.weights[agent]
        like = np.array([w[self.arc_index[(vertex, v)]] for v in cand]) / w.sum()
        post = prior * like
        p = post / post.sum()
        nz = p[p > 0]
        entropy = min(float(-(nz * np.log2(nz)).sum() / math.log2(len(cand))), 1.0)
        table.update(
            cur_avg=cur,
            second=second,
            prior=prior.tolist(),
            likelihood=like.tolist(),
            posterior=p.tolist(),
            entropy=entropy,
        )
        return table

    def _learn(self, agent: int, vertex: int) -> None:
        pend = self.pending[agent]
        self.pending[agent] = None
        if pend is None or pend[1] != vertex:
            return
        c, _, cand, entropy = pend
        t, lv = self.sim.tick, self.sim.last_visit
        idl = [t - lv[v] for v in cand]  # exact ticks
        hi, lo = max(0, max(idl)), min(idl)
        step = 1.0 - entropy
        w = self.weights[agent]
        for v, x in zip(cand, idl, strict=True):
            sign = 0
            if x == hi:
                sign = 1
            if x == lo:  # applied after the plus, as the source: all equal -> all punished
                sign = -1
            if sign:
                k = self.arc_index[(c, v)]
                w[k] = min(max(w[k] + sign * step, self.W_MIN), self.W_MAX)

    def act(self, obs: dict, info: dict) -> int:
        agent, vertex = int(info["agent"]), int(info["vertex"])
        self._sync()
        self._learn(agent, vertex)
        table = self.decision_table(agent, vertex)
        self.last_decision[agent] = table
        cand = table["candidates"]
        if len(cand) == 1:
            return self.slot_to(vertex, cand[0])
        post = np.array(table["posterior"])
        tied = [v for v, p in zip(cand, post, strict=True) if p >= post.max() * (1 - 1e-9)]
        if len(tied) > 1:
            cost = {u: w for u, _, w in self.neighbours[vertex]}
            shortest = min(cost[v] for v in tied)
            tied = [v for v in tied if cost[v] == shortest]
        chosen = tied[0] if len(tied) == 1 else tied[int(self.rng.integers(len(tied)))]
        self.pending[agent] = (vertex, chosen, cand, table["entropy"])
        return self.slot_to(vertex, chosen)
