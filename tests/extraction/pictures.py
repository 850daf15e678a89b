"""Tiny hand-drawn images for the stage tests: ``#``/``.`` pictures and their counts."""

from __future__ import annotations

import cv2
import numpy as np


def picture(text: str) -> np.ndarray:
    """uint8 0/1 image of a ``#``/``.`` picture."""
    rows = text.strip().split()
    assert len({len(r) for r in rows}) == 1, "ragged picture"
    return np.array([[ch == "#" for ch in row] for row in rows], dtype=np.uint8)


def pixels(mask: np.ndarray) -> set[tuple[int, int]]:
    """{(row, col)} of the nonzero pixels."""
    return {(int(r), int(c)) for r, c in np.argwhere(mask)}


def has_2x2(mask: np.ndarray) -> bool:
    m = mask > 0
    return bool((m[:-1, :-1] & m[1:, :-1] & m[:-1, 1:] & m[1:, 1:]).any())


def n_fg8(mask: np.ndarray) -> int:
    return cv2.connectedComponents((mask > 0).astype(np.uint8), connectivity=8)[0] - 1


def n_bg4(mask: np.ndarray) -> int:
    """4-connected background components, with a background frame around the image."""
    bg = np.pad((mask == 0).astype(np.uint8), 1, constant_values=1)
    return cv2.connectedComponents(bg, connectivity=4)[0] - 1
