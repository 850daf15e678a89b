"""Which cells lie within a distance of a set of route pixels (numba), in the 3x3
chamfer metric with OpenCV's ``DIST_L2`` weights for mask 3: a step to a 4-neighbour
costs :data:`AXIAL`, one to a diagonal neighbour :data:`DIAGONAL`, the sum worked out
exactly (OpenCV's transform sums them in float32, which at radii that are exact sums
of steps, such as 38.2 px, can put a cell on the other side).

The ball of radius ``r`` round a pixel in that metric is an octagon, so a pixel set's
cover is, row by row, a union of intervals: each source adds ``[c - w, c + w]`` to the
rows ``dy`` away, ``w = half_widths(r)[|dy|]``, by a difference array. That costs the
sources times the ball's rows plus the window's cells, where a distance transform of
the window costs a few passes over every cell of it.

Pixel arrays are (k, 2) ``(col, row)`` int64, as the skeleton's routes.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numba import njit

#: the metric's step costs (OpenCV's ``DIST_L2`` 3x3 mask), as the float32 it uses
AXIAL = float(np.float32(0.955))
DIAGONAL = float(np.float32(1.3693))


def chamfer(dcols: np.ndarray, drows: np.ndarray) -> np.ndarray:
    """The metric's distance of the offsets (``dcols``, ``drows``)."""
    a, b = np.abs(dcols), np.abs(drows)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    return DIAGONAL * lo + AXIAL * (hi - lo)


@lru_cache(maxsize=64)
def half_widths(radius: float) -> np.ndarray:
    """int64 ``w`` with ``w[dy]`` the largest ``dx`` whose offset (dx, dy) lies within
    ``radius``, for ``dy`` = 0 .. the ball's last row (empty if ``radius`` < 0); one
    array per radius, shared: not to be written to."""
    if radius < 0:
        return np.zeros(0, np.int64)
    reach = int(np.floor(radius / AXIAL)) + 1
    dx, dy = np.meshgrid(np.arange(reach + 1), np.arange(reach + 1))
    inside = chamfer(dx, dy) <= radius
    rows = inside.any(axis=1)
    # rows are runs from dx = 0: a row's half-width is its count of cells inside, less 1
    return inside[rows].sum(axis=1).astype(np.int64) - 1


def reach(radius: float) -> int:
    """How far (px, along a row or column) the ball of ``radius`` reaches (-1: none)."""
    widths = half_widths(radius)
    return int(widths[0]) if len(widths) else -1


@njit(cache=True)
def _add_cover(cover, pixels, r0, c0, widths):
    """Add 1 to the difference array ``cover`` (rows of the window at (r0, c0), one
    column more than it) over each pixel's ball."""
    h, w1 = cover.shape
    ry = widths.shape[0] - 1
    for k in range(pixels.shape[0]):
        c = pixels[k, 0] - c0
        r = pixels[k, 1] - r0
        for dy in range(-ry, ry + 1):
            y = r + dy
            if y < 0 or y >= h:
                continue
            half = widths[abs(dy)]
            a = c - half
            b = c + half + 1
            if b <= 0 or a >= w1 - 1:
                continue
            cover[y, max(a, 0)] += 1
            cover[y, min(b, w1 - 1)] -= 1


@njit(cache=True)
def _served_alone(mine, others, free, widths):
    """The ``free`` cells within the balls of ``mine`` and in none of ``others``."""
    ry = widths.shape[0] - 1
    rx = widths[0]
    hh, ww = free.shape
    r0 = max(mine[:, 1].min() - ry, 0)
    r1 = min(mine[:, 1].max() + ry + 1, hh)
    c0 = max(mine[:, 0].min() - rx, 0)
    c1 = min(mine[:, 0].max() + rx + 1, ww)
    h, w = r1 - r0, c1 - c0
    a = np.zeros((h, w + 1), np.int32)
    b = np.zeros((h, w + 1), np.int32)
    _add_cover(a, mine, r0, c0, widths)
    _add_cover(b, others, r0, c0, widths)
    n = 0
    for y in range(h):
        run_a = 0
        run_b = 0
        for x in range(w):
            run_a += a[y, x]
            run_b += b[y, x]
            if run_a > 0 and run_b == 0 and free[r0 + y, c0 + x]:
                n += 1
    return n


def served_alone(free: np.ndarray, radius: float, mine: np.ndarray, others: np.ndarray) -> int:
    """How many ``free`` cells lie within ``radius`` of the (k, 2) pixels ``mine`` and
    farther than that from every one of the (k, 2) pixels ``others``."""
    if len(mine) == 0 or radius < 0:
        return 0
    return int(
        _served_alone(
            np.ascontiguousarray(mine, dtype=np.int64),
            np.ascontiguousarray(others, dtype=np.int64).reshape(-1, 2),
            np.ascontiguousarray(free, dtype=np.bool_),
            half_widths(radius),
        )
    )


@njit(cache=True)
def _add_within(count, pixels, r0, c0, r1, c1, widths, sign):
    """Add ``sign`` to the cells of ``count``'s window rows r0..r1, cols c0..c1 within
    the balls of ``pixels``."""
    cover = np.zeros((r1 - r0, c1 - c0 + 1), np.int32)
    _add_cover(cover, pixels, r0, c0, widths)
    for y in range(r1 - r0):
        run = 0
        for x in range(c1 - c0):
            run += cover[y, x]
            if run > 0:
                count[r0 + y, c0 + x] += sign


def _in_window(pixels: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """The kernels' window arguments: the (k, 2) ``pixels`` inside ``lo``..``hi`` ((col,
    row) corners, ``hi`` excluded), then the window's first row, first col, row and col
    ends."""
    inside = np.all((pixels >= lo) & (pixels < hi), axis=1)
    pixels = np.ascontiguousarray(pixels[inside], dtype=np.int64)
    return pixels, int(lo[1]), int(lo[0]), int(hi[1]), int(hi[0])


def add_within(
    count: np.ndarray, pixels: np.ndarray, lo: np.ndarray, hi: np.ndarray, radius: float, sign: int
) -> None:
    """In place: add ``sign`` to the int32 ``count``'s cells in the window ``lo``..``hi``
    ((col, row) corners, ``hi`` excluded) that lie within ``radius`` of the (k, 2)
    ``pixels`` in the window (no mask is made)."""
    _add_within(count, *_in_window(pixels, lo, hi), half_widths(radius), int(sign))


@njit(cache=True)
def _served_once(count, free, pixels, r0, c0, r1, c1, widths):
    """The cells of the window rows r0..r1, cols c0..c1 within the balls of ``pixels``,
    ``free`` and with ``count`` 1."""
    cover = np.zeros((r1 - r0, c1 - c0 + 1), np.int32)
    _add_cover(cover, pixels, r0, c0, widths)
    n = 0
    for y in range(r1 - r0):
        run = 0
        for x in range(c1 - c0):
            run += cover[y, x]
            if run > 0 and count[r0 + y, c0 + x] == 1 and free[r0 + y, c0 + x]:
                n += 1
    return n


def served_once(
    count: np.ndarray,
    free: np.ndarray,
    pixels: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    radius: float,
) -> int:
    """How many cells of the window ``lo``..``hi`` lie within ``radius`` of the (k, 2)
    ``pixels`` in it, are ``free`` and have ``count`` 1 (no other route near them)."""
    return int(_served_once(count, free, *_in_window(pixels, lo, hi), half_widths(radius)))
