"""The real-map figures (benchmarks/real_maps.py) on 20 generated SLAM-like maps at the
defaults: laser-ray fans, dotted walls, unknown fringe, specks, and crops
at the walls or free space outside (benchmarks/slam_floors.py prints the figures)."""

from __future__ import annotations

import pytest
from slam_floors import floor_cases, floor_misses

CASES = floor_cases(20)


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_generated_slam_map_meets_the_real_map_figures(case):
    assert floor_misses(case) == []


def test_the_cases_cover_every_artefact():
    drawn = {a for c in CASES for a in c.artefacts}
    assert {"rays", "dotted", "fringe", "specks", "crop", "outside"} <= drawn
    assert {c.style for c in CASES} == {"office", "lab", "campus"}
