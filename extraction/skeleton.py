"""Stages 2-4: clean specks, EVG-THIN-style skeleton of one free region, cluster removal.

Each function is pure: it takes numpy arrays and returns new ones.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import cv2
import numpy as np

from . import kernels
from .load import FREE, OCCUPIED, UNKNOWN

# keep="largest" warns when the region it picks is this many times smaller than one that
# touches the image border (the building itself, on a map cropped at its walls)
SMALL_REGION_RATIO = 10


class ExtractionError(ValueError):
    """The map cannot yield a graph (no free space, robot outside, ...)."""


def clean_specks(classes: np.ndarray, speck_area_px: int, hole_area_px: int) -> np.ndarray:
    """Fill non-free specks and free holes smaller than the given areas (8-connected).

    Specks (occupied or unknown blobs smaller than ``speck_area_px``) become FREE;
    free holes smaller than ``hole_area_px`` become OCCUPIED. Returns a new array.
    """
    out = classes.copy()
    if speck_area_px > 0:
        blocked = (classes != FREE).astype(np.uint8)
        n, labels, stats, _ = cv2.connectedComponentsWithStats(blocked, connectivity=8)
        small = np.zeros(n, dtype=bool)
        small[1:] = stats[1:, cv2.CC_STAT_AREA] < speck_area_px
        out[small[labels]] = FREE
    if hole_area_px > 0:
        free = (out == FREE).astype(np.uint8)
        n, labels, stats, _ = cv2.connectedComponentsWithStats(free, connectivity=8)
        small = np.zeros(n, dtype=bool)
        small[1:] = stats[1:, cv2.CC_STAT_AREA] < hole_area_px
        out[small[labels]] = OCCUPIED
    return out


def _corner_contacts(a, b, c, d) -> tuple[np.ndarray, np.ndarray]:
    """For 2x2 windows of free flags (a b / c d): free on the main diagonal only, and
    free on the other diagonal only."""
    return a & d & ~b & ~c, b & c & ~a & ~d


def plug_diagonal_gaps(classes: np.ndarray) -> np.ndarray:
    """Close zero-width gaps: where two non-free cells touch only at a corner (a 2x2
    window, non-free on one diagonal, free on the other), both free cells become
    OCCUPIED, pass after pass until none is left. Returns a new array.

    Obstacles are 8-connected here (as speck cleaning counts them), so the free
    space, which the skeleton treats as 8-connected, must not slip between two
    cells of one obstacle: a ragged SLAM wall would otherwise sprout a loop round
    every pixel that touches it at a corner, and a 1-px wall drawn diagonally
    would let the graph through. No robot fits such a gap. The first pass looks at
    every window, the next ones only at the windows round the cells just plugged,
    so the work is the image once plus the plugged cells.
    """
    out = classes.copy()
    free = out == FREE
    h, w = free.shape
    if h < 2 or w < 2:
        return out
    main, anti = _corner_contacts(free[:-1, :-1], free[:-1, 1:], free[1:, :-1], free[1:, 1:])
    rows, cols = np.nonzero(main | anti)  # window top-left
    while len(rows):
        main, anti = _corner_contacts(
            free[rows, cols], free[rows, cols + 1], free[rows + 1, cols], free[rows + 1, cols + 1]
        )
        plug_r = np.concatenate([rows[main], rows[main] + 1, rows[anti], rows[anti] + 1])
        plug_c = np.concatenate([cols[main], cols[main] + 1, cols[anti] + 1, cols[anti]])
        if not len(plug_r):
            break
        free[plug_r, plug_c] = False
        out[plug_r, plug_c] = OCCUPIED
        # the windows that hold a plugged cell are the only ones that changed
        near_r = (plug_r[:, None] + np.array([-1, -1, 0, 0])).ravel()
        near_c = (plug_c[:, None] + np.array([-1, 0, -1, 0])).ravel()
        inside = (near_r >= 0) & (near_r < h - 1) & (near_c >= 0) & (near_c < w - 1)
        flat = np.unique(near_r[inside] * (w - 1) + near_c[inside])
        rows, cols = flat // (w - 1), flat % (w - 1)
    return out


def clearance(free: np.ndarray) -> np.ndarray:
    """Euclidean distance (px, float32) of every free pixel to the nearest non-free one.

    Pixels outside the image count as free, as in EVG-THIN (off-grid is not an obstacle).
    """
    padded = cv2.copyMakeBorder(free.astype(np.uint8), 1, 1, 1, 1, cv2.BORDER_REPLICATE)
    if padded.all():
        # No obstacle at all: OpenCV returns ~2**64 values that vary from call to call.
        return np.full(free.shape, np.hypot(*free.shape), dtype=np.float32)
    dist = cv2.distanceTransform(padded, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)[1:-1, 1:-1]
    # Exact distances are square roots of integers, but OpenCV's last bit varies from call
    # to call (memory alignment): snap them, so that the same map gives the same skeleton.
    return np.sqrt(np.round(np.square(dist, dtype=np.float64))).astype(np.float32)


@dataclass
class Region:
    """The free region the skeleton is computed on, as a crop of the full map."""

    mask: np.ndarray  # bool, cropped, padded by 1 px
    top: int  # full-map row of mask[1, :]
    left: int  # full-map col of mask[:, 1]


def select_region(
    free: np.ndarray,
    dist: np.ndarray,
    min_distance: float = 0.0,
    keep: str = "largest",
    robot_loc: tuple[int, int] | None = None,
) -> Region:
    """Bleed obstacles by ``min_distance`` px and choose the free region(s) to skeletonise.

    ``keep``: ``"largest"`` (largest region not touching the image border, or the
    largest of all if every region touches it), ``"all"``, or ``"robot"`` (the
    region containing ``robot_loc`` = (col, row), else the nearest one).
    """
    usable = free & (dist > min_distance) if min_distance > 0 else free.copy()
    if not usable.any():
        raise ExtractionError(
            "no free space left"
            + (
                f" after bleeding obstacles by min_distance={min_distance:g} px"
                if min_distance
                else ""
            )
        )
    n, labels, stats, _ = cv2.connectedComponentsWithStats(usable.astype(np.uint8), connectivity=8)
    h, w = free.shape
    if keep == "all":
        chosen = usable
    else:
        if keep == "robot":
            if robot_loc is None:
                raise ExtractionError("keep='robot' needs robot_loc")
            col, row = robot_loc
            if not (0 <= row < h and 0 <= col < w):
                raise ExtractionError(f"robot_loc {robot_loc} is outside the {w}x{h} px map")
            label = labels[row, col]
            if label == 0:
                rows, cols = np.nonzero(usable)
                k = int(np.argmin((rows - row) ** 2 + (cols - col) ** 2))
                label = labels[rows[k], cols[k]]
        else:
            x, y, bw, bh, area = (stats[1:, i] for i in range(5))
            touches = (x == 0) | (y == 0) | (x + bw == w) | (y + bh == h)
            candidates = np.where(~touches, area, -1)
            if candidates.max() < 0:
                candidates = area
            label = 1 + int(np.argmax(candidates))
            chosen_area, border_area = int(area[label - 1]), int(area[touches].max(initial=0))
            if chosen_area * SMALL_REGION_RATIO < border_area:
                warnings.warn(
                    f"the largest free region that does not touch the image border has "
                    f"{chosen_area} px, while one touching the border has {border_area} px; "
                    "if that one is the building (a map cropped at its walls), set keep: all "
                    "or robot_loc",
                    UserWarning,
                    stacklevel=2,
                )
        chosen = labels == label
    rows = np.flatnonzero(chosen.any(axis=1))
    cols = np.flatnonzero(chosen.any(axis=0))
    top, bottom, left, right = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
    mask = np.pad(chosen[top:bottom, left:right], 1)
    return Region(mask, int(top), int(left))


def ridge_anchors(dist: np.ndarray, min_clearance: float, max_gradient: float) -> np.ndarray:
    """Medial-axis pixels of a distance map: the ends a skeleton must reach.

    A pixel is a ridge pixel if its clearance is a maximum across some direction
    (strictly above the pixel behind, at least the pixel ahead: one pixel wide
    on flat two-pixel ridges) and the central-difference gradient of the
    clearance is at most ``max_gradient`` (1 on a slope, ~0 between parallel
    walls, 0.71 on the bisector of a right-angle corner), so that shallow wall
    kinks do not sprout branches. Clearance must be >= ``min_clearance``.
    """
    d = np.pad(dist.astype(np.float32), 1, mode="edge")
    h, w = dist.shape

    def at(dr: int, dc: int) -> np.ndarray:
        return d[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]

    centre = at(0, 0)
    ridge = np.zeros((h, w), dtype=bool)
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        ridge |= (centre > at(-dr, -dc)) & (centre >= at(dr, dc))
    gx = (at(0, 1) - at(0, -1)) * 0.5
    gy = (at(1, 0) - at(-1, 0)) * 0.5
    return ridge & (gx * gx + gy * gy <= max_gradient * max_gradient) & (centre >= min_clearance)


def thin(
    region: Region,
    dist: np.ndarray,
    max_distance: float | None = None,
    anchor_clearance: float = 2.0,
    anchor_gradient: float = 0.8,
) -> np.ndarray:
    """Distance-ordered homotopic thinning of a region; returns the padded uint8 skeleton.

    Medial-axis anchors (:func:`ridge_anchors`) are never removed, so branches
    reach room corners and dead ends as a medial axis does. With
    ``max_distance`` S, pixels farther than S + 1.5 from obstacles are cut out
    (open areas become holes) and pixels at distance >= S are kept, so the
    skeleton follows the walls at distance S there (EVG-THIN's behaviour).
    """
    h, w = region.mask.shape
    crop = np.zeros((h, w), dtype=np.float32)
    crop[1:-1, 1:-1] = dist[region.top : region.top + h - 2, region.left : region.left + w - 2]
    mask = region.mask
    protect = mask & ridge_anchors(crop, anchor_clearance, anchor_gradient)
    if max_distance is not None and np.isfinite(max_distance):
        mask = mask & (crop < max_distance + 1.5)
        protect = (protect & mask) | (mask & (crop >= max_distance))
    skeleton, _ = kernels.thin_ordered(mask, crop, protect)
    # Anchors did their job (branches reach them); drop the ones left redundant.
    skeleton, _ = kernels.thin_ordered(skeleton, crop, None)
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
    from .tables import ZHANG_SUEN, neighbour_codes

    h, w = region.mask.shape
    crop = np.zeros((h, w), dtype=np.float32)
    crop[1:-1, 1:-1] = dist[region.top : region.top + h - 2, region.left : region.left + w - 2]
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
    minimal, _ = kernels.thin_ordered(img, crop, None)
    return minimal


def remove_clusters(skeleton: np.ndarray, region: Region, dist: np.ndarray) -> np.ndarray:
    """Stage 4: no 2x2 block remains; connectivity unchanged (padded arrays).

    The one exception: a block that cannot go without cutting a branch, where no
    free cell lies beside it (two 1-px diagonal corridors crossing), stays and
    becomes one junction vertex.
    """
    h, w = skeleton.shape
    crop = np.zeros((h, w), dtype=np.float32)
    crop[1:-1, 1:-1] = dist[region.top : region.top + h - 2, region.left : region.left + w - 2]
    return kernels.remove_clusters(skeleton, region.mask, crop)


def uncrop(padded: np.ndarray, region: Region, shape: tuple[int, int]) -> np.ndarray:
    """The full-map bool image of a padded crop."""
    out = np.zeros(shape, dtype=bool)
    h, w = padded.shape
    out[region.top : region.top + h - 2, region.left : region.left + w - 2] = padded[1:-1, 1:-1] > 0
    return out


__all__ = [
    "FREE",
    "OCCUPIED",
    "UNKNOWN",
    "ExtractionError",
    "Region",
    "clean_specks",
    "plug_diagonal_gaps",
    "clearance",
    "remove_clusters",
    "select_region",
    "thin",
    "uncrop",
]
