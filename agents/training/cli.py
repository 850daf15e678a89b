"""``topo-train CONFIG.yaml [-o RUN_DIR] [--resume]``: MaskablePPO on TopoPatrol-v0.

See :mod:`agents.training.train` for what a run folder holds, ``--resume`` and Ctrl-C,
and :mod:`agents.training.config` for the config.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .train import Interrupted, train


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        raise ValueError(message)


def main(argv: list[str] | None = None) -> int:
    p = _Parser(prog="topo-train", description=__doc__.split("\n\n")[0])
    p.add_argument("config", type=Path)
    p.add_argument("-o", "--output", type=Path, help="run folder (default runs/<config name>)")
    p.add_argument("--resume", action="store_true", help="continue from the newest checkpoint")
    try:
        args = p.parse_args(argv)
        run_dir = args.output or Path("runs") / args.config.stem
        model = train(args.config, run_dir, args.resume)
    except (ValueError, OSError, ImportError) as exc:
        print(f"topo-train: error: {exc}", file=sys.stderr)
        return 2
    except Interrupted as exc:
        print(f"topo-train: {exc} (continue with --resume)", file=sys.stderr)
        return 130
    except KeyboardInterrupt:  # before or after training: setting up, the last save
        print("topo-train: interrupted", file=sys.stderr)
        return 130
    print(f"saved {model} (evaluate it: topo-eval --policies ppo:{model} ...)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
