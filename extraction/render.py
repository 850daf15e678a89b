"""The paper's figure view: the map, the skeleton in red, vertices as blue dots with IDs."""

from __future__ import annotations

import os

import cv2
import numpy as np

from topo_base.atomic import atomic_write_bytes

from .graph import TopoGraph
from .load import FREE, OCCUPIED

RED = (0, 0, 220)  # BGR
BLUE = (200, 40, 0)
GREEN = (40, 160, 40)


def overlay(
    classes: np.ndarray | None,
    graph: TopoGraph,
    skeleton: np.ndarray | None = None,
    *,
    scale: float | None = None,
    labels: bool = True,
    draw_edges: bool = False,
) -> np.ndarray:
    """BGR uint8 picture of the map with the skeleton (red) and vertices (blue, with IDs).

    ``classes`` may be None for a bare graph (a white canvas of the map's size).
    ``draw_edges`` draws the edges' routes instead of (or over) the skeleton.
    ``scale`` defaults to a size where labels stay readable (long side ~1200 px).
    """
    h, w = classes.shape if classes is not None else (graph.map.height, graph.map.width)
    if scale is None:
        scale = float(np.clip(1200.0 / max(h, w), 1.0, 4.0))
    base = np.full((h, w), 255, dtype=np.uint8)
    if classes is not None:
        base[classes == OCCUPIED] = 0
        base[(classes != OCCUPIED) & (classes != FREE)] = 205
    img = cv2.cvtColor(base, cv2.COLOR_GRAY2BGR)
    if skeleton is not None:
        img[skeleton] = RED
    size = (int(round(w * scale)), int(round(h * scale)))
    img = cv2.resize(img, size, interpolation=cv2.INTER_NEAREST if scale >= 1 else cv2.INTER_AREA)
    thick = max(1, int(round(scale)))
    if draw_edges or skeleton is None:
        for e in graph.edges:
            if e.path is not None:
                pts = ((e.path + 0.5) * scale).astype(np.int32).reshape(-1, 1, 2)
                cv2.polylines(img, [pts], False, RED, thick, cv2.LINE_AA)
            else:
                a, b = graph.vertices[e.u], graph.vertices[e.v]
                p = (int((a.col + 0.5) * scale), int((a.row + 0.5) * scale))
                q = (int((b.col + 0.5) * scale), int((b.row + 0.5) * scale))
                cv2.line(img, p, q, RED, thick, cv2.LINE_AA)
    radius = max(3, int(round(3 * scale)))
    font = max(0.35, 0.3 * scale)
    for v in graph.vertices:
        centre = (int((v.col + 0.5) * scale), int((v.row + 0.5) * scale))
        cv2.circle(img, centre, radius, BLUE, -1, cv2.LINE_AA)
        if labels:
            org = (centre[0] + radius, centre[1] - radius)
            cv2.putText(img, str(v.id), org, cv2.FONT_HERSHEY_SIMPLEX, font, BLUE, 1, cv2.LINE_AA)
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
