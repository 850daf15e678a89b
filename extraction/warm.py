"""Compile (or load from numba's on-disk cache) every extraction kernel up front.

numba compiles a kernel the first time it is called and caches the machine code in
``__pycache__`` beside the source (``cache=True``), so only a fresh checkout's first
extraction pays for compilation (seconds, against a fraction of a second later).
:func:`warm` runs the whole pipeline on a tiny drawn map so that the cost is paid at
set-up (``make`` runs ``python -m topo_gym.warm``, which calls it) and not inside a timed
extraction; :func:`compiled_kernels` says which kernels this process compiled.
"""

from __future__ import annotations

import time

import numpy as np

from .kernels.chains import _to_representatives, _walk_chains
from .kernels.clusters import _remove_clusters
from .kernels.components import _fill_small
from .kernels.cover import _add_within, _served_alone, _served_once, served_alone, served_once
from .kernels.gaps import _plug_gaps
from .kernels.holes import _holes, _label_box
from .kernels.lines import _fit_window, _has_detour, _median_along, _route_length, median_along
from .kernels.posts import _lower_to_points, lower_to_points
from .kernels.rewire import _rewire
from .kernels.ridges import _ridges
from .kernels.speck_cuts import _narrowest_cuts
from .kernels.thinning import _priority_order, _thin
from .kernels.vertices import _label_vertices
from .pipeline import extract
from .route_edit import rewire
from .stages.region import cut_speck_loops

#: the numba entry points of the extraction (their callees compile with them)
KERNELS = (
    _fill_small,
    _plug_gaps,
    _priority_order,
    _thin,
    _remove_clusters,
    _label_vertices,
    _walk_chains,
    _to_representatives,
    _add_within,
    _served_once,
    _served_alone,
    _fit_window,
    _holes,
    _label_box,
    _narrowest_cuts,
    _ridges,
    _rewire,
    _route_length,
    _median_along,
    _has_detour,
    _lower_to_points,
)


def compiled_kernels() -> list[str]:
    """Names of the kernels this process compiled rather than loaded from the cache."""
    return compiled_among(KERNELS)


def compiled_among(kernels) -> list[str]:
    """Names of those numba ``kernels`` this process compiled rather than loaded."""
    return [k.py_func.__name__ for k in kernels if sum(k.stats.cache_misses.values())]


def _tiny_map() -> np.ndarray:
    """A free cross in a walled square: every stage and kernel has work on it."""
    free = np.zeros((48, 48), bool)
    free[6:42, 20:28] = True
    free[20:28, 6:42] = True
    free[10:16, 8:16] = True  # a room: a loop and a dead end
    free[12:14, 16:20] = True
    return free


def warm() -> tuple[float, list[str]]:
    """Run every kernel once; returns (seconds taken, kernels that had to be compiled)."""
    start = time.perf_counter()
    extract(_tiny_map(), "plan", resolution=0.05)
    extract(_tiny_map(), resolution=0.05)
    # a frontier cut-back is judged by served_alone: the tiny map has no unknown space
    route = np.array([[20, 6], [21, 7]], dtype=np.int64)
    served_alone(_tiny_map(), 3.0, route, route[1:])
    served_once(np.ones((48, 48), np.int32), _tiny_map(), route, route[0], route[1] + 1, 3.0)
    # and a speck's cut needs a corridor wider than the robot's clearance round it
    corridor = np.zeros((9, 15), bool)
    corridor[1:8, 1:14] = True
    corridor[3, 6] = False
    cut_speck_loops(corridor, ~corridor, 5)
    # a junction's lines redrawn (the tiny map's junctions stay where they are)
    rewire(np.zeros((48, 48), bool), np.zeros((48, 48), np.int32), _tiny_map(), [route], [route])
    # a narrow dead end's median clearance, and posts in open space: the tiny map has none
    median_along(np.zeros((2, 2), np.float32), np.array([[0, 0], [1, 1]]))
    # (the thinning passes a window of the clearance map: a view, not a contiguous array)
    lower_to_points(np.zeros((4, 6), np.float32)[:, 1:5], np.array([[1, 1]]), 2.0)
    return time.perf_counter() - start, compiled_kernels()
