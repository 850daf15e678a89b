"""Stage ``trace``: every branch followed from vertex to vertex; the Skeleton and its
full-map image."""

from __future__ import annotations

from itertools import pairwise

import numpy as np

from ..branches import Branch, Skeleton
from ..kernels import walk_chains
from ..kernels.chains import to_representatives
from ..state import State


def run(state: State) -> None:
    """Sets ``branches`` and ``skeleton`` (the full-map image of the thinned region)."""
    region = state.region
    state.branches = trace_branches(
        state.thinned, state.vertex_labels, state.vertex_reps, region.top, region.left
    )
    state.skeleton = region.uncrop(state.thinned, state.free.shape)


def trace_branches(
    skeleton: np.ndarray, label: np.ndarray, reps: np.ndarray, top: int, left: int
) -> Skeleton:
    """Follow every branch from vertex to vertex (padded arrays; output in map pixels).

    Routes run from representative pixel to representative pixel; a chain that
    leaves a junction cluster from another of its pixels is joined to the
    representative through the cluster, so the route stays 8-connected.
    """
    w = skeleton.shape[1]
    sk = skeleton if skeleton.dtype == np.uint8 else (skeleton > 0).astype(np.uint8)
    vertex_flat = np.flatnonzero(label.ravel() >= 0)
    _, _, chain_path, chain_offsets = walk_chains(sk, label, vertex_flat)
    flat_path, offsets = to_representatives(label, reps, chain_path, chain_offsets)
    lab_flat = label.ravel()

    def to_map(idx: np.ndarray) -> np.ndarray:
        return np.stack([idx % w - 1 + left, idx // w - 1 + top], axis=1).astype(np.int64)

    all_pts = to_map(flat_path)  # every route's pixels at once, sliced below
    us = lab_flat[flat_path[offsets[:-1]]].tolist()
    vs = lab_flat[flat_path[offsets[1:] - 1]].tolist()
    bounds = offsets.tolist()
    branches = [
        Branch(u, v, all_pts[bounds[k] : bounds[k + 1]])
        for k, (u, v) in enumerate(zip(us, vs, strict=True))
    ]
    ids = lab_flat[vertex_flat]
    order = np.argsort(ids, kind="stable")
    cuts = [0, *(np.flatnonzero(np.diff(ids[order])) + 1).tolist(), len(order)]
    pixels = to_map(vertex_flat[order])
    vertex_pixels = [pixels[a:b] for a, b in pairwise(cuts)]
    positions = [(int(c), int(r)) for c, r in to_map(reps).tolist()]
    return Skeleton(positions, branches, vertex_pixels)
