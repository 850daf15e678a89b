"""The overlay picture: labels only where they fit, labels over dots, a 1-2-5 scale bar."""

from __future__ import annotations

import math

import numpy as np
import pytest

from extraction.graph import Edge, MapInfo, TopoGraph, Vertex
from extraction.render import BLUE, label_boxes, marker_boxes, overlay, scale_bar


def make_graph(points, width: int, height: int, resolution: float = 0.05) -> TopoGraph:
    """Vertices at ``points`` (col, row), joined in a chain by straight routes."""
    vertices = [Vertex(i, float(c), float(r)) for i, (c, r) in enumerate(points)]
    edges = []
    for i in range(len(points) - 1):
        a, b = np.asarray(points[i], dtype=np.int64), np.asarray(points[i + 1], dtype=np.int64)
        n = int(np.abs(b - a).max())
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        path = np.rint(a + t * (b - a)).astype(np.int64)
        edges.append(Edge(i, i + 1, max(1, n), float(np.hypot(*(b - a))), 0, 0, path))
    return TopoGraph(vertices, edges, MapInfo(width, height, resolution))


def dense_graph() -> TopoGraph:
    rng = np.random.default_rng(7)
    points = rng.integers(2, 198, size=(300, 2))
    return make_graph([tuple(p) for p in points], 200, 200)


def sparse_graph() -> TopoGraph:
    # a plus-shaped corridor: the crossing and the four ends
    return make_graph([(50, 50), (50, 10), (90, 50), (50, 90), (10, 50)], 100, 100)


def overlaps(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def picture_shape(graph: TopoGraph, scale: float) -> tuple[int, int]:
    return round(graph.map.height * scale), round(graph.map.width * scale)


# ---- labels -----------------------------------------------------------------------------------
@pytest.mark.parametrize("scale", [1.0, 2.5, 4.0])
def test_auto_labels_never_overlap_on_a_dense_graph(scale):
    graph = dense_graph()
    shape = picture_shape(graph, scale)
    boxes = label_boxes(graph, shape, scale, "auto")
    assert 0 < len(boxes) < graph.n_vertices  # some fit, some do not
    ids = [b[0] for b in boxes]
    assert ids == sorted(set(ids))
    rects = [b[1:] for b in boxes]
    h, w = shape
    for x0, y0, x1, y1 in rects:
        assert 0 <= x0 < x1 <= w and 0 <= y0 < y1 <= h
    arr = np.array(rects)
    for i, r in enumerate(rects):  # vectorised pairwise check, one row at a time
        hit = (r[0] < arr[:, 2]) & (arr[:, 0] < r[2]) & (r[1] < arr[:, 3]) & (arr[:, 1] < r[3])
        hit[i] = False
        assert not hit.any(), (boxes[i], [boxes[j] for j in np.flatnonzero(hit)])
    dots = [m[1:] for m in marker_boxes(graph, scale)]
    assert not any(overlaps(r, d) for r in rects for d in dots)


def test_auto_labels_every_vertex_of_a_sparse_graph():
    graph = sparse_graph()
    boxes = label_boxes(graph, picture_shape(graph, 4.0), 4.0, "auto")
    assert [b[0] for b in boxes] == [v.id for v in graph.vertices]
    # each next to its own dot: not on it, at most two pixels from it
    dots = {m[0]: m[1:] for m in marker_boxes(graph, 4.0)}
    for vid, *box in boxes:
        dot = dots[vid]
        assert not overlaps(box, dot)
        grown = (dot[0] - 2, dot[1] - 2, dot[2] + 2, dot[3] + 2)
        assert overlaps(box, grown)


def test_labels_true_draws_all_and_false_none():
    graph = dense_graph()
    shape = picture_shape(graph, 2.0)
    assert len(label_boxes(graph, shape, 2.0, True)) == graph.n_vertices
    assert label_boxes(graph, shape, 2.0, False) == []
    # a label avoids its neighbour's dot when some place allows it
    two = make_graph([(20, 20), (26, 20)], 60, 40)
    boxes = label_boxes(two, picture_shape(two, 2.0), 2.0, True)
    dots = [m[1:] for m in marker_boxes(two, 2.0)]
    assert not any(overlaps(b[1:], d) for b in boxes for d in dots)


def test_labels_false_draws_no_label_pixels():
    graph = sparse_graph()
    with_ids = overlay(None, graph, scale=2.0, labels=True)
    without = overlay(None, graph, scale=2.0, labels=False)
    blue = lambda img: int(np.all(img == BLUE, axis=2).sum())  # noqa: E731
    assert blue(with_ids) > blue(without)
    dots_only = overlay(None, make_graph([], 100, 100), scale=2.0, labels=False)
    assert blue(dots_only) == 0


@pytest.mark.parametrize("bad", ["yes", "", None, 1, 0.5, "AUTO"])
def test_bad_labels_value_raises(bad):
    graph = sparse_graph()
    with pytest.raises(ValueError, match="labels"):
        overlay(None, graph, labels=bad)
    with pytest.raises(ValueError, match="labels"):
        label_boxes(graph, (100, 100), 1.0, bad)


# ---- scale bar --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("width", "resolution", "scale"),
    [(400, 0.05, 4.0), (1200, 0.05, 1.0), (1000, 0.1, 2.5), (300, 0.01, 3.0), (5000, 0.5, 1.0)],
)
def test_scale_bar_is_a_round_tenth_to_quarter_of_the_width(width, resolution, scale):
    metres, pixels = scale_bar(width, resolution, scale)
    mantissa = metres / 10 ** math.floor(math.log10(metres))
    assert min(abs(mantissa - m) for m in (1, 2, 5)) < 1e-9
    span = width * resolution / scale
    assert 0.1 * span <= metres <= 0.25 * span
    assert abs(pixels - metres / resolution * scale) <= 1


def test_scale_bar_examples():
    assert scale_bar(400, 0.05, 4.0) == (1.0, 80)  # 5 m across
    assert scale_bar(1200, 0.05, 1.0) == (10.0, 200)  # 60 m across
    with pytest.raises(ValueError, match="resolution"):
        scale_bar(100, 0.0, 1.0)


@pytest.mark.parametrize("scale", [1.0, 3.0])
def test_drawn_scale_bar_has_its_length(scale):
    graph = make_graph([(150, 20), (250, 20)], 300, 200, resolution=0.05)
    img = overlay(None, graph, scale=scale)
    h, w = img.shape[:2]
    metres, pixels = scale_bar(w, 0.05, scale)
    black = np.all(img == 0, axis=2)
    black[: h // 2] = False  # the bar sits at the bottom left
    black[:, w // 2 :] = False
    counts = black.sum(axis=1)
    row = int(np.argmax(counts))
    cols = np.flatnonzero(black[row])
    assert cols[-1] - cols[0] + 1 == counts[row]  # one unbroken bar
    assert abs(counts[row] - metres / 0.05 * scale) <= 1
    assert counts[row] == pixels


# ---- the picture ------------------------------------------------------------------------------
def test_overlay_shape_dtype_and_default_call():
    graph = sparse_graph()
    classes = np.zeros((100, 100), dtype=np.uint8)
    skeleton = np.zeros((100, 100), dtype=bool)
    skeleton[50, 10:91] = skeleton[10:91, 50] = True
    img = overlay(classes, graph, skeleton)
    assert img.dtype == np.uint8 and img.shape == (400, 400, 3)  # default scale 4 here
    img = overlay(None, graph, scale=1.5, draw_edges=True)
    assert img.dtype == np.uint8 and img.shape == (150, 150, 3)
    tiny = overlay(None, make_graph([(2, 2)], 5, 5), scale=1.0)  # no room for the bar
    assert tiny.shape == (5, 5, 3)


def test_labels_are_drawn_over_dots():
    # a tight 7 x 7 cluster: with labels=True the inner labels must cross other dots;
    # drawn last, their white halos show inside the (otherwise solid blue) discs
    points = [(18 + 2 * i, 18 + 2 * j) for j in range(7) for i in range(7)]
    graph = make_graph(points, 50, 50)
    scale = 3.0
    rows, cols = np.mgrid[:150, :150]
    discs = np.zeros((150, 150), dtype=bool)
    for v in graph.vertices:
        cx, cy = int((v.col + 0.5) * scale), int((v.row + 0.5) * scale)
        discs |= (cols - cx) ** 2 + (rows - cy) ** 2 < (3 * scale - 2) ** 2
    for labels, halo_shows in ((False, False), (True, True)):
        img = overlay(None, graph, scale=scale, labels=labels)
        white = np.all(img == 255, axis=2)
        assert (white & discs).any() == halo_shows
