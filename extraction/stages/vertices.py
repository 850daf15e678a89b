"""Stage ``vertices``: dead ends (one skeleton neighbour) and junctions (three or more,
8-adjacent junction pixels being one vertex) labelled on the skeleton."""

from __future__ import annotations

import cv2
import numpy as np

from ..kernels.vertices import label_vertices
from ..state import State


def run(state: State) -> None:
    """Sets ``vertex_labels`` and ``vertex_reps``."""
    state.vertex_labels, state.vertex_reps = detect_vertices(state.thinned)


def detect_vertices(skeleton: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertex labelling of a padded 0/1 skeleton (Algorithm 1 of the paper).

    Dead ends have one skeleton neighbour, junctions three or more; 8-adjacent
    junction pixels form one vertex; a component with no such pixel (a bare
    loop) gets a vertex at its first pixel in raster order; an isolated pixel
    is a vertex of degree 0. Returns (label image int32, -1 = not a vertex,
    representative flat pixel index per vertex).
    """
    label, n_vertices, reps, bare = label_vertices(skeleton)
    if len(bare) > 1:
        # bare loops are numbered in the order of OpenCV's component labels
        _, comp = cv2.connectedComponents((skeleton > 0).astype(np.uint8), connectivity=8)
        bare = bare[np.argsort(comp.ravel()[bare], kind="stable")]
    label.ravel()[bare] = np.arange(n_vertices, n_vertices + len(bare), dtype=np.int32)
    return label, np.concatenate([reps, bare])
