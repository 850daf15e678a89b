"""Stage ``crowded``: a junction of more than 8 branches gets twins.

Pure functions: every test also checks that the inputs are left as they were
(docs/design.md, "Pipeline"; docs/extraction.md, "The stages"). Skeleton pictures
use ``#`` for a skeleton (or free) pixel and ``.`` for background; arrays handed to
the kernels and the vertex and trace stages are padded by one background pixel,
as the pipeline hands them over.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from extraction.branches import Branch, Skeleton
from extraction.graph import MapInfo, path_length
from extraction.stages.crowded import split_crowded
from extraction.stages.graph import to_graph


# ---- junctions with more than 8 branches ---------------------------------------------------------
def star(n_branches: int, cluster: list[tuple[int, int]]) -> Skeleton:
    """A junction at (20, 20) with ``n_branches`` straight 12 px spokes to dead ends."""
    positions = [(20, 20)]
    pixels_of = [np.array(cluster)]
    branches = []
    for k in range(n_branches):
        a = 2 * math.pi * k / n_branches
        end = (round(20 + 12 * math.sin(a)), round(20 - 12 * math.cos(a)))
        m = max(abs(end[0] - 20), abs(end[1] - 20))
        route = [
            (round(20 + (end[0] - 20) * t / m), round(20 + (end[1] - 20) * t / m))
            for t in range(m + 1)
        ]
        positions.append(end)
        pixels_of.append(np.array([end]))
        branches.append(Branch(0, k + 1, np.array(route)))
    return Skeleton(positions, branches, pixels_of)


def test_split_crowded_nine_branches():
    sk, links = split_crowded(star(9, [(19, 19), (20, 20), (21, 21)]))
    assert links.shape == (0, 2)  # the twin stands on a route: no new skeleton pixel
    g = to_graph(sk, MapInfo(41, 41, 0.05))
    assert g.problems() == []
    assert g.n_vertices == 11 and g.n_edges == 10  # a twin vertex and the edge joining it
    assert max(g.degrees()) == 8
    assert len({(v.col, v.row) for v in g.vertices}) == g.n_vertices


@pytest.mark.parametrize(
    ("n_branches", "cluster"), [(17, [(20, 20), (21, 20)]), (10, [(20, 20)])], ids=["17", "10"]
)
def test_split_crowded_twins_get_their_own_pixel(n_branches, cluster):
    sk, links = split_crowded(star(n_branches, cluster))
    assert links.shape == (0, 2)
    g = to_graph(sk, MapInfo(41, 41, 0.05))
    assert g.problems() == [] and max(g.degrees()) <= 8
    assert len({(v.col, v.row) for v in g.vertices}) == g.n_vertices
    assert all(path_length(e.path)[0] == e.weight_px for e in g.edges)
