"""Each extraction stage alone, on tiny hand-drawn arrays with exact expected outputs.

Stages are pure functions (DESIGN.md, Extraction pipeline): every test also
checks that the inputs are left as they were. Skeleton pictures use ``#`` for
a skeleton (or free) pixel and ``.`` for background; arrays handed to
``kernels`` and ``topology`` are padded by one background pixel, as
``pipeline.extract`` hands them over.
"""

from __future__ import annotations

import math
import warnings

import cv2
import numpy as np
import pytest

from extraction import extract, kernels, skeleton, tables, topology
from extraction.graph import (
    DIRECTIONS,
    MapInfo,
    bearing_octant,
    build_graph,
    path_length,
)
from extraction.load import FREE, OCCUPIED, UNKNOWN, classify
from extraction.skeleton import ExtractionError
from extraction.topology import Branch, Skeleton

# Ring bits, clockwise from N (tables.OFFSETS).
N, NE, E, SE, S, SW, W, NW = (1 << k for k in range(8))


def picture(text: str) -> np.ndarray:
    """uint8 0/1 image of a ``#``/``.`` picture."""
    rows = text.strip().split()
    assert len({len(r) for r in rows}) == 1, "ragged picture"
    return np.array([[ch == "#" for ch in row] for row in rows], dtype=np.uint8)


def pixels(mask: np.ndarray) -> set[tuple[int, int]]:
    """{(row, col)} of the nonzero pixels."""
    return {(int(r), int(c)) for r, c in np.argwhere(mask)}


def has_2x2(mask: np.ndarray) -> bool:
    m = mask > 0
    return bool((m[:-1, :-1] & m[1:, :-1] & m[:-1, 1:] & m[1:, 1:]).any())


def n_fg8(mask: np.ndarray) -> int:
    return cv2.connectedComponents((mask > 0).astype(np.uint8), connectivity=8)[0] - 1


def n_bg4(mask: np.ndarray) -> int:
    """4-connected background components, with a background frame around the image."""
    bg = np.pad((mask == 0).astype(np.uint8), 1, constant_values=1)
    return cv2.connectedComponents(bg, connectivity=4)[0] - 1


def rotate_code(code: int, quarter_turns: int = 1) -> int:
    """The ring code of the neighbourhood turned by 90 degrees per quarter turn."""
    s = 2 * quarter_turns % 8
    return ((code << s) | (code >> (8 - s))) & 0xFF


def code_image(code: int) -> np.ndarray:
    """5x5 uint8 image: the centre's ring set from ``code`` (centre itself 0)."""
    img = np.zeros((5, 5), dtype=np.uint8)
    for k, (dr, dc) in enumerate(tables.OFFSETS):
        if code >> k & 1:
            img[2 + dr, 2 + dc] = 1
    return img


# ---- tables ---------------------------------------------------------------------------------
def test_offsets_follow_the_compass_order():
    # (drow, dcol) clockwise from N, as graph.DIRECTIONS (N = up in the image)
    assert tables.OFFSETS == ((-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1))
    assert len(DIRECTIONS) == 8 and DIRECTIONS[0] == "N" and DIRECTIONS[2] == "E"


@pytest.mark.parametrize(
    ("code", "simple", "why"),
    [
        (0, 0, "isolated pixel: removing it deletes a component"),
        (N, 1, "end of a line"),
        (SW, 1, "end of a diagonal line"),
        (N | S, 0, "middle of a vertical line"),
        (E | W, 0, "middle of a horizontal line"),
        (NE | SW, 0, "middle of a diagonal line"),
        (0xFF, 0, "interior pixel: removing it makes a hole"),
        (N | NE, 1, "corner of a thick end"),
        (N | E, 1, "inner corner of an L"),
        (N | NE | E, 1, "corner of a blob"),
        (N | E | S | W, 0, "centre of a plus: removing it makes a hole"),
        (0xFF & ~N, 1, "edge pixel of a blob: one background pixel, N"),
        (NE | SW | N, 0, "joins two branches"),
    ],
)
def test_simple_point_codes_by_hand(code, simple, why):
    assert tables.SIMPLE[code] == simple, why
    assert tables.simple_point(code) == bool(simple)


def test_simple_table_matches_brute_force_topology():
    """Removing the centre of a 3x3 patch keeps 8-fg and 4-bg component counts iff simple."""
    for code in range(256):
        without = code_image(code)
        with_centre = without.copy()
        with_centre[2, 2] = 1
        same = (n_fg8(with_centre), n_bg4(with_centre)) == (n_fg8(without), n_bg4(without))
        assert bool(tables.SIMPLE[code]) == same, f"code {code:08b}"


def test_popcount_table():
    assert tables.POPCOUNT[0] == 0
    assert tables.POPCOUNT[N | S] == 2
    assert tables.POPCOUNT[0xFF] == 8
    assert tables.POPCOUNT[0b10110001] == 4
    assert [int(tables.POPCOUNT[c]) for c in range(256)] == [bin(c).count("1") for c in range(256)]


@pytest.mark.parametrize(
    ("code", "branches"),
    [
        (0, 0),
        (N, 1),
        (N | NE, 1),
        (N | S, 2),
        (N | E | S | W, 1),  # the four 4-neighbours touch diagonally
        (NE | SE | SW | NW, 4),  # an X
        (N | SE | W, 2),  # N and W touch, SE alone
        (N | SE | SW, 3),  # a Y
        (0xFF, 1),
    ],
)
def test_branches_codes_by_hand(code, branches):
    assert tables.BRANCHES[code] == branches


@pytest.mark.parametrize("table", ["SIMPLE", "POPCOUNT", "BRANCHES"])
def test_tables_invariant_under_quarter_turns(table):
    t = getattr(tables, table)
    assert t.shape == (256,)
    for code in range(256):
        for turns in (1, 2, 3):
            assert t[rotate_code(code, turns)] == t[code], (table, code, turns)
    # rotate_code really turns the picture: compare with np.rot90 (clockwise)
    for code in (N, N | NE, N | SE | W, 0b01101001):
        turned = np.rot90(code_image(code), k=-1)
        assert np.array_equal(turned, code_image(rotate_code(code)))


def test_neighbour_codes_exact():
    mask = picture(
        """
        ###
        .#.
        ...
        """
    ).astype(bool)
    before = mask.copy()
    codes = tables.neighbour_codes(mask)
    assert np.array_equal(mask, before)
    expected = np.array(
        [
            [E | SE, W | E | S, W | SW],
            [N | NE | E, N | NE | NW, N | NW | W],
            [NE, N, NW],
        ],
        dtype=np.uint8,
    )
    # e.g. (1, 1) has N, NE and NW set; outside the image counts as background
    assert np.array_equal(codes, expected)


# ---- load.classify ----------------------------------------------------------------------------
def test_classify_map_server_defaults():
    grey = np.array([[254, 0, 205], [255, 100, 206]], dtype=np.uint8)
    before = grey.copy()
    out = classify(grey, negate=False, occupied_thresh=0.65, free_thresh=0.196)
    assert np.array_equal(grey, before)
    assert out.dtype == np.uint8
    assert out.tolist() == [[FREE, OCCUPIED, UNKNOWN], [FREE, UNKNOWN, FREE]]


def test_classify_map_server_bands_exact():
    """p = (255 - v) / 255: occupied if p > 0.65 (v <= 89), free if p < 0.196 (v >= 206)."""
    grey = np.arange(256, dtype=np.uint8)
    out = classify(grey, occupied_thresh=0.65, free_thresh=0.196)
    expected = np.full(256, UNKNOWN)
    expected[:90] = OCCUPIED
    expected[206:] = FREE
    assert np.array_equal(out, expected)


def test_classify_negate():
    """negate: p = v / 255, so black is free: free v <= 49, occupied v >= 166."""
    grey = np.arange(256, dtype=np.uint8)
    out = classify(grey, negate=True, occupied_thresh=0.65, free_thresh=0.196)
    expected = np.full(256, UNKNOWN)
    expected[:50] = FREE
    expected[166:] = OCCUPIED
    assert np.array_equal(out, expected)
    assert classify(np.array([254, 0, 205], np.uint8), negate=True).tolist() == [
        OCCUPIED,
        FREE,
        OCCUPIED,
    ]


def test_classify_evg_thin_bands():
    grey = np.arange(256, dtype=np.uint8)
    out = classify(grey, min_unknown=100, max_unknown=200)
    expected = np.full(256, UNKNOWN)
    expected[:100] = OCCUPIED  # 0 .. min-1
    expected[201:] = FREE  # max+1 .. 255
    assert np.array_equal(out, expected)
    # a one-value band
    out = classify(grey, min_unknown=128, max_unknown=128)
    assert (out[:128] == OCCUPIED).all() and out[128] == UNKNOWN and (out[129:] == FREE).all()


@pytest.mark.parametrize(("lo", "hi"), [(0, 200), (100, 255), (200, 100), (-5, 10)])
def test_classify_invalid_bands_raise(lo, hi):
    with pytest.raises(ValueError, match="min_unknown"):
        classify(np.zeros((3, 3), np.uint8), min_unknown=lo, max_unknown=hi)


def test_classify_invalid_thresholds_and_mode_raise():
    grey = np.zeros((3, 3), np.uint8)
    with pytest.raises(ValueError, match="free_thresh"):
        classify(grey, occupied_thresh=0.2, free_thresh=0.5)
    with pytest.raises(ValueError, match="occupied_thresh"):
        classify(grey, occupied_thresh=1.5)
    with pytest.raises(ValueError, match="mode"):
        classify(grey, mode="ternary")


def test_classify_raw_mode():
    grey = np.array([0, 10, 50, 100, 101, 255], dtype=np.uint8)
    out = classify(grey, mode="raw", occupied_thresh=0.65, free_thresh=0.196)
    assert out.tolist() == [FREE, FREE, UNKNOWN, OCCUPIED, UNKNOWN, UNKNOWN]


# ---- skeleton.clean_specks ------------------------------------------------------------------------
def test_clean_specks_fills_a_one_pixel_speck():
    classes = np.full((7, 7), FREE, dtype=np.uint8)
    classes[3, 3] = OCCUPIED
    classes[1, 5] = UNKNOWN
    before = classes.copy()
    out = skeleton.clean_specks(classes, speck_area_px=2, hole_area_px=0)
    assert np.array_equal(classes, before)
    assert out is not classes
    assert (out == FREE).all()


def test_clean_specks_fills_a_small_free_hole_in_a_wall():
    classes = np.full((8, 8), OCCUPIED, dtype=np.uint8)
    classes[3:5, 3:5] = FREE  # 2x2 free hole
    before = classes.copy()
    out = skeleton.clean_specks(classes, speck_area_px=0, hole_area_px=5)
    assert np.array_equal(classes, before)
    assert (out == OCCUPIED).all()
    # the threshold is strict: area 4 is kept with hole_area_px=4
    assert np.array_equal(skeleton.clean_specks(classes, 0, 4), classes)


def test_clean_specks_keeps_larger_blobs():
    classes = np.full((12, 12), FREE, dtype=np.uint8)
    classes[2:5, 2:5] = OCCUPIED  # 9 px obstacle
    classes[8, 8] = OCCUPIED  # 1 px speck
    classes[8:10, 1:3] = UNKNOWN  # 4 px unknown blob
    out = skeleton.clean_specks(classes, speck_area_px=5, hole_area_px=5)
    expected = np.full((12, 12), FREE, dtype=np.uint8)
    expected[2:5, 2:5] = OCCUPIED
    assert np.array_equal(out, expected)
    # with a smaller limit the 4 px blob stays too
    out = skeleton.clean_specks(classes, speck_area_px=4, hole_area_px=0)
    expected[8:10, 1:3] = UNKNOWN
    assert np.array_equal(out, expected)


def test_clean_specks_uses_8_connectivity():
    classes = np.full((8, 8), FREE, dtype=np.uint8)
    classes[2, 2] = classes[3, 3] = classes[4, 4] = OCCUPIED  # one diagonal 3 px blob
    assert (skeleton.clean_specks(classes, 4, 0) == FREE).all()
    assert np.array_equal(skeleton.clean_specks(classes, 3, 0), classes)


# ---- skeleton.plug_diagonal_gaps ----------------------------------------------------------------
def _grid(rows: list[str]) -> np.ndarray:
    """'.' free, '#' occupied, '?' unknown."""
    code = {".": FREE, "#": OCCUPIED, "?": UNKNOWN}
    return np.array([[code[c] for c in row] for row in rows], dtype=np.uint8)


def test_plug_diagonal_gaps_closes_corner_contacts_only():
    classes = _grid(
        [
            "......",
            ".#....",
            "..#...",
            "......",
            "....?.",
            "...#..",
        ]
    )
    before = classes.copy()
    out = skeleton.plug_diagonal_gaps(classes)
    assert np.array_equal(classes, before)
    expected = _grid(
        [
            "......",
            ".##...",
            ".##...",
            "......",
            "...##.",
            "...##.",
        ]
    )
    expected[4, 4] = UNKNOWN
    assert np.array_equal(out, expected)


def test_plug_diagonal_gaps_leaves_4_connected_walls_and_lone_cells():
    wall = _grid(["......", ".##...", "..##..", "...##.", "......"])  # a 4-connected staircase
    assert np.array_equal(skeleton.plug_diagonal_gaps(wall), wall)
    # a cell touching the image's corner: off the grid is not an obstacle
    corner = _grid(["#....", ".....", "....#"])
    assert np.array_equal(skeleton.plug_diagonal_gaps(corner), corner)


def _plug_by_full_passes(classes: np.ndarray) -> np.ndarray:
    """The definition: every window, every pass, until no window is a corner contact."""
    out = classes.copy()
    while True:
        free = out == FREE
        a, b, c, d = free[:-1, :-1], free[:-1, 1:], free[1:, :-1], free[1:, 1:]
        main, anti = a & d & ~b & ~c, b & c & ~a & ~d
        if not (main.any() or anti.any()):
            return out
        plug = np.zeros_like(free)
        plug[:-1, :-1] |= main
        plug[1:, 1:] |= main
        plug[:-1, 1:] |= anti
        plug[1:, :-1] |= anti
        out[plug] = OCCUPIED


def test_plug_diagonal_gaps_matches_the_definition():
    """Random maps, and a comb whose plugs set off one another along a 1-px corridor
    (each pass makes the next contact): the windowed passes give what full passes give."""
    rng = np.random.default_rng(0)
    for _ in range(60):
        classes = rng.choice(
            [FREE, OCCUPIED, UNKNOWN],
            size=(rng.integers(2, 30), rng.integers(2, 30)),
            p=[0.6, 0.3, 0.1],
        ).astype(np.uint8)
        np.testing.assert_array_equal(
            skeleton.plug_diagonal_gaps(classes), _plug_by_full_passes(classes)
        )
    comb = np.full((9, 200), FREE, np.uint8)
    comb[3, 0::2] = OCCUPIED
    comb[5, 1::2] = OCCUPIED
    comb[4, 0] = OCCUPIED
    out = skeleton.plug_diagonal_gaps(comb)
    np.testing.assert_array_equal(out, _plug_by_full_passes(comb))
    assert (out[4] == OCCUPIED).sum() > 150  # the chain ran along the corridor


def test_plug_diagonal_gaps_closes_a_one_pixel_diagonal_wall():
    """An 8-connected 1-px diagonal wall (as SLAM ray-casting draws them) becomes
    4-connected: no free path crosses it any more (4- or 8-connected)."""
    classes = np.full((12, 12), FREE, dtype=np.uint8)
    for k in range(12):
        classes[k, 11 - k] = OCCUPIED
    out = skeleton.plug_diagonal_gaps(classes)
    n, _ = cv2.connectedComponents((out == FREE).astype(np.uint8), connectivity=8)
    assert n - 1 == 2
    n, _ = cv2.connectedComponents((classes == FREE).astype(np.uint8), connectivity=8)
    assert n - 1 == 1


# ---- skeleton.clearance ---------------------------------------------------------------------------
def test_clearance_small_corridor():
    free = np.zeros((5, 7), dtype=bool)
    free[1:4, 1:6] = True
    before = free.copy()
    dist = skeleton.clearance(free)
    assert np.array_equal(free, before)
    expected = np.array(
        [
            [0, 0, 0, 0, 0, 0, 0],
            [0, 1, 1, 1, 1, 1, 0],
            [0, 1, 2, 2, 2, 1, 0],
            [0, 1, 1, 1, 1, 1, 0],
            [0, 0, 0, 0, 0, 0, 0],
        ],
        dtype=np.float32,
    )
    np.testing.assert_allclose(dist, expected, atol=1e-4)


def test_clearance_off_grid_is_not_an_obstacle():
    free = np.zeros((5, 7), dtype=bool)
    free[1:4, :] = True  # the corridor runs off both sides of the image
    dist = skeleton.clearance(free)
    np.testing.assert_allclose(dist[1], 1.0, atol=1e-4)
    np.testing.assert_allclose(dist[2], 2.0, atol=1e-4)
    np.testing.assert_allclose(dist[3], 1.0, atol=1e-4)
    assert (dist[[0, 4]] == 0).all()


def test_clearance_is_euclidean():
    free = np.ones((9, 9), dtype=bool)
    free[0, :] = free[:, 0] = False
    dist = skeleton.clearance(free)
    assert dist[4, 4] == pytest.approx(4.0, abs=1e-3)
    assert dist[1, 1] == pytest.approx(1.0, abs=1e-3)


def test_clearance_is_exact_and_reproducible():
    """Exact Euclidean distances (square roots of integers), bit-identical from call to call."""
    free = np.ones((30, 30), dtype=bool)
    free[12:28, 26] = False
    free[25, 1] = False
    first = skeleton.clearance(free)
    squares = first.astype(np.float64) ** 2
    np.testing.assert_allclose(squares, np.round(squares), atol=1e-3)
    assert first[0, 9] == pytest.approx(math.sqrt(12**2 + 17**2), abs=1e-5)  # to (12, 26)
    rng = np.random.default_rng(0)
    for _ in range(50):
        churn = [np.empty(int(rng.integers(1, 5000)), np.uint8) for _ in range(3)]
        assert skeleton.clearance(free).tobytes() == first.tobytes()
        del churn


# ---- skeleton.select_region ---------------------------------------------------------------------
def framed_room() -> np.ndarray:
    """20x20 free map with a 2 px thick square wall; inside it an 8x8 room (64 px).

    The free area outside the wall (256 px) touches the border and is larger.
    """
    free = np.ones((20, 20), dtype=bool)
    free[4:16, 4:16] = False
    free[6:14, 6:14] = True
    return free


def test_select_region_largest_not_touching_border():
    free = framed_room()
    dist = skeleton.clearance(free)
    before = (free.copy(), dist.copy())
    region = skeleton.select_region(free, dist)
    assert np.array_equal(free, before[0]) and np.array_equal(dist, before[1])
    assert (region.top, region.left) == (6, 6)
    assert region.mask.shape == (10, 10)  # 8x8 crop padded by 1
    assert region.mask.dtype == bool
    assert region.mask[1:-1, 1:-1].all()
    assert not region.mask[[0, -1], :].any() and not region.mask[:, [0, -1]].any()


def test_select_region_falls_back_to_largest_touching_border():
    free = np.zeros((10, 12), dtype=bool)
    free[0:3, :] = True  # 36 px, touches the border
    free[5:10, 0:4] = True  # 20 px, touches the border
    region = skeleton.select_region(free, skeleton.clearance(free))
    assert (region.top, region.left) == (0, 0)
    assert region.mask.shape == (5, 14)
    assert region.mask[1:-1, 1:-1].all()


def test_select_region_warns_when_it_skips_a_much_larger_border_region():
    """A map cropped at the building's walls: the building touches the border, and the
    default rule takes the largest region that does not, here a 4 px pocket; it says so."""
    free = np.zeros((30, 30), dtype=bool)
    free[0:20, 0:30] = True  # the building, cut by the image border: 600 px
    free[24:26, 4:6] = True  # a closed pocket: 4 px
    with pytest.warns(UserWarning, match=r"has 4 px, while one touching the border has 600 px"):
        region = skeleton.select_region(free, skeleton.clearance(free))
    assert (region.top, region.left) == (24, 4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        skeleton.select_region(free, skeleton.clearance(free), keep="all")
        skeleton.select_region(framed_room(), skeleton.clearance(framed_room()))


def test_select_region_robot():
    free = framed_room()
    dist = skeleton.clearance(free)
    outside = skeleton.select_region(free, dist, keep="robot", robot_loc=(1, 1))
    assert (outside.top, outside.left, outside.mask.shape) == (0, 0, (22, 22))
    assert outside.mask.sum() == 256
    inside = skeleton.select_region(free, dist, keep="robot", robot_loc=(10, 7))
    assert (inside.top, inside.left, inside.mask.sum()) == (6, 6, 64)
    # robot on a wall pixel: the nearest region ((col 5, row 10) is next to the room)
    near_room = skeleton.select_region(free, dist, keep="robot", robot_loc=(5, 10))
    assert near_room.mask.sum() == 64
    near_outside = skeleton.select_region(free, dist, keep="robot", robot_loc=(4, 10))
    assert near_outside.mask.sum() == 256


def test_select_region_robot_errors():
    free = framed_room()
    dist = skeleton.clearance(free)
    with pytest.raises(ExtractionError, match="outside"):
        skeleton.select_region(free, dist, keep="robot", robot_loc=(25, 3))
    with pytest.raises(ExtractionError, match="robot_loc"):
        skeleton.select_region(free, dist, keep="robot")


def test_select_region_all_and_bleeding():
    free = framed_room()
    dist = skeleton.clearance(free)
    everything = skeleton.select_region(free, dist, keep="all")
    assert (everything.top, everything.left) == (0, 0)
    assert everything.mask.sum() == 256 + 64
    bled = skeleton.select_region(free, dist, min_distance=1)
    # the room loses its 1 px rim: 6x6 left, the outside keeps (it runs off the border)
    assert (bled.top, bled.left, bled.mask.shape, bled.mask.sum()) == (7, 7, (8, 8), 36)


def test_select_region_no_free_space():
    free = np.zeros((6, 6), dtype=bool)
    with pytest.raises(ExtractionError, match="no free space"):
        skeleton.select_region(free, skeleton.clearance(free))
    free[2:4, 2:4] = True
    with pytest.raises(ExtractionError, match="min_distance"):
        skeleton.select_region(free, skeleton.clearance(free), min_distance=3)


# ---- thinning -------------------------------------------------------------------------------------
def skeleton_of(free: np.ndarray, **kw) -> np.ndarray:
    """Full-map bool skeleton of ``free`` through select_region + thin."""
    dist = skeleton.clearance(free)
    region = skeleton.select_region(free, dist, **kw)
    mask_before = region.mask.copy()
    dist_before = dist.copy()
    thin = skeleton.thin(region, dist)
    assert np.array_equal(region.mask, mask_before) and np.array_equal(dist, dist_before)
    assert thin.dtype == np.uint8 and thin.shape == region.mask.shape
    assert not (thin.astype(bool) & ~region.mask).any()
    return skeleton.uncrop(thin, region, free.shape)


def test_thin_odd_corridor_is_its_centre_row():
    free = np.zeros((11, 20), dtype=bool)
    free[2:9, :] = True  # 7 px wide, runs off both sides
    sk = skeleton_of(free)
    assert pixels(sk) == {(5, c) for c in range(20)}


def test_thin_ordered_odd_corridor_alone():
    free = np.zeros((11, 20), dtype=bool)
    free[2:9, :] = True
    mask = np.pad(free, 1)
    priority = np.pad(skeleton.clearance(free), 1)
    before = (mask.copy(), priority.copy())
    img, removed = kernels.thin_ordered(mask, priority)
    assert np.array_equal(mask, before[0]) and np.array_equal(priority, before[1])
    assert img.dtype == np.uint8
    assert pixels(img) == {(6, c) for c in range(1, 21)}  # padded coordinates
    assert removed == 7 * 20 - 20


def test_thin_ordered_keeps_protected_pixels_and_end_points():
    mask = np.pad(np.ones((5, 9), dtype=bool), 1)
    priority = skeleton.clearance(mask)
    protect = np.zeros_like(mask)
    protect[1, 1] = protect[5, 9] = True  # two opposite corners
    img, _ = kernels.thin_ordered(mask, priority, protect)
    assert img[1, 1] and img[5, 9]
    assert n_fg8(img) == 1  # still one piece joining the two protected corners
    assert not has_2x2(img)


def test_thin_plus_crossing():
    free = np.zeros((21, 21), dtype=bool)
    free[8:13, :] = True
    free[:, 8:13] = True
    sk = skeleton_of(free)
    assert pixels(sk) == {(10, c) for c in range(21)} | {(r, 10) for r in range(21)}


def test_thin_ring_is_one_closed_loop_with_its_hole():
    free = np.zeros((17, 17), dtype=bool)
    free[2:15, 2:15] = True
    free[7:10, 7:10] = False  # the ring is 5 px wide all round
    sk = skeleton_of(free)
    loop = {(r, c) for r in (4, 12) for c in range(4, 13)} | {
        (r, c) for c in (4, 12) for r in range(4, 13)
    }
    assert loop <= pixels(sk)  # the medial square, exactly on the centre lines
    # the rest are short corner spurs, on the diagonals towards the room's corners
    for r, c in pixels(sk) - loop:
        assert r == c or r + c == 16, (r, c)
        assert min(r, c) >= 2 and max(r, c) <= 14
    # topology: one piece, the hole kept (background: outside + hole), Euler number 0
    assert n_fg8(sk) == 1
    assert n_bg4(sk) == 2
    assert n_bg4(free) == 2


def test_thin_preserves_topology_of_a_blob_with_two_holes():
    free = np.zeros((20, 30), dtype=bool)
    free[2:18, 2:28] = True
    free[6:12, 6:10] = False
    free[8:14, 18:24] = False
    sk = skeleton_of(free)
    assert n_fg8(sk) == 1 and n_bg4(sk) == 3
    assert not has_2x2(sk)


# ---- cluster removal ------------------------------------------------------------------------------
def test_remove_clusters_on_a_line_with_a_block():
    sk = picture(
        """
        ...........
        ...........
        .####......
        .....##....
        .....#####.
        ...........
        """
    )
    free = np.ones_like(sk)
    priority = np.ones(sk.shape, dtype=np.float32)
    before = sk.copy()
    out = kernels.remove_clusters(sk, free, priority)
    assert np.array_equal(sk, before)
    expected = picture(
        """
        ...........
        ...........
        .####......
        .....#.....
        .....#####.
        ...........
        """
    )
    assert np.array_equal(out, expected)


def test_remove_clusters_drops_the_lowest_clearance_pixel():
    sk = picture(
        """
        ...........
        ...........
        .####......
        .....##....
        .....#####.
        ...........
        """
    )
    priority = np.ones(sk.shape, dtype=np.float32)
    priority[4, 5] = 0.5
    out = kernels.remove_clusters(sk, np.ones_like(sk), priority)
    expected = picture(
        """
        ...........
        ...........
        .####......
        .....##....
        ......####.
        ...........
        """
    )
    assert np.array_equal(out, expected)


def test_remove_clusters_block_with_four_diagonal_branches():
    """No pixel of the block is simple: a corner's branch moves onto a bridging pixel."""
    sk = picture(
        """
        ..........
        .#......#.
        ..#....#..
        ...#..#...
        ....##....
        ....##....
        ...#..#...
        ..#....#..
        .#......#.
        ..........
        """
    )
    before = sk.copy()
    out = kernels.remove_clusters(sk, np.ones_like(sk), np.ones(sk.shape, np.float32))
    assert np.array_equal(sk, before)
    assert not has_2x2(out)
    assert n_fg8(out) == n_fg8(sk) == 1
    assert n_bg4(out) == n_bg4(sk) == 1
    for tip in ((1, 1), (1, 8), (8, 1), (8, 8)):
        assert out[tip]
    # the four tips are still dead ends
    codes = tables.neighbour_codes(out > 0)
    assert [int(tables.POPCOUNT[codes[t]]) for t in ((1, 1), (1, 8), (8, 1), (8, 8))] == [1] * 4


def test_skeleton_remove_clusters_keeps_components():
    sk = picture(
        """
        ............
        .##.....###.
        .##.....###.
        ........###.
        ....#.......
        ...###......
        ....#.......
        ............
        """
    )
    mask = np.ones(sk.shape, dtype=bool)
    mask[[0, -1], :] = mask[:, [0, -1]] = False
    region = skeleton.Region(mask, top=0, left=0)
    dist = np.ones((sk.shape[0] - 2, sk.shape[1] - 2), dtype=np.float32)
    out = skeleton.remove_clusters(sk, region, dist)
    assert not has_2x2(out)
    assert n_fg8(out) == n_fg8(sk) == 3


# ---- vertices and branches ---------------------------------------------------------------------
def vertices_of(sk: np.ndarray, top: int = 0, left: int = 0):
    """(reps as padded (row, col), label image, Skeleton) of a padded skeleton picture."""
    before = sk.copy()
    label, reps = topology.detect_vertices(sk)
    label_before = label.copy()
    traced = topology.trace_branches(sk, label, reps, top, left)
    assert np.array_equal(sk, before) and np.array_equal(label, label_before)
    w = sk.shape[1]
    return [(int(p // w), int(p % w)) for p in reps], label, traced


def branch_summary(traced) -> list[tuple[int, int, int]]:
    """Sorted (u, v, path pixel count) with u <= v."""
    return sorted((min(b.u, b.v), max(b.u, b.v), len(b.path)) for b in traced.branches)


def test_vertices_of_a_line():
    sk = picture(
        """
        .......
        .#####.
        .......
        """
    )
    reps, label, traced = vertices_of(sk)
    assert reps == [(1, 1), (1, 5)]
    assert pixels(label >= 0) == {(1, 1), (1, 5)}
    assert traced.positions == [(0, 0), (4, 0)]  # map (col, row): padding removed
    assert traced.degrees().tolist() == [1, 1]
    assert branch_summary(traced) == [(0, 1, 5)]
    assert traced.branches[0].path.tolist() == [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]


def test_vertices_of_a_t():
    sk = picture(
        """
        .........
        .#######.
        ....#....
        ....#....
        ....#....
        .........
        """
    )
    reps, label, traced = vertices_of(sk)
    assert reps == [(1, 1), (1, 4), (1, 7), (4, 4)]
    # the junction is the 4 pixels with >= 3 neighbours, one vertex
    assert pixels(label == 1) == {(1, 3), (1, 4), (1, 5), (2, 4)}
    assert traced.positions == [(0, 0), (3, 0), (6, 0), (3, 3)]
    assert traced.degrees().tolist() == [1, 3, 1, 1]
    # routes run representative to representative: 3 steps each
    assert branch_summary(traced) == [(0, 1, 4), (1, 2, 4), (1, 3, 4)]
    assert sum(path_length(b.path)[0] for b in traced.branches) == 9


def test_routes_through_a_wide_junction_stay_8_connected():
    # two branches hang from a line a pixel apart: one junction cluster 5 px wide;
    # the branch to the left leaves it 2 px from its representative
    sk = picture(
        """
        .........
        .#######.
        ...#.#...
        ...#.#...
        .........
        """
    )
    reps, label, traced = vertices_of(sk)
    assert reps == [(1, 1), (1, 4), (1, 7), (3, 3), (3, 5)]
    assert len(traced.vertex_pixels[1]) == 7
    assert sorted(b.path.tolist() for b in traced.branches) == [
        [[0, 0], [1, 0], [2, 0], [3, 0]],  # through the cluster, not a 2 px jump
        [[3, 0], [2, 1], [2, 2]],
        [[3, 0], [4, 0], [5, 0], [6, 0]],
        [[3, 0], [4, 1], [4, 2]],
    ]


def test_joined_routes_lose_their_detour_at_the_joint():
    # two routes spliced at a dissolved junction's pixel (2, 1) that both left elsewhere
    first = np.array([[0, 0], [1, 0], [2, 0], [2, 1]])
    second = np.array([[2, 1], [2, 0], [3, 0], [4, 0]])
    assert topology._join(first, second).tolist() == [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]]
    # a corner whose ends already touch is cut; the ends stay
    corner = np.array([[0, 0], [1, 0], [1, 1], [2, 2]])
    assert topology._shortcut(corner).tolist() == [[0, 0], [1, 1], [2, 2]]
    # a closed route (a loop back to its vertex) stays closed
    ring = np.array([[0, 0], [1, 0], [2, 1], [1, 2], [0, 2], [-1, 1], [0, 0]])
    assert np.array_equal(topology._shortcut(ring), ring)
    assert np.array_equal(topology._join(ring[:4], ring[3:]), ring)
    # a route with no detour is left as it is
    long = np.array([[c, 0] for c in range(12)] + [[12, 1], [13, 2], [13, 3]])
    assert np.array_equal(topology._join(long[:7], long[6:]), long)


def test_drop_empty_loops_keeps_loops_round_a_pixel():
    """A loop out and back round nothing goes (its pixels no other route uses with it);
    a diamond round one pixel stays."""
    from extraction.topology import drop_empty_loops

    def px(*pts):
        return np.array(pts, dtype=np.int64)

    sk = Skeleton(
        positions=[(5, 5), (1, 1), (10, 9)],
        branches=[
            Branch(1, 0, px((1, 1), (2, 2), (3, 3), (4, 4), (5, 5))),
            Branch(0, 0, px((5, 5), (4, 4), (3, 3), (4, 3), (4, 4), (5, 5))),
            Branch(2, 2, px((10, 9), (11, 10), (10, 11), (9, 10), (10, 9))),
            Branch(0, 2, px((5, 5), (6, 6), (7, 7), (8, 8), (9, 9), (10, 9))),
        ],
        vertex_pixels=[px((5, 5)), px((1, 1)), px((10, 9))],
    )
    out, removed = drop_empty_loops(sk)
    assert [(b.u, b.v) for b in out.branches] == [(1, 0), (2, 2), (0, 2)]
    assert removed.tolist() == [[4, 3]]
    assert len(sk.branches) == 4  # the input is not modified
    same, none = drop_empty_loops(out)
    assert same is out and none.shape == (0, 2)


def test_a_rotated_generated_office_has_no_loop_round_nothing():
    """Office seed 2, turned a quarter: cluster removal left a pixel between two pixels
    of one junction cluster, which was traced as a loop round nothing (two parallel
    edges of 2 and 3 px); every loop now goes round an obstacle."""
    from extraction.compare import empty_cycles
    from extraction.floorplan import draw_floor

    image = np.ascontiguousarray(np.rot90(draw_floor(2, style="office")))
    ex = extract(image, resolution=0.05)
    g = ex.graph
    pairs = [tuple(sorted((e.u, e.v))) for e in g.edges]
    assert len(pairs) == len(set(pairs))
    assert empty_cycles(g, ex.grid.classes != FREE, min_area_m2=0) == []


def test_vertices_of_an_x():
    sk = picture(
        """
        .........
        .#.....#.
        ..#...#..
        ...#.#...
        ....#....
        ...#.#...
        ..#...#..
        .#.....#.
        .........
        """
    )
    reps, _, traced = vertices_of(sk)
    assert reps == [(1, 1), (1, 7), (4, 4), (7, 1), (7, 7)]
    assert traced.degrees().tolist() == [1, 1, 4, 1, 1]
    assert branch_summary(traced) == [(0, 2, 4), (1, 2, 4), (2, 3, 4), (2, 4, 4)]
    for b in traced.branches:
        steps, length = path_length(b.path)
        assert steps == 3 and length == pytest.approx(3 * math.sqrt(2))


def test_vertices_of_a_bare_loop():
    sk = picture(
        """
        .......
        ..###..
        .#...#.
        .#...#.
        ..###..
        .......
        """
    )
    reps, label, traced = vertices_of(sk)
    assert reps == [(1, 2)]  # first pixel in raster order
    assert pixels(label >= 0) == {(1, 2)}
    assert traced.degrees().tolist() == [2]
    (loop,) = traced.branches
    assert (loop.u, loop.v) == (0, 0)
    assert len(loop.path) == 11  # 10 pixels, back to the start
    assert loop.path[0].tolist() == loop.path[-1].tolist() == [1, 0]
    assert {tuple(p) for p in loop.path.tolist()} == {(c - 1, r - 1) for r, c in pixels(sk)}
    # split_loops gives the loop a midway vertex: no self-loop remains
    split = topology.split_loops(traced)
    assert sorted((b.u, b.v) for b in split.branches) == [(0, 1), (1, 0)]
    assert split.degrees().tolist() == [2, 2]


def test_vertices_of_an_isolated_pixel():
    sk = picture(
        """
        ...
        .#.
        ...
        """
    )
    reps, _, traced = vertices_of(sk, top=5, left=7)
    assert reps == [(1, 1)]
    assert traced.positions == [(7, 5)]  # map pixels: the crop offset is added
    assert traced.branches == []
    assert traced.degrees().tolist() == [0]


def test_vertices_dead_ends_next_to_a_junction_stay_their_own():
    """A 1 px arm's dead end touches the junction but is a vertex of its own."""
    sk = picture(
        """
        .......
        ...#...
        ...#...
        .#####.
        ...#...
        ...#...
        .......
        """
    )
    reps, label, traced = vertices_of(sk)
    assert sorted(reps) == [(1, 3), (3, 1), (3, 3), (3, 5), (5, 3)]
    centre = label[3, 3]
    assert pixels(label == centre) == {(2, 3), (3, 2), (3, 3), (3, 4), (4, 3)}
    deg = traced.degrees()
    assert deg[centre] == 4 and sorted(deg.tolist()) == [1, 1, 1, 1, 4]


def test_vertices_of_a_two_pixel_segment():
    sk = picture(
        """
        ....
        .##.
        ....
        """
    )
    reps, _, traced = vertices_of(sk)
    assert reps == [(1, 1), (1, 2)]
    assert traced.degrees().tolist() == [1, 1]
    assert branch_summary(traced) == [(0, 1, 2)]


def test_vertices_of_several_components_at_once():
    sk = picture(
        """
        ............
        .#####...#..
        .........#..
        .###.....#..
        .........#..
        ............
        """
    )
    reps, _, traced = vertices_of(sk)
    assert len(reps) == 6
    assert branch_summary(traced) == [(0, 1, 5), (2, 5, 4), (3, 4, 3)]


# ---- graph.build_graph ------------------------------------------------------------------------------
def straight(start: tuple[int, int], step: tuple[int, int], n: int) -> np.ndarray:
    return np.array([(start[0] + k * step[0], start[1] + k * step[1]) for k in range(n + 1)])


def test_build_graph_compass_directions():
    centre = (10, 10)
    info = MapInfo(21, 21, 0.05)
    positions = [centre]
    edges = []
    # (dcol, drow) of N NE E SE S SW W NW in the image frame (N = up = -row)
    steps = [(0, -1), (1, -1), (1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1)]
    for k, step in enumerate(steps):
        path = straight(centre, step, 6)
        positions.append(tuple(path[-1]))
        edges.append((0, k + 1, path))
    g = build_graph(positions, edges, info)
    assert g.problems() == []
    assert [nb.direction for nb in g.vertices[0].neighbors] == list(DIRECTIONS)
    assert [nb.id for nb in g.vertices[0].neighbors] == list(range(1, 9))
    opposite = {d: DIRECTIONS[(i + 4) % 8] for i, d in enumerate(DIRECTIONS)}
    for k, d in enumerate(DIRECTIONS):
        (back,) = g.vertices[k + 1].neighbors
        assert back == (0, opposite[d], 6)
    for e, (_, _, path) in zip(g.edges, edges, strict=True):
        assert e.weight_px == 6
        diagonal = e.path[1, 0] != e.path[0, 0] and e.path[1, 1] != e.path[0, 1]
        assert e.length_px == pytest.approx(6 * math.sqrt(2) if diagonal else 6.0)
        assert np.array_equal(e.path, path)


def test_build_graph_same_octant_gets_the_nearest_free_one():
    centre = (10, 10)
    positions = [centre, (10, 2), (12, 2), (10, 18)]
    north = straight(centre, (0, -1), 8)
    slightly_east_of_north = np.array(
        [(10, 10), (10, 9), (11, 8), (11, 7), (11, 6), (12, 5)] + [(12, r) for r in range(4, 1, -1)]
    )
    south = straight(centre, (0, 1), 8)
    g = build_graph(
        positions,
        [(0, 1, north), (0, 2, slightly_east_of_north), (0, 3, south)],
        MapInfo(21, 21, 0.05),
    )
    assert bearing_octant(2, -5) == 0  # both bearings fall in N
    dirs = [nb.direction for nb in g.vertices[0].neighbors]
    assert dirs == ["N", "NE", "S"]
    assert g.problems() == []


def test_build_graph_ties_go_clockwise():
    centre = (10, 10)
    paths = [straight(centre, (0, -1), 5) for _ in range(3)]
    g = build_graph([centre, (10, 5)], [(0, 1, p) for p in paths], MapInfo(21, 21, 0.05))
    # three edges due N at the centre: N, then NE (45 deg clockwise), then NW
    assert [nb.direction for nb in g.vertices[0].neighbors] == ["N", "NE", "NW"]
    assert [nb.direction for nb in g.vertices[1].neighbors] == ["S", "SW", "SE"]
    assert g.problems() == []  # multi-edges are allowed, told apart by direction


def test_build_graph_direction_lookahead():
    path = np.array([(0, 10), (1, 10), (2, 9), (3, 8), (4, 7), (5, 6), (6, 5)])
    positions = [(0, 10), (6, 5)]
    info = MapInfo(10, 12, 0.05)
    far = build_graph(positions, [(0, 1, path)], info, direction_lookahead=5)
    near = build_graph(positions, [(0, 1, path)], info, direction_lookahead=1)
    assert far.vertices[0].neighbors[0].direction == "NE"  # (5, -4): 51 deg
    assert near.vertices[0].neighbors[0].direction == "E"  # first step is due E
    assert far.edges[0].weight_px == near.edges[0].weight_px == 6


def test_build_graph_refuses_more_than_eight_edges():
    centre = (10, 10)
    paths = [straight(centre, (1, 0), 3) for _ in range(9)]
    with pytest.raises(ValueError, match="at most 8"):
        build_graph([centre, (13, 10)], [(0, 1, p) for p in paths], MapInfo(21, 21, 0.05))


def test_build_graph_does_not_modify_its_inputs():
    positions = [(0, 0), (3, 0)]
    path = straight((0, 0), (1, 0), 3)
    before = path.copy()
    g = build_graph(positions, [(0, 1, path)], MapInfo(5, 5, 0.1))
    assert np.array_equal(path, before)
    assert positions == [(0, 0), (3, 0)]
    assert g.n_vertices == 2 and g.n_edges == 1


@pytest.mark.parametrize(
    ("dcol", "drow", "octant"),
    [(0, -1, 0), (1, -1, 1), (1, 0, 2), (1, 1, 3), (0, 1, 4), (-1, 1, 5), (-1, 0, 6), (-1, -1, 7)]
    + [(math.tan(math.radians(22.4)), -1, 0), (math.tan(math.radians(22.6)), -1, 1)],
)
def test_bearing_octant(dcol, drow, octant):
    assert bearing_octant(dcol, drow) == octant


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
    sk = topology.split_crowded(star(9, [(19, 19), (20, 20), (21, 21)]))
    g = topology.to_graph(sk, MapInfo(41, 41, 0.05))
    assert g.problems() == []
    assert g.n_vertices == 11 and g.n_edges == 10  # a twin vertex and the edge joining it
    assert max(g.degrees()) == 8
    assert len({(v.col, v.row) for v in g.vertices}) == g.n_vertices


@pytest.mark.parametrize(
    ("n_branches", "cluster"), [(17, [(20, 20), (21, 20)]), (10, [(20, 20)])], ids=["17", "10"]
)
def test_split_crowded_twins_get_their_own_pixel(n_branches, cluster):
    sk = topology.split_crowded(star(n_branches, cluster))
    g = topology.to_graph(sk, MapInfo(41, 41, 0.05))
    assert g.problems() == [] and max(g.degrees()) <= 8
    assert len({(v.col, v.row) for v in g.vertices}) == g.n_vertices
    assert all(path_length(e.path)[0] == e.weight_px for e in g.edges)
