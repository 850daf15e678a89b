"""Small 8-connected components (numba), found from the image's row runs.

A component is a maximal 8-connected set of pixels whose class is a member
(``member[class]`` true, a 256-entry uint8 table over the class values). Its area is
its pixel count; it is *flagged* when one of its pixels has a flagged class. The
components come from the shared row-run labelling (:mod:`.runs`): the work is one
read of the image plus the runs, and only the pixels of small components are written.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .runs import _row_runs


@njit(cache=True)
def _fill_small(classes, member, flagged, limit_flagged, limit_plain, value):
    """Set to ``value`` every component with area below ``limit_flagged`` (flagged)
    or ``limit_plain`` (not flagged); in place."""
    n, row, start, end, root, flag = _row_runs(classes, member, flagged, True)
    area = np.zeros(n, np.int64)
    flagged_root = np.zeros(n, np.uint8)
    for i in range(n):
        area[root[i]] += end[i] - start[i]
        flagged_root[root[i]] |= flag[i]
    for i in range(n):
        a = root[i]
        limit = limit_flagged if flagged_root[a] else limit_plain
        if area[a] < limit:
            classes[row[i], start[i] : end[i]] = value


def fill_small_components(
    classes: np.ndarray,
    member: tuple[int, ...],
    flagged: tuple[int, ...],
    limit_flagged: int,
    limit_plain: int,
    value: int,
) -> None:
    """Set ``value``, in the C-contiguous uint8 ``classes``, on every component of the
    pixels whose class is in ``member`` that is smaller than ``limit_flagged`` px if it
    has a pixel whose class is in ``flagged``, else smaller than ``limit_plain`` px."""
    tables = np.zeros((2, 256), np.uint8)
    tables[0, list(member)] = 1
    tables[1, list(flagged)] = 1
    _fill_small(classes, tables[0], tables[1], int(limit_flagged), int(limit_plain), int(value))
