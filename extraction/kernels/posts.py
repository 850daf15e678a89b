"""Distance to the nearest of a few points, only where it can be below a bound (numba):
the clearance map the thinning orders by once virtual posts stand in open space.

``lower_to_points(values, points, radius)`` lowers every cell of ``values`` within
``radius`` of a point to its Euclidean distance to that point (float32 of the exact
square root), point by point: the cells farther than ``radius`` from every point keep
their value, which is right wherever ``values`` <= ``radius``. That costs the points
times their disc, where a distance transform costs a few passes over the whole image.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def _lower_to_points(values, points, radius):
    h, w = values.shape
    reach = int(math.floor(radius))
    r2 = radius * radius
    for k in range(points.shape[0]):
        pr, pc = points[k, 0], points[k, 1]
        for r in range(max(pr - reach, 0), min(pr + reach + 1, h)):
            dr = r - pr
            for c in range(max(pc - reach, 0), min(pc + reach + 1, w)):
                dc = c - pc
                sq = dr * dr + dc * dc
                if sq > r2:
                    continue
                d = np.float32(math.sqrt(sq))
                if d < values[r, c]:
                    values[r, c] = d


def lower_to_points(values: np.ndarray, points: np.ndarray, radius: float) -> None:
    """In place: each cell of the float32 image ``values`` within ``radius`` of one of the
    (k, 2) (row, col) ``points`` becomes min(its value, its distance to that point)."""
    if values.dtype != np.float32:
        raise ValueError(f"lower_to_points: values must be float32, not {values.dtype}")
    _lower_to_points(values, np.ascontiguousarray(points, dtype=np.int64), float(radius))
