"""``topo-eval``: run a grid of maps x team sizes x policies x seeds and write the results."""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from agents.training.config import env_grid, env_kwargs, run_config
from extraction.bundled import DEFAULT_MAP
from topo_base import data
from topo_base.cli import Parser, run_main
from topo_base.config import finite_number, is_integer, read_mapping, unknown_key
from topo_gym.maps import reads_as_name

from .grid import DEFAULTS, check_unique, evaluate, map_identity


def build_parser() -> argparse.ArgumentParser:
    p = Parser(prog="topo-eval", description=__doc__)
    p.add_argument("--config", type=Path, help="suite YAML (defaults block + maps/agents/policies)")
    p.add_argument(
        "--maps",
        nargs="+",
        help="bundled map names or paths (.graph, .json, .yaml, image) (default: the maps "
        "of the ppo:RUN/model.zip policies' runs)",
    )
    p.add_argument(
        "--agents",
        nargs="+",
        type=int,
        help="team sizes (default: those of the ppo:RUN/model.zip policies' runs)",
    )
    p.add_argument("--policies", nargs="+", help="strategy names, or ppo:PATH for a learned model")
    p.add_argument(
        "--seeds",
        type=int,
        help=f"run seeds 0..N-1: start positions and tie-breaks (default: {DEFAULTS['seeds']})",
    )
    p.add_argument(
        "--horizon",
        type=float,
        help=f"simulated seconds per run (default: {DEFAULTS['horizon']:g})",
    )
    p.add_argument(
        "--warmup",
        type=float,
        help=f"seconds excluded from every figure (default: {DEFAULTS['warmup']:g})",
    )
    p.add_argument("--speed", type=float, help=f"agent speed, m/s (default: {DEFAULTS['speed']:g})")
    p.add_argument(
        "--workers", type=int, help="processes, or Ray tasks at a time (default: all cores)"
    )
    p.add_argument(
        "--backend",
        choices=("pool", "ray"),
        default="pool",
        help="what runs the jobs: a process pool on this machine, or Ray (docs/ray.md)",
    )
    p.add_argument(
        "--address", help="with --backend ray: the Ray cluster to join (auto, HOST:PORT)"
    )
    p.add_argument(
        "--resume", action="store_true", help="keep the rows in OUT/results.csv, run the rest"
    )
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("-o", "--output", type=Path, required=True, help="output folder")
    return p


GRID_WHAT = {"maps": "map", "agents": "team size", "policies": "policy"}
SUITE_KEYS = ("maps", "agents", "policies", "seeds", "horizon", "warmup", "speed")
DEFAULT_KEYS = tuple(DEFAULTS)


def _check_suite_value(key: str, value, where: str) -> None:
    if key in ("maps", "policies"):
        if not (isinstance(value, list) and value and all(isinstance(v, str) for v in value)):
            raise ValueError(f"{where}: {key} must be a list of names or paths, got {value!r}")
    elif key == "agents":
        if not (isinstance(value, list) and value and all(is_integer(v) and v > 0 for v in value)):
            raise ValueError(f"{where}: agents must be a list of team sizes >= 1, got {value!r}")
    elif key == "seeds":
        if not (is_integer(value) and value > 0):
            raise ValueError(
                f"{where}: seeds must be an integer >= 1 (runs seeds 0..N-1), got {value!r}"
            )
    elif not finite_number(value):
        raise ValueError(f"{where}: {key} must be a number, got {value!r}")


def load_suite(path: Path) -> dict:
    """A suite YAML: ``defaults:`` (seeds, horizon, warmup, speed) plus maps/agents/policies.

    Every value is checked (ValueError naming the file and key). Relative map paths
    are resolved from the YAML's folder; a map path starting with ``data:`` is read
    under the data root (:mod:`topo_base.data`).
    """
    doc = read_mapping(path)
    defaults = doc.get("defaults") or {}
    if not isinstance(defaults, dict):
        raise ValueError(f"{path}: 'defaults' must be a mapping of key: value, got {defaults!r}")
    for key in defaults:
        if key not in DEFAULT_KEYS:
            raise unknown_key(f"{path}: defaults", key, DEFAULT_KEYS)
    out = dict(defaults)
    for key, value in doc.items():
        if key in ("defaults", "description"):
            continue
        if key not in SUITE_KEYS:
            raise unknown_key(str(path), key, SUITE_KEYS)
        out[key] = value
    for key, value in out.items():
        _check_suite_value(
            key, value, f"{path}: defaults" if key in defaults and key not in doc else str(path)
        )

    def beside(m: str) -> str:
        return relative_to(m, path.parent)

    _check_unique(out, lambda key: f"{path}: {key}", beside)
    if out.get("maps"):
        out["maps"] = [beside(m) for m in out["maps"]]
    if out.get("policies"):  # ppo:PATH models, like maps, relative to the YAML
        out["policies"] = [
            f"ppo:{beside(p[4:])}" if p.startswith("ppo:") and p[4:] else p for p in out["policies"]
        ]
    return out


def relative_to(m: str, folder: Path) -> str:
    """A config's map (or model) path as read from ``folder``, the config's: ``data:``
    paths under the data root, absolute paths as they are, a name (a bundled map's: no
    folder, no file suffix) as a name unless a file of that name is in ``folder``, any
    other relative path from ``folder``."""
    if m.startswith(data.PREFIX):
        return data.expand(m)
    candidate = folder / m
    is_name = reads_as_name(m, other_suffixes=(".zip",))  # ".zip": a ppo: model's path
    if Path(m).is_absolute() or (is_name and not candidate.exists()):
        return m  # a bundled map's name (a misspelt one gets a did-you-mean)
    return str(candidate.resolve())


def runs_grid(policies: list[str]) -> dict:
    """The maps and team sizes of the runs whose ``ppo:RUN/model.zip`` models are in
    ``policies``, read from each run's config.yaml (``env.map``, ``env.n_agents``, each a
    value or a list; the env's defaults where it gives none), in order, each once; {}
    without such a run."""
    grid: dict = {"maps": [], "agents": []}
    for p in policies:
        found = run_config(p)
        if found is None:
            continue
        maps, sizes = env_grid(env_kwargs(found[1]["env"]))
        for key, values in (
            ("maps", [DEFAULT_MAP if m is None else m for m in maps]),
            ("agents", [int(k) for k in sizes]),
        ):
            grid[key] += [v for v in values if v not in grid[key]]
    return grid if grid["maps"] else {}


def _check_unique(grid: dict, where, locate=str) -> None:
    """Refuse a map, team size or policy given twice (it would be run twice and counted
    as two samples); ``where(key)`` names the option or the file and key, ``locate``
    finds a map's file."""
    for key, what in GRID_WHAT.items():
        if grid.get(key):
            same = (lambda m: map_identity(locate(m))) if key == "maps" else None
            check_unique(where(key), grid[key], what, same)


def run(argv: list[str] | None = None) -> str:
    args = build_parser().parse_args(argv)
    suite = load_suite(args.config) if args.config else {}
    _check_unique(vars(args), lambda key: f"--{key}")
    for key in SUITE_KEYS:
        value = getattr(args, key)
        if value is not None:
            suite[key] = value
    if suite.get("policies") and not (suite.get("maps") and suite.get("agents")):
        # ppo:RUN/model.zip: the run's own map and team size (its config.yaml)
        for key, values in runs_grid(suite["policies"]).items():
            suite.setdefault(key, values)
            suite[key] = suite[key] or values
    missing = [k for k in ("maps", "agents", "policies") if not suite.get(k)]
    if missing:
        raise ValueError(
            f"missing --{' --'.join(missing)} (or a --config suite naming them, or a "
            "ppo:RUN/model.zip policy whose run's config.yaml does)"
        )
    backend = None
    if args.backend == "ray":
        from .ray_backend import RayBackend  # Ray's first import is slow: only when asked

        backend = RayBackend(address=args.address, workers=args.workers)
    elif args.address is not None:
        raise ValueError("--address is for --backend ray; add --backend ray or drop --address")
    with backend or contextlib.nullcontext():  # a cluster is joined before anything is written
        rows = evaluate(
            suite["maps"],
            suite["agents"],
            suite["policies"],
            seeds=int(suite.get("seeds", DEFAULTS["seeds"])),
            horizon=float(suite.get("horizon", DEFAULTS["horizon"])),
            warmup=float(suite.get("warmup", DEFAULTS["warmup"])),
            speed=float(suite.get("speed", DEFAULTS["speed"])),
            out_dir=args.output,
            resume=args.resume,
            workers=args.workers,
            progress=not args.no_progress,
            config=suite,
            backend=backend,
        )
    return f"{len(rows)} runs -> {args.output}/results.csv, results.json, results.md"


def main(argv: list[str] | None = None) -> int:
    return run_main(
        "topo-eval",
        lambda: run(argv),
        errors=(ValueError, OSError, ImportError),
        interrupted="interrupted; finished rows are in results.csv (use --resume)",
    )


if __name__ == "__main__":
    sys.exit(main())
