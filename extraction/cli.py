"""``topo-extract MAP -o OUT.graph``: a grid map to a patrol graph, from the shell."""

from __future__ import annotations

import argparse
import math
import os
import sys
import warnings
from pathlib import Path

from topo_base.atomic import check_target
from topo_base.cli import Parser, parse_set
from topo_base.config import did_you_mean


def build_parser() -> argparse.ArgumentParser:
    p = Parser(
        prog="topo-extract",
        description="Extract the topological graph of a ROS grid map (YAML + image, or a bare "
        "image) and write it in patrolling_sim's .graph format.",
    )
    p.add_argument(
        "map",
        help="ROS map YAML, image (PGM/PNG), or a bundled map name (a clean plan: the plan "
        "preset unless --config)",
    )
    p.add_argument("-o", "--output", required=True, type=Path, help="OUT.graph (or OUT.json)")
    p.add_argument(
        "--config",
        type=Path,
        help="YAML of extraction parameters, or a preset's name (plan: a clean floor plan)",
    )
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
    from topo_base.atomic import atomic_write_many

    from .bundled import CONFIG as BUNDLED_CONFIG
    from .bundled import is_bundled_name, resolve_map
    from .graph import SUPPORTED_SUFFIXES, graph_text
    from .params import make_params
    from .pipeline import extract
    from .render import overlay, png_bytes
    from .warm import compiled_kernels

    args = build_parser().parse_args(argv)
    if args.output.suffix.lower() not in SUPPORTED_SUFFIXES:
        raise ValueError(f"{args.output}: output must end in .graph or .json")
    if args.json is not None and args.json.suffix.lower() != ".json":
        raise ValueError(f"{args.json}: --json output must end in .json")
    if args.png is not None and args.png.suffix.lower() != ".png":
        raise ValueError(f"{args.png}: --png output must end in .png")
    overrides = parse_set(args.set)
    if args.resolution is not None:
        if not (math.isfinite(args.resolution) and args.resolution > 0):
            raise ValueError(f"--resolution must be a number > 0 (m/px), got {args.resolution}")
        overrides["resolution"] = args.resolution
    source = resolve_map(args.map)
    _check_map_name(args.map, source)
    # a bundled map (given by name) is a clean plan: its own preset unless --config
    bundled = is_bundled_name(args.map)
    config = BUNDLED_CONFIG if args.config is None and bundled else args.config
    params = make_params(config, overrides_label="--set", **overrides)
    _check_destinations(
        [out for out in (args.output, args.json, args.png) if out is not None],
        _input_files(source, params.load.image) + ([args.config] if args.config else []),
    )
    ex = extract(source, params)
    # Everything is computed before anything is written, and written all or nothing.
    files = [(args.output, graph_text(ex.graph, args.output).encode())]
    if args.json:
        files.append((args.json, graph_text(ex.graph, args.json).encode()))
    if args.png:
        files.append((args.png, png_bytes(overlay(ex.grid.classes, ex.graph, ex.skeleton))))
    atomic_write_many(files)
    g = ex.graph
    stages = " ".join(f"{k}={v * 1000:.0f}ms" for k, v in ex.timings.items())
    compiled = compiled_kernels()
    note = (
        f" (includes compiling the numba kernels {', '.join(compiled)}: first run only, "
        f"later runs load them from the cache)"
        if compiled
        else ""
    )
    return (
        f"{args.map}: {g.n_vertices} vertices, {g.n_edges} edges, "
        f"{g.total_length_m():.1f} m of edges; {stages}{note}"
    )


def _check_map_name(given: str, source: Path) -> None:
    """A ValueError with a did-you-mean for a missing map given as a bare name (no
    folder, no file suffix): it was meant as a bundled map, as the env reads names."""
    from .bundled import bundled_names
    from .load import IMAGE_SUFFIXES

    if (
        source.exists()
        or os.sep in given
        or source.suffix.lower() in (".yaml", ".yml", *IMAGE_SUFFIXES)
    ):
        return
    names = bundled_names()
    raise ValueError(
        f"unknown map '{given}'{did_you_mean(given, names)} (a map file, or a bundled map: "
        f"{', '.join(names)})"
    )


def _input_files(source: Path, image: str | None) -> list[Path]:
    """The map file and, for a map YAML, the image it names (when they can be found)."""
    from .load import read_map_yaml

    files = [source]
    if source.suffix.lower() in (".yaml", ".yml") and source.is_file():
        try:
            files.append(read_map_yaml(source, image)[0])
        except ValueError:
            pass  # extract() reports it
    return files


def _same_file(a: Path, b: Path) -> bool:
    # realpath, not Path.resolve: that raises RuntimeError on a symbolic link loop
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):
        return False


def _check_destinations(outputs: list[Path], inputs: list[Path]) -> None:
    """Every output can be written and is neither an input nor another output, checked
    before anything is written so that a failure leaves no partial output."""
    for k, out in enumerate(outputs):
        if not out.parent.is_dir():
            raise ValueError(f"{out}: output folder {out.parent} does not exist")
        if out.is_dir():
            raise ValueError(f"{out}: is a folder; give a file name")
        check_target(out)  # a symbolic link loop; before the extraction, not at the write
        if not os.access(out.parent, os.W_OK):
            raise ValueError(f"{out}: cannot write into {out.parent} (permission denied)")
        for other in inputs:
            if _same_file(out, other):
                raise ValueError(f"{out}: is an input ({other}); writing it would destroy it")
        for other in outputs[:k]:
            if _same_file(out, other):
                raise ValueError(f"{out}: given for two outputs; give each its own file")


def main(argv: list[str] | None = None) -> int:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)  # the map's problems, once each run
        try:
            summary = run(argv)
        except SystemExit as exc:  # --help, --version
            if exc.code not in (0, None):
                raise
            return 0
        except (ValueError, OSError) as exc:
            summary, error = None, str(exc)
        except MemoryError:
            summary, error = None, "out of memory; crop or downsample the map"
        except KeyboardInterrupt:  # outputs are written atomically: none is half written
            print("topo-extract: interrupted", file=sys.stderr)
            return 130
    for warning in caught:  # one line each, not Python's two with the source line
        if issubclass(warning.category, UserWarning):
            print(f"topo-extract: warning: {warning.message}", file=sys.stderr)
    if summary is None:
        print(f"topo-extract: error: {error}", file=sys.stderr)
        return 2
    print(summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
