"""The paper's figure view of an extracted graph drawn on its map.

What :func:`overlay` draws, bottom to top:

1. the map (free white, walls black, unknown grey), scaled up with nearest
   neighbour so its pixels stay sharp;
2. the skeleton in red, or the edges' pixel routes in red (``draw_edges``, or
   when there is no skeleton; an edge without a route is a straight line);
3. every vertex as a blue dot;
4. a scale bar in a white box at the bottom left: a bar of a round length
   (1-2-5 series: ... 1, 2, 5, 10, 20, 50 m ...) chosen to be 10-25 % of the
   picture's width, with its length written above it ("5 m"), from
   ``graph.map.resolution`` and the drawing scale (see :func:`scale_bar`);
5. the vertex IDs in blue, each with a thin white halo so it reads on red
   routes and black walls; labels are drawn after all the dots, so no dot hides
   a label.

The label rule (:func:`label_boxes`): vertices are taken in id order and
each label box (``cv2.getTextSize`` plus the halo) is tried at a few places
around its dot: right-above, right-below, left-above, left-below, above,
below. With ``labels="auto"`` (the default) a label goes to the first place
that lies inside the picture and overlaps no label already placed, no dot and
not the scale bar; a label that fits nowhere is left out, so dense graphs stay
readable. ``labels=True`` draws every label, at the least bad of those places
(inside the picture first, then fewest dot cells covered, then fewest label
cells); ``labels=False`` draws none. Overlaps are checked on a coarse uint8
occupancy grid of the picture with numpy slices, so placing costs a few small
array operations per vertex, not a comparison against every other label.
"""

from __future__ import annotations

import math
import os
from typing import NamedTuple

import cv2
import numpy as np

from topo_base.atomic import atomic_write_bytes

from .graph import TopoGraph
from .load import FREE, OCCUPIED

RED = (0, 0, 220)  # BGR
BLUE = (200, 40, 0)
GREEN = (40, 160, 40)
WHITE = (255, 255, 255)
BLACK = (0, 0, 0)
GREY = (120, 120, 120)

FONT = cv2.FONT_HERSHEY_SIMPLEX
#: side in picture pixels of one cell of the label-occupancy grid
CELL = 2
#: (label mode) values accepted by ``labels``
LABEL_MODES = (True, False, "auto")

#: a box in picture pixels, half-open: columns x0..x1-1, rows y0..y1-1
Box = tuple[int, int, int, int]


class Style(NamedTuple):
    """Sizes in picture pixels for one drawing scale."""

    radius: int  # vertex dot radius
    font: float  # cv2 font scale of the labels and the scale bar
    line: int  # route thickness
    halo: int  # stroke thickness of the white halo behind a label
    pad: int  # margin kept around a label's text in its box


def style(scale: float) -> Style:
    """The sizes :func:`overlay` uses at ``scale`` picture pixels per map pixel."""
    return Style(
        radius=max(3, int(round(3 * scale))),
        font=max(0.35, 0.3 * scale),
        line=max(1, int(round(scale))),
        halo=3,
        pad=1,
    )


def _label_mode(labels) -> bool | str:
    if isinstance(labels, str):
        if labels == "auto":
            return "auto"
    elif isinstance(labels, (bool, np.bool_)):
        return bool(labels)
    raise ValueError(f"labels must be True, False or 'auto', got {labels!r}")


def _centres(graph: TopoGraph, scale: float) -> tuple[list[int], list[int], list[int]]:
    """(ids, x, y) of the vertex dots in picture pixels, in id order."""
    vertices = sorted(graph.vertices, key=lambda v: v.id)
    if not vertices:
        return [], [], []
    pos = np.array([(v.col, v.row) for v in vertices], dtype=float)
    xy = ((pos + 0.5) * scale).astype(np.int64)
    return [v.id for v in vertices], xy[:, 0].tolist(), xy[:, 1].tolist()


def _marker_box(x: int, y: int, radius: int) -> Box:
    # one pixel beyond the radius for the anti-aliased rim
    return (x - radius - 1, y - radius - 1, x + radius + 2, y + radius + 2)


def marker_boxes(graph: TopoGraph, scale: float) -> list[tuple[int, int, int, int, int]]:
    """``(vertex_id, x0, y0, x1, y1)`` of every vertex dot (half-open picture pixels)."""
    radius = style(scale).radius
    ids, xs, ys = _centres(graph, scale)
    return [(i, *_marker_box(x, y, radius)) for i, x, y in zip(ids, xs, ys, strict=True)]


# ---- scale bar --------------------------------------------------------------------------------
def scale_bar(width_px: int, resolution: float, scale: float) -> tuple[float, int]:
    """(metres, picture pixels) of the scale bar for a picture ``width_px`` wide.

    ``resolution`` is metres per map pixel and ``scale`` picture pixels per map
    pixel. The length is the largest 1-2-5 value (..., 0.5, 1, 2, 5, 10, ... m)
    at most 25 % of the picture's width in metres, hence more than 10 % of it.
    """
    for name, value in (("width_px", width_px), ("resolution", resolution), ("scale", scale)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"scale_bar: {name} must be a finite number > 0, got {value!r}")
    limit = 0.25 * width_px * resolution / scale
    if not (math.isfinite(limit) and limit > 0):
        raise ValueError(f"scale_bar: the picture spans {4 * limit!r} m, not a usable length")
    top = math.floor(math.log10(limit))
    metres = 0.0
    for exponent in (top - 1, top, top + 1):  # one either side guards log10's rounding
        for mantissa in (1, 2, 5):
            value = float(f"{mantissa}e{exponent}")
            if value <= limit * (1 + 1e-9):
                metres = value
    return metres, max(1, int(round(metres / resolution * scale)))


def _metres_text(metres: float) -> str:
    return f"{metres:.0f} m" if 1e5 <= metres < 1e15 else f"{metres:g} m"


class _Bar(NamedTuple):
    metres: float
    pixels: int
    text: str
    box: Box  # the white box
    bar: Box  # the black bar
    tick: int  # height of the end ticks (from the bar's bottom)
    org: tuple[int, int]  # cv2 origin of the text


def _bar_layout(shape: tuple[int, ...], resolution: float, scale: float) -> _Bar | None:
    """Where the scale bar goes in a picture of ``shape``; None if it cannot be drawn."""
    h, w = shape[:2]
    try:
        metres, pixels = scale_bar(w, resolution, scale)
    except (TypeError, ValueError):
        return None
    text = _metres_text(metres)
    st = style(scale)
    (tw, th), base = cv2.getTextSize(text, FONT, st.font, 1)
    pad = max(3, int(round(1.5 * scale)))
    thick = max(2, int(round(scale)))
    tick = 3 * thick
    box_w = 2 * pad + max(pixels, tw)
    box_h = 2 * pad + th + base + tick
    x0, y1 = pad, h - pad
    x1, y0 = x0 + box_w, y1 - box_h
    if x1 > w or y0 < 0:
        return None
    bx, by1 = x0 + pad, y1 - pad
    bar = (bx, by1 - thick, bx + pixels, by1)
    org = (bx + max(0, (pixels - tw) // 2), y0 + pad + th)
    return _Bar(metres, pixels, text, (x0, y0, x1, y1), bar, tick, org)


def _draw_bar(img: np.ndarray, bar: _Bar, font: float) -> None:
    x0, y0, x1, y1 = bar.box
    cv2.rectangle(img, (x0, y0), (x1 - 1, y1 - 1), WHITE, -1)
    cv2.rectangle(img, (x0, y0), (x1 - 1, y1 - 1), GREY, 1)
    bx0, by0, bx1, by1 = bar.bar
    thick = by1 - by0
    cv2.rectangle(img, (bx0, by0), (bx1 - 1, by1 - 1), BLACK, -1)
    for tx in (bx0, max(bx0, bx1 - thick)):  # end ticks, inside the bar's span
        cv2.rectangle(img, (tx, by1 - bar.tick), (tx + thick - 1, by1 - 1), BLACK, -1)
    cv2.putText(img, bar.text, bar.org, FONT, font, BLACK, 1, cv2.LINE_AA)


# ---- label placement --------------------------------------------------------------------------
class _Occupancy:
    """Coarse uint8 grid over the picture; boxes cover every cell they touch."""

    def __init__(self, shape: tuple[int, int], cell: int = CELL):
        self.cell = cell
        self.grid = np.zeros((-(-shape[0] // cell), -(-shape[1] // cell)), dtype=np.uint8)

    def _cells(self, box: Box) -> tuple[slice, slice]:
        x0, y0, x1, y1 = box
        c = self.cell
        return (
            slice(max(0, y0 // c), max(0, -(-y1 // c))),
            slice(max(0, x0 // c), max(0, -(-x1 // c))),
        )

    def mark(self, box: Box) -> None:
        self.grid[self._cells(box)] = 1

    def hit(self, box: Box) -> bool:
        return bool(self.grid[self._cells(box)].any())

    def count(self, box: Box) -> int:
        return int(np.count_nonzero(self.grid[self._cells(box)]))


def _text_size(text: str, st: Style) -> tuple[int, int, int]:
    """(box width, box height, text height above the baseline) of a label."""
    (tw, th), base = cv2.getTextSize(text, FONT, st.font, st.halo)
    return tw + 2 * st.pad, th + base + 2 * st.pad, th


def _candidates(x: int, y: int, radius: int, bw: int, bh: int) -> list[Box]:
    """Label boxes around the dot at (x, y): right-above, right-below, left-above,
    left-below, above, below; none overlaps the dot's own box."""
    right, left = x + radius + 2, x - radius - 1 - bw
    top, bottom = y - radius - 1 - bh, y + radius + 2
    mid = x - bw // 2
    spots = (
        (right, y + 1 - bh),
        (right, y),
        (left, y + 1 - bh),
        (left, y),
        (mid, top),
        (mid, bottom),
    )
    return [(sx, sy, sx + bw, sy + bh) for sx, sy in spots]


def _outside(box: Box, h: int, w: int) -> int:
    """Area of ``box`` that lies outside an ``h`` x ``w`` picture."""
    x0, y0, x1, y1 = box
    inside = max(0, min(x1, w) - max(x0, 0)) * max(0, min(y1, h) - max(y0, 0))
    return (x1 - x0) * (y1 - y0) - inside


def label_boxes(
    graph: TopoGraph, shape: tuple[int, ...], scale: float, labels: bool | str = "auto"
) -> list[tuple[int, int, int, int, int]]:
    """``(vertex_id, x0, y0, x1, y1)`` of the ID labels :func:`overlay` draws.

    ``shape`` is the picture's ``(height, width)`` in picture pixels, ``scale``
    picture pixels per map pixel; boxes are half-open (columns ``x0..x1-1``) and
    include the label's halo. See the module docstring for the placement rule.
    """
    mode = _label_mode(labels)
    if mode is False:
        return []
    h, w = shape[:2]
    st = style(scale)
    ids, xs, ys = _centres(graph, scale)
    blocked = _Occupancy((h, w))  # dots and the scale bar
    placed = _Occupancy((h, w))  # labels
    for x, y in zip(xs, ys, strict=True):
        blocked.mark(_marker_box(x, y, st.radius))
    bar = _bar_layout((h, w), graph.map.resolution, scale)
    if bar is not None:
        blocked.mark(bar.box)
    out: list[tuple[int, int, int, int, int]] = []
    for vid, x, y in zip(ids, xs, ys, strict=True):
        bw, bh, _ = _text_size(str(vid), st)
        boxes = _candidates(x, y, st.radius, bw, bh)
        if mode == "auto":
            box = next(
                (
                    b
                    for b in boxes
                    if b[0] >= 0
                    and b[1] >= 0
                    and b[2] <= w
                    and b[3] <= h
                    and not blocked.hit(b)
                    and not placed.hit(b)
                ),
                None,
            )
            if box is None:
                continue
        else:  # min keeps the first of equally good places
            box = min(boxes, key=lambda b: (_outside(b, h, w), blocked.count(b), placed.count(b)))
        placed.mark(box)
        out.append((vid, *box))
    return out


# ---- the picture ------------------------------------------------------------------------------
def overlay(
    classes: np.ndarray | None,
    graph: TopoGraph,
    skeleton: np.ndarray | None = None,
    *,
    scale: float | None = None,
    labels: bool | str = "auto",
    draw_edges: bool = False,
) -> np.ndarray:
    """BGR uint8 picture of the map with the skeleton (red), vertices (blue), IDs and a scale bar.

    ``classes`` may be None for a bare graph (a white canvas of the map's size).
    ``draw_edges`` draws the edges' routes instead of (or over) the skeleton.
    ``scale`` defaults to a size where labels stay readable (long side ~1200 px).
    ``labels``: ``"auto"`` (IDs only where they fit), True (all) or False (none).
    """
    _label_mode(labels)
    h, w = classes.shape if classes is not None else (graph.map.height, graph.map.width)
    if scale is None:
        scale = float(np.clip(1200.0 / max(h, w), 1.0, 4.0))
    st = style(scale)
    base = np.full((h, w), 255, dtype=np.uint8)
    if classes is not None:
        base[classes == OCCUPIED] = 0
        base[(classes != OCCUPIED) & (classes != FREE)] = 205
    img = cv2.cvtColor(base, cv2.COLOR_GRAY2BGR)
    if skeleton is not None:
        img[skeleton] = RED
    size = (int(round(w * scale)), int(round(h * scale)))
    img = cv2.resize(img, size, interpolation=cv2.INTER_NEAREST if scale >= 1 else cv2.INTER_AREA)
    if draw_edges or skeleton is None:
        for e in graph.edges:
            if e.path is not None:
                pts = ((e.path + 0.5) * scale).astype(np.int32).reshape(-1, 1, 2)
                cv2.polylines(img, [pts], False, RED, st.line, cv2.LINE_AA)
            else:
                a, b = graph.vertices[e.u], graph.vertices[e.v]
                p = (int((a.col + 0.5) * scale), int((a.row + 0.5) * scale))
                q = (int((b.col + 0.5) * scale), int((b.row + 0.5) * scale))
                cv2.line(img, p, q, RED, st.line, cv2.LINE_AA)
    _, xs, ys = _centres(graph, scale)
    for x, y in zip(xs, ys, strict=True):
        cv2.circle(img, (x, y), st.radius, BLUE, -1, cv2.LINE_AA)
    bar = _bar_layout(img.shape, graph.map.resolution, scale)
    if bar is not None:
        _draw_bar(img, bar, st.font)
    for vid, x0, y0, _, _ in label_boxes(graph, img.shape, scale, labels):
        text = str(vid)
        org = (x0 + st.pad, y0 + st.pad + _text_size(text, st)[2])
        cv2.putText(img, text, org, FONT, st.font, WHITE, st.halo, cv2.LINE_AA)
        cv2.putText(img, text, org, FONT, st.font, BLUE, 1, cv2.LINE_AA)
    return img


def png_bytes(image: np.ndarray, path: str | os.PathLike = "picture") -> bytes:
    """The PNG encoding of ``image`` (``path`` names it in an error)."""
    ok, data = cv2.imencode(".png", image)
    if not ok:  # pragma: no cover - cv2 failure
        raise ValueError(f"{path}: could not encode the picture as PNG")
    return data.tobytes()


def write_png(path: str | os.PathLike, image: np.ndarray) -> None:
    """Encode and write a PNG atomically."""
    atomic_write_bytes(path, png_bytes(image, path))
