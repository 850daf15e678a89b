"""The geometry kernels: chamfer cover (kernels.cover), route lengths, medians and line
fits (kernels.lines), ridge pixels (kernels.ridges)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from extraction.graph import path_length
from extraction.kernels.cover import (
    add_within,
    chamfer,
    half_widths,
    reach,
    served_alone,
    served_once,
)
from extraction.kernels.lines import fit_window, has_detour, median_along, route_length
from extraction.kernels.posts import lower_to_points
from extraction.kernels.ridges import ridge_pixels
from extraction.route_edit import fit_branch, meeting_point


def test_half_widths_by_hand():
    # radius 1: 0.955 along a row reaches 1 px, the next row only its own column
    assert half_widths(1.0).tolist() == [1, 0]
    # radius 2: 2 px along; one row off, a diagonal step (1.3693) and no more; two
    # rows off (1.91), the column only
    assert half_widths(2.0).tolist() == [2, 1, 0]
    assert half_widths(0.0).tolist() == [0]
    assert half_widths(-1.0).tolist() == []
    assert (reach(2.0), reach(40.0), reach(-1.0)) == (2, 41, -1)  # 40 / 0.955 = 41.9


def test_chamfer_by_hand():
    assert chamfer(np.array([3]), np.array([0]))[0] == pytest.approx(3 * 0.955, abs=1e-6)
    assert chamfer(np.array([2]), np.array([-5]))[0] == pytest.approx(
        2 * 1.3693 + 3 * 0.955, abs=1e-6
    )


def _route(rng, size):
    steps = rng.integers(-1, 2, (int(rng.integers(1, 50)), 2))
    return np.clip(rng.integers(0, size, 2) + np.cumsum(steps, axis=0), 0, size - 1).astype(
        np.int64
    )


@pytest.mark.parametrize("radius", [0.0, 1.0, 5.0, 13.5, 40.0])
def test_cover_is_opencv_chamfer_threshold(radius):
    """The cover equals OpenCV's DIST_L2 3x3 distance transform thresholded, cell for
    cell, for routes inside, across and outside the window."""
    rng = np.random.default_rng(7)
    for _ in range(40):
        pixels = _route(rng, 120)
        lo = rng.integers(0, 60, 2)
        hi = lo + rng.integers(1, 60, 2)
        away = np.ones((hi[1] - lo[1], hi[0] - lo[0]), np.uint8)
        inside = np.all((pixels >= lo) & (pixels < hi), axis=1)
        away[pixels[inside, 1] - lo[1], pixels[inside, 0] - lo[0]] = 0
        expected = (
            np.zeros(away.shape, bool)
            if away.all()
            else cv2.distanceTransform(away, cv2.DIST_L2, 3) <= radius
        )
        count = np.zeros((130, 130), np.int32)
        add_within(count, pixels, lo, hi, radius, 2)
        window = count[lo[1] : hi[1], lo[0] : hi[0]]
        np.testing.assert_array_equal(window, 2 * expected)
        assert count.sum() == window.sum()  # nothing outside the window
        free = np.ones_like(count, bool)
        assert served_once(count // 2, free, pixels, lo, hi, radius) == expected.sum()


def _near(pixels, radius, cols, rows):
    d = np.full(cols.shape, np.inf)
    for c, r in pixels:
        d = np.minimum(d, chamfer(cols - c, rows - r))
    return d <= radius


def test_served_alone_against_brute_force():
    rng = np.random.default_rng(3)
    free = rng.random((90, 90)) < 0.7
    rows, cols = np.mgrid[0:90, 0:90]
    for radius in (2.0, 6.5, 12.0):
        for _ in range(15):
            mine, others = _route(rng, 90), _route(rng, 90)

            expected = int(
                np.sum(_near(mine, radius, cols, rows) & ~_near(others, radius, cols, rows) & free)
            )
            assert served_alone(free, radius, mine, others) == expected
    assert served_alone(free, 5.0, np.zeros((0, 2), np.int64), mine) == 0


def test_fit_window_straight_and_diagonal():
    row = np.stack([np.arange(10), np.full(10, 4)], axis=1)
    n, first, cx, cy, dx, dy = fit_window(row, 2.0, 5.0)
    assert (n, first, cx, cy) == (4, 2, 3.5, 4.0)
    assert abs(dx) == pytest.approx(1.0) and dy == pytest.approx(0.0)
    diag = np.stack([np.arange(10), np.arange(10)], axis=1)
    n, first, cx, cy, dx, dy = fit_window(diag, 1.0, 4.5)  # steps of sqrt(2)
    assert (n, first) == (3, 1)
    assert (cx, cy) == (2.0, 2.0)
    assert abs(dx) == pytest.approx(np.sqrt(0.5)) and dx * dy > 0
    assert fit_window(row, 20.0, 30.0)[0] == 0


def test_fit_branch_is_the_total_least_squares_line():
    rng = np.random.default_rng(11)
    for _ in range(30):
        route = _route(rng, 200)
        fit = fit_branch(route, 4.0, 0.5, 8.0)
        if fit is None:
            continue
        s = np.r_[
            0.0, np.cumsum(np.where(np.abs(np.diff(route, axis=0)).min(axis=1) > 0, 2**0.5, 1))
        ]
        pts = route[(s >= 2.0) & (s <= 32.0)].astype(float)
        centre = pts.mean(axis=0)
        _, sv, vt = np.linalg.svd(pts - centre)
        np.testing.assert_allclose(fit.line[0], centre)
        if len(sv) > 1 and sv[0] > sv[1] * (1 + 1e-6):  # a principal axis exists
            assert abs(float(np.dot(fit.line[1], vt[0]))) == pytest.approx(1.0)
        assert fit.cut == int(np.argmax((s >= 2.0) & (s <= 32.0)))


def test_meeting_point_by_hand():
    lines = [
        (np.array([0.0, 5.0]), np.array([1.0, 0.0])),
        (np.array([3.0, 0.0]), np.array([0.0, 1.0])),
    ]
    q, worst = meeting_point(lines, 0.5)
    np.testing.assert_allclose(q, [3.0, 5.0])
    assert worst == pytest.approx(0.0)
    # parallel lines do not meet
    parallel = [
        (np.array([0.0, 0.0]), np.array([1.0, 0.0])),
        (np.array([0.0, 1.0]), np.array([1.0, 0.0])),
    ]
    assert meeting_point(parallel, 5.0) is None
    # three lines missing one point by 1 px: beyond a tolerance of 0.5, within 2
    third = (np.array([0.0, 0.0]), np.array([2**-0.5, 2**-0.5]))
    assert meeting_point([*lines, third], 0.5) is None
    assert meeting_point([*lines, third], 2.0) is not None


def _ridges_numpy(dist, min_clearance, max_gradient):
    """The ridge rule written with whole-image numpy shifts (the oracle)."""
    d = np.pad(dist.astype(np.float32), 1, mode="edge")
    h, w = dist.shape

    def at(dr, dc):
        return d[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]

    centre, ridge = at(0, 0), np.zeros((h, w), bool)
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        ridge |= (centre > at(-dr, -dc)) & (centre >= at(dr, dc))
    gx, gy = (at(0, 1) - at(0, -1)) * 0.5, (at(1, 0) - at(-1, 0)) * 0.5
    return ridge & (gx * gx + gy * gy <= max_gradient * max_gradient) & (centre >= min_clearance)


def test_ridge_pixels_match_the_whole_image_rule():
    rng = np.random.default_rng(5)
    free = np.pad(rng.random((60, 80)) < 0.93, 1)
    dist = cv2.distanceTransform(free.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    for min_clearance, max_gradient in ((1.0, 0.8), (2.5, 0.3), (0.0, 2.0)):
        expected = free & _ridges_numpy(dist, min_clearance, max_gradient)
        got = ridge_pixels(dist, free, min_clearance, max_gradient)
        np.testing.assert_array_equal(got, expected)
        assert got.any()
    with pytest.raises(ValueError, match="border"):
        ridge_pixels(dist, np.ones_like(free), 1.0, 0.8)


def test_ridge_pixels_of_a_corridor_by_hand():
    """A corridor 5 px wide: its centre row is the ridge, the ends' slopes are not."""
    free = np.zeros((9, 12), bool)
    free[2:7, 1:11] = True
    dist = cv2.distanceTransform(free.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    ridge = ridge_pixels(dist, free, 2.0, 0.5)
    assert np.argwhere(ridge).tolist() == [[4, c] for c in range(3, 9)]


def test_median_along_is_numpys_median_in_float32():
    rng = np.random.default_rng(2)
    values = (np.round(rng.random((30, 30)) * 40) / 4).astype(np.float32)  # many ties
    for _ in range(300):
        route = rng.integers(0, 30, (int(rng.integers(1, 25)), 2))
        expected = np.median(values[route[:, 1], route[:, 0]])
        got = median_along(values, route)
        assert got == expected and isinstance(got, np.float32)
    # by hand: 1, 2, 4, 8 -> (2 + 4) / 2
    line = np.array([[0, 0], [1, 0], [2, 0], [3, 0]])
    assert median_along(np.array([[1, 2, 4, 8]], np.float32), line) == np.float32(3.0)


def test_route_length_is_path_length():
    rng = np.random.default_rng(4)
    for _ in range(100):
        route = _route(rng, 50)
        assert route_length(route) == path_length(route)[1]
    assert route_length(np.array([[0, 0], [1, 1], [2, 1], [2, 1]])) == 1 + 2**0.5
    assert route_length(np.zeros((1, 2), np.int64)) == 0.0


def test_lower_to_points_is_the_exact_distance_where_it_matters():
    rng = np.random.default_rng(9)
    values = (rng.random((70, 90)) * 12).astype(np.float32)
    points = np.stack([rng.integers(0, 70, 6), rng.integers(0, 90, 6)], axis=1)
    away = np.ones(values.shape, np.uint8)
    away[points[:, 0], points[:, 1]] = 0
    opencv = cv2.distanceTransform(away, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    # OpenCV's last bit can be off: the exact distances are square roots of integers
    exact = np.sqrt(np.round(np.square(opencv, dtype=np.float64))).astype(np.float32)
    lowered = values.copy()
    lower_to_points(lowered, points, 12.0)
    np.testing.assert_array_equal(lowered, np.minimum(values, exact))
    # by hand: a point at (1, 1) lowers its cell to 0, (1, 3) to 2 and (2, 2) to sqrt 2
    grid = np.full((3, 5), 9.0, np.float32)
    lower_to_points(grid, np.array([[1, 1]]), 2.0)
    assert grid[1, 1] == 0 and grid[1, 3] == 2 and grid[2, 2] == np.float32(2**0.5)
    assert grid[1, 4] == 9  # 3 px away: beyond the radius
    with pytest.raises(ValueError, match="float32"):
        lower_to_points(grid.astype(float), np.array([[1, 1]]), 2.0)


def test_has_detour_by_hand():
    straight = np.array([[0, 0], [1, 0], [2, 0], [3, 1]])
    assert not has_detour(straight)
    assert has_detour(np.array([[0, 0], [1, 0], [1, 1]]))  # the corner pixel is a detour
    assert has_detour(np.array([[0, 0], [1, 0], [2, 0], [3, 0], [2, 0]]))  # a revisit
    assert not has_detour(np.zeros((1, 2), np.int64))
