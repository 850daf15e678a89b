"""The 3x3 lookup tables of extraction.kernels.tables, checked against their definitions.

Pure functions: every test also checks that the inputs are left as they were
(docs/design.md, "Pipeline"; docs/extraction.md, "The stages"). Skeleton pictures
use ``#`` for a skeleton (or free) pixel and ``.`` for background; arrays handed to
the kernels and the vertex and trace stages are padded by one background pixel,
as the pipeline hands them over.
"""

from __future__ import annotations

import numpy as np
import pytest
from pictures import n_bg4, n_fg8, picture

from extraction.graph import DIRECTIONS
from extraction.kernels import tables

# Ring bits, clockwise from N (tables.OFFSETS).
N, NE, E, SE, S, SW, W, NW = (1 << k for k in range(8))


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
