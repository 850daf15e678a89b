"""How configs/maps/{example,cumberland}.yaml were chosen: a grid over the main parameters.

For each combination, extract the anchor map and compare with the graph
patrolling_sim ships (extraction.compare); print the best combinations by
vertex recall, then edge recall. Not a speed benchmark: a reproducible record.

    python benchmarks/fidelity_sweep.py [example cumberland]
    python benchmarks/fidelity_sweep.py --relocation   # the relocation's constants

``--relocation`` keeps each map's config and varies the constants of
``extraction.relocate.relocate_junctions`` (in multiples of the junction's
clearance, and the lines' tolerance in px), printing both maps' figures.
"""

from __future__ import annotations

import functools
import itertools
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
sys.path.insert(0, str(ROOT))

from extraction import extract, load_graph, pipeline  # noqa: E402
from extraction.compare import compare  # noqa: E402
from extraction.relocate import relocate_junctions  # noqa: E402

ANCHORS = ROOT.parent / "shared" / "anchors" / "patrolling_sim" / "maps"
CONFIGS = ROOT / "configs" / "maps"
METHOD_MAPS = ["example", "cumberland"]
GRID = {
    "min_distance": [0, 2, 4],
    "spur_clearance_factor": [0.8, 1.0, 1.5, 2.0],
    "spur_min_m": [0.3, 0.5, 1.0],
    "junction_merge_factor": [0.0, 0.7],
    "thinning": ["ordered", "zhang-suen"],
    "relocate_junctions": [True, False],
}
RELOCATION_GRID = {
    "near": [0.5, 1.0, 1.5],
    "far": [2.0, 3.0, 4.0],
    "max_shift": [1.0, 1.5, 2.0],
    "tolerance": [1.5, 2.0, 3.0],
}


def sweep_parameters(names: list[str]) -> None:
    for name in names:
        ref = load_graph(ANCHORS / name / f"{name}.graph")
        results = []
        for values in itertools.product(*GRID.values()):
            params = dict(zip(GRID, values, strict=True))
            graph = extract(ANCHORS / name / f"{name}.yaml", **params).graph
            f = compare(graph, ref)
            results.append((f.vertex_recall, f.edge_recall, -f.vertex_count_error, params))
        results.sort(key=lambda r: r[:3], reverse=True)
        print(f"{name}: best of {len(results)} combinations")
        for v, e, c, params in results[:5]:
            print(f"  vertices {v:.0%} edges {e:.0%} count error {-c:.0%}  {params}")


def sweep_relocation() -> None:
    refs = {name: load_graph(ANCHORS / name / f"{name}.graph") for name in METHOD_MAPS}
    print(" ".join(RELOCATION_GRID), " ".join(f"{n} (v/e)" for n in METHOD_MAPS))
    try:
        for values in itertools.product(*RELOCATION_GRID.values()):
            constants = dict(zip(RELOCATION_GRID, values, strict=True))
            pipeline.relocate_junctions = functools.partial(relocate_junctions, **constants)
            figures = []
            for name, ref in refs.items():
                ex = extract(ANCHORS / name / f"{name}.yaml", CONFIGS / f"{name}.yaml")
                f = compare(ex.graph, ref)
                figures.append(f"{f.vertex_recall:.0%}/{f.edge_recall:.0%}")
            print(*values, *figures, flush=True)
    finally:
        pipeline.relocate_junctions = relocate_junctions


if __name__ == "__main__":
    args = sys.argv[1:]
    if args == ["--relocation"]:
        sweep_relocation()
    else:
        sweep_parameters(args or METHOD_MAPS)
