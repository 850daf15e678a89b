"""Stage ``region``: the clearance map, obstacles bled by the robot's clearance, the free
region to skeletonise (the largest that is not the free space round a building, all, or
the robot's), and cuts that keep the skeleton from looping round specks."""

from __future__ import annotations

import warnings

import cv2
import numpy as np

from ..errors import ExtractionError
from ..kernels.holes import label_box, region_holes
from ..kernels.speck_cuts import narrowest_cuts
from ..state import Region, State

#: a free region along this share of the image's outermost pixels or more is the free
#: space round a building (a plan drawn white outside), not the building
OUTSIDE_BORDER_SHARE = 0.3
#: keep="largest" does not keep a region this many times smaller than one it passed
#: over: it takes that one (with a warning), or fails with advice if that one runs along
#: SURROUNDING_BORDER_SHARE of the image's outermost pixels (the space round a building)
SMALL_REGION_RATIO = 10
SURROUNDING_BORDER_SHARE = 0.9
#: rounds of speck cuts (two specks cut to each other are one speck in the next round)
CUT_ROUNDS = 4
#: the offsets of OpenCV's 5x5 distance mask (DIST_MASK_5): a pixel's label can only come
#: from a zero pixel at one of them (and the centre)
MASK5_REACH = np.array(
    [[0, 1, 0, 1, 0], [1, 1, 1, 1, 1], [0, 1, 1, 1, 0], [1, 1, 1, 1, 1], [0, 1, 0, 1, 0]],
    dtype=np.uint8,
)


def run(state: State) -> None:
    """Sets ``dist``, ``robot_px`` and ``region``."""
    p, robot = state.params.region, state.params.robot
    state.dist = clearance(state.free)
    if robot.loc is not None:
        c, r = state.grid.info.to_pixels(robot.loc[0], robot.loc[1])
        state.robot_px = (int(round(float(c))), int(round(float(r))))
    # a robot location given with the default keep means its region
    keep = "robot" if (robot.loc is not None and p.keep == "largest") else p.keep
    bleed = state.clearance_px
    try:
        region = select_region(state.free, state.dist, bleed, keep, state.robot_px)
    except ExtractionError as exc:
        raise ExtractionError(f"{state.name}: {exc}") from None
    loop_m2 = 0.75 * (bleed * state.grid.info.resolution) ** 2
    loop_m2 = loop_m2 if p.speck_loop_m2 is None else p.speck_loop_m2
    loop_px = state.area_px(loop_m2)
    if loop_px > 0:
        blocked = region.crop((~state.free).astype(np.float32)) > 0
        region = Region(cut_speck_loops(region.mask, blocked, loop_px), region.top, region.left)
    state.region = region
    state.images["region"] = region.uncrop(region.mask, state.free.shape)


def clearance(free: np.ndarray) -> np.ndarray:
    """Euclidean distance (px, float32) of every free pixel to the nearest non-free one.

    Pixels outside the image count as free, as in EVG-THIN (off-grid is not an obstacle).
    """
    padded = cv2.copyMakeBorder(free.astype(np.uint8), 1, 1, 1, 1, cv2.BORDER_REPLICATE)
    if padded.all():
        # No obstacle at all: OpenCV returns ~2**64 values that vary from call to call.
        return np.full(free.shape, np.hypot(*free.shape), dtype=np.float32)
    dist = cv2.distanceTransform(padded, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)[1:-1, 1:-1]
    # (Non-free pixels are 0 already: only the free ones need snapping.)
    at = np.flatnonzero(free)
    out = np.zeros(free.shape, dtype=np.float32)
    out.ravel()[at] = exact_distances(dist.ravel()[at])
    return out


def exact_distances(dist: np.ndarray) -> np.ndarray:
    """OpenCV's precise Euclidean distances snapped, as float32: exact distances are
    square roots of integers, but OpenCV's last bit varies from call to call (memory
    alignment), so that the same map gives the same skeleton."""
    return np.sqrt(np.round(np.square(dist, dtype=np.float64))).astype(np.float32)


def select_region(
    free: np.ndarray,
    dist: np.ndarray,
    min_distance: float = 0.0,
    keep: str = "largest",
    robot_loc: tuple[int, int] | None = None,
) -> Region:
    """Bleed obstacles by ``min_distance`` px and choose the free region(s) to skeletonise.

    ``keep``: ``"largest"`` (the largest region that is not the free space round a
    building, i.e. along less than ``OUTSIDE_BORDER_SHARE`` of the image's outermost
    pixels; the largest of all if every region is; if that one is
    ``SMALL_REGION_RATIO`` times smaller than one passed over, that one, with a
    warning, or an ExtractionError with advice where it surrounds the map),
    ``"all"``, or ``"robot"`` (the region containing ``robot_loc`` = (col, row), else
    the nearest one).
    """
    usable = free & (dist > min_distance) if min_distance > 0 else free.copy()
    if not usable.any():
        raise ExtractionError(
            "no free space left"
            + (
                f" after bleeding obstacles by the robot's clearance ({min_distance:g} px: "
                "robot_radius_m, or min_distance in cells)"
                if min_distance
                else ""
            )
        )
    h, w = free.shape
    if keep == "all":
        chosen = usable
    else:
        n, labels = cv2.connectedComponents(usable.astype(np.uint8), connectivity=8)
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
            area = np.bincount(labels.ravel(), minlength=n)[1:]  # pixels per region
            label = _largest_inside(labels, area)
        top, bottom, left, right = label_box(labels, label)
        mask = np.pad(labels[top:bottom, left:right] == label, 1)
        return Region(mask, top, left)
    rows = np.flatnonzero(chosen.any(axis=1))
    cols = np.flatnonzero(chosen.any(axis=0))
    top, bottom, left, right = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
    mask = np.pad(chosen[top:bottom, left:right], 1)
    return Region(mask, int(top), int(left))


def outermost(image: np.ndarray) -> np.ndarray:
    """The image's outermost pixels, each once (top and bottom rows, then the sides)."""
    return np.concatenate([image[0], image[-1], image[1:-1, 0], image[1:-1, -1]])


def _largest_inside(labels: np.ndarray, area: np.ndarray) -> int:
    """keep="largest"'s region label (see :func:`select_region`)."""
    rim = outermost(labels)
    share = np.bincount(rim, minlength=len(area) + 1)[1:] / len(rim)
    outside = share >= OUTSIDE_BORDER_SHARE
    candidates = np.where(~outside, area, -1)
    if candidates.max() < 0:
        candidates = area
    label = 1 + int(np.argmax(candidates))
    others = np.where(np.arange(len(area)) != label - 1, area, 0)
    passed = 1 + int(np.argmax(others)) if len(area) > 1 else label
    chosen, big = int(area[label - 1]), int(others.max(initial=0))
    if chosen * SMALL_REGION_RATIO < big:
        if share[passed - 1] >= SURROUNDING_BORDER_SHARE:
            raise ExtractionError(
                f"the largest free region inside the building has {chosen} px, while the "
                f"free space round it has {big} px; is that the building? Set robot_loc: "
                "[x, y] (a point inside it, in metres) or keep: all"
            )
        warnings.warn(
            f"the largest free region that is not along the image border has {chosen} px, "
            f"one along the border {big} px: taking that one (a map cropped at its walls); "
            "set robot_loc: [x, y] or keep: all to choose",
            UserWarning,
            stacklevel=3,
        )
        return passed
    return label


def cut_speck_loops(mask: np.ndarray, blocked: np.ndarray, max_area_px: float) -> np.ndarray:
    """The padded region ``mask`` with a 4-connected cut from each small hole to the
    nearest other non-region pixel, so that thinning does not loop round specks.

    A hole is a 4-connected component of non-region pixels enclosed by the region
    (the free space is 8-connected); it is small if fewer than ``max_area_px`` of its
    pixels are ``blocked`` (the map's own non-free cells, not the bleeding round
    them). The cut runs between the two nearest pixels of the hole and of another
    non-region component, across the narrower gap, so the skeleton passes on the
    wider side. Two specks cut to each other are one hole in the next round
    (``CUT_ROUNDS``). Returns a new mask.
    """
    out = mask.copy()
    reach = None  # the largest distance of a region pixel to the rim, once known
    for _ in range(CUT_ROUNDS):
        n, comp, content, outer, boxes = region_holes(out, blocked)
        small = content < max_area_px
        small[outer] = False
        small[0] = False  # label 0 is the region itself
        if not small.any():
            break
        crops = None if reach is None else _hole_boxes(boxes, small, reach, out.shape)
        lines = []
        if crops is None:  # one transform of the whole region
            lines, reach = _cuts_in(out, comp, small, (0, out.shape[0], 0, out.shape[1]))
        else:  # a few holes: each in its own crop, far enough round it
            for hole, box in crops:
                only = np.zeros_like(small)
                only[hole] = True
                lines += _cuts_in(out, comp, only, box)[0]
        if not lines:
            break
        cut = np.zeros(out.shape, np.uint8)
        for c0, r0, c1, r1 in lines:
            cv2.line(cut, (c0, r0), (c1, r1), 1, 1, cv2.LINE_4)
        out &= cut == 0
    return out


#: the chamfer distance of the transform's 5x5 mask is within this factor of the
#: Euclidean one (its knight step, 2.1969 for sqrt(5) = 2.236, is the farthest off)
CHAMFER_SLACK = 1.05


def _hole_boxes(boxes, small, reach, shape):
    """(hole, (top, bottom, left, right)) crops that hold every pixel whose label could
    decide each small hole's cut: the hole's box (``boxes``, per label) grown by twice
    ``reach`` (the largest distance of a region pixel to the rim: a pixel of the hole's
    share lies within that distance of it, and its label comes from within its own
    distance), times ``CHAMFER_SLACK`` and 8 px more for the transform's reach; None if
    one transform of the whole region costs less."""
    grow = int(np.ceil(2 * reach * CHAMFER_SLACK)) + 8
    h, w = shape
    crops = []
    for hole in np.flatnonzero(small).tolist():
        top, bottom, left, right = (int(v) for v in boxes[hole])
        crops.append(
            (
                hole,
                (
                    max(top - grow, 0),
                    min(bottom + grow, h),
                    max(left - grow, 0),
                    min(right + grow, w),
                ),
            )
        )
    area = sum((b - t) * (r - lf) for _, (t, b, lf, r) in crops)
    return crops if 2 * area < h * w else None


def _cuts_in(out, comp, small, box):
    """The cuts ((col, row, col, row) line ends) of the small holes, the labelled
    distance transform taken over the crop ``box`` (top, bottom, left, right) only, and
    the largest distance of a region pixel in it to the rim."""
    top, bottom, left, right = box
    sub = out[top:bottom, left:right]
    # each region pixel's nearest non-region pixel, and that pixel's component. Only
    # non-region pixels within the distance mask's reach of the region can be one:
    # the others (the inside of big obstacles) are left out, which changes no label
    rim = ~sub & (cv2.dilate(sub.astype(np.uint8), MASK5_REACH) > 0)
    dist, nearest = cv2.distanceTransformWithLabels(
        (~rim).astype(np.uint8), cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL
    )
    # int32 throughout: a map has fewer than 2**31 pixels (load.MAX_PIXELS)
    zr, zc = (a.astype(np.int32) for a in np.nonzero(rim))
    where = np.zeros(int(nearest.max()) + 1, dtype=np.int32)
    where[nearest[zr, zc]] = np.arange(len(zr), dtype=np.int32)
    rim_comp = comp[top:bottom, left:right][zr, zc]
    h, w = out.shape
    open_sides = (top > 0, bottom < h, left > 0, right < w)
    sides, others = narrowest_cuts(sub, nearest, where, zr, zc, rim_comp, small, dist, open_sides)
    lines = [
        (int(zc[i]) + left, int(zr[i]) + top, int(zc[j]) + left, int(zr[j]) + top)
        for i, j in zip(sides.tolist(), others.tolist(), strict=True)
    ]
    return lines, float(dist[sub].max(initial=0.0))
