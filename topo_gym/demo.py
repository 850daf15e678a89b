"""A short patrol on a bundled map: GIF + metrics (``make demo``).

Two agents follow a simple greedy rule (go to the neighbour with the highest
shared idleness, ties to the lowest direction index) for a few simulated
minutes; the run is recorded as an animated GIF and its metrics as JSON.

    python -m topo_gym.demo --map office --agents 2 --horizon 300 -o out/demo
"""

from __future__ import annotations

import argparse
import io
import json
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import topo_gym  # noqa: F401  (registers the env)
from topo_base.atomic import atomic_write_bytes, atomic_write_text


def greedy_action(obs: dict, mask: np.ndarray) -> int:
    """Legal direction whose neighbour has the highest idleness."""
    idle = np.where(mask, obs["neighbor_idleness"], -np.inf)
    return int(np.argmax(idle))


def run(map_name: str, agents: int, horizon: float, seed: int, frames: int, out: Path) -> dict:
    env = gym.make(
        "TopoPatrol-v0", map=map_name, n_agents=agents, horizon=horizon, render_mode="rgb_array"
    )
    obs, info = env.reset(seed=seed)
    pictures = []
    every = max(1, int(horizon / frames))  # one frame per `every` simulated seconds
    next_frame = 0.0
    truncated = False
    while not truncated:
        if info["time"] >= next_frame and len(pictures) < frames:
            pictures.append(env.render())
            next_frame += every
        obs, _, _, truncated, info = env.step(greedy_action(obs, info["action_mask"]))
    metrics = {k: float(v) for k, v in info["metrics"].items()}
    env.close()
    out.mkdir(parents=True, exist_ok=True)
    gif = out / f"{map_name}-patrol.gif"
    write_gif(gif, pictures, fps=8)
    record = {
        "map": map_name,
        "n_agents": agents,
        "horizon": horizon,
        "seed": seed,
        "policy": "greedy neighbour idleness",
        **metrics,
    }
    atomic_write_text(out / f"{map_name}-patrol-metrics.json", json.dumps(record, indent=2) + "\n")
    return record


def write_gif(path: Path, frames: list[np.ndarray], fps: int) -> None:
    """Animated GIF with pillow, written atomically."""
    from PIL import Image

    if not frames:
        raise ValueError("no frames to write")
    images = [
        Image.fromarray(f).convert("P", palette=Image.Palette.ADAPTIVE, colors=64) for f in frames
    ]
    buf = io.BytesIO()
    images[0].save(
        buf,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=int(1000 / fps),
        loop=0,
        optimize=True,
    )
    atomic_write_bytes(path, buf.getvalue())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--map", default="office")
    ap.add_argument("--agents", type=int, default=2)
    ap.add_argument("--horizon", type=float, default=300.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--frames", type=int, default=100)
    ap.add_argument("-o", "--output", type=Path, default=Path("out/demo"))
    args = ap.parse_args(argv)
    try:
        rec = run(args.map, args.agents, args.horizon, args.seed, args.frames, args.output)
    except ValueError as exc:
        print(f"topo_gym.demo: error: {exc}", file=sys.stderr)
        return 2
    print(
        f"{args.map}, {args.agents} agents, {args.horizon:g} s: AGI {rec['agi']:.1f} s, "
        f"WI {rec['wi']:.1f} s, {rec['visits']:.0f} visits -> {args.output}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
