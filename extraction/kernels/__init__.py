"""The compiled inner loops (numba) and the 3x3 lookup tables they read.

- :mod:`.tables`: neighbourhood codes and the tables generated from their
  definitions (simple points, popcounts, branches, Zhang-Suen's deletion tests);
- :mod:`.thinning`: distance-ordered homotopic thinning;
- :mod:`.clusters`: removal of 2x2 blocks without changing connectivity;
- :mod:`.chains`: walking the skeleton's chains from vertex pixel to vertex pixel;
- :mod:`.vertices`: vertex pixels, junction clusters and their representatives;
- :mod:`.components`, :mod:`.gaps`: small blobs and holes filled, diagonal gaps plugged;
- :mod:`.holes`, :mod:`.speck_cuts`: the region's holes and each small one's cut;
- :mod:`.ridges`, :mod:`.posts`: the thinning's anchors and open-space clearance;
- :mod:`.cover`: cells within a chamfer distance of routes (frontiers, serving);
- :mod:`.lines`: route lengths, detours, median clearances and fitted lines;
- :mod:`.runs`: connected components from row runs (shared by components and holes);
- :mod:`.rewire`: a junction's route heads replaced by straight lines, if they fit.

numba's on-disk cache (``cache=True``) is keyed by each kernel's own file: a kernel
that calls one from another file (components and holes call :mod:`.runs`, clusters
call :mod:`.thinning`) keeps its cached code when only the callee's file changes.
After editing a callee, delete ``extraction/kernels/__pycache__``.

The thinning, cluster and chain kernels take arrays padded by one background pixel,
uint8 0/1, flat index ``r * w + c``; each other module states its own arrays.
"""

from .chains import walk_chains
from .clusters import remove_clusters
from .tables import (
    BRANCHES,
    DCOLS,
    DROWS,
    FOUR_NEIGHBOURS,
    OFFSETS,
    POPCOUNT,
    SIMPLE,
    ZHANG_SUEN,
    neighbour_codes,
    ring_branches,
    simple_point,
    zhang_suen_removable,
)
from .thinning import thin_ordered

__all__ = [
    "BRANCHES",
    "DCOLS",
    "DROWS",
    "FOUR_NEIGHBOURS",
    "OFFSETS",
    "POPCOUNT",
    "SIMPLE",
    "ZHANG_SUEN",
    "neighbour_codes",
    "remove_clusters",
    "ring_branches",
    "simple_point",
    "thin_ordered",
    "walk_chains",
    "zhang_suen_removable",
]
