"""Office-like floor plans drawn as ROS occupancy grids, for the bundled maps.

``draw_floor(seed, style=...)`` returns a uint8 image in the ROS convention
(254 free, 0 occupied, 205 unknown): rooms off corridors, each reached through
a door (a ~0.9 m gap in a 0.2 m wall), corridors 1.6-2.5 m wide with at least
one loop, square pillars (0.3-0.6 m) in halls, a 0.3 m outer wall and unknown
outside the building. The whole free interior is one 8-connected region that
does not touch the image border. Every random choice comes from
``numpy.random.default_rng(seed)``; drawing is numpy slicing of rectangles.

Styles (nominal size, used when ``width_m``/``height_m`` are not given):

- ``"office"`` (40 x 25 m): a ring corridor around a central core; rooms on
  both sides of the ring (outer band, corner rooms reached through their
  neighbours, core rooms), a lobby with pillars open to the ring.
- ``"campus"`` (60 x 35 m): two wings, each with a spine corridor and rooms on
  both sides, joined by two corridors around a pillared hall.
- ``"lab"`` (30 x 20 m): an east-west spine that splits into a loop around a
  block of lab rooms; many rooms; pillars in the largest room.

``write_ros_map`` (:mod:`.ros_map`) writes ``name.pgm`` + ``name.yaml``
(map_server format) atomically; ``python -m extraction.floorplan`` writes the
three bundled maps to ``extraction/maps/<name>/<name>.{pgm,yaml}``.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from .bundled import MAPS_DIR
from .ros_map import write_ros_map

#: the grey levels drawn (ROS's convention), not the cell classes of extraction.load
FREE_GREY = 254
OCCUPIED_GREY = 0
UNKNOWN_GREY = 205

STYLES: tuple[str, ...] = ("office", "campus", "lab")
NOMINAL_SIZE_M: dict[str, tuple[float, float]] = {
    "office": (40.0, 25.0),
    "campus": (60.0, 35.0),
    "lab": (30.0, 20.0),
}
# Seeds of the bundled maps (extraction/maps/<name>/); the default map is "office".
BUNDLED_SEEDS: dict[str, int] = {"office": 1, "campus": 2, "lab": 3}

WALL_M = 0.2  # interior walls
OUTER_WALL_M = 0.3
MARGIN_M = 1.0  # unknown outside the outer wall
DOOR_M = (0.85, 1.0)
ROOM_M = (2.8, 6.0)  # room widths along a corridor
PILLAR_M = (0.3, 0.6)
PILLAR_CLEARANCE_M = 1.0

Rect = tuple[int, int, int, int]  # x0, y0, x1, y1 in px, half-open


class _Plan:
    """A canvas plus the seeded generator and the plan's sizes in pixels."""

    def __init__(self, rng: np.random.Generator, width_m: float, height_m: float, res: float):
        self.rng = rng
        self.res = res
        self.width = int(round(width_m / res))
        self.height = int(round(height_m / res))
        self.img = np.full((self.height, self.width), UNKNOWN_GREY, dtype=np.uint8)
        self.t = self.px(WALL_M)
        self.to = max(self.t, self.px(OUTER_WALL_M))
        self.margin = self.px(MARGIN_M)
        self.rooms: list[Rect] = []
        self.pillars = 0

    def px(self, metres: float) -> int:
        """Metres to a whole number of pixels (at least 1)."""
        return max(1, int(round(metres / self.res)))

    def rpx(self, lo_m: float, hi_m: float) -> int:
        """A random length in [lo_m, hi_m] metres, in pixels."""
        return self.px(float(self.rng.uniform(lo_m, hi_m)))

    def jitter(self, lo_m: float, hi_m: float) -> int:
        """A random signed offset in [lo_m, hi_m] metres, in pixels."""
        return int(round(float(self.rng.uniform(lo_m, hi_m)) / self.res))

    def solid(self, x0: int, y0: int, x1: int, y1: int) -> None:
        self.img[y0:y1, x0:x1] = OCCUPIED_GREY

    def free(self, x0: int, y0: int, x1: int, y1: int) -> None:
        if x1 <= x0 or y1 <= y0:
            raise _TooSmall(f"empty area ({x0}, {y0}, {x1}, {y1})")
        self.img[y0:y1, x0:x1] = FREE_GREY

    def ring(self, x0: int, y0: int, x1: int, y1: int, cw: int) -> None:
        """A corridor loop of width ``cw`` along the inside of rectangle (x0, y0, x1, y1)."""
        if x1 - x0 < 2 * cw + 3 * self.t or y1 - y0 < 2 * cw + 3 * self.t:
            raise _TooSmall("ring corridor")
        self.free(x0, y0, x1, y0 + cw)
        self.free(x0, y1 - cw, x1, y1)
        self.free(x0, y0, x0 + cw, y1)
        self.free(x1 - cw, y0, x1, y1)

    def door_offset(self, lo: int, hi: int, width: int) -> int:
        """Start of a door of ``width`` px in the wall segment [lo, hi), clear of its ends."""
        first, last = lo + self.t, hi - self.t - width
        if last < first:
            return (lo + hi - width) // 2
        return int(self.rng.integers(first, last + 1))

    def door(self, along: tuple[int, int], wall: tuple[int, int], horizontal: bool) -> None:
        """A door through a wall; ``wall``: the wall's across-range, ``along``: the room's side."""
        width = min(self.rpx(*DOOR_M), along[1] - along[0] - 2)
        a = self.door_offset(along[0], along[1], width)
        if horizontal:
            self.free(a, wall[0], a + width, wall[1])
        else:
            self.free(wall[0], a, wall[1], a + width)

    def split(
        self, lo: int, hi: int, sizes_m: tuple[float, float] = ROOM_M
    ) -> list[tuple[int, int]]:
        """Partition [lo, hi) into rooms of random widths separated by walls."""
        min_w, max_w = self.px(sizes_m[0]), self.px(sizes_m[1])
        if max_w < 2 * min_w + self.t:
            raise ValueError("room size range too narrow to partition")
        if hi - lo < self.px(DOOR_M[1]) + 2 * self.t + 2:
            return []
        out: list[tuple[int, int]] = []
        a = lo
        while a < hi:
            rest = hi - a
            if rest <= max_w:
                out.append((a, hi))
                break
            width = int(self.rng.integers(min_w, max_w + 1))
            if rest - width - self.t < min_w:
                width = (rest - self.t) // 2
            out.append((a, a + width))
            a += width + self.t
        return out

    def band(
        self,
        along: tuple[int, int],
        across: tuple[int, int],
        horizontal: bool,
        door_side: str,
        sizes_m: tuple[float, float] = ROOM_M,
    ) -> list[Rect]:
        """A row of rooms filling ``across`` x ``along``, each with a door on ``door_side``.

        ``horizontal``: the rooms line up along x (``along`` is an x range,
        ``across`` a y range). ``door_side`` "lo"/"hi": the corridor lies past the
        wall of thickness ``t`` before ``across[0]`` / after ``across[1]``.
        """
        if across[1] - across[0] < self.px(2.0):
            raise _TooSmall("room band")
        wall = (
            (across[0] - self.t, across[0])
            if door_side == "lo"
            else (across[1], across[1] + self.t)
        )
        rooms: list[Rect] = []
        for a0, a1 in self.split(along[0], along[1], sizes_m):
            rect = (a0, across[0], a1, across[1]) if horizontal else (across[0], a0, across[1], a1)
            self.free(*rect)
            self.door((a0, a1), wall, horizontal)
            rooms.append(rect)
        self.rooms.extend(rooms)
        return rooms

    def room(self, rect: Rect) -> Rect:
        self.free(*rect)
        self.rooms.append(rect)
        return rect

    def place_pillars(self, rect: Rect, pitch_m: tuple[float, float] = (3.0, 4.5)) -> int:
        """A regular grid of square pillars in an open area, >= 1 m from its walls."""
        x0, y0, x1, y1 = rect
        size = self.rpx(*PILLAR_M)
        clear = self.px(PILLAR_CLEARANCE_M)
        pitch = max(self.rpx(*pitch_m), size + clear)
        placed = 0
        spans = []
        for lo, hi in ((x0, x1), (y0, y1)):
            usable = hi - lo - 2 * clear - size
            if usable < 0:
                return 0
            n = 1 + usable // pitch
            spans.append(lo + clear + (usable - (n - 1) * pitch) // 2 + pitch * np.arange(n))
        for py in spans[1]:
            for px_ in spans[0]:
                self.solid(int(px_), int(py), int(px_) + size, int(py) + size)
                placed += 1
        self.pillars += placed
        return placed


class _TooSmall(ValueError):
    """Raised inside a layout when a region comes out empty or too small."""


# --------------------------------------------------------------------------------------------
# Styles
# --------------------------------------------------------------------------------------------
def _office(p: _Plan) -> None:
    t, to, m = p.t, p.to, p.margin
    bx0, by0, bx1, by1 = m, m, p.width - m, p.height - m
    p.solid(bx0, by0, bx1, by1)
    ix0, iy0, ix1, iy1 = bx0 + to, by0 + to, bx1 - to, by1 - to
    depth = p.rpx(3.5, 5.0)  # outer rooms
    cw = p.rpx(1.8, 2.4)
    rx0, ry0, rx1, ry1 = ix0 + depth + t, iy0 + depth + t, ix1 - depth - t, iy1 - depth - t
    p.ring(rx0, ry0, rx1, ry1, cw)

    # Outer band: top, left and right rows of rooms; the bottom row has a lobby.
    p.band((rx0, rx1), (iy0, iy0 + depth), True, "hi")
    p.band((ry0, ry1), (ix0, ix0 + depth), False, "hi")
    p.band((ry0, ry1), (ix1 - depth, ix1), False, "lo")
    lobby_w = min(p.rpx(7.0, 10.0), (rx1 - rx0) // 2)
    if lobby_w < p.px(4.0) or rx1 - rx0 < lobby_w + 2 * p.px(3.0):
        raise _TooSmall("office lobby")
    lx0 = int(p.rng.integers(rx0 + p.px(3.0), rx1 - lobby_w - p.px(3.0) + 1))
    lx1 = lx0 + lobby_w
    p.band((rx0, lx0 - t), (iy1 - depth, iy1), True, "lo")
    p.band((lx1 + t, rx1), (iy1 - depth, iy1), True, "lo")
    lobby = p.room((lx0, iy1 - depth, lx1, iy1))
    p.free(lx0 + p.px(0.5), ry1, lx1 - p.px(0.5), iy1 - depth)  # open to the ring
    p.place_pillars(lobby, pitch_m=(2.5, 3.5))

    # Corner rooms, reached through the neighbouring room of the top/bottom or side band.
    for cx, cy in ((ix0, iy0), (ix1 - depth, iy0), (ix0, iy1 - depth), (ix1 - depth, iy1 - depth)):
        p.room((cx, cy, cx + depth, cy + depth))
        if p.rng.integers(2):  # door into the top/bottom band's end room
            wall = (ix0 + depth, rx0) if cx == ix0 else (rx1, ix1 - depth)
            p.door((cy, cy + depth), wall, False)
        else:  # door into the side band's end room
            wall = (iy0 + depth, ry0) if cy == iy0 else (ry1, iy1 - depth)
            p.door((cx, cx + depth), wall, True)

    # Core: two rows of rooms back to back, a service block between them if deep.
    cx0, cy0, cx1, cy1 = rx0 + cw + t, ry0 + cw + t, rx1 - cw - t, ry1 - cw - t
    row = min((cy1 - cy0 - t) // 2, p.px(6.0))
    if row < p.px(2.5) or cx1 - cx0 < p.px(6.0):
        raise _TooSmall("office core")
    p.band((cx0, cx1), (cy0, cy0 + row), True, "lo")
    p.band((cx0, cx1), (cy1 - row, cy1), True, "hi")


def _campus(p: _Plan) -> None:
    t, to, m = p.t, p.to, p.margin
    wing = p.rpx(17.0, 20.0)
    gap = p.width - 2 * m - 2 * wing
    if gap < p.px(8.0):
        wing = (p.width - 2 * m - p.px(8.0)) // 2
        gap = p.width - 2 * m - 2 * wing
    if wing < p.px(12.0) or p.height - 2 * m < p.px(24.0):
        raise _TooSmall("campus wings")
    iy0, iy1 = m + to, p.height - m - to
    cw = p.rpx(1.8, 2.5)
    end = p.rpx(3.5, 5.0)  # end rooms at both ends of each spine
    sy0, sy1 = iy0 + end + t, iy1 - end - t
    ccw = p.rpx(2.0, 2.5)  # connectors
    # Rooms of 3.5-6 m between each end room and its connector, a hall >= 9 m between.
    offset_max_m = min(6.0, (sy1 - sy0 - 2 * ccw - p.px(9.0)) / 2 * p.res)
    if offset_max_m < 3.5:
        raise _TooSmall("campus hall")
    ct0 = sy0 + p.rpx(3.5, offset_max_m)
    cb0 = sy1 - p.rpx(3.5, offset_max_m) - ccw
    spines: list[tuple[int, int]] = []
    for x0, link_side in ((m, "east"), (p.width - m - wing, "west")):
        x1 = x0 + wing
        p.solid(x0, m, x1, p.height - m)
        ix0, ix1 = x0 + to, x1 - to
        west_depth = (ix1 - ix0 - cw - 2 * t) // 2 + p.jitter(-2.0, 0.0)
        sx0 = ix0 + west_depth + t
        sx1 = sx0 + cw
        spines.append((sx0, sx1))
        p.free(sx0, sy0, sx1, sy1)
        for y0, y1, side in ((iy0, iy0 + end, "hi"), (iy1 - end, iy1, "lo")):
            p.room((ix0, y0, ix1, y1))
            wall = (y1, y1 + t) if side == "hi" else (y0 - t, y0)
            p.door((sx0, sx1), wall, True)
        west, east = (ix0, sx0 - t), (sx1 + t, ix1)
        inner, outer = (east, west) if link_side == "east" else (west, east)
        outer_side = "hi" if outer == west else "lo"
        inner_side = "hi" if inner == west else "lo"
        p.band((sy0, sy1), outer, False, outer_side)
        for lo, hi in ((sy0, ct0 - t), (ct0 + ccw + t, cb0 - t), (cb0 + ccw + t, sy1)):
            p.band((lo, hi), inner, False, inner_side)
    # The link: two connectors around a hall with pillars, between the wings.
    lx0, lx1 = m + wing, p.width - m - wing
    p.solid(lx0, ct0 - to, lx1, cb0 + ccw + to)
    (_, left_spine_east), (right_spine_west, _) = spines[0], spines[1]
    p.free(left_spine_east, ct0, right_spine_west, ct0 + ccw)
    p.free(left_spine_east, cb0, right_spine_west, cb0 + ccw)
    hall = p.room((lx0, ct0 + ccw + t, lx1, cb0 - t))
    half = (lx1 - lx0) // 2
    for a0, a1 in ((lx0, lx0 + half), (lx0 + half, lx1)):
        for wall in ((ct0 + ccw, ct0 + ccw + t), (cb0 - t, cb0)):
            width = min(p.rpx(1.8, 3.0), a1 - a0 - 2 * t - 2)
            a = p.door_offset(a0, a1, width)
            p.free(a, wall[0], a + width, wall[1])
    p.place_pillars(hall)


def _lab(p: _Plan) -> None:
    t, to, m = p.t, p.to, p.margin
    bx0, by0, bx1, by1 = m, m, p.width - m, p.height - m
    p.solid(bx0, by0, bx1, by1)
    ix0, iy0, ix1, iy1 = bx0 + to, by0 + to, bx1 - to, by1 - to
    iw = ix1 - ix0
    cw = p.rpx(1.6, 2.2)
    depth = p.rpx(3.0, 4.0)  # rooms above and below the loop
    ry0, ry1 = iy0 + depth + t, iy1 - depth - t
    rx0 = ix0 + int(iw * p.rng.uniform(0.22, 0.3))
    rx1 = ix1 - int(iw * p.rng.uniform(0.22, 0.3))
    p.ring(rx0, ry0, rx1, ry1, cw)
    sy0 = (ry0 + ry1 - cw) // 2 + p.jitter(-1.0, 1.0)
    sy1 = sy0 + cw
    p.free(ix0, sy0, rx0, sy1)  # west spine, ends at the outer wall
    p.free(rx1, sy0, ix1, sy1)  # east spine
    lab_rooms = (3.0, 6.5)
    p.band((rx0, rx1), (iy0, ry0 - t), True, "hi", lab_rooms)
    p.band((rx0, rx1), (ry1 + t, iy1), True, "lo", lab_rooms)
    for x0, x1 in ((ix0, rx0 - t), (rx1 + t, ix1)):
        p.band((x0, x1), (iy0, sy0 - t), True, "hi", lab_rooms)
        p.band((x0, x1), (sy1 + t, iy1), True, "lo", lab_rooms)
    # The block inside the loop: two rows of rooms, or one row opening both ways.
    cx0, cy0, cx1, cy1 = rx0 + cw + t, ry0 + cw + t, rx1 - cw - t, ry1 - cw - t
    if cy1 - cy0 >= 2 * p.px(2.5) + t:
        row = (cy1 - cy0 - t) // 2
        p.band((cx0, cx1), (cy0, cy0 + row), True, "lo", lab_rooms)
        p.band((cx0, cx1), (cy1 - row, cy1), True, "hi", lab_rooms)
    else:
        for room in p.band((cx0, cx1), (cy0, cy1), True, "lo", lab_rooms):
            if p.rng.integers(2):
                p.door((room[0], room[2]), (cy1, cy1 + t), True)
    # Pillars in the largest room.
    largest = max(p.rooms, key=lambda r: (r[2] - r[0]) * (r[3] - r[1]))
    if p.place_pillars(largest, pitch_m=(2.5, 3.0)) == 0:
        raise _TooSmall("lab: no room large enough for pillars")


_LAYOUTS: dict[str, Callable[[_Plan], None]] = {"office": _office, "campus": _campus, "lab": _lab}


def draw_floor(
    seed: int,
    *,
    width_m: float | None = None,
    height_m: float | None = None,
    resolution: float = 0.05,
    style: str = "office",
) -> np.ndarray:
    """An office-like floor plan as a uint8 ROS occupancy image (254 free, 0 occupied, 205 unknown).

    The image is ``round(height_m / resolution)`` x ``round(width_m / resolution)``
    px; the building's outer wall is inset 1 m from the image border, unknown
    outside. ``width_m``/``height_m`` default to the style's nominal size
    (``NOMINAL_SIZE_M``). Deterministic per ``seed``. Raises ``ValueError`` for
    an unknown style or a size too small for it.
    """
    if style not in _LAYOUTS:
        raise ValueError(f"unknown floor style {style!r}; expected one of {', '.join(STYLES)}")
    if not resolution > 0:
        raise ValueError(f"resolution must be > 0, got {resolution}")
    if not 0.01 <= resolution <= 0.1:
        raise ValueError(f"resolution {resolution} m/px out of range [0.01, 0.1]")
    nominal = NOMINAL_SIZE_M[style]
    width_m = nominal[0] if width_m is None else float(width_m)
    height_m = nominal[1] if height_m is None else float(height_m)
    plan = _Plan(np.random.default_rng(seed), width_m, height_m, resolution)
    try:
        _LAYOUTS[style](plan)
    except _TooSmall as exc:
        raise ValueError(
            f"floor {width_m} x {height_m} m is too small for style {style!r} ({exc})"
        ) from None
    return plan.img


def bundled_floor(name: str) -> np.ndarray:
    """The image of bundled map ``name`` ("office", "campus" or "lab") as generated."""
    if name not in BUNDLED_SEEDS:
        raise ValueError(f"no bundled floor {name!r}; expected one of {', '.join(STYLES)}")
    return draw_floor(BUNDLED_SEEDS[name], style=name)


def main(argv: Sequence[str] | None = None) -> int:
    """Write the bundled maps: ``<out>/<name>/<name>.pgm`` and ``.yaml`` for each style."""
    parser = argparse.ArgumentParser(
        prog="python -m extraction.floorplan", description="Write TopoPatrol's bundled floor maps."
    )
    parser.add_argument("--out", type=Path, default=MAPS_DIR, help=f"default: {MAPS_DIR}")
    args = parser.parse_args(argv)
    for name in STYLES:
        image = bundled_floor(name)
        path = write_ros_map(image, args.out / name, name, 0.05)
        h, w = image.shape
        print(f"{path}  {w}x{h} px  ({w * 0.05:g} x {h * 0.05:g} m)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
