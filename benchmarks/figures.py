"""Render the paper's figure view for patrolling_sim's anchor maps (``make figures``).

The anchor maps are not ours to commit, so the pictures go to a local folder.

    python benchmarks/figures.py --anchors DIR [-o out/figures]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

if __name__ == "__main__":  # this folder holds a module named like the package: off the path
    here = Path(__file__).resolve().parent
    sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != here]

from extraction import extract  # noqa: E402
from extraction.render import overlay, write_png  # noqa: E402

CONFIGS = Path(__file__).resolve().parents[1] / "configs" / "maps"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--anchors", type=Path, required=True, help="patrolling_sim anchor folder")
    ap.add_argument("-o", "--output", type=Path, default=Path("out/figures"))
    args = ap.parse_args(argv)
    maps = sorted((args.anchors / "maps").glob("*/*.yaml"))
    if not maps:
        print(
            f"benchmarks/figures.py: error: no maps under {args.anchors / 'maps'} "
            "(expected <name>/<name>.yaml: patrolling_sim's anchor folder)",
            file=sys.stderr,
        )
        return 2
    args.output.mkdir(parents=True, exist_ok=True)
    for yaml_path in maps:
        name = yaml_path.stem
        config = CONFIGS / f"{name}.yaml"
        ex = extract(yaml_path, config if config.is_file() else None)
        out = args.output / f"{name}-graph.png"
        write_png(out, overlay(ex.grid.classes, ex.graph, ex.skeleton))
        print(f"{out}: {ex.graph.n_vertices} vertices, {ex.graph.n_edges} edges")
    return 0


if __name__ == "__main__":
    sys.exit(main())
