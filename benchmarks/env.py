"""Env speed: TopoPatrol-v0's steps/s against CartPole-v1 and against itself on a small
graph, and the cost of a ``start="spread"`` reset on a big one. PASS/FAIL per target.

Targets (4 agents throughout):

- broughton.graph, local observations: ``step()`` >= 0.5x CartPole-v1's steps/s;
- broughton.graph, global observations: >= 0.25x CartPole-v1's;
- a 5,041-vertex grid graph (71 x 71): ``step()`` alone >= 0.8x the steps/s of a
  49-vertex one (7 x 7): a step's cost does not grow with the graph;
- the same two grids, whole episodes of the default horizon (1800 s) counting their
  resets (``reset`` + every ``step`` timed): >= 0.8x;
- one ``reset(seed=...)`` with the default ``start="spread"`` on the 5,041-vertex grid:
  <= 2 ms (``start="random"`` is timed beside it for reference).

Every env is timed in this process, in rounds: each round runs every measurement once,
in turn, so both sides of a comparison see the same machine state; a figure is the best
over ``--repeat`` rounds (highest steps/s, lowest reset time), after one untimed warm-up
(numba's cache, first resets). Step-only figures time ``step()`` alone (CartPole
included); resets between their episodes are not timed. Exits 1 if a target is missed,
2 if the data root is missing. The machine should be quiet: figures taken beside other
work are indicative only.

    python benchmarks/env.py [--steps 20000] [--repeat 5] [--resets 50] [--anchors DIR]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import topo_gym  # noqa: E402,F401
from extraction.graph import MapInfo, TopoGraph, build_graph  # noqa: E402
from topo_base.data import anchors_dir  # noqa: E402

clock = time.perf_counter


class Runner:
    """An env and a cheap deterministic policy (the i-th legal direction, in turn), with
    the episode carried over between timed chunks."""

    def __init__(self, env: gym.Env, masked: bool):
        self.env = env
        self.masked = masked
        self.i = 0
        self.obs, self.info = env.reset(seed=0)
        if masked:
            mask = env.unwrapped.layout.mask
            self.legal = [np.flatnonzero(row).tolist() for row in mask]

    def action(self) -> int:
        self.i += 1
        if not self.masked:
            return self.i % 2
        legal = self.legal[self.info["vertex"]]
        return legal[self.i % len(legal)]

    def step_rate(self, steps: int) -> float:
        """Steps/s of ``step()`` alone over ``steps`` steps (resets untimed)."""
        env, spent = self.env, 0.0
        for _ in range(steps):
            a = self.action()
            t = clock()
            _, _, term, trunc, self.info = env.step(a)
            spent += clock() - t
            if term or trunc:
                _, self.info = env.reset()
        return steps / spent

    def episode_rate(self, seed: int) -> float:
        """Steps/s of one whole episode, its ``reset(seed=seed)`` counted with its steps."""
        env = self.env
        t = clock()
        _, self.info = env.reset(seed=seed)
        spent, steps, done = clock() - t, 0, False
        while not done:
            a = self.action()
            t = clock()
            _, _, term, trunc, self.info = env.step(a)
            spent += clock() - t
            steps += 1
            done = term or trunc
        return steps / spent


def reset_seconds(env: gym.Env, seeds: range) -> float:
    """Mean seconds of ``env.reset(seed=s)`` over ``seeds``."""
    t = clock()
    for s in seeds:
        env.reset(seed=s)
    return (clock() - t) / len(seeds)


def grid_graph(side: int) -> TopoGraph:
    """A side x side 4-connected grid graph, 10 px between neighbours."""
    positions = [(10 + 10 * c, 10 + 10 * r) for r in range(side) for c in range(side)]
    edges = []
    for r in range(side):
        for c in range(side):
            v = r * side + c
            if c + 1 < side:
                edges.append((v, v + 1, np.array([positions[v], positions[v + 1]])))
            if r + 1 < side:
                edges.append((v, v + side, np.array([positions[v], positions[v + side]])))
    size = 20 + 10 * side
    return build_graph(positions, edges, MapInfo(size, size, 0.05))


def best_of(rounds: int, measures: dict[str, Callable[[int], float]], better) -> dict:
    """Run every measure once per round, in turn; keep each one's best (``better``)."""
    best: dict[str, float] = {}
    for r in range(rounds):
        for name, measure in measures.items():
            value = measure(r)
            best[name] = value if name not in best else better(best[name], value)
    return best


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20_000, help="steps per env per round")
    ap.add_argument("--repeat", type=int, default=5, help="rounds")
    ap.add_argument("--resets", type=int, default=50, help="resets timed per round")
    ap.add_argument("--anchors", type=Path, help="patrolling_sim's anchor folder")
    args = ap.parse_args(argv)
    for name in ("steps", "repeat", "resets"):
        if getattr(args, name) < 1:
            print(f"env: --{name} must be >= 1, got {getattr(args, name)}", file=sys.stderr)
            return 2
    broughton = (args.anchors or anchors_dir(must_exist=False)) / "maps/broughton/broughton.graph"
    if not broughton.is_file():
        print(
            f"env: {broughton}: not found (set TOPOPATROL_DATA to the data root, or pass "
            "--anchors; docs/data.md)",
            file=sys.stderr,
        )
        return 2
    small, big = grid_graph(7), grid_graph(71)

    def topo(**kw) -> gym.Env:
        return gym.make("TopoPatrol-v0", n_agents=4, **kw)

    steppers = {
        "CartPole-v1": Runner(gym.make("CartPole-v1"), masked=False),
        "broughton, local": Runner(topo(map=broughton), masked=True),
        "broughton, global": Runner(topo(map=broughton, observation="global"), masked=True),
        "grid 49": Runner(topo(map=small), masked=True),
        "grid 5,041": Runner(topo(map=big), masked=True),
    }
    episodes = {"grid 49": Runner(topo(map=small), True), "grid 5,041": Runner(topo(map=big), True)}
    resetters = {"spread": topo(map=big), "random": topo(map=big, start="random")}
    n, k = args.steps, args.resets
    # warm-up: numba's kernels, first resets, the episodes' lazily built tables
    for runner in steppers.values():
        runner.step_rate(min(n, 1000))
    for env in resetters.values():
        reset_seconds(env, range(5))

    measures: dict[str, Callable[[int], float]] = {}
    for name, runner in steppers.items():
        measures[f"step {name}"] = lambda r, x=runner: x.step_rate(n)
    for name, runner in episodes.items():
        measures[f"episode {name}"] = lambda r, x=runner: x.episode_rate(seed=r)
    for name, env in resetters.items():
        measures[f"reset {name}"] = lambda r, e=env: -reset_seconds(e, range(r * k, r * k + k))
    best = best_of(args.repeat, measures, max)  # resets negated: max = fastest

    cart = best["step CartPole-v1"]
    print(f"{args.repeat} rounds of {n:,} steps per env, {k} resets per round; best of each")
    print("| env (4 agents) | steps/s | vs CartPole-v1 |")
    print("|---|---|---|")
    for name in steppers:
        rate = best[f"step {name}"]
        print(f"| {name}: step() | {rate:,.0f} | {rate / cart:.2f} |")
    for name in episodes:
        rate = best[f"episode {name}"]
        print(f"| {name}: episodes of 1800 s, resets counted | {rate:,.0f} | {rate / cart:.2f} |")
    spread_ms, random_ms = -best["reset spread"] * 1e3, -best["reset random"] * 1e3
    print(f"reset on the 5,041-vertex grid: spread {spread_ms:.3f} ms, random {random_ms:.3f} ms")
    print()
    targets = [
        ("broughton local step() / CartPole", best["step broughton, local"] / cart, ">=", 0.5),
        ("broughton global step() / CartPole", best["step broughton, global"] / cart, ">=", 0.25),
        (
            "grid 5,041 / grid 49, step()",
            best["step grid 5,041"] / best["step grid 49"],
            ">=",
            0.8,
        ),
        (
            "grid 5,041 / grid 49, episodes with resets",
            best["episode grid 5,041"] / best["episode grid 49"],
            ">=",
            0.8,
        ),
        ("spread reset on grid 5,041 (ms)", spread_ms, "<=", 2.0),
    ]
    failed = 0
    for label, value, op, target in targets:
        ok = value >= target if op == ">=" else value <= target
        failed += not ok
        print(f"{'PASS' if ok else 'FAIL'}  {label}: {value:.3f} (target {op} {target})")
    print(f"{'FAIL' if failed else 'PASS'}: {failed} of {len(targets)} target(s) missed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
