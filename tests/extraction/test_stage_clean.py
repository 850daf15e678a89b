"""Stage ``clean``: specks filled, holes closed, diagonal gaps plugged, on tiny arrays.

Pure functions: every test also checks that the inputs are left as they were
(docs/design.md, "Pipeline"; docs/extraction.md, "The stages"). Skeleton pictures
use ``#`` for a skeleton (or free) pixel and ``.`` for background; arrays handed to
the kernels and the vertex and trace stages are padded by one background pixel,
as the pipeline hands them over.
"""

from __future__ import annotations

import cv2
import numpy as np

from extraction.load import FREE, OCCUPIED, UNKNOWN
from extraction.stages.clean import clean_specks, plug_diagonal_gaps


# ---- clean_specks ------------------------------------------------------------------------
def test_clean_specks_fills_a_one_pixel_speck():
    classes = np.full((7, 7), FREE, dtype=np.uint8)
    classes[3, 3] = OCCUPIED
    classes[1, 5] = UNKNOWN
    before = classes.copy()
    out = clean_specks(classes, speck_area_px=2, hole_area_px=0)
    assert np.array_equal(classes, before)
    assert out is not classes
    assert (out == FREE).all()


def test_clean_specks_fills_a_small_free_hole_in_a_wall():
    classes = np.full((8, 8), OCCUPIED, dtype=np.uint8)
    classes[3:5, 3:5] = FREE  # 2x2 free hole
    before = classes.copy()
    out = clean_specks(classes, speck_area_px=0, hole_area_px=5)
    assert np.array_equal(classes, before)
    assert (out == OCCUPIED).all()
    # the threshold is strict: area 4 is kept with hole_area_px=4
    assert np.array_equal(clean_specks(classes, 0, 4), classes)


def test_clean_specks_keeps_larger_blobs():
    classes = np.full((12, 12), FREE, dtype=np.uint8)
    classes[2:5, 2:5] = OCCUPIED  # 9 px obstacle
    classes[8, 8] = OCCUPIED  # 1 px speck
    classes[8:10, 1:3] = UNKNOWN  # 4 px unknown blob
    out = clean_specks(classes, speck_area_px=5, hole_area_px=5)
    expected = np.full((12, 12), FREE, dtype=np.uint8)
    expected[2:5, 2:5] = OCCUPIED
    assert np.array_equal(out, expected)
    # with a smaller limit the 4 px blob stays too
    out = clean_specks(classes, speck_area_px=4, hole_area_px=0)
    expected[8:10, 1:3] = UNKNOWN
    assert np.array_equal(out, expected)


def test_clean_specks_uses_8_connectivity():
    classes = np.full((8, 8), FREE, dtype=np.uint8)
    classes[2, 2] = classes[3, 3] = classes[4, 4] = OCCUPIED  # one diagonal 3 px blob
    assert (clean_specks(classes, 4, 0) == FREE).all()
    assert np.array_equal(clean_specks(classes, 3, 0), classes)


# ---- plug_diagonal_gaps ----------------------------------------------------------------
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
    out = plug_diagonal_gaps(classes)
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
    assert np.array_equal(plug_diagonal_gaps(wall), wall)
    # a cell touching the image's corner: off the grid is not an obstacle
    corner = _grid(["#....", ".....", "....#"])
    assert np.array_equal(plug_diagonal_gaps(corner), corner)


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
        np.testing.assert_array_equal(plug_diagonal_gaps(classes), _plug_by_full_passes(classes))
    comb = np.full((9, 200), FREE, np.uint8)
    comb[3, 0::2] = OCCUPIED
    comb[5, 1::2] = OCCUPIED
    comb[4, 0] = OCCUPIED
    out = plug_diagonal_gaps(comb)
    np.testing.assert_array_equal(out, _plug_by_full_passes(comb))
    assert (out[4] == OCCUPIED).sum() > 150  # the chain ran along the corridor


def test_plug_diagonal_gaps_closes_a_one_pixel_diagonal_wall():
    """An 8-connected 1-px diagonal wall (as SLAM ray-casting draws them) becomes
    4-connected: no free path crosses it any more (4- or 8-connected)."""
    classes = np.full((12, 12), FREE, dtype=np.uint8)
    for k in range(12):
        classes[k, 11 - k] = OCCUPIED
    out = plug_diagonal_gaps(classes)
    n, _ = cv2.connectedComponents((out == FREE).astype(np.uint8), connectivity=8)
    assert n - 1 == 2
    n, _ = cv2.connectedComponents((classes == FREE).astype(np.uint8), connectivity=8)
    assert n - 1 == 1
