"""Tests for extraction.graph (patrolling_sim .graph and JSON I/O) and topo_base.atomic."""

from __future__ import annotations

import json
import math
import os
import re
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from conftest import ANCHOR_MAP_NAMES, ANCHORS_DIR
from hypothesis import given, settings
from hypothesis import strategies as st

from extraction.graph import (
    DIRECTIONS,
    GraphFormatError,
    MapInfo,
    Neighbor,
    TopoGraph,
    Vertex,
    build_graph,
    load_graph,
    pair_slots,
    read_graph_file,
    read_json,
    save_graph,
    write_graph_file,
    write_json,
)
from extraction.graph import io as graph_io
from topo_base import atomic
from topo_base.atomic import atomic_write_bytes, atomic_write_text

_MAPS_DIR = ANCHORS_DIR / "maps"
# Parametrisation needs the names at collection time; the tests also take the
# ``anchors_dir`` fixture, which skips them when the anchors are missing.
MAP_NAMES = sorted(p.parent.name for p in _MAPS_DIR.glob("*/*.graph") if p.stem == p.parent.name)
KNOWN_MAPS = set(ANCHOR_MAP_NAMES)


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------
def file_tokens(path: Path) -> list[tuple[type, object]]:
    """Every token of a .graph file as (type, value): ints, floats, direction strings."""
    out: list[tuple[type, object]] = []
    for token in path.read_text().split():
        try:
            out.append((int, int(token)))
        except ValueError:
            try:
                out.append((float, float(token)))
            except ValueError:
                out.append((str, token))
    return out


def graph_numbers(g: TopoGraph) -> tuple:
    """Everything a TopoGraph holds, with types, in order (paths as lists)."""
    m = g.map
    return (
        (m.width, m.height, m.resolution, tuple(m.origin), m.image),
        tuple(
            (type(v.col), v.col, type(v.row), v.row, v.id, tuple(tuple(nb) for nb in v.neighbors))
            for v in g.vertices
        ),
        tuple(
            (
                e.u,
                e.v,
                e.slot_u,
                e.slot_v,
                e.weight_px,
                e.length_px,
                None if e.path is None else np.asarray(e.path).tolist(),
            )
            for e in g.edges
        ),
    )


def anchor_graph(anchors_dir: Path, name: str) -> Path:
    return anchors_dir / "maps" / name / f"{name}.graph"


def layout(header: str, *vertices: str) -> str:
    """A .graph text in patrolling_sim's layout: one token per line, blank line per vertex."""
    blocks = [header, *vertices]
    return "".join("\n".join(b.split()) + "\n\n" for b in blocks)


def one_line(*parts: str) -> str:
    """The same tokens all on one line, without a final newline."""
    return " ".join(parts)


HEADER = "3 100 50 0.05 0 0"
V0 = "0 10 10 1  1 E 20"
V1 = "1 30 10 2  0 W 20  2 N 15"
V2 = "2 30 25 1  1 S 15"


def write(tmp_path: Path, text: str | bytes, name: str = "bad.graph") -> Path:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


# ---------------------------------------------------------------------------
# anchors
# ---------------------------------------------------------------------------
def test_anchor_maps_fixture(anchor_maps):
    assert anchor_maps == sorted(anchor_maps)
    assert set(anchor_maps) >= KNOWN_MAPS
    assert anchor_maps == MAP_NAMES


@pytest.mark.parametrize("name", MAP_NAMES)
def test_anchor_graph_round_trip(anchors_dir, tmp_path, name):
    src = anchor_graph(anchors_dir, name)
    g = read_graph_file(src)
    assert g.n_vertices == file_tokens(src)[0][1]
    out = tmp_path / f"{name}.graph"
    write_graph_file(g, out)
    assert file_tokens(out) == file_tokens(src)
    g2 = read_graph_file(out)
    assert graph_numbers(g2) == graph_numbers(g)
    # and a second generation is byte-identical to the first
    out2 = tmp_path / f"{name}-2.graph"
    write_graph_file(g2, out2)
    assert out2.read_bytes() == out.read_bytes()


@pytest.mark.parametrize("name", MAP_NAMES)
def test_anchor_json_round_trip(anchors_dir, tmp_path, name):
    src = anchor_graph(anchors_dir, name)
    g = read_graph_file(src)
    js = tmp_path / f"{name}.json"
    write_json(g, js)
    g2 = read_json(js)
    assert graph_numbers(g2) == graph_numbers(g)
    out = tmp_path / f"{name}.graph"
    write_graph_file(g2, out)
    assert file_tokens(out) == file_tokens(src)
    doc = json.loads(js.read_text())
    assert doc["format"] == "topopatrol-graph" and doc["version"] == 1
    xy = g.positions_m()
    for k, v in enumerate(doc["vertices"]):
        assert v["x"] == pytest.approx(xy[k, 0]) and v["y"] == pytest.approx(xy[k, 1])
        assert v["degree"] == len(v["neighbors"])


def test_anchor_files_in_canonical_layout_are_byte_identical(anchors_dir, tmp_path):
    # Files that end with patrolling_sim's usual blank line come back byte for byte.
    for name in ("example", "grid", "broughton", "ctcv"):
        src = anchor_graph(anchors_dir, name)
        out = tmp_path / f"{name}.graph"
        write_graph_file(read_graph_file(src), out)
        assert out.read_bytes() == src.read_bytes(), name


def test_load_save_by_suffix(anchors_dir, tmp_path):
    g = load_graph(anchor_graph(anchors_dir, "example"))
    for suffix in (".graph", ".json", ".JSON"):
        out = tmp_path / f"copy{suffix}"
        save_graph(g, out)
        assert graph_numbers(load_graph(out)) == graph_numbers(g)
    with pytest.raises(ValueError, match=r"\.graph.*\.json"):
        save_graph(g, tmp_path / "copy.txt")
    with pytest.raises(ValueError, match=r"\.graph.*\.json"):
        load_graph(tmp_path / "copy.yaml")
    assert not (tmp_path / "copy.txt").exists()
    assert not any(p.name.endswith(".tmp") for p in tmp_path.iterdir())


def test_missing_file(tmp_path):
    for name in ("nope.graph", "nope.json"):
        with pytest.raises(GraphFormatError, match=f"{name}: no such file"):
            load_graph(tmp_path / name)
    assert issubclass(GraphFormatError, ValueError)


def test_move_base_arena_oddities_preserved(anchors_dir, tmp_path):
    src = anchor_graph(anchors_dir, "move_base_arena")
    uneven = r"1 edge\(s\) list different costs .*vertex 3 -> 12 costs 83, 12 -> 3 costs 49"
    with pytest.warns(UserWarning, match=uneven):
        g = read_graph_file(src)
    js = tmp_path / "mba.json"
    write_json(g, js)
    gj = read_json(js)
    out = tmp_path / "mba.graph"
    write_graph_file(g, out)
    with pytest.warns(UserWarning, match=uneven):
        gg = read_graph_file(out)
    for h in (g, gj, gg):
        assert h.n_vertices == 14 and h.n_edges == 22
        v3 = h.vertices[3]
        assert [nb.direction for nb in v3.neighbors] == ["N", "S", "W", "NW", "W"]
        assert [nb.id for nb in v3.neighbors] == [2, 4, 11, 12, 13]
        cost_3_12 = next(nb.weight_px for nb in v3.neighbors if nb.id == 12)
        cost_12_3 = next(nb.weight_px for nb in h.vertices[12].neighbors if nb.id == 3)
        assert (cost_3_12, cost_12_3) == (83, 49)
        # negative file coordinates; y up: row = H - 1 - y
        v0 = h.vertices[0]
        assert (v0.col, v0.row) == (-80, 210 - 1 - 80)
        assert (h.vertices[7].col, h.vertices[7].row) == (-10, 209 + 90)
        assert (h.vertices[2].col, h.vertices[2].row) == (v0.col, v0.row)  # same point
        # header offsets are written "0.0": floats, not ints
        assert h.map.origin == (0.0, 0.0)
        assert all(type(o) is float for o in h.map.origin)
        problems = h.problems()
        assert any("vertex 3" in p and "twice" in p for p in problems)
        assert any("83" in p and "49" in p for p in problems)
    assert "0.0\n0.0\n" in out.read_text()


def test_to_networkx_counts(anchors_dir):
    ex = read_graph_file(anchor_graph(anchors_dir, "example")).to_networkx()
    assert (ex.number_of_nodes(), ex.number_of_edges()) == (29, 36)
    # example has parallel edges, told apart by direction
    assert ex.number_of_edges(8, 12) == 2 and ex.number_of_edges(14, 16) == 2
    grid = read_graph_file(anchor_graph(anchors_dir, "grid")).to_networkx()
    assert (grid.number_of_nodes(), grid.number_of_edges()) == (25, 40)
    assert {w for _, _, w in grid.edges(data="weight")} == {76}


def test_anchor_totals(anchors_dir):
    # Figures of the anchors' graphs (docs/data.md names where they come from).
    expected = {
        "1r5": (12, 11, 850),
        "DIAG_floor1": (60, 63, 4867),
        "DIAG_labs": (27, 26, 1549),
        "broughton": (163, 186, 8321),
        "ctcv": (18, 17, 1196),
        "cumberland": (40, 44, 3345),
        "example": (29, 36, 1964),
        "grid": (25, 40, 3040),
        "move_base_arena": (14, 22, 1463),
    }
    for name, (n, m, total) in expected.items():
        g = read_graph_file(anchor_graph(anchors_dir, name))
        assert (g.n_vertices, g.n_edges, g.total_weight_px()) == (n, m, total), name
        assert g.n_components() == 1


# ---------------------------------------------------------------------------
# hand-made .graph files
# ---------------------------------------------------------------------------
def test_small_file_reads(tmp_path):
    g = read_graph_file(write(tmp_path, layout(HEADER, V0, V1, V2), "small.graph"))
    assert g.map == MapInfo(100, 50, 0.05, origin=(0, 0))
    assert [(v.col, v.row) for v in g.vertices] == [(10, 39), (30, 39), (30, 24)]
    assert all(type(v.col) is int and type(v.row) is int for v in g.vertices)
    assert g.vertices[1].neighbors == [Neighbor(0, "W", 20), Neighbor(2, "N", 15)]
    assert [(e.u, e.v, e.slot_u, e.slot_v, e.weight_px, e.path) for e in g.edges] == [
        (0, 1, 0, 0, 20, None),
        (1, 2, 1, 0, 15, None),
    ]
    assert g.problems() == []


@pytest.mark.parametrize(
    "text",
    [
        layout(HEADER, V0, V1, V2) + "   \n\t\n  ",  # trailing whitespace
        one_line(HEADER, V0, V1, V2),  # all on one line, no final newline
        layout(HEADER, V0, V1, V2).replace("\n", "\r\n"),  # CRLF
        "\t" + layout(HEADER, V0, V1, V2).replace("\n", " \t\n"),  # tabs, trailing blanks
    ],
    ids=["trailing-whitespace", "one-line", "crlf", "tabs"],
)
def test_whitespace_variants_accepted(tmp_path, text):
    ref = read_graph_file(write(tmp_path, layout(HEADER, V0, V1, V2), "ref.graph"))
    g = read_graph_file(write(tmp_path, text, "variant.graph"))
    assert graph_numbers(g) == graph_numbers(ref)


def test_float_coordinates_kept(tmp_path):
    text = layout("2 100 50 0.05 -1.5 2.25", "0 10.5 0.1 1 1 E 20", "1 30 12.34 1 0 W 20")
    g = read_graph_file(write(tmp_path, text, "floats.graph"))
    assert g.vertices[0].col == 10.5 and g.vertices[1].col == 30
    assert g.vertices[0].row == 49 - 0.1 and g.vertices[1].row == 49 - 12.34
    assert g.map.origin == (-1.5, 2.25)
    out = tmp_path / "floats-out.graph"
    write_graph_file(g, out)
    assert file_tokens(out) == file_tokens(tmp_path / "floats.graph")


MALFORMED = {
    # name: (text, substrings the message must contain)
    "empty": ("", ["empty"]),
    "blank": ("  \n\n \t\n", ["empty"]),
    "header-truncated": ("3 100 50", ["header", "'resolution'"]),
    "header-width-text": ("3 wide 50 0.05 0 0", ["header", "width 'wide'", "not an integer"]),
    "header-n-float": ("3.0 100 50 0.05 0 0", ["header", "N '3.0'", "not an integer"]),
    "header-n-negative": ("-1 100 50 0.05 0 0", ["header", "N", "negative"]),
    "header-height-zero": ("3 100 0 0.05 0 0", ["header", "height 0"]),
    "header-resolution-text": ("3 100 50 fine 0 0", ["header", "resolution 'fine'"]),
    "header-resolution-zero": ("3 100 50 0 0 0", ["header", "resolution 0", "positive"]),
    "header-offset-text": ("3 100 50 0.05 0 z", ["header", "offset_y 'z'", "not a number"]),
    "truncated-mid-vertex": (
        layout(HEADER, V0) + "1\n30\n10\n2\n0\nW\n20\n2\nN\n",
        ["vertex 1", "cost", "neighbour 2 of 2", "truncated"],
    ),
    "truncated-before-vertex": (layout(HEADER, V0, V1), ["vertex 2", "N=3", "truncated"]),
    "truncated-after-degree": (
        layout(HEADER, V0, V1) + "2\n30\n25\n1\n",
        ["vertex 2", "neighbour id", "truncated"],
    ),
    "degree-too-large": (
        layout(HEADER, V0, "1 30 10 3  0 W 20  2 N 15", V2),
        ["vertex 1", "degree 3", "lists 2 'neighbour_id direction cost' triple(s)"],
    ),
    "degree-too-small": (
        layout(HEADER, V0, "1 30 10 1  0 W 20  2 N 15", V2),
        ["vertex 1", "degree 1", "lists 2 'neighbour_id"],
    ),
    "degree-too-small-last": (
        layout(HEADER, V0, V1, "2 30 25 0  1 S 15"),
        ["vertex 2", "degree 0", "lists 1 'neighbour_id"],
    ),
    "degree-partial-triple": (
        layout(HEADER, V0, "1 30 10 2  0 W 20  2 N", V2),
        ["vertex 1", "degree 2", "5 token(s)", "not whole"],
    ),
    "degree-too-large-one-line": (
        one_line(HEADER, V0, "1 30 10 3  0 W 20  2 N 15", V2),
        ["vertex 1", "direction '30'", "not one of", "degree 3 is too large"],
    ),
    "leftover-one-line": (one_line(HEADER, V0, V1, V2, "7"), ["vertex 2", "left over", "'7'"]),
    "unknown-direction": (
        layout(HEADER, "0 10 10 1  1 NNE 20", V1, V2),
        ["vertex 0: neighbour 1 direction 'NNE' is not one of N NE E SE S SW W NW"],
    ),
    "lowercase-direction": (
        layout(HEADER, "0 10 10 1  1 e 20", V1, V2),
        ["vertex 0", "direction 'e'"],
    ),
    "id-text": (layout(HEADER, V0, "one 30 10 2  0 W 20  2 N 15", V2), ["vertex 1", "id 'one'"]),
    "x-text": (layout(HEADER, V0, "1 abc 10 2  0 W 20  2 N 15", V2), ["vertex 1", "x 'abc'"]),
    "y-text": (layout(HEADER, V0, V1, "2 30 ten 1  1 S 15"), ["vertex 2", "y 'ten'"]),
    "x-nan": (layout(HEADER, "0 nan 10 1  1 E 20", V1, V2), ["vertex 0", "x 'nan'"]),
    "degree-text": (layout(HEADER, V0, "1 30 10 two  0 W 20  2 N 15", V2), ["vertex 1", "degree"]),
    "degree-float": (layout(HEADER, "0 10 10 1.0  1 E 20", V1, V2), ["vertex 0", "degree '1.0'"]),
    "degree-negative": (layout(HEADER, "0 10 10 -1", V1, V2), ["vertex 0", "degree -1"]),
    "neighbour-id-text": (
        layout(HEADER, "0 10 10 1  one E 20", V1, V2),
        ["vertex 0", "neighbour id 'one'"],
    ),
    "cost-text": (layout(HEADER, "0 10 10 1  1 E lots", V1, V2), ["vertex 0", "cost 'lots'"]),
    "cost-float": (layout(HEADER, "0 10 10 1  1 E 20.5", V1, V2), ["vertex 0", "cost '20.5'"]),
    "cost-zero": (
        layout(HEADER, "0 10 10 1  1 E 0", "1 30 10 2  0 W 0  2 N 15", V2),
        ["vertex 0", "neighbour 1 cost 0", "not positive"],
    ),
    "cost-negative": (
        layout(HEADER, V0, V1, "2 30 25 1  1 S -15"),
        ["vertex 2", "neighbour 1 cost -15", "not positive"],
    ),
    "cost-huge": (
        layout(HEADER, "0 10 10 1  1 E 100000000000000000000", V1, V2),
        ["vertex 0", "neighbour 1 cost 100000000000000000000", "largest supported cost"],
    ),
    "neighbour-out-of-range": (
        layout(HEADER, "0 10 10 1  7 E 20", V1, V2),
        ["vertex 0", "neighbour id 7", "out of range"],
    ),
    "neighbour-negative": (
        layout(HEADER, "0 10 10 1  -1 E 20", V1, V2),
        ["vertex 0", "neighbour id -1", "out of range"],
    ),
    "neighbour-not-listing-back": (
        layout(HEADER, V0, "1 30 10 1  0 W 20", V2),
        ["vertex 2", "neighbour 1", "does not list 2 back"],
    ),
    "self-listed-once": (
        layout(HEADER, V0, "1 30 10 3  0 W 20  2 N 15  1 E 5", V2),
        ["vertex 1", "neighbour 1 (E)", "self-loop"],
    ),
    "self-listed-twice": (
        layout(HEADER, V0, "1 30 10 4  0 W 20  2 N 15  1 E 5  1 S 5", V2),
        ["vertex 1", "neighbour 1 (E)", "self-loop"],
    ),
    "ids-out-of-order": (layout(HEADER, V0, V2, V1), ["vertex 1", "id is 2, expected 1"]),
    "ids-from-one": (
        layout("2 100 50 0.05 0 0", "1 10 10 1  2 E 20", "2 30 10 1  1 W 20"),
        ["vertex 0", "id is 1, expected 0"],
    ),
    "binary": (b"\xff\xfe\x00\x01garbage", ["not a text file"]),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_graph_file(tmp_path, case):
    text, needles = MALFORMED[case]
    path = write(tmp_path, text, "move.graph")
    with pytest.raises(GraphFormatError) as info:
        read_graph_file(path)
    message = str(info.value)
    assert message.startswith(f"{path}: "), message
    for needle in needles:
        assert needle in message, (case, message)
    with pytest.raises(GraphFormatError):  # load_graph routes there too
        load_graph(path)


def test_the_brief_example_message(tmp_path):
    text = layout(
        "4 100 50 0.05 0 0",
        "0 10 10 1  3 E 20",
        "1 30 10 1  2 W 20",
        "2 40 10 1  1 E 20",
        "3 30 20 2  0 W 20  2 NNE 20",
    )
    path = write(tmp_path, text, "move.graph")
    with pytest.raises(GraphFormatError) as info:
        read_graph_file(path)
    assert str(info.value).startswith(
        f"{path}: vertex 3: neighbour 2 direction 'NNE' is not one of N NE E SE S SW W NW"
    )


def test_graph_writer_rejects_unwritable_graphs(tmp_path):
    m = MapInfo(10, 10, 0.1)
    bad_dir = TopoGraph(
        [Vertex(0, 1, 1, [Neighbor(1, "UP", 3)]), Vertex(1, 2, 2, [Neighbor(0, "S", 3)])], [], m
    )
    dangling = TopoGraph(
        [Vertex(0, 1, 1, [Neighbor(1, "N", 3)]), Vertex(1, 2, 2, [])],
        [],
        m,
    )
    float_cost = TopoGraph(
        [Vertex(0, 1, 1, [Neighbor(1, "N", 3.5)]), Vertex(1, 2, 2, [Neighbor(0, "S", 3.5)])],
        [],
        m,
    )
    nan_col = TopoGraph([Vertex(0, math.nan, 1, [])], [], m)
    for g, needle in (
        (bad_dir, "direction 'UP'"),
        (dangling, "dangling"),
        (float_cost, "weight_px 3.5"),
        (nan_col, "col"),
    ):
        out = tmp_path / "out.graph"
        with pytest.raises(ValueError, match=needle):
            write_graph_file(g, out)
        assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------------
# JSON
# ---------------------------------------------------------------------------
def small_built_graph() -> TopoGraph:
    positions = [(10, 10), (40, 10), (40, 40), (10, 40)]

    def line(a, b):
        (c0, r0), (c1, r1) = a, b
        k = max(abs(c1 - c0), abs(r1 - r0))
        return np.array(
            [(round(c0 + (c1 - c0) * t / k), round(r0 + (r1 - r0) * t / k)) for t in range(k + 1)],
            dtype=np.int32,
        )

    detour = np.concatenate(
        [line((10, 10), (25, 2)), line((25, 2), (40, 10))[1:]]
    )  # a second, parallel route 0-1
    edges = [
        (0, 1, line(positions[0], positions[1])),
        (1, 2, line(positions[1], positions[2])),
        (2, 3, line(positions[2], positions[3])),
        (3, 0, line(positions[3], positions[0])),
        (0, 2, line(positions[0], positions[2])),  # diagonal
        (0, 1, detour),
    ]
    info = MapInfo(60, 50, 0.05, origin=(-5.375, -5.25), image="small.pgm")
    return build_graph(positions, edges, info)


def test_built_graph_json_round_trip(tmp_path):
    g = small_built_graph()
    assert g.problems() == []
    out = tmp_path / "small.json"
    write_json(g, out)
    g2 = read_json(out)
    assert graph_numbers(g2) == graph_numbers(g)
    for e, e2 in zip(g.edges, g2.edges, strict=True):
        assert np.issubdtype(e2.path.dtype, np.integer) and e2.path.shape == e.path.shape
        assert np.array_equal(e2.path, e.path)
        assert e2.length_px == e.length_px
    assert g2.map == g.map
    assert g2.problems() == []
    doc = json.loads(out.read_text())
    assert doc["map"] == {
        "width": 60,
        "height": 50,
        "resolution": 0.05,
        "origin": [-5.375, -5.25],
        "image": "small.pgm",
    }
    assert doc["edges"][4]["length_px"] == pytest.approx(30 * math.sqrt(2))
    assert doc["vertices"][0]["x"] == pytest.approx(-5.375 + 10 * 0.05)
    assert doc["vertices"][0]["y"] == pytest.approx(-5.25 + (50 - 1 - 10) * 0.05)
    # save_graph/load_graph choose JSON by suffix
    save_graph(g, tmp_path / "again.json")
    assert (tmp_path / "again.json").read_bytes() == out.read_bytes()


def test_built_graph_through_graph_file(tmp_path):
    g = small_built_graph()
    out = tmp_path / "small.graph"
    write_graph_file(g, out)
    g2 = read_graph_file(out)
    assert [(v.col, v.row, v.neighbors) for v in g2.vertices] == [
        (v.col, v.row, v.neighbors) for v in g.vertices
    ]
    assert g2.n_edges == g.n_edges and g2.problems() == []
    assert all(e.path is None for e in g2.edges)


def test_json_without_edges_pairs_slots(tmp_path, anchors_dir):
    g = read_graph_file(anchor_graph(anchors_dir, "example"))
    out = tmp_path / "ex.json"
    write_json(g, out)
    doc = json.loads(out.read_text())
    del doc["edges"]
    for v in doc["vertices"]:
        del v["x"], v["y"], v["degree"]
    out.write_text(json.dumps(doc))
    assert graph_numbers(read_json(out)) == graph_numbers(g)


def _json_doc() -> dict:
    return {
        "format": "topopatrol-graph",
        "version": 1,
        "map": {"width": 100, "height": 50, "resolution": 0.05, "origin": [0, 0], "image": None},
        "vertices": [
            {
                "id": 0,
                "col": 10,
                "row": 39,
                "neighbors": [{"id": 1, "direction": "E", "weight_px": 20}],
            },
            {
                "id": 1,
                "col": 30,
                "row": 39,
                "neighbors": [{"id": 0, "direction": "W", "weight_px": 20}],
            },
        ],
        "edges": [
            {
                "u": 0,
                "v": 1,
                "slot_u": 0,
                "slot_v": 0,
                "weight_px": 20,
                "length_px": 20.0,
                "path": [[10, 39], [30, 39]],
            }
        ],
    }


def _set(doc: dict, keys: tuple, value) -> dict:
    target = doc
    for key in keys[:-1]:
        target = target[key]
    if value is _DELETE:
        del target[keys[-1]]
    else:
        target[keys[-1]] = value
    return doc


_DELETE = object()
JSON_MALFORMED = {
    "format": (("format",), "topopatrol-mesh", ["top level", "'format'"]),
    "version": (("version",), 2, ["top level", "'version' is 2"]),
    "no-map": (("map",), _DELETE, ["top level", "missing field 'map'"]),
    "width-text": (("map", "width"), "100", ["map", "'width'", "expected an integer"]),
    "resolution-neg": (("map", "resolution"), -1, ["map", "'resolution'"]),
    "origin-short": (("map", "origin"), [0], ["map", "'origin'"]),
    "image-number": (("map", "image"), 3, ["map", "'image'"]),
    "vertices-object": (("vertices",), {}, ["top level", "'vertices'", "expected an array"]),
    "vertex-id": (("vertices", 1, "id"), 5, ["vertex 1", "'id' is 5"]),
    "col-text": (("vertices", 1, "col"), "30", ["vertex 1", "'col'", "expected a number"]),
    "row-missing": (("vertices", 0, "row"), _DELETE, ["vertex 0", "missing field 'row'"]),
    "row-bool": (("vertices", 0, "row"), True, ["vertex 0", "'row'", "boolean"]),
    "degree": (("vertices", 0, "degree"), 3, ["vertex 0", "'degree' is 3"]),
    "direction": (
        ("vertices", 0, "neighbors", 0, "direction"),
        "NNE",
        ["vertex 0: neighbors[0]", "'direction' 'NNE'", "not one of N NE E SE S SW W NW"],
    ),
    "neighbour-range": (
        ("vertices", 0, "neighbors", 0, "id"),
        9,
        ["vertex 0: neighbors[0]", "'id' 9", "out of range"],
    ),
    "weight-zero": (
        ("vertices", 1, "neighbors", 0, "weight_px"),
        0,
        ["vertex 1: neighbors[0]", "'weight_px' is 0"],
    ),
    "weight-huge": (
        ("vertices", 1, "neighbors", 0, "weight_px"),
        10**30,
        ["vertex 1: neighbors[0]", "expected <= 2147483647"],
    ),
    "edge-weight": (
        ("edges", 0, "weight_px"),
        1,
        ["edge 0", "'weight_px' is 1, but vertex 0 lists it at"],
    ),
    "edge-slot": (("edges", 0, "slot_u"), 1, ["edge 0", "'slot_u' 1", "out of range"]),
    "edge-v": (("edges", 0, "v"), 0, ["edge 0", "'slot_u'", "not 0"]),
    "edge-length": (("edges", 0, "length_px"), "20", ["edge 0", "'length_px'"]),
    "edge-path-item": (("edges", 0, "path"), [[10, 39], [30.5, 39]], ["edge 0", "'path' item 1"]),
    "edge-path-type": (("edges", 0, "path"), "10,39", ["edge 0", "'path'"]),
    "edges-missing-slot": (("edges",), [], ["vertex 0", "neighbors[0]", "no edge"]),
}


@pytest.mark.parametrize("case", sorted(JSON_MALFORMED))
def test_malformed_json(tmp_path, case):
    keys, value, needles = JSON_MALFORMED[case]
    path = tmp_path / "g.json"
    path.write_text(json.dumps(_set(_json_doc(), keys, value)))
    with pytest.raises(GraphFormatError) as info:
        read_json(path)
    message = str(info.value)
    assert message.startswith(f"{path}: "), message
    for needle in needles:
        assert needle in message, (case, message)


def test_json_doc_fixture_is_valid(tmp_path):
    path = tmp_path / "g.json"
    path.write_text(json.dumps(_json_doc()))
    g = read_json(path)
    assert g.n_vertices == 2 and g.n_edges == 1 and g.problems() == []
    assert g.edges[0].path.dtype == np.int64


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("", "empty"),
        ("{not json", "not valid JSON"),
        ("[1, 2]", "top level: expected an object"),
        (
            (
                '{"format": "topopatrol-graph", "version": 1, "map": {"width": 1, "height": 1, '
                '"resolution": 1, "origin": [0, 0]}, "vertices": [{"id": 0, "col": NaN, '
                '"row": 0, "neighbors": []}]}'
            ),
            "'col' is nan",
        ),
    ],
)
def test_malformed_json_text(tmp_path, text, needle):
    path = tmp_path / "g.json"
    path.write_text(text)
    with pytest.raises(GraphFormatError, match=f"^{path}: .*{needle}"):
        read_json(path)


# ---------------------------------------------------------------------------
# properties
# ---------------------------------------------------------------------------
file_coord = st.one_of(
    st.integers(-2000, 4000),
    st.decimals(-2000, 4000, places=3, allow_nan=False, allow_infinity=False).map(float),
)


@st.composite
def file_graphs(draw, coord=file_coord):
    """A well-formed .graph as (header values, per-vertex (x, y, [(nid, dir, cost)]))."""
    n = draw(st.integers(1, 7))
    height = draw(st.integers(1, 3000))
    tables: list[list[tuple[int, str, int]]] = [[] for _ in range(n)]
    pairs = draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=10))
    for u, v in pairs:
        if u == v:
            continue
        cost = draw(st.integers(1, 500))
        tables[u].append((v, draw(st.sampled_from(DIRECTIONS)), cost))
        tables[v].append((u, draw(st.sampled_from(DIRECTIONS)), cost))
    header = (
        n,
        draw(st.integers(1, 3000)),
        height,
        draw(st.sampled_from([0.05, 0.1, 1, 0.075])),
        draw(coord),
        draw(coord),
    )
    vertices = [(draw(coord), draw(coord), tables[k]) for k in range(n)]
    return header, vertices


def graph_text(header, vertices) -> str:
    parts = [" ".join(map(str, header))]
    for k, (x, y, table) in enumerate(vertices):
        parts.append(" ".join(map(str, [k, x, y, len(table), *[t for nb in table for t in nb]])))
    return "\n\n".join(parts) + "\n"


@settings(max_examples=60, deadline=None)
@given(file_graphs())
def test_property_graph_file_round_trip(spec):
    header, vertices = spec
    with tempfile.TemporaryDirectory() as d:
        src = Path(d) / "in.graph"
        src.write_text(graph_text(header, vertices))
        g = read_graph_file(src)
        out = Path(d) / "out.graph"
        write_graph_file(g, out)
        assert file_tokens(out) == file_tokens(src)
        js = Path(d) / "out.json"
        write_json(g, js)
        assert graph_numbers(read_json(js)) == graph_numbers(g)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.floats(allow_nan=False, allow_infinity=False, width=64),
            st.floats(allow_nan=False, allow_infinity=False, width=64),
        ),
        min_size=1,
        max_size=5,
    )
)
def test_property_json_any_float_positions(positions):
    vertices = [Vertex(k, c, r, []) for k, (c, r) in enumerate(positions)]
    n = len(vertices)
    for k in range(n - 1):
        vertices[k].neighbors.append(Neighbor(k + 1, "E", 3))
        vertices[k + 1].neighbors.append(Neighbor(k, "W", 3))
    g = TopoGraph(vertices, pair_slots(vertices), MapInfo(7, 9, 0.5, origin=(1.25, -3)))
    with tempfile.TemporaryDirectory() as d:
        js = Path(d) / "g.json"
        write_json(g, js)
        assert graph_numbers(read_json(js)) == graph_numbers(g)


# ---------------------------------------------------------------------------
# atomic writes
# ---------------------------------------------------------------------------
def _example_graph() -> TopoGraph:
    vertices = [Vertex(0, 1, 1, [Neighbor(1, "E", 4)]), Vertex(1, 5, 1, [Neighbor(0, "W", 4)])]
    return TopoGraph(vertices, pair_slots(vertices), MapInfo(10, 10, 0.1))


def _boom(*args, **kwargs):
    raise OSError(28, "No space left on device")


@pytest.mark.parametrize("writer", [write_graph_file, write_json], ids=["graph", "json"])
@pytest.mark.parametrize("failing", ["fsync", "replace"])
def test_atomic_failure_leaves_no_file(tmp_path, monkeypatch, writer, failing):
    monkeypatch.setattr(atomic.os, failing, _boom)
    out = tmp_path / ("out.graph" if writer is write_graph_file else "out.json")
    with pytest.raises(OSError, match="No space"):
        writer(_example_graph(), out)
    monkeypatch.undo()
    assert list(tmp_path.iterdir()) == []


class _HalfWriter:
    """A file object that writes half of the data, then fails (a full disk mid-write)."""

    def __init__(self, f):
        self.f = f

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.f.close()
        return False

    def write(self, data):
        self.f.write(data[: len(data) // 2])
        self.f.flush()
        raise OSError(28, "No space left on device")

    def __getattr__(self, name):
        return getattr(self.f, name)


def test_atomic_failure_mid_write_keeps_existing_file(tmp_path, monkeypatch):
    out = tmp_path / "out.graph"
    out.write_text("old content\n")
    real_fdopen = os.fdopen
    monkeypatch.setattr(atomic.os, "fdopen", lambda fd, mode: _HalfWriter(real_fdopen(fd, mode)))
    with pytest.raises(OSError, match="No space"):
        save_graph(_example_graph(), out)
    monkeypatch.undo()
    assert out.read_text() == "old content\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.graph"]


@pytest.mark.parametrize("failing", ["fsync", "replace"])
def test_atomic_failure_keeps_existing_file(tmp_path, monkeypatch, failing):
    out = tmp_path / "out.json"
    out.write_text("old content\n")
    monkeypatch.setattr(atomic.os, failing, _boom)
    with pytest.raises(OSError):
        save_graph(_example_graph(), out)
    monkeypatch.undo()
    assert out.read_text() == "old content\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


def test_atomic_interrupt_cleans_up(tmp_path, monkeypatch):
    def interrupt(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(atomic.os, "fsync", interrupt)
    with pytest.raises(KeyboardInterrupt):
        atomic_write_bytes(tmp_path / "x.bin", b"data")
    monkeypatch.undo()
    assert list(tmp_path.iterdir()) == []


def test_atomic_write_many_is_all_or_nothing(tmp_path, monkeypatch):
    """The second of two files cannot be written: the first keeps its old content, no
    temporary file is left, and the error names the second target."""
    first, second = tmp_path / "a.graph", tmp_path / "b.json"
    first.write_text("old a\n")
    real_mkstemp = atomic.tempfile.mkstemp
    calls = []

    def second_fails(*args, **kwargs):
        calls.append(kwargs["prefix"])
        if len(calls) == 2:
            raise OSError(30, "Read-only file system")
        return real_mkstemp(*args, **kwargs)

    monkeypatch.setattr(atomic.tempfile, "mkstemp", second_fails)
    with pytest.raises(OSError, match=r"b\.json: cannot write \(Read-only file system\)"):
        atomic.atomic_write_many([(first, b"new a\n"), (second, b"new b\n")])
    monkeypatch.undo()
    assert first.read_text() == "old a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["a.graph"]
    atomic.atomic_write_many([(first, b"new a\n"), (second, b"new b\n")])
    assert first.read_bytes() == b"new a\n" and second.read_bytes() == b"new b\n"


def test_atomic_error_names_the_target_not_the_temporary_file(tmp_path):
    with pytest.raises(OSError, match=r"^\S*nodir[/\\]x\.graph: cannot write") as info:
        atomic_write_bytes(tmp_path / "nodir" / "x.graph", b"x")
    assert ".tmp" not in str(info.value)


def test_invalid_graph_leaves_existing_file(tmp_path):
    out = tmp_path / "out.graph"
    out.write_text("old content\n")
    bad = TopoGraph([Vertex(0, 1, 1, [Neighbor(0, "NNE", 3)])], [], MapInfo(10, 10, 0.1))
    with pytest.raises(ValueError):
        write_graph_file(bad, out)
    with pytest.raises(ValueError):
        write_json(bad, tmp_path / "out.json")
    unpaired = _example_graph()
    unpaired.edges[0].slot_u = 3
    with pytest.raises(ValueError, match=r"cannot write .*out\.json: edge 0: field 'slot_u' 3"):
        write_json(unpaired, tmp_path / "out.json")
    assert out.read_text() == "old content\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.graph"]


def test_atomic_write_contents_and_modes(tmp_path):
    path = tmp_path / "t.txt"
    atomic_write_text(path, "a\r\nb\n")
    assert path.read_bytes() == b"a\r\nb\n"
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask
    path.chmod(0o640)
    atomic_write_bytes(path, b"new")
    assert path.read_bytes() == b"new"
    assert stat.S_IMODE(path.stat().st_mode) == 0o640
    assert [p.name for p in tmp_path.iterdir()] == ["t.txt"]
    with pytest.raises(UnicodeEncodeError):
        atomic_write_text(path, "\u00e9", encoding="ascii")
    assert path.read_bytes() == b"new"


def test_uneven_costs_load_with_a_warning(tmp_path):
    # patrolling_sim's move_base_arena lists one edge at 83 px one way and 49 px back
    path = tmp_path / "uneven.graph"
    path.write_text(layout(HEADER, V0, "1 30 10 2  0 W 25  2 N 15", V2))
    with pytest.warns(UserWarning, match=r"1 edge\(s\) list different costs.*0 -> 1 costs 20"):
        g = load_graph(path)
    assert [nb.weight_px for nb in g.vertices[1].neighbors] == [25, 15]  # kept as listed
    assert g.edges[0].weight_px == 20


def test_even_costs_load_without_a_warning(tmp_path, recwarn):
    path = tmp_path / "even.graph"
    path.write_text(layout(HEADER, V0, V1, V2))
    load_graph(path)
    assert not [w for w in recwarn if "different costs" in str(w.message)]


def test_parallel_edges_pair_by_cost_and_direction(tmp_path, recwarn):
    """Two edges between 0 and 1 listed in another order at 1: each slot pairs with the
    back slot of the same cost (and the opposite direction), not the first one."""
    path = tmp_path / "parallel.graph"
    path.write_text(
        layout("2 100 50 0.05 0 0", "0 10 10 2  1 E 20  1 NE 30", "1 30 10 2  0 SW 30  0 W 20")
    )
    g = load_graph(path)
    assert not [w for w in recwarn if "different costs" in str(w.message)]
    assert g.problems() == []
    pairs = sorted((e.weight_px, e.slot_u, e.slot_v) for e in g.edges)
    assert pairs == [(20, 0, 1), (30, 1, 0)]


# ---------------------------------------------------------------------------
# arguments that are not paths or graphs (ValueError naming the argument)
# ---------------------------------------------------------------------------
_GRAPH = "graph must be a TopoGraph, got"
_PATH = "path must be a file path (a str or pathlib.Path), got"


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda g, d: load_graph(None), f"load_graph(): {_PATH} None"),
        (lambda g, d: load_graph(5), f"load_graph(): {_PATH} int"),
        (lambda g, d: load_graph(b"x.graph"), f"load_graph(): {_PATH} bytes"),
        (
            lambda g, d: load_graph("x\0.graph"),
            "load_graph(): path 'x\\x00.graph' contains a NUL byte; give a file path",
        ),
        (lambda g, d: read_graph_file(None), f"read_graph_file(): {_PATH} None"),
        (lambda g, d: read_json(None), f"read_json(): {_PATH} None"),
        (lambda g, d: save_graph(g, None), f"save_graph(): {_PATH} None"),
        (lambda g, d: save_graph(None, d / "x.graph"), f"save_graph(): {_GRAPH} None"),
        (lambda g, d: save_graph("text", d / "x.json"), f"save_graph(): {_GRAPH} str"),
        (lambda g, d: write_graph_file(g, None), f"write_graph_file(): {_PATH} None"),
        (lambda g, d: write_graph_file(None, d / "x.graph"), f"write_graph_file(): {_GRAPH} None"),
        (lambda g, d: write_json(g, None), f"write_json(): {_PATH} None"),
        (lambda g, d: write_json([], d / "x.json"), f"write_json(): {_GRAPH} list"),
        (lambda g, d: graph_io.graph_text(g, None), f"graph_text(): {_PATH} None"),
    ],
    ids=[
        "load-None",
        "load-int",
        "load-bytes",
        "load-NUL",
        "read_graph_file",
        "read_json",
        "save-path",
        "save-None",
        "save-str",
        "write_graph_file-path",
        "write_graph_file-graph",
        "write_json-path",
        "write_json-graph",
        "graph_text",
    ],
)
def test_graph_io_arguments_that_are_not_paths_or_graphs(tmp_path, call, message):
    """load_graph(None) raised TypeError, save_graph(None, ...) AttributeError."""
    with pytest.raises(ValueError) as info:
        call(_example_graph(), tmp_path)
    assert type(info.value) is ValueError
    assert str(info.value) == message
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------------
# symbolic link loops
# ---------------------------------------------------------------------------
def _loop(tmp_path: Path, name: str) -> Path:
    (tmp_path / name).symlink_to(f"other-{name}")
    (tmp_path / f"other-{name}").symlink_to(name)
    return tmp_path / name


@pytest.mark.parametrize("suffix", [".graph", ".json"])
def test_loading_a_symlink_loop(tmp_path, suffix):
    path = _loop(tmp_path, f"g{suffix}")
    with pytest.raises(GraphFormatError) as info:
        load_graph(path)
    assert str(info.value) == (
        f"{path}: is a symbolic link loop (it leads back to itself); point it at a graph file"
    )


@pytest.mark.parametrize("suffix", [".graph", ".json"])
def test_saving_to_a_symlink_loop_is_refused(tmp_path, suffix):
    """os.replace swapped the looping link for the file without a word."""
    path = _loop(tmp_path, f"g{suffix}")
    with pytest.raises(ValueError) as info:
        save_graph(_example_graph(), path)
    assert str(info.value) == (
        f"{path}: is a symbolic link loop (it leads back to itself); "
        "remove it or give another output file"
    )
    assert os.readlink(path) == f"other-g{suffix}"
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"g{suffix}", f"other-g{suffix}"]


# ---------------------------------------------------------------------------
# numbers too long to read (found by tests/test_fuzz.py)
# ---------------------------------------------------------------------------
def test_graph_file_with_a_number_of_thousands_of_digits(tmp_path):
    """int() of over 4300 digits raised a ValueError naming no file."""
    path = write(tmp_path, layout(HEADER, V0, "1 " + "1" * 5000 + " 10 2  0 W 20  2 N 15", V2))
    with pytest.raises(GraphFormatError) as info:
        load_graph(path)
    assert str(info.value) == (
        f"{path}: token '11111111111111111111'... (5000 characters) is too long for a number "
        "or a direction (line 17)"
    )


def test_json_with_a_number_of_thousands_of_digits(tmp_path):
    doc = json.dumps(_json_doc()).replace('"col": 10', '"col": 1' + "0" * 5000, 1)
    assert "0" * 5000 in doc
    path = write(tmp_path, doc, "big.json")
    with pytest.raises(GraphFormatError) as info:
        load_graph(path)
    assert str(info.value) == (
        f"{path}: holds a number too long to read (Exceeds the limit (4300 digits) for "
        "integer string conversion: value has 5001 digits)"
    )


# ---------------------------------------------------------------------------
# stale temporary files of killed writers
# ---------------------------------------------------------------------------
def _dead_pid() -> int:
    """The PID of a process that has finished (and been reaped)."""
    child = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        capture_output=True,
        text=True,
        check=True,
    )
    pid = int(child.stdout)
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return pid
    pytest.skip(f"PID {pid} was reused at once")


@pytest.mark.skipif(os.name != "posix", reason="the liveness test is POSIX's kill(pid, 0)")
def test_a_write_removes_the_stale_temporaries_of_its_target(tmp_path):
    """After kill -9, ``.out.graph.<pid>.XXXXXXXX.tmp`` stayed; the next write of
    out.graph removes those of dead writers and leaves the others alone."""
    dead, live = _dead_pid(), os.getpid()
    stale = tmp_path / f".out.graph.{dead}.abcd1234.tmp"
    running = tmp_path / f".out.graph.{live}.efgh5678.tmp"  # a writer at work
    old_style = tmp_path / ".out.graph.ijkl9012.tmp"  # no PID: whose is unknown
    other = tmp_path / f".other.graph.{dead}.mnop3456.tmp"  # another target's
    longer = tmp_path / f".out.graph.{dead}.x.qrst7890.tmp"  # not the pattern
    for path in (stale, running, old_style, other, longer):
        path.write_text("half a graph")
    save_graph(_example_graph(), tmp_path / "out.graph")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["out.graph", running.name, old_style.name, other.name, longer.name]
    )
    assert load_graph(tmp_path / "out.graph").n_vertices == 2


def test_temporary_files_carry_the_writers_pid(tmp_path, monkeypatch):
    seen = []
    real_replace = os.replace

    def replace(src, dst):
        seen.append(Path(src).name)
        real_replace(src, dst)

    monkeypatch.setattr(atomic.os, "replace", replace)
    atomic_write_bytes(tmp_path / "x.bin", b"data")
    assert len(seen) == 1
    assert re.fullmatch(rf"\.x\.bin\.{os.getpid()}\.[a-z0-9_]{{8}}\.tmp", seen[0]), seen[0]
