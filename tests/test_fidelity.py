"""Fidelity to the method: our graphs against the ones patrolling_sim ships.

``example`` and ``cumberland`` were produced by the paper's method; the other
maps' graphs were partly drawn by hand, so their figures are reported only.
Matching: see ``extraction.compare`` (one-to-one, nearest pairs first, same
degree, within 1.0 m; edges matched with weight within 15 %).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import ANCHOR_MAP_NAMES, REPORT

from extraction import extract, load_graph
from extraction.compare import compare

CONFIGS = Path(__file__).resolve().parents[1] / "configs" / "maps"
METHOD_MAPS = ("example", "cumberland")
ALL_MAPS = ANCHOR_MAP_NAMES


def fidelity(anchors_dir: Path, name: str):
    folder = anchors_dir / "maps" / name
    ex = extract(folder / f"{name}.yaml", CONFIGS / f"{name}.yaml")
    return compare(ex.graph, load_graph(folder / f"{name}.graph"))


@pytest.fixture(scope="module")
def figures(anchors_dir):
    out = {name: fidelity(anchors_dir, name) for name in ALL_MAPS}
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
