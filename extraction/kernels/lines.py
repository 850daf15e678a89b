"""The straight line fitted to a window of a route (numba): the pixels whose arc length
from the route's first pixel lies in ``[lo, hi]`` px, and their total-least-squares
line, from the pixels' integer moments.

A route is a (k, 2) int64 ``(col, row)`` 8-connected pixel path; a step to a
4-neighbour is 1 px long, a diagonal one sqrt(2).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _fit_window(route, lo, hi):
    """(count, first, centre col, centre row, direction col, direction row) of the
    window's pixels: how many, the index of the first, their mean and the unit
    direction of their principal axis ((1, 0) where they have none)."""
    s = 0.0
    n = 0
    first = -1
    sx = sy = sxx = syy = sxy = 0
    for k in range(route.shape[0]):
        if k > 0:
            dc = abs(route[k, 0] - route[k - 1, 0])
            dr = abs(route[k, 1] - route[k - 1, 1])
            s += math.sqrt(2.0) if min(dc, dr) > 0 else 1.0
        if s > hi:
            break
        if s >= lo:
            if first < 0:
                first = k
            x = route[k, 0]
            y = route[k, 1]
            n += 1
            sx += x
            sy += y
            sxx += x * x
            syy += y * y
            sxy += x * y
    if n == 0:
        return 0, -1, 0.0, 0.0, 1.0, 0.0
    # n^2 x the scatter matrix [[a, b], [b, c]], exact in integers
    a = float(n * sxx - sx * sx)
    c = float(n * syy - sy * sy)
    b = float(n * sxy - sx * sy)
    half = 0.5 * (a - c)
    big = 0.5 * (a + c) + math.sqrt(half * half + b * b)  # the larger eigenvalue
    if a >= c:
        ux, uy = big - c, b
    else:
        ux, uy = b, big - a
    norm = math.hypot(ux, uy)
    if norm == 0.0:
        ux, uy, norm = 1.0, 0.0, 1.0
    return n, first, sx / n, sy / n, ux / norm, uy / norm


def fit_window(route: np.ndarray, lo: float, hi: float):
    """:func:`_fit_window` of a route of any int dtype or layout."""
    return _fit_window(np.ascontiguousarray(route, dtype=np.int64), float(lo), float(hi))
