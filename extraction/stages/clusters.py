"""Stage ``clusters``: no 2x2 block of skeleton pixels remains; connectivity unchanged."""

from __future__ import annotations

import numpy as np

from ..kernels import remove_clusters as remove_blocks
from ..kernels.clusters import MAX_ROUNDS
from ..state import Region, State


def run(state: State) -> None:
    """Replaces ``thinned`` by the skeleton without 2x2 blocks."""
    state.thinned = remove_clusters(
        state.thinned, state.region, state.dist, state.params.clusters.max_rounds
    )


def remove_clusters(
    skeleton: np.ndarray, region: Region, dist: np.ndarray, max_rounds: int = MAX_ROUNDS
) -> np.ndarray:
    """No 2x2 block remains; connectivity unchanged (padded arrays). Returns a new array.

    The one exception: a block that cannot go without cutting a branch, where no
    free cell lies beside it (two 1-px diagonal corridors crossing), stays and
    becomes one junction vertex.
    """
    return remove_blocks(skeleton, region.mask, region.crop(dist), max_rounds)
