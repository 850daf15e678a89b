"""Ground truth: the extractor recovers the known topology of generated corridor mazes.

For each seed, the extracted graph's degree-2 vertices are contracted (their
edges' ``length_px`` summed) and the result is matched with the maze's truth
(see ``tests/mazes.py`` for the convention): the same number of vertices; each
truth vertex paired, nearest pairs first, with an extracted vertex within one
corridor width and of the same degree; the same multiset of edges under that
pairing; every edge's length within 15 % of the truth. A dead end's truth
vertex is half a corridor width inside the end wall, where the medial axis
stops, and its edges' lengths stop there too, so no extra slack is given.

Skipped until ``extraction.extract`` exists.
"""

from __future__ import annotations

import pytest
from mazes import contract_degree2, graph_from_topograph, make_maze, match_graphs

try:
    import extraction

    extract = extraction.extract
except (ImportError, AttributeError):
    pytest.skip("extraction.extract is not available yet", allow_module_level=True)

SEEDS = range(20)
LENGTH_RTOL = 0.15


@pytest.mark.parametrize("seed", SEEDS)
def test_extracted_topology_matches_truth(seed):
    maze = make_maze(seed)
    # 0.6 m corridors drawn to the pixel: a clean plan (the plan preset; the robot-map
    # defaults' clearance would fill them)
    ex = extract(maze.image, "plan", resolution=maze.resolution)
    found = contract_degree2(graph_from_topograph(ex.graph))
    report = match_graphs(
        maze.truth, found, max_dist=maze.corridor_width_px, length_rtol=LENGTH_RTOL
    )
    assert report.ok, f"seed {seed}: {report.summary()}"
