"""Maps bundled with the package (drawn by extraction.floorplan) and their graphs."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from topo_base.config import did_you_mean

from .graph import save_graph
from .pipeline import extract
from .render import overlay, write_png

MAPS_DIR = Path(__file__).resolve().parent / "maps"
DEFAULT_MAP = "office"
#: the bundled maps are clean plans: their graphs are extracted with this preset
CONFIG = "plan"


def bundled_names() -> list[str]:
    """Names of the bundled maps (folders holding <name>.yaml)."""
    if not MAPS_DIR.is_dir():
        return []
    return sorted(p.name for p in MAPS_DIR.iterdir() if (p / f"{p.name}.yaml").is_file())


def _folder(name: str) -> Path:
    names = bundled_names()
    if name not in names:
        hint = did_you_mean(name, names)
        raise ValueError(f"unknown bundled map '{name}'{hint} (bundled: {', '.join(names)})")
    return MAPS_DIR / name


def bundled_map(name: str = DEFAULT_MAP) -> Path:
    """Path of a bundled map's ROS YAML."""
    return _folder(name) / f"{name}.yaml"


def bundled_graph(name: str = DEFAULT_MAP) -> Path:
    """Path of a bundled map's extracted patrolling_sim graph."""
    return _folder(name) / f"{name}.graph"


def is_bundled_name(source: str | os.PathLike) -> bool:
    """Whether ``source`` names a bundled map (and no file of that name exists)."""
    text = os.fspath(source)
    return text in bundled_names() and not Path(text).exists()


def resolve_map(source: str | os.PathLike) -> Path:
    """A path as given, or the YAML of the bundled map of that name."""
    return bundled_map(os.fspath(source)) if is_bundled_name(source) else Path(source)


def rebuild(docs: Path | None = None) -> None:
    """Re-extract every bundled map's graph (.graph + .json) and, optionally, overlays."""
    for name in bundled_names():
        ex = extract(bundled_map(name), CONFIG)
        save_graph(ex.graph, bundled_graph(name))
        save_graph(ex.graph, MAPS_DIR / name / f"{name}.json")
        if docs is not None:
            write_png(docs / f"{name}-graph.png", overlay(ex.grid.classes, ex.graph, ex.skeleton))
        g = ex.graph
        print(f"{name}: {g.n_vertices} vertices, {g.n_edges} edges")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rebuild", action="store_true", help="re-extract the bundled graphs")
    parser.add_argument("--docs", type=Path, default=Path("docs"), help="folder for overlay PNGs")
    args = parser.parse_args(argv)
    if args.rebuild:
        rebuild(args.docs)
    else:
        print("\n".join(bundled_names()))


if __name__ == "__main__":
    main()
