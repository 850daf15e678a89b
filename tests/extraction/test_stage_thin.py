"""Stage ``thin``: distance-ordered homotopic thinning, on tiny arrays.

Pure functions: every test also checks that the inputs are left as they were
(docs/design.md, "Pipeline"; docs/extraction.md, "The stages"). Skeleton pictures
use ``#`` for a skeleton (or free) pixel and ``.`` for background; arrays handed to
the kernels and the vertex and trace stages are padded by one background pixel,
as the pipeline hands them over.
"""

from __future__ import annotations

import numpy as np
from pictures import has_2x2, n_bg4, n_fg8, pixels

from extraction import kernels
from extraction.stages import thin as thinning
from extraction.stages.region import clearance, select_region


# ---- thinning -------------------------------------------------------------------------------------
def skeleton_of(free: np.ndarray, **kw) -> np.ndarray:
    """Full-map bool skeleton of ``free`` through select_region + thin."""
    dist = clearance(free)
    region = select_region(free, dist, **kw)
    mask_before = region.mask.copy()
    dist_before = dist.copy()
    thin = thinning.thin(region, dist)
    assert np.array_equal(region.mask, mask_before) and np.array_equal(dist, dist_before)
    assert thin.dtype == np.uint8 and thin.shape == region.mask.shape
    assert not (thin.astype(bool) & ~region.mask).any()
    return region.uncrop(thin, free.shape)


def test_thin_odd_corridor_is_its_centre_row():
    free = np.zeros((11, 20), dtype=bool)
    free[2:9, :] = True  # 7 px wide, runs off both sides
    sk = skeleton_of(free)
    assert pixels(sk) == {(5, c) for c in range(20)}


def test_thin_ordered_odd_corridor_alone():
    free = np.zeros((11, 20), dtype=bool)
    free[2:9, :] = True
    mask = np.pad(free, 1)
    priority = np.pad(clearance(free), 1)
    before = (mask.copy(), priority.copy())
    img, removed = kernels.thin_ordered(mask, priority)
    assert np.array_equal(mask, before[0]) and np.array_equal(priority, before[1])
    assert img.dtype == np.uint8
    assert pixels(img) == {(6, c) for c in range(1, 21)}  # padded coordinates
    assert removed == 7 * 20 - 20


def test_thin_ordered_keeps_protected_pixels_and_end_points():
    mask = np.pad(np.ones((5, 9), dtype=bool), 1)
    priority = clearance(mask)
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


def test_priority_order_is_a_stable_sort_by_key():
    """The thinning's visiting order: set pixels by 1/16-px clearance key, raster order
    among equal keys (what np.argsort(kind="stable") gives)."""
    from extraction.kernels.thinning import MAX_PRIORITY_KEY, PRIORITY_STEPS_PER_PX, _priority_order

    rng = np.random.default_rng(0)
    for _ in range(30):
        n = int(rng.integers(1, 3000))
        img = (rng.random(n) < 0.4).astype(np.uint8)
        priority = (np.round(rng.random(n) * 800) / 16).astype(np.float32)  # many ties
        priority[: n // 5] = rng.random(n // 5).astype(np.float32) * 9000  # beyond the cap
        fg = np.flatnonzero(img)
        key = np.minimum(priority[fg] * PRIORITY_STEPS_PER_PX, MAX_PRIORITY_KEY).astype(np.uint16)
        expected = fg[np.argsort(key, kind="stable")]
        got = _priority_order(img, priority, PRIORITY_STEPS_PER_PX, MAX_PRIORITY_KEY)
        np.testing.assert_array_equal(got, expected)
    by_hand = _priority_order(
        np.array([1, 1, 0, 1], np.uint8), np.array([2.0, 0.5, 0.0, 0.5], np.float32), 16.0, 65535
    )
    assert by_hand.tolist() == [1, 3, 0]
