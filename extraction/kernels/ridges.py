"""Medial-axis ("ridge") pixels of a clearance map (numba), looked for only where a mask
is set: the anchors the distance-ordered thinning keeps.

A pixel is a ridge pixel if its clearance is a maximum across one of the four
directions (strictly above the pixel behind, at least the pixel ahead: one pixel wide
on flat two-pixel ridges), the central-difference gradient of the clearance is at most
a bound (1 on a slope, ~0 between parallel walls, 0.71 on the bisector of a
right-angle corner, so that shallow wall kinks sprout no branches) and the clearance is
at least a minimum. The arithmetic is float32, as numpy's on a float32 map.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: the four directions (drow, dcol) a ridge is looked for across
ACROSS = np.array([[0, 1], [1, 0], [1, 1], [1, -1]], dtype=np.int64)


@njit(cache=True)
def _ridges(dist, mask, min_clearance, max_gradient_sq, across):
    """bool: the ``mask`` pixels (none on the border) that are ridge pixels of the
    float32 ``dist``; ``min_clearance`` and ``max_gradient_sq`` are float32."""
    h, w = dist.shape
    out = np.zeros((h, w), np.bool_)
    half = np.float32(0.5)
    for r in range(1, h - 1):
        for c in range(1, w - 1):
            if not mask[r, c]:
                continue
            d = dist[r, c]
            if not d >= min_clearance:
                continue
            gx = (dist[r, c + 1] - dist[r, c - 1]) * half
            gy = (dist[r + 1, c] - dist[r - 1, c]) * half
            if not gx * gx + gy * gy <= max_gradient_sq:
                continue
            for k in range(across.shape[0]):
                dr, dc = across[k, 0], across[k, 1]
                if d > dist[r - dr, c - dc] and d >= dist[r + dr, c + dc]:
                    out[r, c] = True
                    break
    return out


def ridge_pixels(
    dist: np.ndarray, mask: np.ndarray, min_clearance: float, max_gradient: float
) -> np.ndarray:
    """bool: the pixels of ``mask`` (False along the border) that are ridge pixels of
    ``dist``, with clearance >= ``min_clearance`` and gradient <= ``max_gradient``."""
    if mask.shape != dist.shape:
        raise ValueError(f"ridge_pixels: mask {mask.shape} and dist {dist.shape} differ in shape")
    if mask.size and (mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any()):
        raise ValueError("ridge_pixels: the mask must be False along the border (pad it)")
    return _ridges(
        np.ascontiguousarray(dist, dtype=np.float32),
        np.ascontiguousarray(mask, dtype=np.bool_),
        np.float32(min_clearance),
        np.float32(max_gradient * max_gradient),
        ACROSS,
    )
