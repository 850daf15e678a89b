"""The bundled maps' shipped graphs are what the extractor makes of them today."""

from __future__ import annotations

import pytest

from extraction import extract, load_graph
from extraction.bundled import CONFIG, DEFAULT_MAP, bundled_graph, bundled_map, bundled_names

#: (vertices, edges) of each bundled map's graph, as extracted today
SIZES = {"campus": (75, 88), "lab": (42, 45), "office": (62, 65)}


def test_three_maps_and_a_default():
    assert bundled_names() == ["campus", "lab", "office"]
    assert DEFAULT_MAP == "office"


@pytest.mark.parametrize("name", bundled_names())
def test_bundled_graph_is_up_to_date(name):
    ours = extract(bundled_map(name), CONFIG).graph
    assert (ours.n_vertices, ours.n_edges) == SIZES[name]
    for stored in (
        load_graph(bundled_graph(name)),
        load_graph(bundled_graph(name).with_suffix(".json")),
    ):
        assert stored.n_vertices == ours.n_vertices, "run `make maps` to refresh the bundled graphs"
        assert stored.n_edges == ours.n_edges
        for a, b in zip(stored.vertices, ours.vertices, strict=True):
            assert (a.col, a.row, a.neighbors) == (b.col, b.row, b.neighbors)
