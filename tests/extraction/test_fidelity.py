"""Fidelity to the method: our graphs against the ones patrolling_sim ships.

``example`` and ``cumberland`` were produced by the paper's method; the other
maps' graphs were partly drawn by hand, so their figures are reported only.
Matching: see ``benchmarks/fidelity.py`` (one-to-one, nearest pairs first, same
degree, within 1.0 m; edges matched with weight within 15 %).
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
from conftest import ANCHOR_MAP_NAMES, REPORT
from fidelity import compare, empty_cycles, misses, obstacles
from graphs import four_vertex_line, route

from extraction import extract, load_graph
from extraction.graph import MapInfo, build_graph, pixel_line
from extraction.load import FREE, load_map

CONFIGS = Path(__file__).resolve().parents[2] / "configs" / "maps"
METHOD_MAPS = ("example", "cumberland")
#: shipped edges of the method's maps our graph does not match (the report says why)
UNMATCHED_EDGES = {"example": 12, "cumberland": 13}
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
        f"{'v matched':>9s} {'e matched':>9s} {'e joined':>9s}"
    )
    for name, f in out.items():
        REPORT.append(
            f"{name:16s} {f.ours_vertices:4d}/{f.ref_vertices:<4d} {f.ours_edges:4d}/{f.ref_edges:<4d} "
            f"{f.vertex_count_error:9.0%} {f.vertex_recall:9.0%} {f.edge_recall:9.0%} "
            f"{f.joined_edges / max(1, f.ref_edges):9.0%}"
        )
    REPORT.append("(e joined: shipped edges whose ends match and are joined in ours, any weight)")
    return out


#: per map with its config: (our vertices, our edges, shipped vertices matched, shipped
#: edges matched, shipped edges joined), the table of docs/extraction.md
FIGURES = {
    "1r5": (16, 15, 8, 7, 7),
    "DIAG_floor1": (66, 70, 22, 12, 13),
    "DIAG_labs": (28, 30, 5, 2, 2),
    "broughton": (115, 123, 35, 15, 17),
    "ctcv": (14, 14, 5, 0, 0),
    "cumberland": (37, 41, 35, 31, 35),
    "example": (26, 33, 22, 24, 26),
    "grid": (21, 36, 21, 32, 32),
    "move_base_arena": (10, 13, 3, 1, 1),
}
#: shipped cycles round no obstacle (as each config classes the image)
EMPTY_SHIPPED_CYCLES = {"broughton": 20}


@pytest.mark.parametrize("name", ALL_MAPS)
def test_every_map_gives_a_graph(figures, name):
    f = figures[name]
    got = (f.ours_vertices, f.ours_edges, f.matched_vertices, f.matched_edges, f.joined_edges)
    assert got == FIGURES[name]


@pytest.mark.parametrize("name", METHOD_MAPS)
def test_vertex_count_within_15_percent(figures, name):
    assert figures[name].vertex_count_error <= 0.15


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(
            "example",
            marks=pytest.mark.xfail(
                strict=True,
                reason="open (issue 2, item 2): example's edge recall is below the 70 % "
                "target; see the report and docs/extraction.md",
            ),
        ),
        "cumberland",
    ],
)
def test_vertices_and_edges_matched(figures, name):
    f = figures[name]
    assert f.vertex_recall >= 0.75
    assert f.edge_recall >= 0.70


def test_report_why_shipped_edges_miss(extractions, figures):
    """The method's maps: every shipped edge not matched, and why."""
    for name in METHOD_MAPS:
        ex, ref = extractions[name]
        lines = misses(ex.graph, ref)
        f = figures[name]
        REPORT.append(f"{name}: {len(lines)} shipped edges not matched:")
        REPORT.extend(f"  {line}" for line in lines)
        assert len(lines) == f.ref_edges - f.matched_edges == UNMATCHED_EDGES[name]


@pytest.mark.parametrize("name", ALL_MAPS)
def test_every_cycle_of_ours_goes_round_an_obstacle(extractions, name):
    ex, _ = extractions[name]
    assert empty_cycles(ex.graph, obstacles(ex)) == []


def test_report_shipped_cycles_round_no_obstacle(extractions):
    """A shipped graph with cycles round empty floor was not drawn from a skeleton of
    the image as its config classes it; the report lists such cycles (the other maps'
    graphs were partly drawn by hand). The method's two maps have none."""
    REPORT.append("shipped cycles that enclose no obstacle of the map image (vertex ids):")
    counts = {}
    for name, (ex, ref) in extractions.items():
        cycles = empty_cycles(ref, ex.grid.classes != FREE)
        counts[name] = len(cycles)
        if cycles:
            listed = "; ".join(" ".join(map(str, ids)) for ids in cycles[:6])
            more = f"; ... ({len(cycles)} in all)" if len(cycles) > 6 else ""
            REPORT.append(f"  {name:16s} {len(cycles):3d}: {listed}{more}")
    assert counts == {name: EMPTY_SHIPPED_CYCLES.get(name, 0) for name in ALL_MAPS}


def test_report_shipped_weights_are_straight_lines(extractions):
    """Most shipped edges of the method's maps cost exactly the Chebyshev distance of
    their ends (a straight digital line), which ours, following a thinned curve between
    ends up to 1 m away, meet only within a few pixels."""
    straight = total = 0
    for name in METHOD_MAPS:
        ref = extractions[name][1]
        pos = ref.positions_px()
        for e in ref.edges:
            straight += e.weight_px == int(np.abs(pos[e.u] - pos[e.v]).max())
            total += 1
    REPORT.append(
        f"example + cumberland: {straight} of {total} shipped edges cost the Chebyshev "
        "distance of their ends"
    )
    assert (straight, total) == (58, 80)


def test_cumberland_graph_was_drawn_on_the_white_strokes(anchors_dir, extractions):
    """Why configs/maps/cumberland.yaml counts only white (255) as free: the shipped
    graph's vertices lie on the white strokes painted over the grey (254) floor, and
    with map_server's classes (all the floor free) three of its cycles go round
    nothing."""
    folder = anchors_dir / "maps" / "cumberland"
    ref = extractions["cumberland"][1]
    image = cv2.imread(str(folder / "cumberland.pgm"), cv2.IMREAD_UNCHANGED)
    white = image == 255
    cols, rows = ref.positions_px().astype(int).T
    on_white = white[rows, cols].mean()
    white_share = white.sum() / (image >= 254).sum()
    assert (int(white[rows, cols].sum()), len(cols)) == (39, 40)
    assert (int(white.sum()), int((image >= 254).sum())) == (123811, 309149)
    REPORT.append(
        f"cumberland: {on_white:.0%} of the shipped vertices on white pixels "
        f"(white: {white_share:.0%} of the floor)"
    )
    map_server_classes = load_map(folder / "cumberland.yaml").classes
    assert (map_server_classes[image == 254] == FREE).all()
    assert len(empty_cycles(ref, map_server_classes != FREE)) == 3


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


def test_compare_on_hand_built_graphs():
    """0 -10- 1 -20- 2 -5- 3 against copies: a shifted vertex still matches within
    1 m (10 px at 0.1 m/px) and joins its edges, but a weight off by more than 15 %
    is joined, not matched; a vertex over 1 m away loses its edges."""
    ref = four_vertex_line()
    f = compare(ref, ref)
    assert (f.matched_vertices, f.matched_edges, f.joined_edges) == (4, 3, 3)
    # end 3 moved 4 px further out: edge 2-3 is 9 px for 5 (joined, weight off)
    p = [(5, 5), (15, 5), (35, 5), (44, 5)]
    ours = build_graph(p, [(i, i + 1, route(p[i], p[i + 1])) for i in range(3)], ref.map)
    f = compare(ours, ref)
    assert (f.matched_vertices, f.matched_edges, f.joined_edges) == (4, 2, 3)
    assert f.vertex_recall == 1.0 and f.edge_recall == 2 / 3
    assert misses(ours, ref) == ["2-3 (5 px): ours 9 px"]
    assert misses(ref, ref) == []
    # vertex 3 more than 1 m away: it and edge 2-3 are lost
    p[3] = (52, 5)
    wider = MapInfo(60, 10, ref.map.resolution)
    ours = build_graph(p, [(i, i + 1, route(p[i], p[i + 1])) for i in range(3)], wider)
    f = compare(ours, ref)
    assert (f.matched_vertices, f.matched_edges, f.joined_edges) == (3, 2, 2)
    assert misses(ours, ref) == ["2-3 (5 px): 3 (degree 1) unmatched, ours nearest 1.20 m"]


def _shipped_picture(folder: Path, ref) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """patrolling_sim's ``<name>-graph.png``: its red drawing and blue vertex dots.

    Returns the red mask with the dots cut out, the per-axis fit (scale, offset) from
    map pixels to picture pixels (fitted on the dots' centres), the dots' radius
    (picture px) and each shipped vertex's distance to its dot under the fit."""
    image = cv2.imread(str(folder / f"{folder.name}-graph.png")).astype(int)
    blue_c, green_c, red_c = image[..., 0], image[..., 1], image[..., 2]
    blue = ((blue_c > 150) & (red_c < 120) & (green_c < 120)).astype(np.uint8)
    _, _, stats, centres = cv2.connectedComponentsWithStats(blue, connectivity=8)
    big = stats[1:, cv2.CC_STAT_AREA] > 80
    dots = centres[1:][big]
    radius = float(np.sqrt(np.median(stats[1:, cv2.CC_STAT_AREA][big]) / np.pi))
    pos = ref.positions_px()
    fit = np.array([[image.shape[1] / ref.map.width, 0.0], [image.shape[0] / ref.map.height, 0.0]])
    for _ in range(4):
        predicted = pos * fit[:, 0] + fit[:, 1]
        nearest = dots[np.argmin(np.linalg.norm(predicted[:, None] - dots[None], axis=2), axis=1)]
        for axis in (0, 1):
            fit[axis] = np.polyfit(pos[:, axis], nearest[:, axis], 1)
    residuals = np.linalg.norm(pos * fit[:, 0] + fit[:, 1] - nearest, axis=1)
    red = (red_c > 150) & (green_c < 150) & (blue_c < 150)
    red &= cv2.dilate(blue, np.ones((3, 3), np.uint8)) == 0
    return red, fit, radius, residuals


def test_example_picture_draws_the_two_14_16_edges_unequal(anchors_dir, extractions):
    """example's shipped graph lists both edges between 14 and 16 (the two ways round
    the box) at 139 px; patrolling_sim's own picture of it draws them round the box,
    one about 139 px long and the other a third of that, so no graph of ours can
    match both weights (the 15 % band)."""
    from skimage.morphology import skeletonize

    ref = extractions["example"][1]
    red, fit, radius, residuals = _shipped_picture(anchors_dir / "maps" / "example", ref)
    assert np.median(residuals) < 1.0  # the picture is the graph, scaled
    costs = [n.weight_px for n in ref.vertices[14].neighbors if n.id == 16]
    assert costs == [139, 139]
    lines = skeletonize(red)
    n, labels = cv2.connectedComponents(lines.astype(np.uint8), connectivity=8)
    # the drawing's pieces inside the box's room, clear of the 10-14 edge to its west
    room = (
        slice(int(52 * fit[1, 0] + fit[1, 1]), int(100 * fit[1, 0] + fit[1, 1])),
        slice(int(125 * fit[0, 0] + fit[0, 1]), int(202 * fit[0, 0] + fit[0, 1])),
    )
    inside = np.zeros_like(lines)
    inside[room] = True
    pieces = [k for k in range(1, n) if (labels == k).sum() > 20 and inside[labels == k].all()]
    # visible length (map px) plus the two ends hidden under the dots
    hidden = 2 * radius / fit[0, 0]
    lengths = sorted((labels == k).sum() / fit[0, 0] + hidden for k in pieces)
    REPORT.append(
        "example: the shipped picture draws the two 14-16 edges "
        f"{lengths[0]:.0f} and {lengths[1]:.0f} px long; the graph lists both at 139 px"
    )
    assert [round(x) for x in lengths] == [39, 137]
    assert abs(lengths[1] - 139) <= 0.15 * 139 < 139 - lengths[0]
