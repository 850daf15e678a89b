"""Env speed: steps/s of TopoPatrol-v0 as a ratio to CartPole-v1 in the same run.

Targets (issue 3): broughton.graph, 4 agents, local observations >= 0.5x
CartPole; global observations >= 0.25x; a 5,000-vertex grid graph >= 0.8x the
steps/s of a 50-vertex one (step cost does not grow with the graph). Only
``step()`` is timed, for every env alike (CartPole included): a reset's set-up
(start placement, per-vertex tables) is per episode, not per step.

    python benchmarks/env.py [--steps 50000] [--anchors DATA_ROOT/anchors/patrolling_sim]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import topo_gym  # noqa: E402,F401
from extraction import save_graph  # noqa: E402
from extraction.graph import MapInfo, build_graph  # noqa: E402
from topo_base.data import anchors_dir  # noqa: E402


def steps_per_second(env, steps: int, masked: bool) -> float:
    """Steps per second of ``env.step`` alone: resets (and their O(N) set-up) are not timed."""
    obs, info = env.reset(seed=0)
    clock = time.perf_counter
    spent = 0.0
    for i in range(steps):
        if masked:
            mask = info["action_mask"]
            legal = [a for a in range(8) if mask[a]]
            action = legal[i % len(legal)]
        else:
            action = i % 2
        t = clock()
        obs, r, term, trunc, info = env.step(action)
        spent += clock() - t
        if term or trunc:
            obs, info = env.reset()
    return steps / spent


def grid_graph(side: int):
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=50_000)
    ap.add_argument("--anchors", type=Path, default=anchors_dir(must_exist=False))
    args = ap.parse_args()
    broughton = args.anchors / "maps/broughton/broughton.graph"
    cart = steps_per_second(gym.make("CartPole-v1"), args.steps, masked=False)
    local = steps_per_second(
        gym.make("TopoPatrol-v0", map=broughton, n_agents=4), args.steps, masked=True
    )
    glob = steps_per_second(
        gym.make("TopoPatrol-v0", map=broughton, n_agents=4, observation="global"),
        args.steps,
        masked=True,
    )
    with tempfile.TemporaryDirectory() as tmp:
        small, big = Path(tmp) / "g50.graph", Path(tmp) / "g5000.graph"
        save_graph(grid_graph(7), small)  # 49 vertices
        save_graph(grid_graph(71), big)  # 5041 vertices
        s_small = steps_per_second(
            gym.make("TopoPatrol-v0", map=small, n_agents=4), args.steps, True
        )
        s_big = steps_per_second(gym.make("TopoPatrol-v0", map=big, n_agents=4), args.steps, True)
    print("| env | steps/s | ratio | target |")
    print("|---|---|---|---|")
    print(f"| CartPole-v1 | {cart:,.0f} | 1.00 | reference |")
    print(
        f"| TopoPatrol-v0 broughton, 4 agents, local | {local:,.0f} | {local / cart:.2f} | >= 0.5 |"
    )
    print(
        f"| TopoPatrol-v0 broughton, 4 agents, global | {glob:,.0f} | {glob / cart:.2f} | >= 0.25 |"
    )
    print(f"| grid 49 vertices, 4 agents | {s_small:,.0f} | {s_small / cart:.2f} | |")
    print(
        f"| grid 5,041 vertices, 4 agents | {s_big:,.0f} | {s_big / cart:.2f} | "
        f">= 0.8x the 49-vertex grid: {s_big / s_small:.2f} |"
    )


if __name__ == "__main__":
    main()
