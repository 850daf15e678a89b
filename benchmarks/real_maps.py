"""Graph quality on real robot maps at default settings: the figures, PASS/FAIL each.

    python benchmarks/real_maps.py [--config FILE] [--png-dir DIR]

Extracts nav2's depot and tb3_sandbox and patrolling_sim's DIAG_floor1, DIAG_labs and
ctcv (its YAML names a missing image: the bare ``ctcv.pgm`` at 0.05 m) from the data
root (docs/data.md) with no config (or the one given, the same for every map) and no
overrides, and prints each map's figures
(:func:`extraction.quality.graph_quality`) with the target each must meet. Exits 1
if any target is missed, 2 if the data root is missing.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

from extraction import extract, load_map
from extraction.quality import Quality, graph_quality
from extraction.render import overlay, write_png
from topo_base.data import DataMissingError, anchors_dir, data_path

#: patrolling_sim's shipped graphs' vertex counts, and the allowed relative difference
SHIPPED_VERTICES = {"DIAG_floor1": 60, "DIAG_labs": 27, "ctcv": 18}
VERTEX_TOLERANCE = 0.35
#: the least clearance a default graph keeps (m): a small real robot's radius
MIN_CLEARANCE_M = 0.1


@dataclass(frozen=True)
class MapCase:
    name: str
    source: Path
    params: dict


def cases() -> list[MapCase]:
    maps, anchors = data_path("maps"), anchors_dir() / "maps"
    return [
        MapCase("depot", maps / "depot" / "depot.yaml", {}),
        MapCase("tb3_sandbox", maps / "tb3_sandbox" / "tb3_sandbox.yaml", {}),
        MapCase("DIAG_floor1", anchors / "DIAG_floor1" / "DIAG_floor1.yaml", {}),
        MapCase("DIAG_labs", anchors / "DIAG_labs" / "DIAG_labs.yaml", {}),
        MapCase("ctcv", anchors / "ctcv" / "ctcv.pgm", {"resolution": 0.05}),
    ]


def checks(name: str, q: Quality) -> list[tuple[str, str, bool]]:
    """(figure, shown value, pass) for one map (the issue's items 1-3)."""
    out = [
        ("isolated vertices", f"{q.isolated}", q.isolated == 0),
        ("components", f"{q.components}", q.components == 1),
        (
            "dead-end edges < 1 m",
            f"{q.short_dead_end_share:.1%} (<= 5 %)",
            q.short_dead_end_share <= 0.05,
        ),
        (
            "junction pairs < 1 m",
            f"{q.close_junction_share:.1%} (<= 10 %)",
            q.close_junction_share <= 0.10,
        ),
        (
            "free cells > 2 m from graph",
            f"{q.uncovered_share:.1%} (<= 5 %)",
            q.uncovered_share <= 0.05,
        ),
        (
            "worst direction",
            f"{q.direction_worst_deg:.1f} deg (<= 67.5)",
            q.direction_worst_deg <= 67.5,
        ),
        (
            "directions within 22.5 deg",
            f"{q.direction_good_share:.1%} (>= 95 %)",
            q.direction_good_share >= 0.95,
        ),
        (
            "edge clearance",
            f"{q.min_clearance_m:.2f} m (>= {q.robot_clearance_m:.2f} m default)",
            q.min_clearance_m >= q.robot_clearance_m - 1e-9
            and q.robot_clearance_m >= MIN_CLEARANCE_M,
        ),
        ("vertices off the chosen free space", f"{q.outside_vertices}", q.outside_vertices == 0),
    ]
    if name in SHIPPED_VERTICES:
        ref = SHIPPED_VERTICES[name]
        err = abs(q.vertices - ref) / ref
        out.append(
            (
                "vertices vs shipped",
                f"{q.vertices} vs {ref} ({err:.0%}, <= 35 %)",
                err <= VERTEX_TOLERANCE,
            )
        )
    if name == "depot":
        out.append(("vertices", f"{q.vertices} (>= 40)", q.vertices >= 40))
        out.append(("vertices on the image border", f"{q.border_vertices}", q.border_vertices == 0))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, help="one extraction config for every map")
    parser.add_argument("--png-dir", type=Path, help="write each map's overlay here")
    args = parser.parse_args(argv)
    try:
        todo = cases()
    except DataMissingError as exc:
        print(f"real_maps: {exc}", file=sys.stderr)
        return 2
    failed = 0
    for case in todo:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            ex = extract(case.source, args.config, **case.params)
        raw = load_map(case.source, **case.params).classes
        q = graph_quality(ex, raw)
        print(
            f"{case.name}: {q.vertices} vertices, {q.edges} edges, "
            f"{ex.timings['total'] * 1000:.0f} ms"
        )
        for w in caught:
            print(f"  warning: {w.message}")
        for figure, shown, ok in checks(case.name, q):
            failed += not ok
            print(f"  {'PASS' if ok else 'FAIL'}  {figure}: {shown}")
        if args.png_dir:
            args.png_dir.mkdir(parents=True, exist_ok=True)
            write_png(
                args.png_dir / f"{case.name}.png", overlay(ex.grid.classes, ex.graph, ex.skeleton)
            )
    print(f"{'FAIL' if failed else 'PASS'}: {failed} figure(s) missed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
