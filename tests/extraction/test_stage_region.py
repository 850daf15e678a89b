"""Stage ``region``: the clearance map and the choice of the free region, on tiny arrays.

Pure functions: every test also checks that the inputs are left as they were
(docs/design.md, "Pipeline"; docs/extraction.md, "The stages"). Skeleton pictures
use ``#`` for a skeleton (or free) pixel and ``.`` for background; arrays handed to
the kernels and the vertex and trace stages are padded by one background pixel,
as the pipeline hands them over.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from extraction import ExtractionError
from extraction.stages.region import clearance, cut_speck_loops, select_region


# ---- clearance ---------------------------------------------------------------------------
def test_clearance_small_corridor():
    free = np.zeros((5, 7), dtype=bool)
    free[1:4, 1:6] = True
    before = free.copy()
    dist = clearance(free)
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
    dist = clearance(free)
    np.testing.assert_allclose(dist[1], 1.0, atol=1e-4)
    np.testing.assert_allclose(dist[2], 2.0, atol=1e-4)
    np.testing.assert_allclose(dist[3], 1.0, atol=1e-4)
    assert (dist[[0, 4]] == 0).all()


def test_clearance_is_euclidean():
    free = np.ones((9, 9), dtype=bool)
    free[0, :] = free[:, 0] = False
    dist = clearance(free)
    assert dist[4, 4] == pytest.approx(4.0, abs=1e-3)
    assert dist[1, 1] == pytest.approx(1.0, abs=1e-3)


def test_clearance_is_exact_and_reproducible():
    """Exact Euclidean distances (square roots of integers), bit-identical from call to call."""
    free = np.ones((30, 30), dtype=bool)
    free[12:28, 26] = False
    free[25, 1] = False
    first = clearance(free)
    squares = first.astype(np.float64) ** 2
    np.testing.assert_allclose(squares, np.round(squares), atol=1e-3)
    assert first[0, 9] == pytest.approx(math.sqrt(12**2 + 17**2), abs=1e-5)  # to (12, 26)
    rng = np.random.default_rng(0)
    for _ in range(50):
        churn = [np.empty(int(rng.integers(1, 5000)), np.uint8) for _ in range(3)]
        assert clearance(free).tobytes() == first.tobytes()
        del churn


# ---- select_region ---------------------------------------------------------------------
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
    dist = clearance(free)
    before = (free.copy(), dist.copy())
    region = select_region(free, dist)
    assert np.array_equal(free, before[0]) and np.array_equal(dist, before[1])
    assert (region.top, region.left) == (6, 6)
    assert region.mask.shape == (10, 10)  # 8x8 crop padded by 1
    assert region.mask.dtype == bool
    assert region.mask[1:-1, 1:-1].all()
    assert not region.mask[[0, -1], :].any() and not region.mask[:, [0, -1]].any()


def test_select_region_passes_over_the_free_space_along_the_border():
    free = np.zeros((10, 12), dtype=bool)
    free[0:3, :] = True  # 36 px, along 18 of the 40 outermost pixels (>= 30 %)
    free[5:10, 0:4] = True  # 20 px, along 9 of them
    region = select_region(free, clearance(free))
    assert (region.top, region.left, region.mask.sum()) == (5, 0, 20)


def test_select_region_falls_back_to_the_largest_when_all_run_along_the_border():
    free = np.zeros((10, 12), dtype=bool)
    free[0:3, :] = True  # 36 px
    free[5:10, :] = True  # 60 px
    region = select_region(free, clearance(free))
    assert (region.top, region.left, region.mask.sum()) == (5, 0, 60)


def test_select_region_takes_the_building_of_a_map_cropped_at_its_walls():
    """A map cropped at the building's walls: the building runs along the border, and the
    largest region that does not is a 4 px pocket; the building is taken, with a warning."""
    free = np.zeros((30, 30), dtype=bool)
    free[0:20, 0:30] = True  # the building, cut by the image border: 600 px
    free[24:26, 4:6] = True  # a closed pocket: 4 px
    with pytest.warns(UserWarning, match=r"has 4 px, one along the border 600 px: taking"):
        region = select_region(free, clearance(free))
    assert (region.top, region.left) == (0, 0)
    assert region.mask.sum() == 600
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        select_region(free, clearance(free), keep="all")
        select_region(framed_room(), clearance(framed_room()))


def test_select_region_robot():
    free = framed_room()
    dist = clearance(free)
    outside = select_region(free, dist, keep="robot", robot_loc=(1, 1))
    assert (outside.top, outside.left, outside.mask.shape) == (0, 0, (22, 22))
    assert outside.mask.sum() == 256
    inside = select_region(free, dist, keep="robot", robot_loc=(10, 7))
    assert (inside.top, inside.left, inside.mask.sum()) == (6, 6, 64)
    # robot on a wall pixel: the nearest region ((col 5, row 10) is next to the room)
    near_room = select_region(free, dist, keep="robot", robot_loc=(5, 10))
    assert near_room.mask.sum() == 64
    near_outside = select_region(free, dist, keep="robot", robot_loc=(4, 10))
    assert near_outside.mask.sum() == 256


def test_select_region_robot_errors():
    free = framed_room()
    dist = clearance(free)
    with pytest.raises(ExtractionError, match="outside"):
        select_region(free, dist, keep="robot", robot_loc=(25, 3))
    with pytest.raises(ExtractionError, match="robot_loc"):
        select_region(free, dist, keep="robot")


def test_select_region_all_and_bleeding():
    free = framed_room()
    dist = clearance(free)
    everything = select_region(free, dist, keep="all")
    assert (everything.top, everything.left) == (0, 0)
    assert everything.mask.sum() == 256 + 64
    bled = select_region(free, dist, min_distance=1)
    # the room loses its 1 px rim: 6x6 left, the outside keeps (it runs off the border)
    assert (bled.top, bled.left, bled.mask.shape, bled.mask.sum()) == (7, 7, (8, 8), 36)


def test_select_region_no_free_space():
    free = np.zeros((6, 6), dtype=bool)
    with pytest.raises(ExtractionError, match="no free space"):
        select_region(free, clearance(free))
    free[2:4, 2:4] = True
    with pytest.raises(ExtractionError, match="min_distance"):
        select_region(free, clearance(free), min_distance=3)


def test_cut_speck_loops_cuts_each_small_hole_across_its_narrower_gap():
    """A one-pixel speck in a 7-row corridor is cut to the nearer wall, 4-connected; a
    hole with as many blocked pixels as the limit stays."""
    region = np.zeros((9, 15), bool)
    region[1:8, 1:14] = True
    above = region.copy()
    above[3, 6] = False  # 2 rows to the top wall, 4 to the bottom one
    cut = above & ~cut_speck_loops(above, ~above, 5)
    assert np.argwhere(cut).tolist() == [[1, 6], [2, 6]]
    below = region.copy()
    below[5, 9] = False  # 2 rows to the bottom wall
    cut = below & ~cut_speck_loops(below, ~below, 5)
    assert np.argwhere(cut).tolist() == [[6, 9], [7, 9]]
    big = region.copy()
    big[3:5, 6:9] = False  # 6 blocked pixels: no speck at a limit of 5
    np.testing.assert_array_equal(cut_speck_loops(big, ~big, 5), big)
    assert (big & ~cut_speck_loops(big, ~big, 7)).any()  # below a limit of 7 it is cut


def _rooms_with_specks(rng):
    """A grid of rooms with doors, and specks in pairs two pixels apart (cut to each
    other in one round, then one hole: the next round's few holes)."""
    h, w = (int(v) for v in rng.integers(300, 500, 2))
    step = int(rng.integers(12, 30))
    region = np.ones((h, w), bool)
    region[::step, :] = False
    region[:, ::step] = False
    for y in range(0, h, step):
        for x in range(0, w, step):
            region[y, x + step // 2 : x + step // 2 + 3] = True
            region[y + step // 2 : y + step // 2 + 3, x] = True
    region[[0, -1], :] = False
    region[:, [0, -1]] = False
    k = int(rng.integers(4, 30))
    rows, cols = rng.integers(2, h - 2, k), rng.integers(2, w - 4, k)
    region[rows, cols] = False
    region[rows, cols + 2] = False
    return region


def test_cut_speck_loops_in_crops_cuts_as_the_whole_region_does(monkeypatch):
    """Later rounds transform only crops round their few holes: the cuts are those of
    a transform of the whole region."""
    import extraction.stages.region as region_stage

    rng = np.random.default_rng(1)
    boxes = region_stage._hole_boxes
    cropped = []

    def counting(*args):
        out = boxes(*args)
        cropped.append(out is not None)
        return out

    for _ in range(6):
        region = _rooms_with_specks(rng)
        monkeypatch.setattr(region_stage, "_hole_boxes", counting)
        in_crops = cut_speck_loops(region, ~region, 5)
        monkeypatch.setattr(region_stage, "_hole_boxes", lambda *args: None)
        whole = cut_speck_loops(region, ~region, 5)
        np.testing.assert_array_equal(in_crops, whole)
        assert (region & ~whole).any()
    assert any(cropped)
