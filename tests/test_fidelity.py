"""Fidelity to the method: our graphs against the ones patrolling_sim ships.

``example`` and ``cumberland`` were produced by the paper's method; the other
maps' graphs were partly drawn by hand, so their figures are reported only.
Matching: see ``extraction.compare`` (one-to-one, nearest pairs first, same
degree, within 1.0 m; edges matched with weight within 15 %).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import ANCHOR_MAP_NAMES, REPORT

from extraction import extract, load_graph
from extraction.compare import compare, empty_cycles
from extraction.graph import MapInfo, build_graph, pixel_line
from extraction.load import FREE

CONFIGS = Path(__file__).resolve().parents[1] / "configs" / "maps"
METHOD_MAPS = ("example", "cumberland")
ALL_MAPS = ANCHOR_MAP_NAMES


def extract_anchor(anchors_dir: Path, name: str):
    folder = anchors_dir / "maps" / name
    ex = extract(folder / f"{name}.yaml", CONFIGS / f"{name}.yaml")
    return ex, load_graph(folder / f"{name}.graph")


@pytest.fixture(scope="module")
def extractions(anchors_dir):
    return {name: extract_anchor(anchors_dir, name) for name in ALL_MAPS}


@pytest.fixture(scope="module")
def figures(extractions):
    out = {name: compare(ex.graph, ref) for name, (ex, ref) in extractions.items()}
    REPORT.append("fidelity vs patrolling_sim graphs (ours/shipped, matched within 1.0 m):")
    REPORT.append(
        f"{'map':16s} {'vertices':>9s} {'edges':>9s} {'count err':>9s} "
        f"{'v matched':>9s} {'e matched':>9s}"
    )
    for name, f in out.items():
        REPORT.append(
            f"{name:16s} {f.ours_vertices:4d}/{f.ref_vertices:<4d} {f.ours_edges:4d}/{f.ref_edges:<4d} "
            f"{f.vertex_count_error:9.0%} {f.vertex_recall:9.0%} {f.edge_recall:9.0%}"
        )
    return out


@pytest.mark.parametrize("name", ALL_MAPS)
def test_every_map_gives_a_graph(figures, name):
    f = figures[name]
    assert f.ours_vertices > 0 and f.ours_edges > 0


@pytest.mark.parametrize("name", METHOD_MAPS)
def test_vertex_count_within_15_percent(figures, name):
    assert figures[name].vertex_count_error <= 0.15


@pytest.mark.xfail(
    strict=True,
    reason="open (issue 2, item 2): vertex/edge recall on the method's maps is below the "
    "75 % / 70 % targets; see the report for the figures",
)
@pytest.mark.parametrize("name", METHOD_MAPS)
def test_vertices_and_edges_matched(figures, name):
    f = figures[name]
    assert f.vertex_recall >= 0.75
    assert f.edge_recall >= 0.70


@pytest.mark.parametrize("name", ALL_MAPS)
def test_every_cycle_of_ours_goes_round_an_obstacle(extractions, name):
    ex, _ = extractions[name]
    assert empty_cycles(ex.graph, ex.grid.classes != FREE) == []


def test_report_shipped_cycles_round_no_obstacle(extractions):
    """Shipped graphs with cycles round empty floor were not drawn from these images'
    skeletons; the report lists them (cumberland has three)."""
    REPORT.append("shipped cycles that enclose no obstacle of the map image (vertex ids):")
    counts = {}
    for name, (ex, ref) in extractions.items():
        cycles = empty_cycles(ref, ex.grid.classes != FREE)
        counts[name] = len(cycles)
        if cycles:
            listed = "; ".join(" ".join(map(str, ids)) for ids in cycles[:6])
            more = f"; ... ({len(cycles)} in all)" if len(cycles) > 6 else ""
            REPORT.append(f"  {name:16s} {len(cycles):3d}: {listed}{more}")
    assert counts["example"] == 0 and counts["cumberland"] >= 1


def square_graph(side: int, size: int) -> tuple:
    corners = [(2, 2), (2 + side, 2), (2 + side, 2 + side), (2, 2 + side)]
    edges = [(k, (k + 1) % 4, pixel_line(corners[k], corners[(k + 1) % 4])) for k in range(4)]
    return build_graph(corners, edges, MapInfo(size, size, 0.05))


def test_empty_cycles_on_a_drawn_square():
    graph = square_graph(20, 30)
    blocked = np.zeros((30, 30), dtype=bool)
    assert empty_cycles(graph, blocked) == [[0, 1, 2, 3]]
    blocked[12, 12] = True  # one obstacle pixel inside: the cycle goes round it
    assert empty_cycles(graph, blocked) == []
    blocked[12, 12] = False
    blocked[0, 0] = True  # outside the square: does not count
    assert empty_cycles(graph, blocked) == [[0, 1, 2, 3]]
    # a square smaller than min_area_m2 is a sliver, not a cycle
    assert empty_cycles(graph, np.zeros((30, 30), bool), min_area_m2=1.0) == []
