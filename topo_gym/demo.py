"""A short patrol on a bundled map: GIF + metrics (``make demo``).

Two agents follow a simple greedy rule (go to the neighbour with the highest
shared idleness, ties to the lowest direction index) for a few simulated
minutes; the run is recorded as an animated GIF and its metrics as JSON. The
GIF's frames are evenly spaced in simulated time (``horizon / frames`` apart),
agents in transit drawn along their edges' routes. :func:`record` takes any act
function ``(obs, info) -> action``: ``agents.enjoy`` and ``topo-train``'s ``team.gif``
record their strategies and models through it.

    python -m topo_gym.demo --map office --agents 2 --horizon 300 -o out/demo
"""

from __future__ import annotations

import io
import json
import sys
from collections.abc import Callable
from pathlib import Path

import cv2
import gymnasium as gym
import numpy as np

import topo_gym  # noqa: F401  (registers the env)
from topo_base.atomic import atomic_write_bytes, atomic_write_text
from topo_base.cli import Parser, run_main
from topo_base.config import is_integer
from topo_gym.render import frame_palette


def greedy_action(obs: dict, mask: np.ndarray) -> int:
    """Legal direction whose neighbour has the highest idleness."""
    idle = np.where(mask, obs["neighbor_idleness"], -np.inf)
    return int(np.argmax(idle))


def greedy_policy(obs: dict, info: dict) -> int:
    """:func:`greedy_action` as an act function ``(obs, info) -> action``."""
    return greedy_action(obs, info["action_mask"])


#: what decides: ``(obs, info) -> action`` of the agent ``info["agent"]`` deciding now
ActFn = Callable[[dict, dict], int]
#: called after each ``env.reset(seed=seed)`` as ``on_reset(env, seed)`` (a strategy's
#: :meth:`~agents.strategies.Policy.reset`)
ResetFn = Callable[[gym.Env, int], None]


def record(
    env: gym.Env,
    seed: int,
    frames: int,
    act: ActFn = greedy_policy,
    on_reset: ResetFn | None = None,
) -> tuple[list[np.ndarray], dict[str, float]]:
    """Run ``act`` (by default the greedy rule) for one episode of ``env`` (made with
    ``render_mode="rgb_array"``) from ``seed``; returns (``frames`` pictures at ticks
    ``k * horizon / frames``, k = 0..frames-1, the last step's metrics).

    A step runs the clock from one decision to the next arrival, and nothing but the
    agents' progress and the idleness changes in between: from the state before the step
    (origins, last visits) and after it (destinations, departure and arrival ticks) every
    frame inside the step is drawn exactly. The last visits are mirrored in an array
    updated at the agents' vertices after each step (a visit happens only where an agent
    arrives), so a step costs O(agents), not O(vertices), beyond the frames it draws.
    """
    if not (is_integer(frames) and frames >= 1):
        raise ValueError(f"frames must be an integer >= 1, got {frames!r}")
    u = env.unwrapped
    sim = u.sim
    obs, info = env.reset(seed=seed)
    if on_reset is not None:
        on_reset(env, seed)
    renderer = u.rendering.renderer()
    times = np.arange(frames) * (u.horizon_ticks / frames)
    last_visit = np.array(sim.last_visit)  # a copy: as it stands from this tick to the next arrival
    pictures: list[np.ndarray] = []
    truncated = False
    while not truncated:
        origin = list(sim.position)
        obs, _, _, truncated, info = env.step(act(obs, info))
        while len(pictures) < frames and times[len(pictures)] < sim.tick:
            t = float(times[len(pictures)])
            pictures.append(
                renderer.draw(t, last_visit, origin, sim.destination, sim.departed, sim.arrival)
            )
        if len(pictures) < frames:
            for v in sim.position:
                last_visit[v] = sim.last_visit[v]
    return pictures, {k: float(v) for k, v in info["metrics"].items()}


def record_gif(
    path: Path,
    env: gym.Env,
    seed: int,
    frames: int,
    act: ActFn = greedy_policy,
    on_reset: ResetFn | None = None,
    fps: int | None = None,
    side: int | None = None,
) -> dict[str, float]:
    """:func:`record` one episode into the GIF ``path`` (:func:`write_gif`; ``fps``
    defaults to the env's ``render_fps``); returns the episode's metrics."""
    pictures, metrics = record(env, seed, frames, act, on_reset)
    write_gif(path, pictures, fps=fps or env.metadata["render_fps"], side=side)
    return metrics


def run(map_name: str, agents: int, horizon: float, seed: int, frames: int, out: Path) -> dict:
    """Record the greedy patrol into ``out`` (``<map>-patrol.gif`` and
    ``<map>-patrol-metrics.json``); returns the metrics record written."""
    if not (is_integer(frames) and frames >= 1):
        raise ValueError(f"--frames must be an integer >= 1, got {frames!r}")
    env = gym.make(
        "TopoPatrol-v0", map=map_name, n_agents=agents, horizon=horizon, render_mode="rgb_array"
    )
    pictures, metrics = record(env, seed, frames)
    env.close()
    out.mkdir(parents=True, exist_ok=True)
    name = Path(map_name).stem
    write_gif(out / f"{name}-patrol.gif", pictures, fps=env.metadata["render_fps"])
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


def fit(picture: np.ndarray, side: int) -> np.ndarray:
    """``picture`` scaled down (area-averaged) so that its long side is at most ``side``
    pixels; unchanged if it already is."""
    h, w = picture.shape[:2]
    if max(h, w) <= side:
        return picture
    f = side / max(h, w)
    size = (max(1, round(w * f)), max(1, round(h * f)))
    return cv2.resize(picture, size, interpolation=cv2.INTER_AREA)


def write_gif(path: Path, frames: list[np.ndarray], fps: int, side: int | None = None) -> None:
    """Animated GIF with pillow, written atomically; every frame on one palette
    (:func:`~topo_gym.render.frame_palette`), so a colour means the same idleness in each.
    With ``side`` the frames are first scaled down to a long side of at most ``side``
    pixels (:func:`fit`: a smaller GIF, encoded several times faster)."""
    from PIL import Image

    if not frames:
        raise ValueError("no frames to write")
    if side is not None:
        frames = [fit(f, side) for f in frames]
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
    p = Parser(prog="python -m topo_gym.demo", description=__doc__)
    p.add_argument("--map", default="office", help="bundled map name or path")
    p.add_argument("--agents", type=int, default=2, help="team size")
    p.add_argument("--horizon", type=float, default=300.0, help="simulated seconds")
    p.add_argument("--seed", type=int, default=0, help="start positions")
    p.add_argument("--frames", type=int, default=100, help="frames of the GIF")
    p.add_argument("-o", "--output", type=Path, default=Path("out/demo"), help="output folder")

    def body() -> str:
        args = p.parse_args(argv)
        rec = run(args.map, args.agents, args.horizon, args.seed, args.frames, args.output)
        return (
            f"{args.map}, {args.agents} agents, {args.horizon:g} s: AGI {rec['agi']:.1f} s, "
            f"WI {rec['wi']:.1f} s, {rec['visits']:.0f} visits -> {args.output}"
        )

    return run_main("topo_gym.demo", body, errors=(ValueError, OSError))


if __name__ == "__main__":
    sys.exit(main())
