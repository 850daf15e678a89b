"""render_mode="human": an OpenCV window for the env's frames, when a display exists."""

from __future__ import annotations

import os
import sys

import cv2
import numpy as np


class DisplayUnavailableError(RuntimeError):
    """A :class:`Window` cannot open (no display, or OpenCV without GUI support)."""


def display_available(environ: dict | None = None, platform: str | None = None) -> bool:
    """Whether a window can be shown: on Linux, DISPLAY or WAYLAND_DISPLAY must be set."""
    environ = os.environ if environ is None else environ
    platform = sys.platform if platform is None else platform
    if platform.startswith("linux"):
        return bool(environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"))
    return True


class Window:
    """An OpenCV window showing RGB frames at ``fps`` (``render_mode="human"``).

    Raises :class:`DisplayUnavailableError` when there is no display or the OpenCV build
    has no GUI (``opencv-python-headless``, the project's default); the env turns that
    into one warning.
    """

    def __init__(self, title: str, fps: float):
        if not display_available():
            raise DisplayUnavailableError(
                "render_mode='human' needs a display, and neither DISPLAY nor WAYLAND_DISPLAY "
                "is set; use render_mode='rgb_array' and save the frames "
                "(python -m topo_gym.demo writes a GIF)"
            )
        try:
            cv2.namedWindow(title, cv2.WINDOW_AUTOSIZE)
        except cv2.error as exc:
            raise DisplayUnavailableError(
                "render_mode='human' needs an OpenCV build with GUI support (opencv-python, "
                "not opencv-python-headless); or use render_mode='rgb_array' "
                f"(OpenCV said: {str(exc).strip().splitlines()[-1]})"
            ) from None
        self.title = title
        self.delay_ms = max(1, int(round(1000.0 / fps)))

    def show(self, frame: np.ndarray) -> None:
        """Show an RGB frame and wait one frame period (``metadata["render_fps"]``)."""
        cv2.imshow(self.title, np.ascontiguousarray(frame[:, :, ::-1]))
        cv2.waitKey(self.delay_ms)

    def close(self) -> None:
        cv2.destroyWindow(self.title)
