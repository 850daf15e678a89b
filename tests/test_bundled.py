"""The bundled maps' shipped graphs are what the extractor makes of them today."""

from __future__ import annotations

import pytest

from extraction import extract, load_graph
from extraction.bundled import DEFAULT_MAP, bundled_graph, bundled_map, bundled_names


def test_three_maps_and_a_default():
    assert len(bundled_names()) >= 3 and DEFAULT_MAP in bundled_names()


@pytest.mark.parametrize("name", bundled_names())
def test_bundled_graph_is_up_to_date(name):
    ours = extract(bundled_map(name)).graph
    for stored in (
        load_graph(bundled_graph(name)),
        load_graph(bundled_graph(name).with_suffix(".json")),
    ):
        assert stored.n_vertices == ours.n_vertices, "run `make maps` to refresh the bundled graphs"
        for a, b in zip(stored.vertices, ours.vertices, strict=True):
            assert (a.col, a.row, a.neighbors) == (b.col, b.row, b.neighbors)
