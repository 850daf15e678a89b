"""How configs/maps/{example,cumberland}.yaml were chosen: a grid over the main parameters.

For each combination, extract the anchor map and compare with the graph
patrolling_sim ships (extraction.compare); print the best combinations by
vertex recall, then edge recall. Not a speed benchmark: a reproducible record.

    python benchmarks/fidelity_sweep.py example cumberland
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
sys.path.insert(0, str(ROOT))

from extraction import extract, load_graph  # noqa: E402
from extraction.compare import compare  # noqa: E402

ANCHORS = ROOT.parent / "shared" / "anchors" / "patrolling_sim" / "maps"
GRID = {
    "min_distance": [0, 2, 4],
    "spur_clearance_factor": [0.8, 1.0, 1.5, 2.0],
    "spur_min_m": [0.3, 0.5, 1.0],
    "junction_merge_factor": [0.0, 0.7],
    "thinning": ["ordered", "zhang-suen"],
}


def main(names: list[str]) -> None:
    for name in names or ["example", "cumberland"]:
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


if __name__ == "__main__":
    main(sys.argv[1:])
