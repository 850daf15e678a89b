"""route_edit.rewire (kernels.rewire): a junction's route heads replaced by straight lines
only where the lines are free, touch no other route and leave the skeleton thin."""

from __future__ import annotations

import numpy as np

from extraction.graph import pixel_line
from extraction.route_edit import rewire


def _state(routes, shape=(12, 16)):
    skeleton = np.zeros(shape, bool)
    coverage = np.zeros(shape, np.int32)
    for route in routes:
        np.add.at(coverage, (route[:, 1], route[:, 0]), 1)
    skeleton[coverage > 0] = True
    return skeleton, coverage


def test_rewire_replaces_a_bent_head_by_a_straight_line():
    head = np.array([[2, 5], [3, 4], [4, 5], [5, 5], [6, 5]])  # a detour up and back
    rest = pixel_line((7, 5), (12, 5))  # the route goes on past the cut pixel (6, 5)
    skeleton, coverage = _state([head, rest])
    free = np.ones_like(skeleton)
    line = pixel_line((2, 5), (6, 5))
    assert rewire(skeleton, coverage, free, [head], [line])
    assert not skeleton[4, 3]  # the detour's pixel left the skeleton
    assert skeleton[5, 2:13].all() and skeleton.sum() == 11
    assert coverage[5, 6] == 1 and coverage[4, 3] == 0


def test_rewire_refuses_lines_off_the_free_space_or_into_other_routes():
    head = np.array([[2, 5], [3, 4], [4, 5]])
    other = pixel_line((3, 7), (3, 10))  # another route, 2 px below the line
    skeleton, coverage = _state([head, other])
    before = skeleton.copy(), coverage.copy()
    free = np.ones_like(skeleton)
    free[5, 3] = False
    line = pixel_line((2, 5), (4, 5))
    assert not rewire(skeleton, coverage, free, [head], [line])
    np.testing.assert_array_equal(skeleton, before[0])
    free[5, 3] = True
    assert rewire(skeleton, coverage, free, [head], [line])  # 2 px clear of the other
    skeleton, coverage = _state([head, pixel_line((3, 6), (3, 10))])
    before = skeleton.copy(), coverage.copy()
    assert not rewire(skeleton, coverage, free, [head], [line])  # it would touch it
    np.testing.assert_array_equal(coverage, before[1])


def test_rewire_refuses_a_2x2_block_and_two_lines_that_touch():
    head = np.array([[5, 5]])
    skeleton, coverage = _state([head, np.array([[6, 6], [7, 7]])])
    free = np.ones_like(skeleton)
    # two lines out of (5, 5) side by side: they touch beyond the hub
    lines = [pixel_line((5, 5), (10, 5)), pixel_line((5, 5), (10, 6))]
    assert not rewire(skeleton, coverage, free, [head], lines)
    # a line that makes a 2x2 block with a route it may touch at its end
    lines = [pixel_line((5, 5), (7, 5))]
    skeleton, coverage = _state([head, np.array([[7, 6], [6, 6]])])
    assert not rewire(skeleton, coverage, free, [head], lines, hub=3)
