"""A short patrol on a bundled map: GIF + metrics (``make demo``).

Two agents follow a simple greedy rule (go to the neighbour with the highest
shared idleness, ties to the lowest direction index) for a few simulated
minutes; the run is recorded as an animated GIF and its metrics as JSON. The
GIF's frames are evenly spaced in simulated time (``horizon / frames`` apart),
agents in transit drawn along their edges' routes.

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
from topo_base.config import is_integer
from topo_gym.render import frame_palette


def greedy_action(obs: dict, mask: np.ndarray) -> int:
    """Legal direction whose neighbour has the highest idleness."""
    idle = np.where(mask, obs["neighbor_idleness"], -np.inf)
    return int(np.argmax(idle))


def record(env: gym.Env, seed: int, frames: int) -> tuple[list[np.ndarray], dict]:
    """Run the greedy policy for one episode; (``frames`` pictures at ticks
    ``k * horizon / frames``, the last step's metrics).

    A step runs the clock from one decision to the next arrival, and nothing but the
    agents' progress and the idleness changes in between: from the state before the step
    (origins, last visits) and after it (destinations, departure and arrival ticks) every
    frame inside the step is drawn exactly.
    """
    u = env.unwrapped
    sim = u.sim
    obs, info = env.reset(seed=seed)
    renderer = u.rendering.renderer()
    times = np.arange(frames) * (u.horizon_ticks / frames)
    pictures: list[np.ndarray] = []
    truncated = False
    while not truncated:
        origin, last_visit = list(sim.position), np.asarray(sim.last_visit)
        obs, _, _, truncated, info = env.step(greedy_action(obs, info["action_mask"]))
        while len(pictures) < frames and times[len(pictures)] < sim.tick:
            t = float(times[len(pictures)])
            pictures.append(
                renderer.draw(t, last_visit, origin, sim.destination, sim.departed, sim.arrival)
            )
    return pictures, {k: float(v) for k, v in info["metrics"].items()}


def run(map_name: str, agents: int, horizon: float, seed: int, frames: int, out: Path) -> dict:
    if not (is_integer(frames) and frames >= 1):
        raise ValueError(f"--frames must be an integer >= 1, got {frames!r}")
    env = gym.make(
        "TopoPatrol-v0", map=map_name, n_agents=agents, horizon=horizon, render_mode="rgb_array"
    )
    pictures, metrics = record(env, seed, frames)
    env.close()
    out.mkdir(parents=True, exist_ok=True)
    name = Path(map_name).stem
    gif = out / f"{name}-patrol.gif"
    write_gif(gif, pictures, fps=env.metadata["render_fps"])
    result = {
        "map": map_name,
        "n_agents": agents,
        "horizon": horizon,
        "seed": seed,
        "policy": "greedy neighbour idleness",
        **metrics,
    }
    atomic_write_text(out / f"{name}-patrol-metrics.json", json.dumps(result, indent=2) + "\n")
    return result


def write_gif(path: Path, frames: list[np.ndarray], fps: int) -> None:
    """Animated GIF with pillow, written atomically; every frame on one palette
    (:func:`~topo_gym.render.frame_palette`), so a colour means the same idleness in each."""
    from PIL import Image

    if not frames:
        raise ValueError("no frames to write")
    palette = Image.new("P", (1, 1))
    palette.putpalette(frame_palette().ravel().tolist())
    images = [
        Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames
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
