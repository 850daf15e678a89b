"""Stage ``trace``: every branch followed from vertex to vertex; the Skeleton and its
full-map image."""

from __future__ import annotations

import numpy as np

from ..branches import Branch, Skeleton, breadth_first, walk_back
from ..kernels import walk_chains
from ..state import State


def run(state: State) -> None:
    """Sets ``branches`` and ``skeleton`` (the full-map image of the thinned region)."""
    region = state.region
    state.branches = trace_branches(
        state.thinned, state.vertex_labels, state.vertex_reps, region.top, region.left
    )
    state.skeleton = region.uncrop(state.thinned, state.free.shape)


def _cluster_route(label: np.ndarray, w: int, start: int, goal: int) -> np.ndarray:
    """Flat indices of a shortest 8-connected route from ``start`` to ``goal`` through
    the pixels of their vertex cluster (flat ``label`` of a padded image ``w`` wide)."""
    vid = label[start]
    steps = [dr * w + dc for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]
    came, _ = breadth_first(
        int(start), lambda p: (p + d for d in steps if label[p + d] == vid), int(goal)
    )
    return np.asarray(walk_back(came, int(goal)), dtype=np.int64)


def trace_branches(
    skeleton: np.ndarray, label: np.ndarray, reps: np.ndarray, top: int, left: int
) -> Skeleton:
    """Follow every branch from vertex to vertex (padded arrays; output in map pixels)."""
    w = skeleton.shape[1]
    sk = (skeleton > 0).astype(np.uint8)
    vertex_flat = np.flatnonzero(label.ravel() >= 0)
    starts, ends, flat_path, offsets = walk_chains(sk, label, vertex_flat)
    lab_flat = label.ravel()

    def to_map(idx: np.ndarray) -> np.ndarray:
        return np.stack([idx % w - 1 + left, idx // w - 1 + top], axis=1).astype(np.int64)

    rep_px = to_map(reps)
    all_pts = to_map(flat_path)  # every chain's pixels at once, sliced below
    branches: list[Branch] = []
    for k in range(len(starts)):
        seg = flat_path[offsets[k] : offsets[k + 1]]
        u = int(lab_flat[seg[0]])
        v = int(lab_flat[seg[-1]])
        pts = all_pts[offsets[k] : offsets[k + 1]]
        # Routes run from representative pixel to representative pixel; a chain that
        # leaves a junction cluster from another of its pixels is joined to the
        # representative through the cluster, so the route stays 8-connected.
        if seg[0] != reps[u]:
            pts = np.vstack([to_map(_cluster_route(lab_flat, w, reps[u], seg[0]))[:-1], pts])
        if seg[-1] != reps[v]:
            pts = np.vstack([pts, to_map(_cluster_route(lab_flat, w, seg[-1], reps[v]))[1:]])
        branches.append(Branch(u, v, pts))
    ids = lab_flat[vertex_flat]
    order = np.argsort(ids, kind="stable")
    splits = np.flatnonzero(np.diff(ids[order])) + 1
    vertex_pixels = np.split(to_map(vertex_flat[order]), splits)
    positions = [(int(c), int(r)) for c, r in rep_px]
    return Skeleton(positions, branches, vertex_pixels)
