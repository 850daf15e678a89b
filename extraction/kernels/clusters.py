"""Cluster removal (numba): no 2x2 block of skeleton pixels, connectivity unchanged.

Arrays are padded by one background pixel, uint8 0/1 (see :mod:`.thinning`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .tables import DCOLS, DROWS, POPCOUNT, SIMPLE
from .thinning import ring_code

#: passes over the image before giving up (each pass removes every block it can; a
#: skeleton needs one or two)
MAX_ROUNDS = 50


@njit(cache=True)
def _remove_clusters(img, free, priority, simple, popcount, drows, dcols, max_rounds):
    h, w = img.shape
    for _ in range(max_rounds):
        changed = 0
        for r in range(1, h - 2):
            for c in range(1, w - 2):
                if not (img[r, c] and img[r + 1, c] and img[r, c + 1] and img[r + 1, c + 1]):
                    continue
                # Try the block's pixels from lowest clearance up: drop a simple one.
                best_r, best_c, best_p = -1, -1, np.float32(1e30)
                for dr in range(2):
                    for dc in range(2):
                        rr = r + dr
                        cc = c + dc
                        code = ring_code(img, rr, cc, drows, dcols)
                        if simple[code] and popcount[code] >= 2 and priority[rr, cc] < best_p:
                            best_r, best_c, best_p = rr, cc, priority[rr, cc]
                if best_r >= 0:
                    img[best_r, best_c] = 0
                    changed += 1
                    continue
                # No simple pixel (e.g. four branches leaving the block's corners):
                # move one corner's branch onto a bridging pixel beside the block.
                fixed = False
                for dr in range(2):
                    if fixed:
                        break
                    for dc in range(2):
                        pr = r + dr
                        pc = c + dc
                        sr = -1 if dr == 0 else 1  # outward diagonal from the block
                        sc = -1 if dc == 0 else 1
                        qr = pr + sr
                        qc = pc + sc
                        if not img[qr, qc]:
                            continue
                        # bridges: the two pixels 4-adjacent to both p and q
                        for br, bc in ((pr, qc), (qr, pc)):
                            if img[br, bc] or not free[br, bc]:
                                continue
                            img[pr, pc] = 0
                            img[br, bc] = 1
                            fixed = True
                            break
                        if fixed:
                            break
                if fixed:
                    changed += 1
        if changed == 0:
            return


def remove_clusters(
    skeleton: np.ndarray, free: np.ndarray, priority: np.ndarray, max_rounds: int = MAX_ROUNDS
) -> np.ndarray:
    """Remove every 2x2 block of a padded uint8 skeleton without changing connectivity.

    Returns a new array. A block none of whose pixels is simple, with no free
    cell beside it to re-route a branch (two 1-px diagonal corridors crossing),
    stays; it then becomes one junction vertex. ``max_rounds``: passes at most.
    """
    img = skeleton.astype(np.uint8).copy()
    _remove_clusters(
        img,
        free.astype(np.uint8),
        priority.astype(np.float32),
        SIMPLE,
        POPCOUNT,
        DROWS,
        DCOLS,
        int(max_rounds),
    )
    return img
