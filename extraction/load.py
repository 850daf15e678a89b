"""Reading a ROS map_server map (YAML + image), a bare image or an array into cell
classes (the ``load`` stage's work; image files are decoded by :mod:`.images`)."""

from __future__ import annotations

import errno
import os
import stat
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from topo_base.config import finite_number, finite_xy, is_integer, read_mapping
from topo_base.paths import is_link_loop

from .errors import MapLoadError
from .graph import MapInfo
from .images import IMAGE_SUFFIXES, MAX_PIXELS, check_pixel_count, read_image

#: the cell classes (uint8) of a GridMap; not grey levels (those are in .floorplan)
FREE, UNKNOWN, OCCUPIED = 0, 1, 2

# ROS map_server's defaults for bare images (and for YAML keys it makes optional).
DEFAULT_OCCUPIED_THRESH = 0.65
DEFAULT_FREE_THRESH = 0.196
DEFAULT_RESOLUTION = 0.05

__all__ = [
    "DEFAULT_FREE_THRESH",
    "DEFAULT_OCCUPIED_THRESH",
    "DEFAULT_RESOLUTION",
    "FREE",
    "IMAGE_SUFFIXES",
    "MAX_PIXELS",
    "OCCUPIED",
    "UNKNOWN",
    "GridMap",
    "MapLoadError",
    "classify",
    "load_map",
    "read_map_yaml",
]


@dataclass
class GridMap:
    """Cell classes (FREE/UNKNOWN/OCCUPIED, uint8) plus the map metadata."""

    classes: np.ndarray
    info: MapInfo
    source: str

    @property
    def free(self) -> np.ndarray:
        return self.classes == FREE


def classify(
    grey: np.ndarray,
    *,
    negate: bool = False,
    occupied_thresh: float = DEFAULT_OCCUPIED_THRESH,
    free_thresh: float = DEFAULT_FREE_THRESH,
    mode: str = "trinary",
    min_unknown: int | None = None,
    max_unknown: int | None = None,
) -> np.ndarray:
    """Classify a greyscale image into FREE/UNKNOWN/OCCUPIED.

    ``grey`` is uint8, or float on the same 0..255 scale (the mean of a colour
    pixel's channels, a 16-bit value scaled), compared without rounding.

    map_server's rule: p = (255 - v) / 255 (or v / 255 with negate); occupied if
    p > occupied_thresh, free if p < free_thresh, unknown otherwise. With
    EVG-THIN's ``min_unknown``/``max_unknown`` given instead: occupied
    0..min-1, unknown min..max, free max+1..255. ``mode: raw`` reads values as
    occupancy percentages p = v / 100 (values above 100 are unknown).
    """
    grey = np.asarray(grey)
    out = np.full(grey.shape, UNKNOWN, dtype=np.uint8)
    if min_unknown is not None or max_unknown is not None:
        lo = 1 if min_unknown is None else int(min_unknown)
        hi = 254 if max_unknown is None else int(max_unknown)
        if not 1 <= lo <= hi <= 254:
            raise ValueError(
                f"min_unknown={lo}, max_unknown={hi}: need 1 <= min_unknown <= max_unknown <= 254"
            )
        out[grey < lo] = OCCUPIED
        out[grey > hi] = FREE
        return out
    if mode not in ("trinary", "scale", "raw"):
        raise ValueError(f"mode={mode!r}: expected one of trinary, scale, raw")
    if not 0.0 <= free_thresh <= occupied_thresh <= 1.0:
        raise ValueError(
            f"free_thresh={free_thresh}, occupied_thresh={occupied_thresh}: "
            "need 0 <= free_thresh <= occupied_thresh <= 1"
        )
    if grey.dtype == np.uint8:
        # a table over the 256 grey values: the same decisions as map_server's float test
        table = _classes_of(
            np.arange(256, dtype=np.float64), negate, occupied_thresh, free_thresh, mode
        )
        if grey.ndim == 2 and grey.size:
            return cv2.LUT(np.ascontiguousarray(grey), table)  # table[grey], faster
        return table[grey]
    return _classes_of(
        grey.astype(np.float64, copy=False), negate, occupied_thresh, free_thresh, mode
    )


def _classes_of(values: np.ndarray, negate, occupied_thresh, free_thresh, mode) -> np.ndarray:
    if mode == "raw":
        with np.errstate(invalid="ignore"):
            p = np.where(values <= 100, values / 100.0, np.nan)
    else:
        p = values / 255.0 if negate else (255.0 - values) / 255.0
    out = np.full(values.shape, UNKNOWN, dtype=np.uint8)
    out[p > occupied_thresh] = OCCUPIED
    out[p < free_thresh] = FREE
    return out


def _check_pixels(shape: tuple[int, ...], source: str) -> None:
    if len(shape) != 2 or shape[0] < 3 or shape[1] < 3:
        raise MapLoadError(f"{source}: map must be a 2-D image of at least 3x3 px, got {shape}")
    check_pixel_count(shape[1], shape[0], source)


def _check_arguments(label: str, negate, occupied_thresh, free_thresh, min_unknown, max_unknown):
    """load_map's classification arguments (None: the YAML's or map_server's default)."""
    if negate is not None and not (
        isinstance(negate, (bool, np.bool_)) or (is_integer(negate) and negate in (0, 1))
    ):
        raise MapLoadError(f"{label}: negate must be 0 or 1 (or true or false), got {negate!r}")
    for key, value in (("occupied_thresh", occupied_thresh), ("free_thresh", free_thresh)):
        if value is not None and not (finite_number(value) and 0 <= value <= 1):
            raise MapLoadError(f"{label}: {key} must be a number from 0 to 1, got {value!r}")
    for key, value in (("min_unknown", min_unknown), ("max_unknown", max_unknown)):
        if value is not None and not (is_integer(value) and 1 <= value <= 254):
            raise MapLoadError(
                f"{label}: {key} must be an integer grey level from 1 to 254, got {value!r}"
            )


def _number(doc: dict, key: str, path: Path, default=None) -> float:
    if key not in doc:
        if default is None:
            raise MapLoadError(f"{path}: missing required field '{key}'")
        return default
    value = doc[key]
    if not finite_number(value):
        raise MapLoadError(f"{path}: field '{key}' must be a finite number, got {value!r}")
    return float(value)


def read_map_yaml(path: str | os.PathLike, image: str | None = None) -> tuple[Path, dict]:
    """Parse a map_server YAML; returns (image path, classification keywords + metadata).

    ``image`` overrides the YAML's image (relative to the YAML's folder), for maps
    whose YAML names a file that does not exist (patrolling_sim's ctcv).
    """
    path = Path(path)
    try:
        doc = read_mapping(path, "map file")
    except ValueError as exc:
        raise MapLoadError(str(exc)) from None
    if not doc:
        raise MapLoadError(
            f"{path}: expected a map_server YAML mapping with 'image' and 'resolution'"
        )
    if image is not None and not (isinstance(image, str) and image):
        raise MapLoadError(f"{path}: image must be a file name (relative to it), got {image!r}")
    name = image if image is not None else doc.get("image")
    if not isinstance(name, str) or not name:
        raise MapLoadError(f"{path}: missing required field 'image'")
    resolution = _number(doc, "resolution", path)
    if resolution <= 0:
        raise MapLoadError(f"{path}: field 'resolution' must be > 0, got {resolution}")
    origin = doc.get("origin", [0.0, 0.0, 0.0])
    if not finite_xy(origin):
        raise MapLoadError(f"{path}: field 'origin' must be a list [x, y, yaw], got {origin!r}")
    negate = doc.get("negate", 0)
    if negate not in (0, 1, True, False):
        raise MapLoadError(f"{path}: field 'negate' must be 0 or 1, got {negate!r}")
    mode = doc.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise MapLoadError(f"{path}: field 'mode' must be trinary, scale or raw, got {mode!r}")
    if "\x00" in name:
        raise MapLoadError(f"{path}: field 'image' {name!r} contains a NUL byte")
    image_path = Path(name) if os.path.isabs(name) else path.parent / name
    try:
        image_mode = image_path.stat().st_mode
    except OSError as exc:
        if exc.errno in (errno.ENOENT, errno.ENOTDIR):
            problem = "which does not exist"
        elif exc.errno == errno.ELOOP:
            problem = "a symbolic link loop (it leads back to itself); point it at the map image"
        else:
            problem = f"which cannot be read ({exc.strerror or exc})"
        raise MapLoadError(f"{path}: field 'image' names {image_path}, {problem}") from None
    if stat.S_ISDIR(image_mode):
        raise MapLoadError(f"{path}: field 'image' names {image_path}, a folder, not an image")
    meta = {
        "resolution": resolution,
        "origin": (float(origin[0]), float(origin[1])),
        "negate": bool(negate),
        "occupied_thresh": _number(doc, "occupied_thresh", path, DEFAULT_OCCUPIED_THRESH),
        "free_thresh": _number(doc, "free_thresh", path, DEFAULT_FREE_THRESH),
        "mode": mode,
    }
    return image_path, meta


def load_map(
    source,
    *,
    image: str | None = None,
    resolution: float | None = None,
    origin: tuple[float, float] | None = None,
    negate: bool | None = None,
    occupied_thresh: float | None = None,
    free_thresh: float | None = None,
    min_unknown: int | None = None,
    max_unknown: int | None = None,
) -> GridMap:
    """Load ``source`` (map YAML path, image path, or uint8/bool array) as a GridMap.

    Arrays: bool means True = free; uint8 is a greyscale map image. Keyword
    arguments override the YAML's values; bare images use map_server's defaults
    and ``resolution`` (default 0.05 m/px).
    """
    meta: dict = {
        "resolution": DEFAULT_RESOLUTION,
        "origin": (0.0, 0.0),
        "negate": False,
        "occupied_thresh": DEFAULT_OCCUPIED_THRESH,
        "free_thresh": DEFAULT_FREE_THRESH,
        "mode": "trinary",
    }
    image_name = None
    if isinstance(source, np.ndarray):
        label = "<array>"
        _check_pixels(source.shape, label)
        if source.dtype == bool:
            classes = np.where(source, FREE, OCCUPIED).astype(np.uint8)
            grey = None
        elif source.dtype == np.uint8:
            grey = source
        else:
            raise MapLoadError(f"{label}: expected a bool or uint8 array, got {source.dtype}")
    else:
        text = os.fspath(source) if isinstance(source, os.PathLike) else source
        if not isinstance(text, str):
            raise MapLoadError(
                "map source must be a map YAML or image path or a numpy array, "
                f"got {type(source).__name__}"
            )
        if "\x00" in text:
            raise MapLoadError(f"map source {text!r} contains a NUL byte; give a file path")
        path = Path(text)
        label = str(path)
        if path.suffix.lower() in (".yaml", ".yml"):
            image_path, yaml_meta = read_map_yaml(path, image)
            meta.update(yaml_meta)
        elif path.suffix.lower() in IMAGE_SUFFIXES or path.is_file() or is_link_loop(path):
            image_path = path
        else:
            raise MapLoadError(f"{path}: no such map file")
        grey = read_image(image_path, meta["mode"])
        image_name = image_path.name
        _check_pixels(grey.shape, label)
    for key, value in (
        ("resolution", resolution),
        ("negate", negate),
        ("occupied_thresh", occupied_thresh),
        ("free_thresh", free_thresh),
    ):
        if value is not None:
            meta[key] = value
    _check_arguments(label, negate, occupied_thresh, free_thresh, min_unknown, max_unknown)
    if origin is not None:
        if not finite_xy(origin, (list, tuple, np.ndarray)):
            raise MapLoadError(f"{label}: origin must be [x, y] finite numbers, got {origin!r}")
        meta["origin"] = (float(origin[0]), float(origin[1]))
    if not (finite_number(meta["resolution"]) and meta["resolution"] > 0):
        raise MapLoadError(
            f"{label}: resolution must be a finite number > 0, got {meta['resolution']}"
        )
    if grey is not None:
        try:
            classes = classify(
                grey,
                negate=bool(meta["negate"]),
                occupied_thresh=float(meta["occupied_thresh"]),
                free_thresh=float(meta["free_thresh"]),
                mode=meta["mode"],
                min_unknown=min_unknown,
                max_unknown=max_unknown,
            )
        except ValueError as exc:
            raise MapLoadError(f"{label}: {exc}") from None
    h, w = classes.shape
    info = MapInfo(w, h, float(meta["resolution"]), meta["origin"], image_name)
    return GridMap(classes, info, label)
