"""topo-train: train MaskablePPO on TopoPatrol-v0, from a config file or from a map.

    topo-train CONFIG.yaml [-o RUN_DIR] [--resume] [--steps N] [--set KEY=VALUE ...]
    topo-train --map MAP --agents K [-o RUN_DIR] [--steps N] [--set KEY=VALUE ...]
    topo-train --map A --map B --agents 1 2 4 [-o RUN_DIR] ...   (one policy, every pair)
    topo-train CONFIG.yaml --sweep SWEEP.yaml [-o DIR] [--resume] [--address ADDR]

See agents.training.train for what a run folder holds (the model card README.md among
it), --resume and Ctrl-C, and agents.training.config for the config; --map builds the
same config from the committed default (configs/train/default.yaml); --sweep runs a
Ray Tune search over the config's values (agents.training.sweep, docs/ray.md).
"""

from __future__ import annotations

import sys
from pathlib import Path

from topo_base.cli import EXIT_INTERRUPTED, Parser, parse_set, run_main

from .config import config_for_map, load_config
from .sweep import SweepIncomplete, run_sweep
from .train import Interrupted, train_config

#: exit status of a sweep whose trials failed
EXIT_TRIALS_FAILED = 1


def main(argv: list[str] | None = None) -> int:
    p = Parser(
        prog="topo-train",
        description="Train a shared MaskablePPO policy on TopoPatrol-v0 from a config file, "
        "or from a map (--map, --agents) with the default config; writes the model, "
        "best_model.zip and a report (README.md) into the run folder.",
    )
    p.add_argument("config", type=Path, nargs="?", help="training config YAML")
    p.add_argument(
        "--map",
        action="append",
        help="instead of a config: a ROS map YAML, an image, a .graph/.json or a bundled "
        "name; repeat it to train one policy on several maps (a map drawn per episode)",
    )
    p.add_argument(
        "--agents",
        type=int,
        nargs="+",
        help="team size (with --map); several (--agents 1 2 4): a team size drawn per episode",
    )
    p.add_argument(
        "-o", "--output", type=Path, help="run folder (default runs/<config or map name>)"
    )
    p.add_argument("--resume", action="store_true", help="continue from the newest checkpoint")
    p.add_argument(
        "--steps", type=int, help="total timesteps (default: the config's defaults.total_timesteps)"
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a config value (repeatable), e.g. --set ppo.learning_rate=1e-4",
    )
    p.add_argument(
        "--sweep",
        type=Path,
        help="a Ray Tune search over the config's values (sweep YAML, docs/ray.md); "
        "-o is then the sweep's folder (default runs/<sweep name>)",
    )
    p.add_argument("--address", help="with --sweep: the Ray cluster to join (auto, HOST:PORT)")

    def body() -> str:
        args = p.parse_args(argv)
        overrides = parse_set(args.set)
        if args.steps is not None:
            overrides["defaults.total_timesteps"] = args.steps
        if args.config is not None:
            if args.map is not None or args.agents is not None:
                raise ValueError("give a CONFIG.yaml or --map and --agents, not both")
            cfg = load_config(args.config, overrides)
            where = f"{args.config} with --set" if overrides else str(args.config)
            name = args.config.stem
        elif args.map is not None and args.agents is not None:
            cfg = config_for_map(args.map, args.agents, overrides)
            where = "--map/--agents/--set" if overrides else "--map/--agents"
            stems = "-".join(Path(m).stem for m in args.map)
            name = f"{stems}-{'-'.join(map(str, args.agents))}agents"
        else:
            raise ValueError("give a CONFIG.yaml, or --map MAP and --agents K")
        if args.sweep is not None:
            out = args.output or Path("runs") / args.sweep.stem
            results = run_sweep(cfg, where, args.sweep, out, args.resume, args.address)
            return f"sweep finished: {results} (each trial's run folder in {out / 'runs'})"
        if args.address is not None:
            raise ValueError("--address is for --sweep; add --sweep SWEEP.yaml or drop it")
        run_dir = args.output or Path("runs") / name
        model = train_config(cfg, where, run_dir, args.resume)
        return (
            f"saved {model}; report {run_dir / 'README.md'} (evaluate it: topo-eval "
            f"--policies ppo:{model} -o out/eval/{run_dir.name})"
        )

    try:  # a Ctrl-C before or after training (setting up, the last save) is run_main's
        return run_main("topo-train", body, errors=(ValueError, OSError, ImportError))
    except Interrupted as exc:  # during training: a checkpoint was saved
        print(f"topo-train: {exc} (continue with --resume)", file=sys.stderr)
        return EXIT_INTERRUPTED
    except SweepIncomplete as exc:  # Tune's state is saved: --resume runs the rest
        print(f"topo-train: {exc} (continue with --resume)", file=sys.stderr)
        return EXIT_INTERRUPTED if exc.interrupted else EXIT_TRIALS_FAILED


if __name__ == "__main__":
    sys.exit(main())
