"""Diagonal-gap plugging (kernels.gaps), against whole-image passes and by hand."""

from __future__ import annotations

import numpy as np

from extraction.kernels.gaps import plug_gaps


def _by_full_passes(classes, free, plug):
    out = classes.copy()
    while True:
        f = out == free
        a, b, c, d = f[:-1, :-1], f[:-1, 1:], f[1:, :-1], f[1:, 1:]
        main, anti = a & d & ~b & ~c, b & c & ~a & ~d
        plugs = np.zeros_like(f)
        plugs[:-1, :-1] |= main
        plugs[1:, 1:] |= main
        plugs[:-1, 1:] |= anti
        plugs[1:, :-1] |= anti
        if not plugs.any():
            return out
        out[plugs] = plug


def test_plug_gaps_by_hand():
    classes = np.array([[0, 2, 0], [2, 0, 0], [0, 0, 0]], dtype=np.uint8)
    plug_gaps(classes, 0, 2)
    # the free cells (0,0) and (1,1) of the one contact are plugged; that makes no other
    np.testing.assert_array_equal(classes, [[2, 2, 0], [2, 2, 0], [0, 0, 0]])


def test_plug_gaps_matches_full_passes():
    rng = np.random.default_rng(4)
    for _ in range(300):
        h, w = rng.integers(1, 40, 2)
        classes = rng.choice(3, size=(h, w), p=rng.dirichlet([2, 1, 1])).astype(np.uint8)
        expected = _by_full_passes(classes, 0, 2)
        plug_gaps(classes, 0, 2)
        np.testing.assert_array_equal(classes, expected)
