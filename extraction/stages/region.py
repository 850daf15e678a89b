"""Stage ``region``: the clearance map, obstacles bled by ``min_distance``, and the free
region to skeletonise (the largest not touching the border, all, or the robot's)."""

from __future__ import annotations

import warnings

import cv2
import numpy as np

from ..errors import ExtractionError
from ..state import Region, State

# keep="largest" warns when the region it picks is this many times smaller than one that
# touches the image border (the building itself, on a map cropped at its walls)
SMALL_REGION_RATIO = 10


def run(state: State) -> None:
    """Sets ``dist``, ``robot_px`` and ``region``."""
    p, robot = state.params.region, state.params.robot
    state.dist = clearance(state.free)
    if robot.loc is not None:
        c, r = state.grid.info.to_pixels(robot.loc[0], robot.loc[1])
        state.robot_px = (int(round(float(c))), int(round(float(r))))
    # a robot location given with the default keep means its region
    keep = "robot" if (robot.loc is not None and p.keep == "largest") else p.keep
    try:
        state.region = select_region(state.free, state.dist, p.min_distance, keep, state.robot_px)
    except ExtractionError as exc:
        raise ExtractionError(f"{state.name}: {exc}") from None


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
