"""``topo-train CONFIG.yaml [-o RUN_DIR] [--resume]``: MaskablePPO on TopoPatrol-v0.

See :mod:`agents.training.train` for what a run folder holds, ``--resume`` and Ctrl-C,
and :mod:`agents.training.config` for the config.
"""

from __future__ import annotations

import sys
from pathlib import Path

from topo_base.cli import EXIT_INTERRUPTED, Parser, run_main

from .train import Interrupted, train


def main(argv: list[str] | None = None) -> int:
    p = Parser(prog="topo-train", description=__doc__.split("\n\n")[0])
    p.add_argument("config", type=Path)
    p.add_argument("-o", "--output", type=Path, help="run folder (default runs/<config name>)")
    p.add_argument("--resume", action="store_true", help="continue from the newest checkpoint")

    def body() -> str:
        args = p.parse_args(argv)
        run_dir = args.output or Path("runs") / args.config.stem
        model = train(args.config, run_dir, args.resume)
        return f"saved {model} (evaluate it: topo-eval --policies ppo:{model} ...)"

    try:  # a Ctrl-C before or after training (setting up, the last save) is run_main's
        return run_main("topo-train", body, errors=(ValueError, OSError, ImportError))
    except Interrupted as exc:  # during training: a checkpoint was saved
        print(f"topo-train: {exc} (continue with --resume)", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
