"""Stage ``thin``: the region thinned to a skeleton, distance-ordered with medial
anchors (``thinning: ordered``) or by EVG-THIN's Zhang-Suen sub-steps."""

from __future__ import annotations

import cv2
import numpy as np

from ..errors import ExtractionError
from ..kernels import ZHANG_SUEN, neighbour_codes, thin_ordered
from ..kernels.posts import lower_to_points
from ..kernels.ridges import ridge_pixels
from ..params import ThinParams
from ..state import Region, State
from .region import exact_distances

#: with max_distance S, pixels at S + this (px) or farther from obstacles are cut out:
#: the band kept, S to S + 1.5, is wider than a diagonal step (sqrt 2), so the skeleton
#: following the walls at S stays 8-connected
OPEN_AREA_MARGIN_PX = 1.5


def run(state: State) -> None:
    """Sets ``thinned`` (padded uint8 skeleton of the region's crop) and the images
    ``thinned`` and (if there are any) ``posts``; ExtractionError if max_distance
    leaves no skeleton."""
    p = state.params.thin
    region, dist = state.region, state.dist
    if p.open_space_m > 0:
        posts = open_space_posts(
            region.crop(dist),
            region.mask,
            state.px(p.open_space_m),
            state.px(p.open_space_clearance_m),
        )
        if len(posts):
            region, dist = with_posts(region, dist, posts)
            shown = np.zeros(region.mask.shape, dtype=np.uint8)
            shown[posts[:, 1], posts[:, 0]] = 1
            state.images["posts"] = state.region.uncrop(shown, state.free.shape)
    if p.method == "zhang-suen":
        skeleton = thin_zhang_suen(region, dist, p.max_distance)
    else:
        skeleton = thin(region, dist, p.max_distance, p.anchor_clearance, p.anchor_gradient)
    if not skeleton.any():
        raise ExtractionError(
            f"{state.name}: no skeleton left: max_distance={p.max_distance} cuts out every "
            f"free cell (none lies within max_distance + {OPEN_AREA_MARGIN_PX:g} px of an "
            "obstacle)"
        )
    state.thinned = skeleton
    state.images["thinned"] = state.region.uncrop(skeleton, state.free.shape)


def open_space_posts(
    dist: np.ndarray, mask: np.ndarray, spacing: float, min_clearance: float
) -> np.ndarray:
    """(k, 2) (col, row) pixels of ``mask`` for virtual posts in open space: on a square
    lattice of ``spacing`` px, each lattice cell's post at its centre if that pixel's
    clearance (``dist``) exceeds ``min_clearance``, else at the cell's pixel of largest
    clearance if that does; posts closer than half a spacing to a post of larger
    clearance go. The skeleton then runs between the posts and the walls, within
    about half a spacing of every free cell of a hall."""
    step = max(int(round(spacing)), 2)
    h, w = dist.shape
    # only lattice cells with a region pixel clear enough can hold a post
    hot_r, hot_c = np.nonzero(mask & (dist > min_clearance))
    if not len(hot_r):
        return np.zeros((0, 2), np.int64)
    hot = np.unique((hot_r // step) * (-(-w // step)) + hot_c // step)
    cy, cx = hot // (-(-w // step)), hot % (-(-w // step))
    # each cell's pixels, row by row (k = dy * step + dx), 0 off the map or the mask
    k = np.arange(step * step)
    rows = cy[:, None] * step + k // step
    cols = cx[:, None] * step + k % step
    on = (rows < h) & (cols < w)
    rr, cc = np.minimum(rows, h - 1), np.minimum(cols, w - 1)
    cells = np.where(on & mask[rr, cc], dist[rr, cc], 0).astype(np.float32)
    best = cells.argmax(axis=1)
    centre = (step // 2) * step + step // 2
    pick = np.where(cells[:, centre] > min_clearance, centre, best)
    value = cells[np.arange(len(cells)), pick]
    keep = value > min_clearance
    cy, cx, pick, value = cy[keep], cx[keep], pick[keep], value[keep]
    if not len(cy):
        return np.zeros((0, 2), np.int64)
    rows, cols = cy * step + pick // step, cx * step + pick % step
    order = np.argsort(-value, kind="stable")
    pts = np.stack([cols, rows], axis=1)[order]
    cell = np.stack([cy, cx], axis=1)[order]
    # two posts closer than half a spacing lie in the same or neighbouring lattice cells,
    # each of which holds one post: a pass over the posts (not pixels), 8 checks each
    kept_at: dict[tuple[int, int], int] = {}
    kept: list[int] = []
    for i, (y, x) in enumerate(cell.tolist()):
        close = False
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                j = kept_at.get((y + dy, x + dx))
                if j is not None and np.hypot(*(pts[j] - pts[i])) < step / 2:
                    close = True
        if not close:
            kept_at[(y, x)] = i
            kept.append(i)
    return pts[kept].astype(np.int64)


def with_posts(region: Region, dist: np.ndarray, posts: np.ndarray) -> tuple[Region, np.ndarray]:
    """The region with the (k, 2) (col, row) crop pixels ``posts`` cut out of its mask,
    and the clearance map the thinning orders by (distance to a wall or a post).

    A post lowers the clearance only within the region's largest clearance of it: each
    post's disc of that radius is worked out (few posts, small discs), else one exact
    distance transform of the crop; both give the exact Euclidean distance in float32."""
    mask = region.mask.copy()
    mask[posts[:, 1], posts[:, 0]] = False
    h, w = mask.shape
    full = dist.copy()
    window = full[region.top : region.top + h - 2, region.left : region.left + w - 2]
    radius = float(np.ceil(window.max(initial=0.0)))
    if len(posts) * (2 * radius + 1) ** 2 < window.size:
        # crop (col, row) -> window (row, col): the crop has one pixel of padding
        lower_to_points(window, posts[:, ::-1] - 1, radius)
    else:
        away = np.ones(mask.shape, np.uint8)
        away[posts[:, 1], posts[:, 0]] = 0
        to_post = cv2.distanceTransform(away, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)[1:-1, 1:-1]
        window[...] = np.minimum(window, exact_distances(to_post))
    return Region(mask, region.top, region.left), full


def thin(
    region: Region,
    dist: np.ndarray,
    max_distance: float | None = None,
    anchor_clearance: float = ThinParams.anchor_clearance,
    anchor_gradient: float = ThinParams.anchor_gradient,
) -> np.ndarray:
    """Distance-ordered homotopic thinning of a region; returns the padded uint8 skeleton.

    Medial-axis anchors (:func:`~extraction.kernels.ridges.ridge_pixels`) are never removed, so branches
    reach room corners and dead ends as a medial axis does. With
    ``max_distance`` S, pixels farther than S + 1.5 px from obstacles are cut out
    (open areas become holes; ``OPEN_AREA_MARGIN_PX``) and pixels at distance >= S
    are kept, so the skeleton follows the walls at distance S there (EVG-THIN's
    behaviour).
    """
    crop = region.crop(dist)
    mask = region.mask
    protect = ridge_pixels(crop, mask, anchor_clearance, anchor_gradient)
    if max_distance is not None and np.isfinite(max_distance):
        mask = mask & (crop < max_distance + OPEN_AREA_MARGIN_PX)
        protect = (protect & mask) | (mask & (crop >= max_distance))
    skeleton, _ = thin_ordered(mask, crop, protect)
    # Anchors did their job (branches reach them); drop the ones left redundant.
    skeleton, _ = thin_ordered(skeleton, crop, None)
    return skeleton


def thin_zhang_suen(
    region: Region, dist: np.ndarray, max_distance: float | None = None
) -> np.ndarray:
    """EVG-THIN's thinning: Zhang-Suen sub-steps (table driven) until nothing changes.

    Cells with clearance >= ``max_distance`` are kept, and at the end only cells
    4-adjacent to a removed or obstacle cell stay (EVG-THIN's final pass). Slower
    than :func:`thin` (one whole-crop pass per sub-step), kept for comparison
    with EVG-THIN's output. Returns the padded uint8 skeleton.
    """
    crop = region.crop(dist)
    img = region.mask.copy()
    keep = np.zeros_like(img) if max_distance is None else img & (crop >= max_distance)
    changed = True
    while changed:
        changed = False
        for step in (0, 1):
            remove = img & ZHANG_SUEN[step][neighbour_codes(img)] & ~keep
            if remove.any():
                img &= ~remove
                changed = True
    if max_distance is not None:
        burned = ~img
        touches = np.zeros_like(img)
        touches[1:, :] |= burned[:-1, :]
        touches[:-1, :] |= burned[1:, :]
        touches[:, 1:] |= burned[:, :-1]
        touches[:, :-1] |= burned[:, 1:]
        img &= touches
    # Zhang-Suen can leave pixels that are simple and not end points (3-neighbour
    # corners): one ordered pass makes the skeleton minimal, as ``thin`` does
    minimal, _ = thin_ordered(img, crop, None)
    return minimal
