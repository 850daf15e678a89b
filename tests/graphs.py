"""Hand-drawn graphs for tests: pixel routes through corners, and small graphs."""

from __future__ import annotations

import itertools

import numpy as np

from extraction.graph import MapInfo, build_graph, pixel_line


def route(*corners: tuple[int, int]) -> np.ndarray:
    """8-connected pixel path through ``corners`` (each leg straight or diagonal)."""
    out = [np.array([corners[0]], dtype=np.int64)]
    for (c0, r0), (c1, r1) in itertools.pairwise(corners):
        dc, dr = abs(c1 - c0), abs(r1 - r0)
        assert dc == 0 or dr == 0 or dc == dr, "legs must be straight/diagonal"
        out.append(pixel_line((c0, r0), (c1, r1))[1:])
    return np.vstack(out)


def four_vertex_line():
    """0 -10- 1 -20- 2 -5- 3 (px; 0.1 m/px): length 35 px = 3.5 s, out and back 7 s."""
    p = [(5, 5), (15, 5), (35, 5), (40, 5)]
    return build_graph(
        p, [(i, i + 1, route(p[i], p[i + 1])) for i in range(3)], MapInfo(50, 10, 0.1)
    )


def polygon_graph(points):
    """The cycle through ``points`` in order (straight legs)."""
    n = len(points)
    edges = [(i, (i + 1) % n, route(points[i], points[(i + 1) % n])) for i in range(n)]
    return build_graph(points, edges, MapInfo(120, 120, 0.1))


def cycle_graph():
    """5-cycle with weights 20, 30, 30, 50, 30 px: one lap = 160 px = 16 s."""
    return polygon_graph([(10, 10), (30, 10), (60, 10), (60, 40), (10, 40)])


def drawn(branches, shape: tuple[int, int]) -> np.ndarray:
    """The skeleton image of ``branches``' routes (extraction.branches.Branch)."""
    image = np.zeros(shape, dtype=bool)
    for b in branches:
        image[b.path[:, 1], b.path[:, 0]] = True
    return image
