"""Compile (or load from numba's cache) every numba kernel of the project up front.

The extraction's kernels (:mod:`extraction.warm`) and the env's shortest-path searches
(:mod:`topo_gym.algorithms`, used by ``start="spread"``) and the ``"voronoi"``
observation's pass (:mod:`topo_gym.voronoi`) compile on first use and are
cached in ``__pycache__``; ``make`` runs ``python -m topo_gym.warm`` at set-up so that
no timed run, test or first user command pays for the compilation.
"""

from __future__ import annotations

import sys
import time

from extraction.warm import compiled_among
from extraction.warm import warm as warm_extraction

from .algorithms import _farthest_points, _lower_from, distances_from
from .env import TopoPatrolEnv
from .maps import resolve
from .voronoi import _fields_kernel


def warm() -> tuple[float, list[str]]:
    """Run every kernel once; (seconds, kernels compiled rather than loaded)."""
    start = time.perf_counter()
    _, compiled = warm_extraction()
    env = TopoPatrolEnv(resolve("office"), n_agents=2, observation="voronoi")
    env.reset(seed=0)  # start="spread": the farthest-points search; the voronoi pass
    distances_from(env.layout, 0)
    kernels = (_lower_from, _farthest_points, _fields_kernel)
    compiled += compiled_among(kernels)
    return time.perf_counter() - start, compiled


def main() -> int:
    seconds, compiled = warm()
    if compiled:
        print(f"compiled {len(compiled)} numba kernels in {seconds:.1f} s (cached for later runs)")
    else:
        print(f"numba kernels loaded from the cache ({seconds:.2f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
