"""The figures quoted in docs/baselines-notes.md (GBS, CBLS) and docs/metrics.md, measured.

Not a speed benchmark: it runs the episodes those documents describe and prints every
figure they quote, so anyone can rerun them. At 1 m/s, seeds 0 to ``--seeds - 1``:

1. GBS convoys: the share of decisions that send a robot down the edge a teammate is
   already travelling (same origin, same destination), GBS vs SEBS vs CR, on 1r5,
   cumberland and grid with 2 / 4 / 8 agents, 1800 s.
2. GBS gains vs G2: the largest ``idleness / max(cost, edge_min)`` over the neighbours
   of any GBS decision (1800 s, every team size of patrolling_sim's table), beside the
   table's G2 values, on grid, example and cumberland.
3. CBLS on cumberland's shipped graph: AGI over the late window (1800 s with a 600 s
   warm-up, 10800 s with 3600 s), 2 and 4 agents, for CBLS as the source and variants
   built here by subclassing (learning off; learning reading the chosen vertex's idleness
   before its arrival reset it; learning reading the idleness at decision time), for
   ``prior="idleness"`` with and without learning, CR and SEBS; then the state of the
   default CBLS at the end of the long run (2 agents, first seed).
4. docs/metrics.md's figures: the length of a tick at 1 m/s on patrolling_sim's seven
   maps, and the example on the bundled ``office``, 1 agent, 1800 s, RAND and TSP:
   AGI, avg_idleness and never_visited per seed.

About half a minute at the defaults on one core. Exits 2 if the data root is missing
(or ``--seeds`` is below 1). ``--quick`` is a smoke run (one seed, short
horizons; its figures are not the documents').

    python benchmarks/bayesian_evidence.py [--anchors DATA_ROOT/anchors/patrolling_sim]
                                           [--seeds 3] [--quick]
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from agents import make_policy  # noqa: E402
from agents.strategies.base import Policy, run_episode  # noqa: E402
from agents.strategies.bayesian import (  # noqa: E402
    MAP_TABLE,
    ConcurrentBayesianLearning,
    GreedyBayesian,
)
from topo_base.data import anchors_dir  # noqa: E402
from topo_gym.env import TopoPatrolEnv  # noqa: E402

CONVOY_MAPS = ("1r5", "cumberland", "grid")
CONVOY_TEAMS = (2, 4, 8)
CONVOY_POLICIES = ("GBS", "SEBS", "CR")
GAIN_MAPS = tuple(MAP_TABLE)  # grid, example, cumberland
GAIN_TEAMS = (1, 2, 4, 6, 8, 12)
CBLS_MAP = "cumberland"
TICK_MAPS = ("grid", "example", "cumberland", "1r5", "broughton", "DIAG_labs", "DIAG_floor1")
CBLS_TEAMS = (2, 4)
WINDOWS = ((1800.0, 600.0), (10800.0, 3600.0))  # (horizon, warm-up), seconds
HORIZON = 1800.0
#: a vertex idle for longer than this at the end of the long CBLS run counts as starved
STARVED_S = 500.0


# ---- CBLS variants (experiment-only; not options of the library) --------------------
class _CBLSLearningReads(ConcurrentBayesianLearning):
    """CBLS whose learning step compares the idleness :meth:`learning_idleness` returns.

    With the hook as here (the idleness when the robot has arrived at the chosen vertex,
    which the arrival has reset) it is the library's CBLS; the script checks that it gives
    the library's figures before trusting the variants built on it.
    """

    def learning_idleness(self, agent: int, chosen: int, cand: list[int]) -> list[int]:
        """Idleness (ticks) of ``cand`` that the learning step compares."""
        t, lv = self.sim.tick, self.sim.last_visit
        return [t - lv[v] for v in cand]

    def _learn(self, agent: int, vertex: int) -> None:
        pend = self.pending[agent]
        self.pending[agent] = None
        if pend is None or pend[1] != vertex:
            return
        c, chosen, cand, entropy = pend
        idl = self.learning_idleness(agent, chosen, cand)
        hi, lo = max(0, max(idl)), min(idl)
        step = 1.0 - entropy
        w = self.weights[agent]
        for v, x in zip(cand, idl, strict=True):
            sign = 1 if x == hi else 0
            if x == lo:  # after the plus, as the library and the source
                sign = -1
            if sign:
                k = self.arc_index[(c, v)]
                w[k] = min(max(w[k] + sign * step, self.W_MIN), self.W_MAX)


class CBLSNoLearning(ConcurrentBayesianLearning):
    """CBLS with the learning step switched off: every arc weight stays 1."""

    def _learn(self, agent: int, vertex: int) -> None:
        self.pending[agent] = None


class CBLSLearnBeforeReset(_CBLSLearningReads):
    """Learning reads the chosen vertex's idleness just before the robot's arrival reset
    it (the other candidates' as the library: on arrival)."""

    def learning_idleness(self, agent: int, chosen: int, cand: list[int]) -> list[int]:
        idl = super().learning_idleness(agent, chosen, cand)
        log = self.sim.log
        for i in range(len(log) - 1, -1, -1):  # the robot's arrival is among the last rows
            if log[i][2] == agent:
                if log[i][1] != chosen:
                    raise RuntimeError(f"agent {agent}: last arrival {log[i]} is not {chosen}")
                idl[cand.index(chosen)] = self.sim.arrival_idleness[i]
                return idl
        raise RuntimeError(f"agent {agent}: no arrival in the visit log")


class CBLSLearnAtDecision(_CBLSLearningReads):
    """Learning reads the candidates' idleness at decision time (before the robot left)."""

    def reset(self, env, seed: int | None = None) -> None:
        super().reset(env, seed)
        self.snapshot: list[list[int] | None] = [None] * self.sim.n_agents

    def act(self, obs: dict, info: dict) -> int:
        slot = super().act(obs, info)
        agent = int(info["agent"])
        pend = self.pending[agent]
        if pend is not None:
            t, lv = self.sim.tick, self.sim.last_visit
            self.snapshot[agent] = [t - lv[v] for v in pend[2]]
        return slot

    def learning_idleness(self, agent: int, chosen: int, cand: list[int]) -> list[int]:
        return list(self.snapshot[agent])


class CBLSIdlenessNoLearning(CBLSNoLearning):
    """``prior="idleness"`` with the learning step switched off."""

    def __init__(self, **params):
        super().__init__(prior="idleness", **params)


CBLS_VARIANTS: dict[str, Callable[[], Policy]] = {
    "CBLS as the source (default)": ConcurrentBayesianLearning,
    "learning switched off (weights stay 1)": CBLSNoLearning,
    "learning reads the chosen vertex's idleness before its reset": CBLSLearnBeforeReset,
    "learning reads the idleness at decision time": CBLSLearnAtDecision,
    'prior="idleness"': lambda: make_policy("CBLS", prior="idleness"),
    'prior="idleness", learning switched off': CBLSIdlenessNoLearning,
    "CR": lambda: make_policy("CR"),
    "SEBS": lambda: make_policy("SEBS"),
}


# ---- measurements ---------------------------------------------------------------------
def instrumented_episode(env: TopoPatrolEnv, policy: Policy, seed: int) -> tuple[float, float]:
    """One episode; returns (convoy share, largest GBS gain or nan).

    A decision is a convoy step when another robot is moving along the same edge
    (it left the deciding robot's vertex, by its last decision, towards the same
    destination). The gain is ``idleness (s) / max(cost, edge_min)`` over the deciding
    vertex's distinct neighbours, for a GBS/SEBS policy (nan for others).
    """
    obs, info = env.reset(seed=seed)
    policy.reset(env, seed)
    sim, lay, spt = env.sim, env.layout, env.seconds_per_tick
    k = sim.n_agents
    gbs = isinstance(policy, GreedyBayesian)
    left_from = [-1] * k
    convoy = decisions = 0
    gain = 0.0
    done = False
    while not done:
        agent, vertex = int(info["agent"]), int(info["vertex"])
        if gbs:
            nbrs = policy.neighbours[vertex]
            idl = np.array([sim.tick - sim.last_visit[u] for u, _, _ in nbrs]) * spt
            cost = np.maximum([w for _, _, w in nbrs], policy.edge_min)
            gain = max(gain, float((idl / cost).max()))
        slot = policy.act(obs, info)
        dest = int(lay.slot_neighbor[vertex][slot])
        decisions += 1
        convoy += any(
            b != agent and sim.moving[b] and left_from[b] == vertex and sim.destination[b] == dest
            for b in range(k)
        )
        left_from[agent] = vertex
        obs, _, terminated, truncated, info = env.step(slot)
        done = terminated or truncated
    return convoy / decisions, (gain if gbs else float("nan"))


def graph(anchors: Path, name: str) -> str:
    return str(anchors / "maps" / name / f"{name}.graph")


def spread(values) -> str:
    """``mean (min-max)`` of per-seed shares, or the one value."""
    v = np.asarray(values)
    if len(v) == 1:
        return f"{v[0]:.2f}"
    return f"{v.mean():.2f} ({v.min():.2f}-{v.max():.2f})"


def convoys(anchors: Path, seeds: list[int], horizon: float) -> dict:
    """(map, policy, team) -> per-seed (share, gain); prints the convoy table."""
    print(f"\n== 1. Convoy share of decisions, {horizon:g} s, mean (min-max) over seeds {seeds}")
    print("map         policy  " + "  ".join(f"{k} agents".ljust(18) for k in CONVOY_TEAMS))
    done: dict = {}
    for m in CONVOY_MAPS:
        for pol in CONVOY_POLICIES:
            cells = []
            for k in CONVOY_TEAMS:
                env = TopoPatrolEnv(map=graph(anchors, m), n_agents=k, horizon=horizon)
                done[m, pol, k] = [instrumented_episode(env, make_policy(pol), s) for s in seeds]
                cells.append(spread([x for x, _ in done[m, pol, k]]).ljust(18))
            print(f"{m:11s} {pol:7s} " + "  ".join(cells), flush=True)
    return done


def gains(anchors: Path, seeds: list[int], horizon: float, done: dict) -> None:
    print(f"\n== 2. Largest GBS gain at any decision, {horizon:g} s, seeds {seeds}, vs G2")
    for m in GAIN_MAPS:
        table, edge_min = MAP_TABLE[m]
        per_team = []
        for k in GAIN_TEAMS:
            if (m, "GBS", k) not in done:
                env = TopoPatrolEnv(map=graph(anchors, m), n_agents=k, horizon=horizon)
                done[m, "GBS", k] = [
                    instrumented_episode(env, make_policy("GBS"), s) for s in seeds
                ]
            per_team.append(max(g for _, g in done[m, "GBS", k]))
        pairs = list(zip(GAIN_TEAMS, per_team, strict=True))
        cells = ", ".join(f"{k}: {g:.1f} (G2 {table[k]:g})" for k, g in pairs)
        reached = any(g >= table[k] for k, g in pairs)
        print(
            f"{m:11s} edge_min {edge_min:g} px; largest gain {min(per_team):.1f}-"
            f"{max(per_team):.1f} over team sizes, G2 {min(table.values()):g}-"
            f"{max(table.values()):g}; reached G2: {reached}",
            flush=True,
        )
        print(f"            per team size: {cells}")


def cbls_table(anchors: Path, seeds: list[int], windows) -> None:
    heads = [f"{hz:g}/{wu:g} s" for hz, wu in windows]
    print(
        f"\n== 3. {CBLS_MAP}: AGI over the late window (horizon/warm-up {', '.join(heads)}), "
        f"mean over seeds {seeds}"
    )
    envs = {
        (k, w): TopoPatrolEnv(map=graph(anchors, CBLS_MAP), n_agents=k, horizon=w[0], warmup=w[1])
        for k in CBLS_TEAMS
        for w in windows
    }
    # the subclass base, hook untouched, must be the library's CBLS before the variants count
    k0, w0 = CBLS_TEAMS[0], windows[-1]
    lib = run_episode(envs[k0, w0], ConcurrentBayesianLearning(), seeds[0])["agi"]
    mine = run_episode(envs[k0, w0], _CBLSLearningReads(), seeds[0])["agi"]
    if lib != mine:
        raise RuntimeError(f"the variants' base gives AGI {mine} where the library gives {lib}")
    print(f"(check: the variants' base reproduces the library's CBLS, AGI {lib:.1f} s)")
    print(f"{'variant':64s} " + "  ".join(f"{k} agents".ljust(14) for k in CBLS_TEAMS))
    for name, factory in CBLS_VARIANTS.items():
        cells = []
        for k in CBLS_TEAMS:
            means = [
                np.mean([run_episode(envs[k, w], factory(), s)["agi"] for s in seeds])
                for w in windows
            ]
            cells.append(" / ".join(f"{x:.0f}" for x in means).ljust(14))
        print(f"{name:64s} " + "  ".join(cells), flush=True)

    env = envs[k0, w0]
    policy = ConcurrentBayesianLearning()
    run_episode(env, policy, seeds[0])
    sim = env.sim
    idle_now = (sim.tick - np.asarray(sim.last_visit)) * env.seconds_per_tick
    print(
        f"CBLS state after {w0[0]:g} s, {k0} agents, seed {seeds[0]}: vertices' mean idleness "
        f"at visits {policy.avg_idl.min():.0f}-{policy.avg_idl.max():.0f} s; "
        f"{int((idle_now > STARVED_S).sum())} of {sim.n} vertices idle for over "
        f"{STARVED_S:g} s (largest {idle_now.max():.0f} s)"
    )


def metrics_examples(anchors: Path, seeds: list[int], horizon: float) -> None:
    print("\n== 4. docs/metrics.md")
    ticks = {m: TopoPatrolEnv(map=graph(anchors, m)).seconds_per_tick for m in TICK_MAPS}
    print(
        f"one tick at 1 m/s on patrolling_sim's maps: {min(ticks.values()):g}-"
        f"{max(ticks.values()):g} s (" + ", ".join(f"{m} {t:g}" for m, t in ticks.items()) + ")"
    )
    print(f"office, 1 agent, {horizon:g} s, per seed:")
    env = TopoPatrolEnv(map="office", n_agents=1, horizon=horizon)
    print(f"office has {env.layout.n_vertices} vertices")
    for pol in ("RAND", "TSP"):
        for s in seeds:
            m = run_episode(env, make_policy(pol), s)
            print(
                f"{pol:5s} seed {s}: AGI {m['agi']:.1f} s, avg_idleness "
                f"{m['avg_idleness']:.1f} s, never_visited {m['never_visited']}, WI {m['wi']:.1f} s"
            )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--anchors", type=Path, help="patrolling_sim's anchor folder")
    ap.add_argument("--seeds", type=int, default=3, help="seeds 0 .. N-1 (default 3)")
    ap.add_argument("--quick", action="store_true", help="smoke run: one seed, short horizons")
    args = ap.parse_args(argv)
    if args.seeds < 1:
        print(f"bayesian_evidence: --seeds must be >= 1, got {args.seeds}", file=sys.stderr)
        return 2
    anchors = args.anchors or anchors_dir(must_exist=False)
    needed = sorted({*CONVOY_MAPS, *GAIN_MAPS, CBLS_MAP, *TICK_MAPS})
    missing = [p for p in (graph(anchors, m) for m in needed) if not Path(p).is_file()]
    if missing:
        print(
            f"bayesian_evidence: {missing[0]}: not found (set TOPOPATROL_DATA to the data root, "
            "or pass --anchors; docs/data.md)",
            file=sys.stderr,
        )
        return 2
    seeds = [0] if args.quick else list(range(args.seeds))
    horizon = 120.0 if args.quick else HORIZON
    windows = ((120.0, 40.0), (360.0, 120.0)) if args.quick else WINDOWS
    print("1 m/s; idleness in seconds, edge costs in pixels" + (" (--quick)" if args.quick else ""))
    done = convoys(anchors, seeds, horizon)
    gains(anchors, seeds, horizon, done)
    cbls_table(anchors, seeds, windows)
    metrics_examples(anchors, seeds, horizon)
    return 0


if __name__ == "__main__":
    sys.exit(main())
