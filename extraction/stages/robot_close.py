"""Stage ``robot_close``: EVG-THIN's check that the robot lies in the clearance disc of
some skeleton cell (when ``robot_close`` is on and ``robot_loc`` given)."""

from __future__ import annotations

import numpy as np

from ..errors import ExtractionError
from ..state import State


def run(state: State) -> None:
    """Sets nothing; ExtractionError if the robot is not close to the skeleton."""
    if state.params.robot.close and state.robot_px is not None:
        check_robot_close(state.skeleton, state.dist, state.robot_px, state.name)


def check_robot_close(skeleton: np.ndarray, dist: np.ndarray, robot_px, source: str) -> None:
    """ExtractionError unless pixel ``robot_px`` (col, row) lies within the clearance of
    some pixel of the bool ``skeleton``."""
    rows, cols = np.nonzero(skeleton)
    d = np.hypot(cols - robot_px[0], rows - robot_px[1])
    if not (d <= dist[rows, cols]).any():
        raise ExtractionError(
            f"{source}: robot_close: the robot at pixel {robot_px} lies in the clearance disc "
            "of no skeleton cell; move robot_loc or turn robot_close off"
        )
