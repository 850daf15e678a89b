"""Writing a map in ROS map_server's format: ``name.pgm`` and ``name.yaml``, atomically."""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np

from topo_base.atomic import atomic_write_bytes

from .load import DEFAULT_FREE_THRESH, DEFAULT_OCCUPIED_THRESH


def write_ros_map(
    image: np.ndarray,
    directory: str | os.PathLike[str],
    name: str,
    resolution: float,
    origin: tuple[float, float] = (0.0, 0.0),
) -> Path:
    """Write ``name.pgm`` (binary P5) and ``name.yaml`` (ROS map_server) atomically.

    Each file goes to a temporary file in ``directory`` first and is then moved
    into place with ``os.replace`` (``topo_base.atomic``), so a reader never
    sees half a map; the image is written before the YAML that names it.
    Returns the YAML path.
    """
    image = np.asarray(image)
    if image.ndim != 2 or image.dtype != np.uint8 or image.size == 0:
        raise ValueError(
            f"map image must be a non-empty 2-D uint8 array, got {image.dtype} {image.shape}"
        )
    if not name or Path(name).name != name:
        raise ValueError(f"map name must be a plain file name, got {name!r}")
    if not resolution > 0:
        raise ValueError(f"resolution must be > 0, got {resolution}")
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    ok, encoded = cv2.imencode(".pgm", image)
    if not ok:
        raise ValueError(f"could not encode {name}.pgm")
    pgm = directory / f"{name}.pgm"
    yaml_path = directory / f"{name}.yaml"
    ox, oy = (float(v) for v in origin)
    text = (
        f"image: {pgm.name}\n"
        f"resolution: {float(resolution)!r}\n"
        f"origin: [{ox!r}, {oy!r}, 0.0]\n"
        "negate: 0\n"
        f"occupied_thresh: {DEFAULT_OCCUPIED_THRESH!r}\n"
        f"free_thresh: {DEFAULT_FREE_THRESH!r}\n"
    )
    atomic_write_bytes(pgm, encoded.tobytes())
    atomic_write_bytes(yaml_path, text.encode())
    return yaml_path
