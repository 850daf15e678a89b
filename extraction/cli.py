"""``topo-extract MAP -o OUT.graph``: a grid map to a patrol graph, from the shell."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import yaml


def _parse_set(items: list[str]) -> dict:
    out: dict = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"--set {item!r}: expected key=value")
        try:
            parsed = yaml.safe_load(value)
        except yaml.YAMLError:
            raise ValueError(
                f"--set {item!r}: value is not a number, list, bool or string"
            ) from None
        if isinstance(parsed, str):
            try:  # YAML 1.1 reads "1e1" as a string; a number is meant
                parsed = float(parsed)
            except ValueError:
                pass
        out[key.strip()] = parsed
    return out


class _Parser(argparse.ArgumentParser):
    """argparse that raises instead of printing usage, so errors stay one line."""

    def error(self, message: str):
        raise ValueError(message)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="topo-extract",
        description="Extract the topological graph of a ROS grid map (YAML + image, or a bare "
        "image) and write it in patrolling_sim's .graph format.",
    )
    p.add_argument("map", help="ROS map YAML, image (PGM/PNG), or a bundled map name")
    p.add_argument("-o", "--output", required=True, type=Path, help="OUT.graph (or OUT.json)")
    p.add_argument("--config", type=Path, help="YAML of extraction parameters")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one parameter (repeatable), e.g. --set min_distance=2",
    )
    p.add_argument("--json", type=Path, help="also write the JSON graph (with edge paths)")
    p.add_argument("--png", type=Path, help="also write the overlay picture")
    p.add_argument("--resolution", type=float, help="m/px for bare images (default 0.05)")
    return p


def run(argv: list[str] | None = None) -> str:
    """Run the command; returns its one-line summary. Raises ValueError on bad input."""
    from .bundled import resolve_map
    from .graph_io import SUPPORTED_SUFFIXES, save_graph
    from .pipeline import extract, make_params
    from .render import overlay, write_png

    args = build_parser().parse_args(argv)
    if args.output.suffix.lower() not in SUPPORTED_SUFFIXES:
        raise ValueError(f"{args.output}: output must end in .graph or .json")
    if args.json is not None and args.json.suffix.lower() != ".json":
        raise ValueError(f"{args.json}: --json output must end in .json")
    # Check every destination before writing any, so a failure leaves no partial output.
    for out in (args.output, args.json, args.png):
        if out is not None and not out.parent.is_dir():
            raise ValueError(f"{out}: output folder {out.parent} does not exist")
    overrides = _parse_set(args.set)
    if args.resolution is not None:
        if not (math.isfinite(args.resolution) and args.resolution > 0):
            raise ValueError(f"--resolution must be a number > 0 (m/px), got {args.resolution}")
        overrides["resolution"] = args.resolution
    params = make_params(args.config, overrides_label="--set", **overrides)
    ex = extract(resolve_map(args.map), params)
    picture = overlay(ex.grid.classes, ex.graph, ex.skeleton) if args.png else None
    # Everything is computed before anything is written; each write is atomic.
    save_graph(ex.graph, args.output)
    if args.json:
        save_graph(ex.graph, args.json)
    if picture is not None:
        write_png(args.png, picture)
    g = ex.graph
    stages = " ".join(f"{k}={v * 1000:.0f}ms" for k, v in ex.timings.items())
    return (
        f"{args.map}: {g.n_vertices} vertices, {g.n_edges} edges, "
        f"{g.total_length_m():.1f} m of edges; {stages}"
    )


def main(argv: list[str] | None = None) -> int:
    try:
        print(run(argv))
    except (ValueError, OSError) as exc:
        print(f"topo-extract: error: {exc}", file=sys.stderr)
        return 2
    except MemoryError:
        print("topo-extract: error: out of memory; crop or downsample the map", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
