"""Diagonal-gap plugging (numba): cells that touch only at a corner.

A 2x2 window (a b / c d) of a uint8 class image is a *corner contact* when it is
free on one diagonal only (a and d free, b and c not, or b and c free, a and d
not). Plugging gives both free cells of every contact the plug class, in passes:
each pass finds the contacts among the windows as they stand, then plugs them all
at once. The first pass looks at every window, the next ones only at the windows
that hold a cell just plugged.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _contact(classes, r, c, free):
    """1 if window (r, c) is free on its main diagonal only, 2 if on the other
    only, else 0."""
    a = classes[r, c] == free
    b = classes[r, c + 1] == free
    cc = classes[r + 1, c] == free
    d = classes[r + 1, c + 1] == free
    if a and d and not b and not cc:
        return 1
    if b and cc and not a and not d:
        return 2
    return 0


@njit(cache=True)
def _add_plugs(plugs, kind, r, c, w):
    """Append the flat indices of the free cells of a contact (``kind`` 1 or 2)."""
    if kind == 1:
        plugs.append(r * w + c)
        plugs.append((r + 1) * w + c + 1)
    else:
        plugs.append(r * w + c + 1)
        plugs.append((r + 1) * w + c)


@njit(cache=True)
def _plug_gaps(classes, free, plug):
    """Plug every corner contact, pass after pass until none is left; in place."""
    h, w = classes.shape
    plugs = [np.int64(0) for _ in range(0)]
    for r in range(h - 1):
        # a contact has one free cell in each of its columns, and they are not level
        top = classes[r, 0] == free
        bottom = classes[r + 1, 0] == free
        for c in range(w - 1):
            top_next = classes[r, c + 1] == free
            bottom_next = classes[r + 1, c + 1] == free
            if (top != bottom) & (top_next != bottom_next) & (top != top_next):
                _add_plugs(plugs, 1 if top else 2, r, c, w)
            top = top_next
            bottom = bottom_next
    while len(plugs):
        plugged = [np.int64(0) for _ in range(0)]
        for p in plugs:
            r = p // w
            c = p - r * w
            if classes[r, c] == free:
                classes[r, c] = plug
                plugged.append(p)
        plugs = [np.int64(0) for _ in range(0)]
        for p in plugged:
            r = p // w
            c = p - r * w
            for wr in range(max(r - 1, 0), min(r, h - 2) + 1):
                for wc in range(max(c - 1, 0), min(c, w - 2) + 1):
                    kind = _contact(classes, wr, wc, free)
                    if kind:
                        _add_plugs(plugs, kind, wr, wc, w)


def plug_gaps(classes: np.ndarray, free: int, plug: int) -> None:
    """Plug every corner contact between cells that are not ``free`` with ``plug``, in
    the C-contiguous uint8 ``classes``."""
    if classes.shape[0] < 2 or classes.shape[1] < 2:
        return  # no 2x2 window
    _plug_gaps(classes, int(free), int(plug))
