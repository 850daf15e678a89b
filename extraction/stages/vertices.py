"""Stage ``vertices``: dead ends (one skeleton neighbour) and junctions (three or more,
8-adjacent junction pixels being one vertex) labelled on the skeleton."""

from __future__ import annotations

import cv2
import numpy as np

from ..kernels import POPCOUNT, neighbour_codes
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
    sk = skeleton > 0
    count = POPCOUNT[neighbour_codes(sk)]
    special = sk & (count != 2)
    n_lab, lab = cv2.connectedComponents((sk & (count > 2)).astype(np.uint8), connectivity=8)
    # Junction pixels cluster together; dead ends and isolated pixels are their own
    # (even when 8-adjacent to a junction or to each other).
    lab = lab.ravel().astype(np.int64) - 1
    ends = np.flatnonzero((sk & (count < 2)).ravel())
    lab[ends] = np.arange(n_lab - 1, n_lab - 1 + len(ends))
    # Number vertices in raster order of their first pixel.
    on = np.flatnonzero(lab >= 0)
    _, first = np.unique(lab[on], return_index=True)
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first)] = np.arange(len(first))
    lab[on] = rank[lab[on]]
    label = lab.reshape(sk.shape).astype(np.int32)
    n_vertices = len(first)
    # Bare loops: skeleton components without any vertex pixel.
    n_comp, comp = cv2.connectedComponents(sk.astype(np.uint8), connectivity=8)
    has_vertex = np.zeros(n_comp, dtype=bool)
    has_vertex[comp[special]] = True
    has_vertex[0] = True
    flat_comp = comp.ravel()
    if not has_vertex.all():
        order = np.flatnonzero(sk.ravel())
        first = np.full(n_comp, -1, dtype=np.int64)
        comps_in_order = flat_comp[order]
        # first pixel (raster order) of each component
        uniq, idx = np.unique(comps_in_order, return_index=True)
        first[uniq] = order[idx]
        for c in np.flatnonzero(~has_vertex):
            label.ravel()[first[c]] = n_vertices
            n_vertices += 1
    label[~sk] = -1
    # Representative: the cluster pixel nearest the cluster's centroid.
    flat = np.flatnonzero(label.ravel() >= 0)
    ids = label.ravel()[flat]
    w = skeleton.shape[1]
    rows, cols = flat // w, flat % w
    cnt = np.bincount(ids, minlength=n_vertices)
    mr = np.bincount(ids, rows, minlength=n_vertices) / cnt
    mc = np.bincount(ids, cols, minlength=n_vertices) / cnt
    d2 = (rows - mr[ids]) ** 2 + (cols - mc[ids]) ** 2
    order = np.lexsort((flat, d2, ids))
    first_of_id = np.flatnonzero(np.r_[True, ids[order][1:] != ids[order][:-1]])
    reps = flat[order][first_of_id]
    return label, reps
