"""Chain walking (numba): the pixel routes between vertex pixels of a skeleton.

Arrays are padded by one background pixel (see :mod:`.thinning`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .tables import DCOLS, DROWS


@njit(cache=True)
def _walk_chains(img, label, vertex_pixels, drows, dcols):
    """Trace every chain of non-vertex pixels between vertex pixels.

    Every non-vertex skeleton pixel has exactly two skeleton neighbours, so a
    walk is deterministic. Returns (u_pixel, v_pixel, flat path pixels, offsets).
    """
    h, w = img.shape
    visited = np.zeros(h * w, dtype=np.uint8)
    starts = []
    ends = []
    path = []
    offsets = [0]
    for t in range(vertex_pixels.shape[0]):
        q = vertex_pixels[t]
        qr = q // w
        qc = q - qr * w
        for k in range(8):
            nr = qr + drows[k]
            nc = qc + dcols[k]
            n = nr * w + nc
            if not img[nr, nc]:
                continue
            if label[nr, nc] >= 0:
                # direct vertex-to-vertex step: emitted once, from the smaller pixel index
                if label[nr, nc] != label[qr, qc] and q < n:
                    starts.append(q)
                    ends.append(n)
                    path.append(q)
                    path.append(n)
                    offsets.append(len(path))
                continue
            if visited[n]:
                continue
            path.append(q)
            prev = q
            cur = n
            while True:
                path.append(cur)
                visited[cur] = 1
                cr = cur // w
                cc = cur - cr * w
                nxt = -1
                vert = -1
                for j in range(8):
                    mr = cr + drows[j]
                    mc = cc + dcols[j]
                    m = mr * w + mc
                    if not img[mr, mc] or m == prev:
                        continue
                    if label[mr, mc] >= 0:
                        if vert < 0 or j % 2 == 0:
                            vert = m
                    elif not visited[m]:
                        nxt = m
                if nxt >= 0 and vert < 0:
                    prev = cur
                    cur = nxt
                    continue
                if vert < 0:
                    vert = q  # closed on itself (cannot happen on a valid labelling)
                path.append(vert)
                starts.append(q)
                ends.append(vert)
                offsets.append(len(path))
                break
    return (
        np.array(starts, dtype=np.int64),
        np.array(ends, dtype=np.int64),
        np.array(path, dtype=np.int64),
        np.array(offsets, dtype=np.int64),
    )


def walk_chains(img: np.ndarray, label: np.ndarray, vertex_pixels: np.ndarray):
    """Python entry for :func:`_walk_chains` (padded uint8 img, int32 label, -1 = not a vertex)."""
    return _walk_chains(img, label, vertex_pixels.astype(np.int64), DROWS, DCOLS)
