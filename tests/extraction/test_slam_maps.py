"""Real SLAM maps (laser fans, specks, ragged walls) give clean graphs with their configs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import REPORT
from fidelity import local_widths, spur_lengths_m

from extraction import extract
from extraction.load import FREE
from extraction.stages.region import clearance

CONFIGS = Path(__file__).resolve().parents[2] / "configs" / "maps"
SLAM_MAPS = ("DIAG_labs", "DIAG_floor1")
MAX_SHORT_EDGE_FRACTION = 0.05


@pytest.fixture(scope="module", params=SLAM_MAPS)
def slam(request, anchors_dir):
    name = request.param
    ex = extract(anchors_dir / "maps" / name / f"{name}.yaml", CONFIGS / f"{name}.yaml")
    return name, ex


def test_no_dead_end_spur_shorter_than_half_a_metre(slam):
    name, ex = slam
    spurs = spur_lengths_m(ex.graph)
    assert len(spurs) > 0
    assert spurs.min() >= 0.5, f"{name}: shortest spur {spurs.min():.2f} m"


def test_few_edges_shorter_than_the_local_corridor_width(slam):
    name, ex = slam
    widths = local_widths(ex.graph, clearance(ex.grid.classes == FREE))
    lengths = np.array([e.length_px for e in ex.graph.edges])
    fraction = float(np.mean(lengths < widths))
    REPORT.append(
        f"{name}: {ex.graph.n_vertices} vertices, {ex.graph.n_edges} edges, "
        f"{fraction:.1%} shorter than the local corridor width, "
        f"shortest spur {spur_lengths_m(ex.graph).min():.2f} m"
    )
    assert fraction <= MAX_SHORT_EDGE_FRACTION
