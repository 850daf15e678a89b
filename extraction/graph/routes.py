"""Route geometry of many edges at once, for :func:`~.model.build_graph`: the paths'
lengths and the pixel each end's compass direction is read from.

:func:`path_lengths` is :func:`~.model.path_length` for many paths (integer step counts);
the direction pixels are those :func:`~.model.arc_lengths` finds, bit for bit: arc
lengths summed step by step in path order from each end.
"""

from __future__ import annotations

import math

import numpy as np


def path_lengths(paths: list[np.ndarray]) -> tuple[list[int], list[float]]:
    """(pixel steps, metric length in px) of every 8-connected pixel path: the steps
    counted in integers, the length straight steps + sqrt(2) x diagonal ones."""
    sizes = np.array([len(p) for p in paths], dtype=np.int64)
    pixels = np.concatenate([*paths, np.zeros((0, 2), np.int64)]).astype(np.int64)
    step = np.abs(np.diff(pixels, axis=0))
    chebyshev, diagonal = step.max(axis=1), step.min(axis=1)
    # per path, the sums over its own steps (a path of k pixels has k - 1)
    first = np.cumsum(sizes) - sizes
    last = np.maximum(first + sizes - 1, first)
    total = np.concatenate([[0], np.cumsum(chebyshev)])
    diag = np.concatenate([[0], np.cumsum(diagonal)])
    cheb_sum, diag_sum = total[last] - total[first], diag[last] - diag[first]
    straight_sum = cheb_sum - diag_sum
    lengths = [float(s + math.sqrt(2.0) * d) for s, d in zip(straight_sum, diag_sum, strict=True)]
    return cheb_sum.tolist(), lengths


def end_offsets(
    positions: list[tuple[int, int]],
    ends: np.ndarray,
    paths: list[np.ndarray],
    direction_lookahead: int,
    direction_px: float | None,
) -> np.ndarray:
    """(E, 2, 2) float: per edge and end (u, v), the (dcol, drow) from the end's vertex to
    the path pixel that gives its direction (:func:`~.model.build_graph`; the other vertex
    where that is the vertex itself)."""
    sizes = np.array([len(p) for p in paths], dtype=np.int64)
    pixels = np.concatenate([*paths, np.zeros((0, 2), np.int64)]).astype(np.int64)
    first = np.cumsum(sizes) - sizes
    if direction_px is None:
        j = np.minimum(direction_lookahead, sizes - 1)
        j = np.stack([j, j], axis=1)
    else:
        j = np.minimum(steps_within(pixels, first, sizes, direction_px), (sizes - 1)[:, None])
    at = np.stack([first + j[:, 0], first + sizes - 1 - j[:, 1]], axis=1)
    pos = np.asarray(positions, dtype=float).reshape(-1, 2)
    origin = pos[ends]
    offset = np.where((j > 0)[:, :, None], pixels[at] - origin, 0.0)
    # degenerate (vertex on its own route pixel): the far end
    still = (offset == 0).all(axis=2)
    far = pos[ends[:, ::-1]] - origin
    return np.where(still[:, :, None], far, offset)


def steps_within(
    pixels: np.ndarray, first: np.ndarray, sizes: np.ndarray, along: float
) -> np.ndarray:
    """(E, 2) int: per path (``sizes`` pixels from ``first`` in ``pixels``) and end, the
    first index from that end whose :func:`~.model.arc_lengths` reaches ``along``, as
    ``np.searchsorted`` finds it (the path's size if none does): the same sums in the
    same order. A step is at least 1 px, so ``ceil(along)`` steps decide."""
    m = int(min(max(math.ceil(along), 0), max(int(sizes.max(initial=1)) - 1, 0)))
    t = np.arange(m)
    inside = t[None, :] + 1 < sizes[:, None]
    columns = []
    for a, b in (
        (first[:, None] + t, first[:, None] + t + 1),
        (first[:, None] + sizes[:, None] - 1 - t, first[:, None] + sizes[:, None] - 2 - t),
    ):
        a, b = np.where(inside, a, 0), np.where(inside, b, 0)
        diagonal = np.abs(pixels[b] - pixels[a]).min(axis=2) > 0
        step = np.where(inside, np.where(diagonal, np.sqrt(2.0), 1.0), np.inf)
        arc = np.concatenate([np.zeros((len(sizes), 1)), np.cumsum(step, axis=1)], axis=1)
        columns.append((arc < along).sum(axis=1))
    return np.stack(columns, axis=1)
