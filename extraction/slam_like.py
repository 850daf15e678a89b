"""SLAM-like artefacts drawn on clean floor plans, for test maps that look like robot maps.

``slam_like(image, seed)`` returns a new uint8 image in the ROS grey convention of
:mod:`.floorplan` (254 free, 0 occupied, 205 unknown; input cells are classed with
map_server's default thresholds, untouched cells keep their grey) with the named
artefacts drawn; ``slam_floor(seed, style=...)`` draws a floor plan and adds them.
Each artefact imitates one thing a laser SLAM map shows and a drawn plan does not:

- ``"rays"``: laser rays leaking through a window or an open door: a 1-2 px gap
  opened straight through the outer wall at a few places, and from its outer mouth
  a fan of 1 px free rays (1-6 m, at least 15 degrees apart) over the unknown
  outside; a ray stops at the first cell that is not unknown outside space.
- ``"dotted"``: walls seen at a grazing angle, drawn as dots: on some straight wall
  segments, gaps of 1-3 px straight across the wall (free or unknown), at least
  1 px of wall between gaps, none at a segment's end: a 0.1 m robot cannot pass.
- ``"fringe"``: cells next to walls the scans never reached: a ragged 0-3 px band of
  free cells along walls turned unknown, and unknown blobs (0.5-2 m across) in room
  corners, kept 0.3 m clear of doors and small against the room's size.
- ``"specks"``: SLAM noise: occupied specks of 1-6 px and unknown specks of 1-30 px
  in the free space, 200-400 per 1000 m^2 of it, apart from each other, every cell
  >= 0.3 m from anything not free (so no door is closed).
- ``"crop"``: an image cropped at its walls (like nav2's depot map): the unknown
  margin is cut off and the outer wall shaved to 1-3 px on the border, and on a few
  stretches that wall is dropped, so the free interior touches the image border.
- ``"outside"``: a plan drawn white outside: the unknown outside the building (the
  unknown reaching the image border) becomes free, with a few shallow free bays cut
  into the outer wall's face. Exclusive with ``"crop"``.

Every random choice comes from ``numpy.random.default_rng(seed)``: one stream per
artefact drawn from it, so the same seed gives the same image and leaving one
artefact out does not change the others. Artefacts are applied in a fixed order
(fringe, specks, rays, dotted, outside, crop) whatever the order they are named in.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from .floorplan import FREE_GREY, OCCUPIED_GREY, UNKNOWN_GREY, draw_floor
from .load import FREE, OCCUPIED, UNKNOWN, classify

ARTEFACTS: tuple[str, ...] = ("rays", "dotted", "fringe", "specks", "crop", "outside")
#: all but the exclusive pair ("crop" and "outside" cannot be combined)
DEFAULT_ARTEFACTS: tuple[str, ...] = ("rays", "dotted", "fringe", "specks")
EXCLUSIVE: tuple[str, str] = ("crop", "outside")
_ORDER = ("fringe", "specks", "rays", "dotted", "outside", "crop")

RAY_M = (1.0, 6.0)  # ray lengths beyond the wall
RAY_SLOTS_DEG = -63.0 + 18.0 * np.arange(8)  # fan directions off the wall's normal (+-1.5)
CHANNEL_M = 0.6  # deepest wall a ray gap is opened through
WALL_M = (0.8, 0.35)  # dotted: shortest straight wall segment, thickest wall
CORNER_BLOB_M = (0.25, 1.0)  # blob radii
DOOR_CLEAR_M = 0.3  # corner blobs and specks keep this far from doors and walls
SPECK_CLEAR_M = 0.6  # a speck's centre is this far from anything not free
SPECK_DENSITY = (200.0, 400.0)  # specks per 1000 m^2 of free space
SPECK_R_PX = 4  # specks fit in a disc of this radius (px)

_DIRS = ((-1, 0), (1, 0), (0, -1), (0, 1))  # outward normals (dy, dx)


class _Canvas:
    """The image being drawn on, the input's outside and the resolution."""

    def __init__(self, image: np.ndarray, resolution: float):
        self.img = image.copy()
        self.res = resolution
        self.outside = _outside(self.classes())

    def classes(self) -> np.ndarray:
        return classify(self.img)

    def px(self, metres: float) -> int:
        """Metres to a whole number of pixels (at least 1)."""
        return max(1, int(round(metres / self.res)))


def _outside(classes: np.ndarray) -> np.ndarray:
    """The unknown cells 4-connected to the image border."""
    _, labels = cv2.connectedComponents((classes == UNKNOWN).astype(np.uint8), connectivity=4)
    rim = np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]])
    return np.isin(labels, rim[rim > 0])


def _neighbour(mask: np.ndarray, dy: int, dx: int) -> np.ndarray:
    """``out[y, x] = mask[y + dy, x + dx]``, False past the border."""
    h, w = mask.shape
    out = np.zeros_like(mask)
    out[max(0, -dy) : h - max(0, dy), max(0, -dx) : w - max(0, dx)] = mask[
        max(0, dy) : h - max(0, -dy), max(0, dx) : w - max(0, -dx)
    ]
    return out


def _in_runs(mask: np.ndarray, length: int, axis: int) -> np.ndarray:
    """The True cells in a run of >= ``length`` True cells along ``axis``."""
    kernel = np.ones((length, 1) if axis == 0 else (1, length), np.uint8)
    opened = cv2.morphologyEx(
        mask.astype(np.uint8), cv2.MORPH_OPEN, kernel, borderType=cv2.BORDER_CONSTANT, borderValue=0
    )
    return opened.astype(bool)


def _first(values: np.ndarray, default: int) -> np.ndarray:
    """Index of the first True along axis 0 of ``values``, ``default`` where there is none."""
    return np.where(values.any(0), values.argmax(0), default)


def _line(cls: np.ndarray, y: int, x: int, dy: int, dx: int, n: int):
    """The n cells from (y, x) on in steps (dy, dx) that lie in the image: ys, xs."""
    i = np.arange(n)
    ys, xs = y + i * dy, x + i * dx
    inside = (ys >= 0) & (ys < cls.shape[0]) & (xs >= 0) & (xs < cls.shape[1])
    stop = int(_first(~inside[:, None], n)[0])
    return ys[:stop], xs[:stop]


def _at(mask: np.ndarray, y: int, x: int) -> bool:
    """``mask[y, x]``, False past the border."""
    return 0 <= y < mask.shape[0] and 0 <= x < mask.shape[1] and bool(mask[y, x])


def _mouths(cls: np.ndarray, outside: np.ndarray):
    """Building cells with exactly one 4-neighbour outside: ys, xs, index of the normal."""
    near = np.stack([_neighbour(outside, dy, dx) for dy, dx in _DIRS])
    ys, xs = np.nonzero(~outside & (cls != UNKNOWN) & (near.sum(0) == 1))
    return ys, xs, near[:, ys, xs].argmax(0)


# --------------------------------------------------------------------------------------------
# Artefacts
# --------------------------------------------------------------------------------------------
def _rays(c: _Canvas, rng: np.random.Generator) -> None:
    cls = c.classes()
    sky = c.outside & (cls == UNKNOWN)
    ys, xs, ks = _mouths(cls, c.outside)
    if ys.size == 0:
        return
    apart = 2 * RAY_M[1] / c.res  # fans this far apart: rays of two fans never meet
    fans: list[tuple[int, int]] = []
    want = int(rng.integers(2, 6))
    for i in rng.permutation(ys.size)[:200]:
        if len(fans) == want:
            break
        y, x, (dy, dx) = int(ys[i]), int(xs[i]), _DIRS[ks[i]]
        if any(np.hypot(y - fy, x - fx) < apart for fy, fx in fans):
            continue
        width, gap = int(rng.integers(1, 3)), []  # 1 or 2 px, side by side along (dx, dy)
        for lat in range(width):
            ly, lx = y + lat * dx, x + lat * dy
            cy, cx = _line(cls, ly, lx, -dy, -dx, c.px(CHANNEL_M) + 1)
            hit = np.flatnonzero(cls[cy, cx] == FREE)
            if cy.size and hit.size and cls[ly, lx] != UNKNOWN and _at(sky, ly + dy, lx + dx):
                gap.append((cy[: hit[0]], cx[: hit[0]]))
        if len(gap) < width:
            continue
        fans.append((y, x))
        for cy, cx in gap:
            c.img[cy, cx] = FREE_GREY
        n_rays = int(rng.integers(3, 8))
        slots = np.sort(rng.choice(RAY_SLOTS_DEG, size=n_rays, replace=False))
        for theta in np.radians(slots + rng.uniform(-1.5, 1.5, size=n_rays)):
            ux = dx * np.cos(theta) - dy * np.sin(theta)
            uy = dx * np.sin(theta) + dy * np.cos(theta)
            major = max(abs(ux), abs(uy))
            steps = np.arange(1, int(rng.uniform(*RAY_M) / c.res * major) + 1)
            ry = y + np.rint(steps * uy / major).astype(np.int64)
            rx = x + np.rint(steps * ux / major).astype(np.int64)
            inside = (ry >= 0) & (ry < cls.shape[0]) & (rx >= 0) & (rx < cls.shape[1])
            stop = int(_first(~inside[:, None], steps.size)[0])
            ry, rx = ry[:stop], rx[:stop]
            stop = int(_first(~sky[ry, rx][:, None], ry.size)[0])
            c.img[ry[:stop], rx[:stop]] = FREE_GREY


def _dot_walls(img: np.ndarray, occ: np.ndarray, rng: np.random.Generator, c: _Canvas) -> None:
    """Dotted gaps in the walls running along axis 1 (thin across, long along)."""
    along, thick = c.px(WALL_M[0]), c.px(WALL_M[1]) + 1
    walls = occ & ~_in_runs(occ, thick, axis=0) & _in_runs(occ, along, axis=1)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(walls.astype(np.uint8), connectivity=4)
    share = rng.uniform(0.25, 0.5)
    for lab in range(1, n):
        x0, y0, bw, bh = (int(v) for v in stats[lab, :4])
        if bw < along or rng.random() > share:
            continue
        k = bw // 2 + 1  # enough gap + wall pairs to fill the segment
        gaps, solids = rng.integers(1, 4, size=k), rng.integers(1, 9, size=k)
        starts = 2 + int(rng.integers(0, 6)) + np.concatenate([[0], np.cumsum(gaps + solids)[:-1]])
        keep = starts + gaps <= bw - 2
        starts, gaps = starts[keep], gaps[keep]
        value = np.where(rng.random(gaps.size) < 0.5, FREE_GREY, UNKNOWN_GREY)
        cols = np.repeat(starts - np.cumsum(gaps) + gaps, gaps) + np.arange(gaps.sum())
        grey = np.zeros(bw, dtype=np.int64)  # per column: 0 none, else the gap's grey
        grey[cols] = np.repeat(value, gaps)
        block = img[y0 : y0 + bh, x0 : x0 + bw]
        cut = (labels[y0 : y0 + bh, x0 : x0 + bw] == lab) & (grey > 0)[None, :]
        block[cut] = np.broadcast_to(grey, block.shape)[cut]


def _dotted(c: _Canvas, rng: np.random.Generator) -> None:
    occ = c.classes() == OCCUPIED
    _dot_walls(c.img, occ, rng, c)
    _dot_walls(c.img.T, occ.T, rng, c)


def _fringe(c: _Canvas, rng: np.random.Generator) -> None:
    cls = c.classes()
    h, w = cls.shape
    dist = cv2.distanceTransform((cls != OCCUPIED).astype(np.uint8), cv2.DIST_L2, 5)
    cell = c.px(0.4)
    coarse = rng.uniform(-2.0, 4.0, size=(h // cell + 2, w // cell + 2)).astype(np.float32)
    field = cv2.resize(coarse, (coarse.shape[1] * cell, coarse.shape[0] * cell))[:h, :w]
    field = np.minimum(field + rng.uniform(-0.5, 0.5, size=(h, w)), 3.0)
    c.img[(cls == FREE) & (dist <= field)] = UNKNOWN_GREY
    _corner_blobs(c, rng, cls)


def _corner_blobs(c: _Canvas, rng: np.random.Generator, cls: np.ndarray) -> None:
    """Unknown quarter-discs in concave corners of the free space, clear of doors."""
    free, occ = cls == FREE, cls == OCCUPIED
    corners = []
    for sy, sx in ((1, 1), (1, -1), (-1, 1), (-1, -1)):  # the room lies towards +sy, +sx
        walls = _neighbour(occ, -sy, 0) & _neighbour(occ, 0, -sx) & _neighbour(occ, -sy, -sx)
        ys, xs = np.nonzero(free & walls)
        corners += [(int(y), int(x), sy, sx) for y, x in zip(ys, xs, strict=True)]
    if not corners:
        return
    share = rng.uniform(0.15, 0.3)
    r_lo, r_hi = c.px(CORNER_BLOB_M[0]), c.px(CORNER_BLOB_M[1])
    clear, reach = c.px(DOOR_CLEAR_M), c.px(CORNER_BLOB_M[1] / 0.3) + 1
    for i in np.flatnonzero(rng.random(len(corners)) < share):
        y, x, sy, sx = corners[i]
        ext = []
        for dy, dx in ((0, sx), (sy, 0), (sy, sx)):  # free extent along both walls, diagonal
            ly, lx = _line(cls, y, x, dy, dx, reach)
            ext.append(int(_first(~free[ly, lx][:, None], ly.size)[0]))
        runs = []
        for wy, wx, dy, dx in ((y - sy, x, 0, sx), (y, x - sx, sy, 0)):  # the two walls
            ly, lx = _line(cls, wy, wx, dy, dx, r_hi + clear + 1)
            runs.append(int(_first(~occ[ly, lx][:, None], ly.size)[0]))
        r_max = min(0.3 * ext[0], 0.3 * ext[1], 0.42 * ext[2], runs[0] - clear, runs[1] - clear)
        if min(r_max, r_hi) < r_lo:
            continue
        r = rng.uniform(r_lo, min(r_max, r_hi))
        yy = y + sy * np.arange(int(r) + 2)
        xx = x + sx * np.arange(int(r) + 2)
        yy, xx = yy[(yy >= 0) & (yy < cls.shape[0])], xx[(xx >= 0) & (xx < cls.shape[1])]
        d = np.hypot(np.abs(yy - y)[:, None] + 0.5, np.abs(xx - x)[None, :] + 0.5)
        blob = (d <= r * rng.uniform(0.85, 1.15, size=d.shape)) & free[np.ix_(yy, xx)]
        c.img[np.ix_(yy, xx)] = np.where(blob, UNKNOWN_GREY, c.img[np.ix_(yy, xx)])


def _specks(c: _Canvas, rng: np.random.Generator) -> None:
    free = c.classes() == FREE
    clear = cv2.distanceTransform(free.astype(np.uint8), cv2.DIST_L2, 5)
    ys, xs = np.nonzero(clear >= max(c.px(SPECK_CLEAR_M), c.px(DOOR_CLEAR_M) + SPECK_R_PX))
    n = int(round(rng.uniform(*SPECK_DENSITY) * free.sum() * c.res**2 / 1000.0))
    if ys.size == 0 or n == 0:
        return
    apart = 2 * SPECK_R_PX + 3  # px between centres (square): specks never touch
    taken = np.zeros_like(free)
    placed: list[tuple[int, int]] = []
    for i in rng.permutation(ys.size)[: 4 * n]:
        y, x = int(ys[i]), int(xs[i])
        if taken[y, x]:
            continue
        taken[max(0, y - apart + 1) : y + apart, max(0, x - apart + 1) : x + apart] = True
        placed.append((y, x))
        if len(placed) == n:
            break
    r = SPECK_R_PX
    oy, ox = (a.ravel() for a in np.mgrid[-r : r + 1, -r : r + 1])
    occupied = rng.random(len(placed)) < 0.4
    size = np.where(
        occupied, rng.integers(1, 7, len(placed)), 1 + 30 * rng.random(len(placed)) ** 2
    )
    rank = np.argsort(np.argsort(np.hypot(oy, ox) + rng.uniform(0, 0.4, (len(placed), oy.size))))
    k, j = np.nonzero(rank < size.astype(np.int64)[:, None])  # speck k, offset j: nearest first
    centres = np.array(placed, dtype=np.int64).reshape(-1, 2)
    grey = np.where(occupied, OCCUPIED_GREY, UNKNOWN_GREY).astype(np.uint8)
    c.img[centres[k, 0] + oy[j], centres[k, 1] + ox[j]] = grey[k]


def _outside_free(c: _Canvas, rng: np.random.Generator) -> None:
    cls = c.classes()
    c.img[c.outside & (cls == UNKNOWN)] = FREE_GREY
    ys, xs, ks = _mouths(cls, c.outside)
    ok = cls[ys, xs] == OCCUPIED
    ys, xs, ks = ys[ok], xs[ok], ks[ok]
    occ, deep = cls == OCCUPIED, c.px(CHANNEL_M)
    for i in rng.permutation(ys.size)[: int(rng.integers(0, 4))]:  # bays: shallow recesses
        y, x, (dy, dx) = int(ys[i]), int(xs[i]), _DIRS[ks[i]]
        half = c.px(rng.uniform(1.0, 3.0)) // 2
        lat = np.arange(-half, half + 1)[:, None]
        by, bx = y + lat * dx - np.arange(deep) * dy, x + lat * dy - np.arange(deep) * dx
        inside = ((by >= 0) & (by < cls.shape[0]) & (bx >= 0) & (bx < cls.shape[1])).all(1)
        by, bx = by[inside], bx[inside]
        face = np.pad(c.outside, 1)[by[:, 0] + dy + 1, bx[:, 0] + dx + 1]
        thick = np.where(face, _first(~occ[by, bx].T, deep), 0)
        if not (thick >= 2).any():
            continue
        depth = max(1, int(np.median(thick[thick >= 2])) // 2)
        cut = (thick >= 2 * depth)[:, None] & (np.arange(deep) < depth)[None, :]
        c.img[by[cut], bx[cut]] = FREE_GREY


def _crop(c: _Canvas, rng: np.random.Generator) -> None:
    rows, cols = np.flatnonzero((~c.outside).any(1)), np.flatnonzero((~c.outside).any(0))
    if rows.size == 0:
        return
    img = c.img[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1]
    occ, deep = classify(img) == OCCUPIED, c.px(1.0)
    shave = []
    for k in range(4):  # top, right, bottom, left on top in turn
        side = np.rot90(occ, k)
        thick = _first(~side[:deep], deep)[side[0]]
        shave.append(max(0, int(np.median(thick)) - int(rng.integers(1, 4))) if thick.size else 0)
    h, w = img.shape
    c.img = img = img[shave[0] : h - shave[2], shave[3] : w - shave[1]].copy()
    for _ in range(int(rng.integers(2, 6))):  # stretches where the wall is dropped
        view = np.rot90(img, int(rng.integers(4)))
        cls = classify(view)
        if view.shape[0] < 5:
            continue
        run = _first(cls[:4] != OCCUPIED, 4)
        behind = cls[np.minimum(run, view.shape[0] - 1), np.arange(view.shape[1])] == FREE
        ok = (run >= 1) & (run <= 3) & behind
        if not ok.any():
            continue
        mid, half = int(rng.choice(np.flatnonzero(ok))), c.px(rng.uniform(0.5, 3.0)) // 2
        sel = ok & (np.abs(np.arange(view.shape[1]) - mid) <= half)
        drop = np.arange(3)[:, None] < run[sel][None, :]
        view[:3, sel] = np.where(drop, FREE_GREY, view[:3, sel])


_DRAW = {
    "rays": _rays,
    "dotted": _dotted,
    "fringe": _fringe,
    "specks": _specks,
    "outside": _outside_free,
    "crop": _crop,
}


def slam_like(
    image: np.ndarray,
    seed: int,
    *,
    resolution: float = 0.05,
    artefacts: Sequence[str] = DEFAULT_ARTEFACTS,
) -> np.ndarray:
    """A new uint8 image: ``image`` (2-D uint8, ROS greys) with SLAM-like ``artefacts``.

    ``artefacts`` names any of ``ARTEFACTS`` (a bare string names one); lengths are in
    metres at ``resolution`` m/px. Deterministic per ``seed``; ``image`` is not
    modified. "crop" changes the shape; the others keep it. Raises ``ValueError`` for
    an image that is not 2-D uint8, a resolution that is not > 0, an unknown
    artefact, or "crop" together with "outside".
    """
    image = np.asarray(image)
    if image.ndim != 2 or image.dtype != np.uint8:
        raise ValueError(f"image must be 2-D uint8, got {image.ndim}-D {image.dtype}")
    if not (np.isfinite(resolution) and resolution > 0):
        raise ValueError(f"resolution must be > 0, got {resolution}")
    names = (artefacts,) if isinstance(artefacts, str) else tuple(artefacts)
    unknown = [a for a in names if a not in ARTEFACTS]
    if unknown:
        raise ValueError(f"unknown artefact {unknown[0]!r}; expected any of {', '.join(ARTEFACTS)}")
    if all(a in names for a in EXCLUSIVE):
        raise ValueError('artefacts "crop" and "outside" are exclusive: name one of them')
    canvas = _Canvas(image, float(resolution))
    root = np.random.default_rng(seed)
    streams = root.integers(0, 2**63, size=len(ARTEFACTS))
    for name in _ORDER:
        if name in names:
            _DRAW[name](canvas, np.random.default_rng(int(streams[ARTEFACTS.index(name)])))
    return canvas.img


def slam_floor(
    seed: int,
    *,
    style: str = "office",
    resolution: float = 0.05,
    artefacts: Sequence[str] = DEFAULT_ARTEFACTS,
) -> np.ndarray:
    """``draw_floor(seed, style=style)`` with ``slam_like(..., seed)``'s artefacts on it."""
    return slam_like(
        draw_floor(seed, style=style, resolution=resolution),
        seed,
        resolution=resolution,
        artefacts=artefacts,
    )
