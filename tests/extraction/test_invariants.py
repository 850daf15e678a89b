"""Invariants of every extracted graph: on the anchor maps and on random maps (hypothesis).

For every extraction: no 2x2 block in the skeleton; every vertex on a free
cell and on the skeleton; the neighbour tables symmetric, weights >= 1, no
self-loops, one edge per direction per vertex, degree <= 8
(``TopoGraph.problems()``); as many graph components as 8-connected skeleton
components; the input array left unmodified; and the same input giving the
identical graph twice. A map with no free space may raise ExtractionError
(a ValueError naming the source); nothing else may be raised.
"""

from __future__ import annotations

import contextlib
import warnings
from functools import partial
from pathlib import Path

import cv2
import numpy as np
import pytest
from fidelity import empty_cycles, obstacles
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from extraction import STAGES, ExtractionError, extract, kernels
from extraction.floorplan import draw_floor
from extraction.graph import DIRECTIONS, path_length
from extraction.load import FREE

CONFIGS = Path(__file__).resolve().parents[2] / "configs" / "maps"
ANCHOR_NAMES = sorted(p.stem for p in CONFIGS.glob("*.yaml"))

PROPERTY = settings(
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


#: pixel-scale drawings (1-px walls and corridors) are clean plans: the plan preset
extract_plan = partial(extract, config="plan")


def examples(n: int) -> settings:
    return settings(PROPERTY, max_examples=n)


# ---- the invariants ---------------------------------------------------------------------------
def n_skeleton_components(skeleton: np.ndarray) -> int:
    return cv2.connectedComponents(skeleton.astype(np.uint8), connectivity=8)[0] - 1


def check_invariants(ex, blocks_allowed: bool = False) -> None:
    """Every invariant of issue 2, item 4; ``blocks_allowed`` waives the 2x2 rule for
    meshes of 1 px obstacles, where blocks that cannot go become part of a junction."""
    g, sk, classes = ex.graph, ex.skeleton, ex.grid.classes
    assert sk.dtype == bool and sk.shape == classes.shape
    assert g.problems() == []
    # no 2x2 block of skeleton pixels
    block = sk[:-1, :-1] & sk[1:, :-1] & sk[:-1, 1:] & sk[1:, 1:]
    if not blocks_allowed:
        assert not block.any(), f"2x2 block at (row, col) {np.argwhere(block)[0].tolist()}"
    # vertices: integer pixels, on free cells, on the skeleton
    pos = g.positions_px()
    assert g.n_vertices >= 1
    assert np.array_equal(pos, np.round(pos))
    cols, rows = pos[:, 0].astype(int), pos[:, 1].astype(int)
    assert (cols >= 0).all() and (cols < g.map.width).all()
    assert (rows >= 0).all() and (rows < g.map.height).all()
    assert (classes[rows, cols] == FREE).all(), "a vertex on a non-free cell"
    assert sk[rows, cols].all(), "a vertex off the skeleton"
    # neighbour tables, spelled out (problems() covers them too)
    for v in g.vertices:
        dirs = [nb.direction for nb in v.neighbors]
        assert len(dirs) == len(set(dirs)) and set(dirs) <= set(DIRECTIONS)
        assert v.degree <= 8
        for nb in v.neighbors:
            assert nb.id != v.id, "self-loop"
            assert nb.weight_px >= 1
    for e in g.edges:
        assert e.u != e.v
        a = g.vertices[e.u].neighbors[e.slot_u]
        b = g.vertices[e.v].neighbors[e.slot_v]
        assert (a.id, b.id) == (e.v, e.u) and a.weight_px == b.weight_px == e.weight_px
        # the route: from u's pixel to v's pixel, along skeleton pixels, weight = its steps
        assert e.path is not None and e.path.shape[1] == 2
        assert tuple(e.path[0]) == (g.vertices[e.u].col, g.vertices[e.u].row)
        assert tuple(e.path[-1]) == (g.vertices[e.v].col, g.vertices[e.v].row)
        assert sk[e.path[:, 1], e.path[:, 0]].all(), "a route pixel off the skeleton"
        steps_each = np.abs(np.diff(e.path, axis=0)).max(axis=1)
        assert (steps_each == 1).all(), "a route step that is not to an 8-neighbour"
        pixel_keys = [tuple(p) for p in e.path.tolist()]
        assert len(set(pixel_keys)) == len(pixel_keys), "a route that visits a pixel twice"
        steps, length = path_length(e.path)
        assert e.weight_px == max(1, steps)
        assert e.length_px == pytest.approx(length)
    # components of the graph = 8-connected components of the skeleton
    assert g.n_components() == n_skeleton_components(sk)
    # map metadata
    assert (g.map.height, g.map.width) == classes.shape


def signature(g) -> tuple:
    """Everything a graph holds, for equality."""
    vertices = tuple((v.id, v.col, v.row, tuple(v.neighbors)) for v in g.vertices)
    edges = tuple(
        (e.u, e.v, e.weight_px, e.length_px, e.slot_u, e.slot_v, e.path.tobytes()) for e in g.edges
    )
    m = g.map
    return vertices, edges, (m.width, m.height, m.resolution, tuple(m.origin))


def extract_checked(source, config=None, **params):
    """extract() with the input-unmodified check; None if the map has no free space."""
    before = source.copy() if isinstance(source, np.ndarray) else None
    try:
        ex = extract(source, config, **params)
    except ExtractionError as exc:
        assert "<array>" in str(exc) or str(source) in str(exc)
        ex = None
    if before is not None:
        assert source.dtype == before.dtype and np.array_equal(source, before), "input modified"
    return ex


# ---- anchor maps ------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def anchor_extractions(anchors_dir):
    cache: dict[str, object] = {}

    def get(name: str):
        if name not in cache:
            yaml_path = anchors_dir / "maps" / name / f"{name}.yaml"
            if not yaml_path.is_file():
                pytest.skip(f"anchor map {name} missing")
            cache[name] = extract(yaml_path, CONFIGS / f"{name}.yaml")
        return cache[name]

    return get


@pytest.mark.parametrize("name", ANCHOR_NAMES)
def test_anchor_map_invariants(anchor_extractions, name):
    ex = anchor_extractions(name)
    check_invariants(ex)
    assert ex.graph.n_edges >= 1
    # one timing per stage (each of the edge stages on its own), and the total
    assert list(ex.timings) == [stage.name for stage in STAGES] + ["total"]
    assert all(t >= 0 for t in ex.timings.values())
    assert ex.timings["total"] >= sum(t for name, t in ex.timings.items() if name != "total")


@pytest.mark.parametrize("name", ANCHOR_NAMES)
def test_anchor_map_is_deterministic(anchor_extractions, anchors_dir, name):
    first = anchor_extractions(name)
    again = extract(anchors_dir / "maps" / name / f"{name}.yaml", CONFIGS / f"{name}.yaml")
    assert signature(again.graph) == signature(first.graph)
    assert np.array_equal(again.skeleton, first.skeleton)


def test_anchor_image_array_is_not_modified(anchors_dir):
    name = "example"
    image = cv2.imread(str(anchors_dir / "maps" / name / f"{name}.pgm"), cv2.IMREAD_UNCHANGED)
    assert image is not None and image.dtype == np.uint8
    # the YAML's resolution and thresholds, given as parameters
    ex = extract_checked(image, CONFIGS / f"{name}.yaml", resolution=0.15, free_thresh=0.19)
    assert ex is not None
    check_invariants(ex)
    # the same pixels through the YAML give the same graph
    from_yaml = extract(anchors_dir / "maps" / name / f"{name}.yaml", CONFIGS / f"{name}.yaml")
    assert signature(ex.graph)[:2] == signature(from_yaml.graph)[:2]


def test_anchor_map_with_every_region(anchor_extractions, anchors_dir):
    """keep='all' on a map whose outside is free: several components, all consistent."""
    ex = extract(anchors_dir / "maps" / "broughton" / "broughton.yaml", keep="all")
    check_invariants(ex)
    assert ex.graph.n_components() >= anchor_extractions("broughton").graph.n_components()


# ---- bare loops ---------------------------------------------------------------------------------
def annulus(kind: str) -> np.ndarray:
    if kind == "square":
        img = np.zeros((40, 40), np.uint8)
        img[3:37, 3:37] = 254
        img[14:26, 14:26] = 0
    elif kind == "thin_square":
        img = np.zeros((30, 30), np.uint8)
        img[3:27, 3:27] = 254
        img[6:24, 6:24] = 0
    elif kind == "circle":
        img = np.zeros((61, 61), np.uint8)
        cv2.circle(img, (30, 30), 27, 254, -1)
        cv2.circle(img, (30, 30), 12, 0, -1)
    elif kind == "wide_rectangle":
        img = np.zeros((40, 90), np.uint8)
        img[3:37, 3:87] = 254
        img[12:28, 12:78] = 0
    else:
        raise AssertionError(kind)
    return img


def assert_cycle_graph(g) -> None:
    assert g.problems() == []
    assert g.n_components() == 1
    assert g.n_vertices >= 2
    assert g.n_edges == g.n_vertices
    assert g.degrees().tolist() == [2] * g.n_vertices
    assert all(e.u != e.v for e in g.edges)


@pytest.mark.parametrize("kind", ["square", "thin_square", "circle", "wide_rectangle"])
@pytest.mark.parametrize(
    "params",
    [{}, {"max_edge_length_m": 0.5}, {"junction_merge_factor": 1.0}],
    ids=["default", "subdivided", "merged"],
)
def test_bare_loop_is_a_cycle_graph(kind, params):
    img = annulus(kind)  # a few pixels wide: a drawn plan's (the robot's clearance fills it)
    ex = extract_checked(img, "plan", **params)
    assert ex is not None
    check_invariants(ex)
    assert_cycle_graph(ex.graph)
    # one loop in the skeleton: one piece around one hole
    bg = np.pad((~ex.skeleton).astype(np.uint8), 1, constant_values=1)
    assert cv2.connectedComponents(bg, connectivity=4)[0] - 1 == 2


def test_bare_loop_without_spur_pruning_keeps_its_cycle():
    ex = extract_plan(annulus("circle"), spur_min_m=0, spur_clearance_factor=0)
    check_invariants(ex)
    g = ex.graph
    # E - V + C = 1 independent cycle, whatever spurs remain
    assert g.n_edges - g.n_vertices + g.n_components() == 1


# ---- random maps --------------------------------------------------------------------------------
@st.composite
def grid_maps(draw, dtype=np.uint8) -> np.ndarray:
    """20-60 px maps: a background, rectangles of free / wall / unknown, then specks."""
    h = draw(st.integers(20, 60))
    w = draw(st.integers(20, 60))
    base = draw(st.sampled_from([0, 0, 0, 205, 254]))
    img = np.full((h, w), base, dtype=np.uint8)
    rects = draw(
        st.lists(
            st.tuples(
                st.integers(0, h - 1),
                st.integers(0, w - 1),
                st.integers(1, h),
                st.integers(1, w),
                st.sampled_from([254, 254, 254, 0, 205]),
            ),
            max_size=8,
        )
    )
    for r, c, dh, dw, value in rects:
        img[r : r + dh, c : c + dw] = value
    specks = draw(
        st.lists(
            st.tuples(st.integers(0, h - 1), st.integers(0, w - 1), st.sampled_from([0, 205, 254])),
            max_size=40,
        )
    )
    for r, c, value in specks:
        img[r, c] = value
    if dtype is bool:
        return img >= 206  # True = free
    return img


PARAMS = st.fixed_dictionaries(
    {
        "speck_area_m2": st.sampled_from([0.0, 0.0025, 0.01, 0.02]),
        "hole_area_m2": st.sampled_from([0.0, 0.0025, 0.01, 0.02]),
        "spur_min_m": st.sampled_from([0.0, 0.1, 0.5]),
        "spur_clearance_factor": st.sampled_from([0.0, 1.5]),
        "junction_merge_factor": st.sampled_from([0.0, 1.0]),
    },
    optional={
        "max_edge_length_m": st.sampled_from([0.3, 1.0]),
        "min_distance": st.sampled_from([1.0, 2.0]),
        "max_distance": st.sampled_from([2.0, 4.0]),
        "pruning": st.booleans(),
        "direction_lookahead": st.integers(1, 8),
        "dead_end_extension_m": st.sampled_from([0.1, 0.25]),
    },
)


#: the one warning a random map may give: keep "largest" took a pocket much smaller than
#: a region touching the border (docs/extraction.md, "Reading the map")
SMALL_REGION = "the largest free region that does not touch the image border has"


@contextlib.contextmanager
def small_regions_expected():
    """Swallow the small-region warning (it is right on random maps); pass on any other."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        yield
    for w in caught:
        if not (issubclass(w.category, UserWarning) and str(w.message).startswith(SMALL_REGION)):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)


def run_property(img: np.ndarray, params: dict, blocks_allowed: bool = False) -> None:
    with small_regions_expected():
        ex = extract_checked(img, **params)
        if ex is None:
            return
        check_invariants(ex, blocks_allowed)
        again = extract(img.copy(), **params)
    assert signature(again.graph) == signature(ex.graph), "not deterministic"


@pytest.mark.slow
@examples(400)
@given(img=grid_maps(), params=PARAMS)
def test_random_maps_largest_region(img, params):
    run_property(img, params)


@pytest.mark.slow
@examples(250)
@given(img=grid_maps(), params=PARAMS)
def test_random_maps_every_region(img, params):
    run_property(img, {**params, "keep": "all"})


@examples(100)
@given(img=grid_maps(dtype=bool), params=PARAMS)
def test_random_bool_maps(img, params):
    run_property(img, {**params, "keep": "all"})


@examples(100)
@given(
    img=grid_maps(),
    where=st.tuples(st.floats(0, 0.999), st.floats(0, 0.999)),
    close=st.booleans(),
)
def test_random_maps_robot_region(img, where, close):
    h, w = img.shape
    robot = [where[0] * w * 0.05, where[1] * h * 0.05]  # map metres, resolution 0.05
    run_property(img, {"robot_loc": robot, "robot_close": close})


@st.composite
def noise_maps(draw) -> np.ndarray:
    """Walls scattered pixel by pixel over a free floor: meshes of tiny obstacles, where
    junction clusters grow large and crowded (the hard case for routes and twins)."""
    h = draw(st.integers(10, 60))
    w = draw(st.integers(10, 60))
    density = draw(st.sampled_from([0.05, 0.2, 0.4]))
    seed = draw(st.integers(0, 2**32 - 1))
    walls = np.random.default_rng(seed).random((h, w)) < density
    return np.where(walls, 0, 254).astype(np.uint8)


NOISE_PARAMS = st.fixed_dictionaries(
    {
        "thinning": st.sampled_from(["ordered", "zhang-suen"]),
        "keep": st.sampled_from(["largest", "all"]),
        "speck_area_m2": st.sampled_from([0.0, 0.02]),
        "junction_merge_factor": st.sampled_from([0.0, 0.7, 3.0]),
        "relocate_junctions": st.booleans(),
        "spur_min_m": st.sampled_from([0.0, 2.0]),
        "spur_clearance_factor": st.sampled_from([0.0, 4.0]),
    },
    optional={
        "max_edge_length_m": st.sampled_from([0.1, 0.5]),
        "max_distance": st.sampled_from([1.0, 4.0]),
        "pruning": st.booleans(),
        "dead_end_extension_m": st.sampled_from([0.2, 1.0]),
    },
)


@pytest.mark.slow
@examples(80)
@given(img=noise_maps(), params=NOISE_PARAMS)
def test_random_noise_maps(img, params):
    run_property(img, params, blocks_allowed=True)


def x_of_diagonal_corridors() -> np.ndarray:
    """Two 1 px diagonal corridors crossing between pixels: a 2x2 block of free cells."""
    img = np.zeros((24, 24), np.uint8)
    for k in range(2, 22):
        img[k, k] = img[k, 23 - k] = 254
    return img


def test_crossing_of_one_pixel_diagonal_corridors():
    """The documented exception: the crossing's 2x2 block cannot go without cutting a
    branch (no free cell beside it), so it stays, as one 4-way vertex. (1-px diagonal
    corridors are zero-width gaps, closed by default: plug_diagonal_gaps off keeps them.)"""
    img = x_of_diagonal_corridors()
    ex = extract_plan(img, plug_diagonal_gaps=False)
    sk = ex.skeleton
    blocks = sk[:-1, :-1] & sk[1:, :-1] & sk[:-1, 1:] & sk[1:, 1:]
    assert blocks.sum() == 1
    assert ex.graph.problems() == []
    assert sorted(ex.graph.degrees().tolist()) == [1, 1, 1, 1, 4]


def test_a_pixel_touching_a_wall_at_a_corner_makes_no_loop():
    """A 1 x 5.5 m corridor at 0.05 m/px with a 1-px pit in its wall and one obstacle
    pixel below the pit, touching the wall only at corners: one edge, as without them
    (before plug_diagonal_gaps the skeleton looped through the zero-width gaps)."""
    img = np.zeros((40, 130), np.uint8)
    img[10:30, 10:120] = 254
    clean = extract_plan(img.copy(), resolution=0.05).graph
    img[9, 60] = 254  # the pit in the upper wall
    img[10, 60] = 0  # below it: touches the wall at (9, 59) and (9, 61), corners only
    ex = extract_plan(img, resolution=0.05)
    assert (ex.graph.n_vertices, ex.graph.n_edges) == (clean.n_vertices, clean.n_edges) == (2, 1)
    looped = extract_plan(img, resolution=0.05, plug_diagonal_gaps=False).graph
    assert (looped.n_vertices, looped.n_edges) == (4, 4)


def test_a_one_pixel_diagonal_wall_is_not_crossed():
    """Two rooms split by an 8-connected 1-px diagonal wall: two graphs, no edge across."""
    img = np.zeros((60, 60), np.uint8)
    img[5:55, 5:55] = 254
    for k in range(5, 55):
        img[k, 59 - k] = 0
    assert (
        extract_plan(
            img, resolution=0.05, keep="all", plug_diagonal_gaps=False
        ).graph.n_components()
        == 1
    )
    ex = extract_plan(img, resolution=0.05, keep="all")
    assert ex.graph.n_components() == 2
    wall_side = np.add.outer(np.arange(60), np.arange(60)) < 59  # rows + cols < 59: upper left
    sides = {bool(wall_side[int(v.row), int(v.col)]) for v in ex.graph.vertices}
    assert sides == {True, False}
    for e in ex.graph.edges:
        side = wall_side[e.path[:, 1], e.path[:, 0]]
        assert side.all() or not side.any()


def test_no_free_space_is_the_only_allowed_failure():
    """The property tests' allowance: a map without free space raises ExtractionError."""
    with pytest.raises(ExtractionError, match="no free space"):
        extract(np.zeros((30, 30), np.uint8))
    with pytest.raises(ExtractionError, match="no free space"):
        extract(np.full((30, 30), 205, np.uint8))


# ---- the thinning and cluster-removal kernels alone ----------------------------------------------
@st.composite
def padded_masks(draw) -> tuple[np.ndarray, np.ndarray]:
    h = draw(st.integers(3, 24))
    w = draw(st.integers(3, 24))
    bits = draw(st.lists(st.booleans(), min_size=h * w, max_size=h * w))
    mask = np.pad(np.array(bits, dtype=bool).reshape(h, w), 1)
    seed = draw(st.integers(0, 2**16))
    priority = np.random.default_rng(seed).random(mask.shape).astype(np.float32)
    return mask, priority


def n_bg4(mask: np.ndarray) -> int:
    bg = np.pad((mask == 0).astype(np.uint8), 1, constant_values=1)
    return cv2.connectedComponents(bg, connectivity=4)[0] - 1


@examples(300)
@given(case=padded_masks())
def test_thin_ordered_is_homotopic(case):
    """Thinning keeps 8-connected components and 4-connected holes, removes only mask pixels."""
    mask, priority = case
    before = (mask.copy(), priority.copy())
    img, removed = kernels.thin_ordered(mask, priority)
    assert np.array_equal(mask, before[0]) and np.array_equal(priority, before[1])
    assert not (img.astype(bool) & ~mask).any()
    assert removed == int(mask.sum() - img.astype(bool).sum())
    assert n_skeleton_components(img) == n_skeleton_components(mask)
    assert n_bg4(img) == n_bg4(mask)
    # thinning a thinned image removes nothing more
    again, removed_again = kernels.thin_ordered(img, priority)
    assert removed_again == 0 and np.array_equal(again, img)


@examples(300)
@given(case=padded_masks())
def test_remove_clusters_keeps_topology(case):
    """On a thinned skeleton: no 2x2 block left, same components and holes."""
    mask, priority = case
    thin, _ = kernels.thin_ordered(mask, priority)
    before = thin.copy()
    out = kernels.remove_clusters(thin, mask, priority)  # bridges only on the region
    assert np.array_equal(thin, before)
    sk = out.astype(bool)
    blocks = sk[:-1, :-1] & sk[1:, :-1] & sk[:-1, 1:] & sk[1:, 1:]
    # a block may stay only where it cannot go (no simple pixel, no free bridging cell):
    # see test_crossing_of_one_pixel_diagonal_corridors (about 1 noise mask in 1000)
    assume(not blocks.any())
    assert n_skeleton_components(out) == n_skeleton_components(thin)
    assert n_bg4(out) == n_bg4(thin)


# ---- generated floor plans with SLAM-like specks -----------------------------------------------
@pytest.mark.parametrize("thinning", ["ordered", "zhang-suen"])
@pytest.mark.parametrize("style", ["office", "campus", "lab"])
@pytest.mark.parametrize("seed", [11, 12])
def test_generated_floors_with_specks(seed, style, thinning):
    """Rooms, doors, loops and pillars at building scale (where junctions get relocated),
    sprinkled with occupied/unknown/free specks; also no cycle round empty floor."""
    rng = np.random.default_rng(seed)
    img = draw_floor(seed, style=style)
    k = int(rng.integers(50, 300))
    rows, cols = rng.integers(0, img.shape[0], k), rng.integers(0, img.shape[1], k)
    img[rows, cols] = rng.choice(np.array([0, 205, 254], dtype=np.uint8), k)
    # the zhang-suen runs also bleed and extend dead ends, as the method maps' configs
    extra = {"min_distance": 2, "dead_end_extension_m": 0.4} if thinning == "zhang-suen" else {}
    ex = extract_checked(img, resolution=0.05, thinning=thinning, **extra)
    check_invariants(ex)
    assert empty_cycles(ex.graph, obstacles(ex)) == []
