"""The compiled inner loops (numba) and the 3x3 lookup tables they read.

- :mod:`.tables`: neighbourhood codes and the tables generated from their
  definitions (simple points, popcounts, branches, Zhang-Suen's deletion tests);
- :mod:`.thinning`: distance-ordered homotopic thinning;
- :mod:`.clusters`: removal of 2x2 blocks without changing connectivity;
- :mod:`.chains`: walking the skeleton's chains from vertex pixel to vertex pixel.

Arrays are padded by one background pixel, uint8 0/1, flat index ``r * w + c``.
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
