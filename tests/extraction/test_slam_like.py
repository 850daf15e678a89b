"""Tests of the SLAM-like artefacts drawn on floor plans (extraction.slam_like)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from extraction.floorplan import FREE_GREY, OCCUPIED_GREY, UNKNOWN_GREY, draw_floor
from extraction.slam_like import ARTEFACTS, DEFAULT_ARTEFACTS, slam_floor, slam_like

RES = 0.05
CASES = (("office", 0), ("lab", 1), ("campus", 2))
ROBOT_PX = 2  # a robot of 0.1 m radius


@pytest.fixture(scope="module")
def bases() -> dict[tuple[str, int], np.ndarray]:
    return {(style, seed): draw_floor(seed, style=style) for style, seed in CASES}


@pytest.fixture(params=CASES, ids=[f"{s}-{n}" for s, n in CASES])
def case(request, bases):
    style, seed = request.param
    return style, seed, bases[(style, seed)]


def _components(mask: np.ndarray, connectivity: int = 8):
    return cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=connectivity)


def _distance(mask: np.ndarray) -> np.ndarray:
    """Exact distance of each True cell to the nearest False cell (cell centres)."""
    return cv2.distanceTransform(mask.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)


def _robot_room(img: np.ndarray) -> np.ndarray:
    """Where a 0.1 m robot's centre fits: free cells farther than 2 px from any non-free cell.

    A gap of 3 px has its middle exactly 2 px from the jambs: the robot's disc would
    overlap them, so the comparison is strict.
    """
    return _distance(img == FREE_GREY) > ROBOT_PX


def _next_to(mask: np.ndarray) -> np.ndarray:
    """Cells with a 4-neighbour in ``mask``."""
    out = np.zeros_like(mask)
    out[1:] |= mask[:-1]
    out[:-1] |= mask[1:]
    out[:, 1:] |= mask[:, :-1]
    out[:, :-1] |= mask[:, 1:]
    return out


# --------------------------------------------------------------------------------------------
# Contract
# --------------------------------------------------------------------------------------------
def test_same_seed_gives_the_same_image():
    assert np.array_equal(slam_floor(3, style="lab"), slam_floor(3, style="lab"))


def test_different_seeds_give_different_images(bases):
    base = bases[("lab", 1)]
    assert not np.array_equal(slam_like(base, 0), slam_like(base, 1))


def test_slam_floor_draws_the_floor_then_the_artefacts(bases):
    assert np.array_equal(slam_floor(1, style="lab"), slam_like(bases[("lab", 1)], 1))


@pytest.mark.parametrize("artefacts", [DEFAULT_ARTEFACTS, ("crop",), ("outside",)])
def test_returns_a_new_image_in_the_grey_convention(bases, artefacts):
    base = bases[("lab", 1)]
    before = base.copy()
    out = slam_like(base, 1, artefacts=artefacts)
    assert np.array_equal(base, before)
    assert out.dtype == np.uint8 and out.ndim == 2 and not np.shares_memory(out, base)
    assert set(np.unique(out)) <= {FREE_GREY, OCCUPIED_GREY, UNKNOWN_GREY}


def test_the_order_of_the_names_does_not_matter(bases):
    base = bases[("lab", 1)]
    assert np.array_equal(
        slam_like(base, 5, artefacts=("specks", "rays", "dotted")),
        slam_like(base, 5, artefacts=["dotted", "rays", "specks"]),
    )


def test_no_artefacts_is_a_copy(bases):
    base = bases[("lab", 1)]
    assert np.array_equal(slam_like(base, 0, artefacts=()), base)


@pytest.mark.parametrize(
    "image, match",
    [
        (np.zeros((4, 4, 3), np.uint8), "2-D uint8"),
        (np.zeros((4, 4), np.float32), "2-D uint8"),
    ],
)
def test_a_bad_image_is_refused(image, match):
    with pytest.raises(ValueError, match=match):
        slam_like(image, 0)


def test_bad_arguments_are_refused_by_name(bases):
    base = bases[("lab", 1)]
    with pytest.raises(ValueError, match="'smudge'") as info:
        slam_like(base, 0, artefacts=("rays", "smudge"))
    assert all(name in str(info.value) for name in ARTEFACTS)
    with pytest.raises(ValueError, match="crop.*outside.*exclusive"):
        slam_like(base, 0, artefacts=("outside", "crop"))
    with pytest.raises(ValueError, match="resolution"):
        slam_like(base, 0, resolution=0.0)
    with pytest.raises(ValueError, match="'smudge'"):
        slam_floor(0, artefacts=("smudge",))


# --------------------------------------------------------------------------------------------
# Each artefact
# --------------------------------------------------------------------------------------------
def test_rays_leak_as_thin_lines_through_small_gaps(case):
    _, seed, base = case
    out = slam_like(base, seed, artefacts=("rays",))
    rays = (base == UNKNOWN_GREY) & (out == FREE_GREY)
    opened = (base == OCCUPIED_GREY) & (out == FREE_GREY)
    assert rays.any() and opened.any()
    assert np.array_equal(out != base, rays | opened)  # nothing else changes
    # each gap is 1-2 px wide, at most a 0.6 m wall deep
    _, _, stats, _ = _components(opened, 4)
    assert (np.minimum(stats[1:, 2], stats[1:, 3]) <= 2).all()
    assert (np.maximum(stats[1:, 2], stats[1:, 3]) <= 0.6 / RES + 2).all()
    # rays reach at most 6 m from their gap, and away from the gap's mouth (where
    # the fan's rays start together) no 2 x 2 block of them: 1 px lines
    from_gap = _distance(~opened)
    assert from_gap[rays].max() <= 6.0 / RES + 1
    block = rays[:-1, :-1] & rays[1:, :-1] & rays[:-1, 1:] & rays[1:, 1:]
    assert not (block & (from_gap[:-1, :-1] > 12)).any()
    # the robot still cannot leave the building
    assert _components(_robot_room(out))[0] == _components(_robot_room(base))[0]


def test_dotted_walls_have_gaps_no_robot_passes(case):
    _, seed, base = case
    out = slam_like(base, seed, artefacts=("dotted",))
    gaps = (base == OCCUPIED_GREY) & (out != OCCUPIED_GREY)
    assert np.array_equal(out != base, gaps)
    n, _, stats, _ = _components(gaps, 4)
    assert n > 50
    assert (np.minimum(stats[1:, 2], stats[1:, 3]) <= 3).all()  # 1-3 px along the wall
    assert set(np.unique(out[gaps])) == {FREE_GREY, UNKNOWN_GREY}
    # the free interior shrunk by the robot's radius keeps its components, and the
    # robot's centre fits nowhere inside a wall
    room = _robot_room(out)
    assert _components(room)[0] == _components(_robot_room(base))[0]
    assert not (room & (base == OCCUPIED_GREY)).any()


def test_fringe_turns_free_cells_by_the_walls_unknown(case):
    _, seed, base = case
    out = slam_like(base, seed, artefacts=("fringe",))
    changed = out != base
    assert changed.any()
    assert (base[changed] == FREE_GREY).all() and (out[changed] == UNKNOWN_GREY).all()
    frontier = (out == UNKNOWN_GREY) & _next_to(out == FREE_GREY)
    assert frontier.sum() > ((base == UNKNOWN_GREY) & _next_to(base == FREE_GREY)).sum() + 1000
    # the band is <= 3 px deep; deeper cells belong to corner blobs, not in doors
    deep = changed & (_distance(base != OCCUPIED_GREY) > 3)
    assert deep.any()
    assert _components(_robot_room(out))[0] == _components(_robot_room(base))[0]


def test_specks_are_small_and_strictly_inside_the_free_space(case):
    _, seed, base = case
    out = slam_like(base, seed, artefacts=("specks",))
    changed = out != base
    assert (base[changed] == FREE_GREY).all()
    assert (_distance(base == FREE_GREY)[changed] >= 0.3 / RES).all()  # away from walls, doors
    occupied = changed & (out == OCCUPIED_GREY)
    n, labels, stats, _ = _components(occupied)
    assert n > 10 and (stats[1:, 4] <= 6).all()
    ring = cv2.dilate(occupied.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    assert (out[ring & ~occupied] == FREE_GREY).all()
    unknown = changed & (out == UNKNOWN_GREY)
    n_unknown, _, stats_unknown, _ = _components(unknown)
    assert n_unknown > 10 and (stats_unknown[1:, 4] <= 30).all()
    per_1000_m2 = (n + n_unknown - 2) / ((base == FREE_GREY).sum() * RES**2) * 1000
    assert 150 <= per_1000_m2 <= 450


def test_crop_puts_the_walls_on_the_border_open_in_places(case):
    style, seed, base = case
    out = slam_like(base, seed, artefacts=("crop",))
    h, w = base.shape
    margin = round(1.0 / RES)
    assert h - 2 * margin - 10 <= out.shape[0] <= h - 2 * margin
    assert w - 2 * margin - 10 <= out.shape[1] <= w - 2 * margin
    sides = (out[0], out[-1], out[:, 0], out[:, -1])
    assert all((side == OCCUPIED_GREY).any() for side in sides)
    assert any((side == FREE_GREY).any() for side in sides)  # the interior reaches the border
    if style != "campus":  # a rectangle: nothing unknown is left on the border
        assert not any((side == UNKNOWN_GREY).any() for side in sides)


def test_outside_is_free_all_round_the_building(case):
    _, seed, base = case
    out = slam_like(base, seed, artefacts=("outside",))
    assert not (out == UNKNOWN_GREY).any()
    rim = np.zeros(out.shape, bool)
    rim[:2], rim[-2:], rim[:, :2], rim[:, -2:] = True, True, True, True
    assert (out[rim] == FREE_GREY).all()
    _, labels = cv2.connectedComponents((out == FREE_GREY).astype(np.uint8), connectivity=4)
    around = np.unique(labels[rim])
    assert len(around) == 1  # one free region all round the building
    assert not np.isin(labels[base == FREE_GREY], around).any()  # walls still closed


@pytest.mark.parametrize("style, seed", CASES[:2])
def test_all_default_artefacts_keep_the_free_space_passable(bases, style, seed):
    base = bases[(style, seed)]
    out = slam_like(base, seed)
    assert _components(_robot_room(out))[0] == _components(_robot_room(base))[0]
