"""Route geometry (numba): a route's length, whether it has a detour, the median of an
image along it, and the straight line fitted to a window of it (the pixels whose arc
length from the route's first pixel lies in ``[lo, hi]`` px: their total-least-squares
line, from the pixels' integer moments).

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


@njit(cache=True)
def _route_length(route):
    """(steps, diagonal steps) of an 8-connected route."""
    steps = 0
    diagonal = 0
    for k in range(1, route.shape[0]):
        dc = abs(route[k, 0] - route[k - 1, 0])
        dr = abs(route[k, 1] - route[k - 1, 1])
        steps += max(dc, dr)
        diagonal += min(dc, dr)
    return steps, diagonal


def route_length(route: np.ndarray) -> float:
    """The metric length (px) of an 8-connected route: :func:`extraction.graph.path_length`'s
    figure, in one compiled pass."""
    steps, diagonal = _route_length(np.ascontiguousarray(route, dtype=np.int64))
    return float((steps - diagonal) + math.sqrt(2.0) * diagonal)


@njit(cache=True)
def _median_along(values, route):
    """numpy's median (float32) of the float32 ``values`` at the route's pixels."""
    n = route.shape[0]
    v = np.empty(n, np.float32)
    for k in range(n):
        v[k] = values[route[k, 1], route[k, 0]]
    v.sort()
    if n % 2:
        return v[n // 2]
    # numpy: the mean of the two middle values, summed and divided in float32
    return np.float32(v[n // 2 - 1] + v[n // 2]) / np.float32(2.0)


def median_along(values: np.ndarray, route: np.ndarray) -> np.float32:
    """``np.median(values[route rows, route cols])`` of a float32 image along a (k, 2)
    (col, row) route, in one compiled pass (NaN for an empty route, as numpy's)."""
    if len(route) == 0:
        return np.float32(np.nan)
    median = _median_along(
        np.ascontiguousarray(values, dtype=np.float32),
        np.ascontiguousarray(route, dtype=np.int64),
    )
    return np.float32(median)  # compared as numpy compares a float32


@njit(cache=True)
def _has_detour(route):
    n = route.shape[0]
    for k in range(n - 2):
        if max(abs(route[k + 2, 0] - route[k, 0]), abs(route[k + 2, 1] - route[k, 1])) <= 1:
            return True
    keys = np.empty(n, np.int64)
    for k in range(n):
        keys[k] = (route[k, 0] << 32) + route[k, 1]  # branches.PIXEL_KEY's key: col * 2**32 + row
    keys.sort()
    return n > 1 and np.any(keys[1:] == keys[:-1])


def has_detour(route: np.ndarray) -> bool:
    """Whether the (k, 2) (col, row) route visits a pixel twice or has a pixel whose
    neighbours on it touch (8-adjacent): what :func:`extraction.branches.shortcut` cuts."""
    return bool(_has_detour(np.ascontiguousarray(route, dtype=np.int64)))
