"""How configs/maps/{example,cumberland}.yaml were chosen: a grid over the main parameters.

For each combination, extract the anchor map and compare with the graph
patrolling_sim ships (benchmarks/fidelity.py); print the best combinations among
those within the vertex-count target (15 %), by the recall further below its
target (vertices 75 %, edges 70 %), then by their sum.
Each map keeps its config's greyscale classes (``CLASS_KEYS``: cumberland
counts only its white strokes as free), or with ``--map-server-classes`` the map
YAML's own (map_server's). The main grid runs on two processes. Not a speed
benchmark: a reproducible record.

    python benchmarks/fidelity_sweep.py [--map-server-classes] [example cumberland]
    python benchmarks/fidelity_sweep.py --relocation   # the relocation's constants
    python benchmarks/fidelity_sweep.py --bleeding     # each config, min_distance 0-8

``--relocation`` keeps each map's config and varies the ``relocate`` stage's
parameters (``relocate.near``, ``.far``, ``.max_shift`` in multiples of the
junction's clearance, ``.tolerance`` in px), printing both maps' figures.
"""

from __future__ import annotations

import functools
import itertools
import sys
from multiprocessing import Pool
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HERE = Path(__file__).resolve().parent
# this folder holds a module named like the package: import the package first
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != HERE]
sys.path.insert(0, str(ROOT))

from extraction import extract, load_graph  # noqa: E402
from topo_base.config import read_mapping  # noqa: E402
from topo_base.data import anchors_dir  # noqa: E402

sys.path.append(str(HERE))
from fidelity import compare  # noqa: E402

ANCHORS = anchors_dir(must_exist=False) / "maps"
CONFIGS = ROOT / "configs" / "maps"
METHOD_MAPS = ["example", "cumberland"]
CLASS_KEYS = ("negate", "occupied_thresh", "free_thresh", "min_unknown", "max_unknown")
GRID = {
    "min_distance": [0, 2, 4, 5, 6, 7],
    "speck_area_m2": [0.02, 0.5, 1.0],
    "spur_clearance_factor": [1.0, 1.5],
    "spur_min_m": [0.5, 1.0],
    "junction_merge_factor": [0.0, 0.7, 1.5],
    "thinning": ["ordered", "zhang-suen"],
    "relocate_junctions": [True, False],
    "dead_end_extension_m": [0.0, 0.4],
}
RELOCATION_GRID = {
    "near": [0.5, 1.0, 1.5],
    "far": [2.0, 3.0, 4.0],
    "max_shift": [1.0, 1.5, 2.0],
    "tolerance": [1.5, 2.0, 3.0],
}


@functools.cache
def reference(name: str):
    """The graph patrolling_sim ships for ``name`` (read once per process)."""
    return load_graph(ANCHORS / name / f"{name}.graph")


@functools.cache
def class_params(name: str) -> dict:
    """The greyscale classes a map's config sets (kept fixed by the sweep)."""
    config = read_mapping(CONFIGS / f"{name}.yaml")
    return {key: config[key] for key in CLASS_KEYS if key in config}


def figures(name: str, params: dict, classes: bool = True) -> tuple[float, float, float, dict]:
    kept = class_params(name) if classes else {}
    graph = extract(ANCHORS / name / f"{name}.yaml", **kept, **params).graph
    f = compare(graph, reference(name))
    return f.vertex_recall, f.edge_recall, -f.vertex_count_error, params


def sweep_parameters(names: list[str], classes: bool = True) -> None:
    combos = [dict(zip(GRID, values, strict=True)) for values in itertools.product(*GRID.values())]
    with Pool(2) as pool:
        for name in names:
            results = pool.starmap(figures, [(name, params, classes) for params in combos])
            # within the count target first, then by the recall further below its target
            results.sort(
                key=lambda r: (r[2] >= -0.15, min(r[0] / 0.75, r[1] / 0.70), r[0] + r[1]),
                reverse=True,
            )
            shown = class_params(name) if classes else "the map YAML's"
            print(f"{name}: best of {len(results)} combinations (classes: {shown})")
            for v, e, c, params in results[:5]:
                print(f"  vertices {v:.0%} edges {e:.0%} count error {-c:.0%}  {params}")


def sweep_relocation() -> None:
    print(" ".join(RELOCATION_GRID), " ".join(f"{n} (v/e)" for n in METHOD_MAPS))
    for values in itertools.product(*RELOCATION_GRID.values()):
        constants = dict(zip(RELOCATION_GRID, values, strict=True))
        cells = []
        for name in METHOD_MAPS:
            config = CONFIGS / f"{name}.yaml"
            ex = extract(ANCHORS / name / f"{name}.yaml", config, relocate=constants)
            f = compare(ex.graph, reference(name))
            cells.append(f"{f.vertex_recall:.0%}/{f.edge_recall:.0%}")
        print(*values, *cells, flush=True)


def sweep_bleeding() -> None:
    """Each map's config with only ``min_distance`` changed: how much hangs on it."""
    print("min_distance", " ".join(f"{n} (v/e/count)" for n in METHOD_MAPS))
    for md in range(9):
        cells = []
        for name in METHOD_MAPS:
            ex = extract(ANCHORS / name / f"{name}.yaml", CONFIGS / f"{name}.yaml", min_distance=md)
            f = compare(ex.graph, reference(name))
            cells.append(f"{f.vertex_recall:.0%}/{f.edge_recall:.0%}/{f.vertex_count_error:.0%}")
        print(md, *cells, flush=True)


if __name__ == "__main__":
    args = sys.argv[1:]
    if args == ["--relocation"]:
        sweep_relocation()
    elif args == ["--bleeding"]:
        sweep_bleeding()
    else:
        map_server = "--map-server-classes" in args
        names = [a for a in args if a != "--map-server-classes"]
        sweep_parameters(names or METHOD_MAPS, classes=not map_server)
