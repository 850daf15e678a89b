"""Watch a team patrol: one episode of a strategy or a trained model, drawn as a GIF,
its metrics printed (the habit of rl-zoo's enjoy script).

    python -m agents.enjoy --map office --agents 2 --policy CR -o out/enjoy
    python -m agents.enjoy --policy ppo:runs/office/model.zip -o out/enjoy

A ``ppo:RUN/model.zip`` given without ``--map`` and ``--agents`` plays on its run's
map and team size, with its env settings (the run's ``config.yaml``); a run on several
maps or team sizes plays its first of each, as its report's GIF does. Writes
``OUT/<map>-<policy>.gif`` and ``OUT/<map>-<policy>-metrics.json``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from agents.evaluation.grid import policy_of
from agents.training.config import env_grid, env_kwargs, run_config
from agents.training.report import GIF_FRAMES, policy_gif
from agents.training.scores import make_eval_env
from topo_base.atomic import atomic_write_text
from topo_base.cli import Parser, run_main
from topo_gym.maps import resolve

__all__ = ["enjoy", "main"]


def enjoy(
    policy: str,
    out: Path,
    map_arg: str | None = None,
    n_agents: int | None = None,
    horizon: float | None = None,
    seed: int = 0,
    frames: int = GIF_FRAMES,
) -> dict:
    """Play one episode of ``policy`` (a strategy name or ``ppo:PATH``) from ``seed``
    and write its GIF and metrics into ``out``; returns the record written. Without
    ``map_arg`` and ``n_agents`` a model plays on its run's map and team size (the first
    of each of a mixed run)."""
    if not (isinstance(frames, int) and frames >= 1):
        raise ValueError(f"--frames must be an integer >= 1, got {frames!r}")
    found = run_config(policy)
    run = found[1] if found is not None else None
    if (map_arg is None or n_agents is None) and run is None:
        raise ValueError(
            "give --map and --agents (only a ppo:RUN/model.zip saved with its run's "
            "config.yaml knows its own)"
        )
    player = policy_of(policy)
    env_block = dict(run["env"]) if run is not None else {}
    maps, sizes = env_grid(env_block)
    if len(maps) > 1 or len(sizes) > 1:  # a mixed run: its first pair, as its report's GIF
        env_block["map"], env_block["n_agents"] = maps[0], sizes[0]
    if map_arg is not None:
        env_block["map"] = map_arg
    if n_agents is not None:
        env_block["n_agents"] = n_agents
    if horizon is not None:
        env_block["horizon"] = horizon
    env_block["observation"] = getattr(player, "observation", "local")
    source = resolve(env_kwargs(env_block).get("map"))
    env = make_eval_env(env_block, source, render_mode="rgb_array")
    if hasattr(player, "check_env"):
        player.check_env(env, f"map {source.name}")
    name = "ppo" if policy.startswith("ppo:") else policy
    stem = f"{source.name}-{name}"
    out.mkdir(parents=True, exist_ok=True)
    metrics = policy_gif(out / f"{stem}.gif", env, player, seed, frames)
    env.close()
    record = {
        "map": source.name,
        "n_agents": env.n_agents,
        "policy": policy,
        "seed": seed,
        "horizon": env.horizon_ticks * env.seconds_per_tick,
        "gif": str(out / f"{stem}.gif"),
        **{k: float(v) for k, v in metrics.items()},
    }
    atomic_write_text(out / f"{stem}-metrics.json", json.dumps(record, indent=2) + "\n")
    return record


def main(argv: list[str] | None = None) -> int:
    p = Parser(
        prog="python -m agents.enjoy",
        description="Play one episode of a strategy or a trained model; write its GIF "
        "and metrics, print the metrics.",
    )
    p.add_argument("--policy", required=True, help="a strategy name (CR, TSP, ...) or ppo:PATH")
    p.add_argument("--map", help="bundled map name or path (default: a model's run's map)")
    p.add_argument("--agents", type=int, help="team size (default: a model's run's)")
    p.add_argument("--horizon", type=float, help="simulated seconds (default: 1800, or the run's)")
    p.add_argument("--seed", type=int, default=0, help="start positions and tie-breaks")
    p.add_argument("--frames", type=int, default=GIF_FRAMES, help="frames of the GIF")
    p.add_argument("-o", "--output", type=Path, default=Path("out/enjoy"), help="output folder")

    def body() -> str:
        args = p.parse_args(argv)
        rec = enjoy(
            args.policy, args.output, args.map, args.agents, args.horizon, args.seed, args.frames
        )
        return (
            f"{rec['map']}, {rec['n_agents']} agents, {args.policy}, {rec['horizon']:g} s: "
            f"AGI {rec['agi']:.1f} s, WI {rec['wi']:.1f} s, {rec['visits']:.0f} visits "
            f"-> {rec['gif']}"
        )

    return run_main("agents.enjoy", body, errors=(ValueError, OSError, ImportError))


if __name__ == "__main__":
    sys.exit(main())
