"""Stage 1: read a ROS map_server map (YAML + image) or a bare image into cell classes."""

from __future__ import annotations

import os
import struct
import warnings
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from .graph import MapInfo
from .yamlio import finite_number, finite_xy, read_mapping

FREE, UNKNOWN, OCCUPIED = 0, 1, 2

# ROS map_server's defaults for bare images (and for YAML keys it makes optional).
DEFAULT_OCCUPIED_THRESH = 0.65
DEFAULT_FREE_THRESH = 0.196
DEFAULT_RESOLUTION = 0.05

# Refuse maps that would not fit the documented memory bound (see docs/extraction.md):
# benchmarks/memory.py measures 30-38 bytes per pixel at the peak, 3.5-3.8 GB here.
MAX_PIXELS = 100_000_000

IMAGE_SUFFIXES = (".pgm", ".png", ".bmp", ".jpg", ".jpeg", ".tif", ".tiff", ".ppm")


class MapLoadError(ValueError):
    """A map file that cannot be read; the message names the file and the problem."""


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
        return _classes_of(
            np.arange(256, dtype=np.float64), negate, occupied_thresh, free_thresh, mode
        )[grey]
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


def _header_size(head: bytes) -> tuple[int, int, int, int] | None:
    """(width, height, file bytes needed or 0 if unknown, the maxval to scale the decoded
    samples by or 0) from a PNG or PNM header, else None.

    Read before decoding, so that a small file claiming a huge image (a PNG of
    zeros compresses ~1000:1) is refused without allocating it.
    """
    if head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR" and len(head) >= 24:
        width, height = struct.unpack(">II", head[16:24])
        return width, height, 0, 0
    if len(head) < 2 or head[:1] != b"P" or head[1:2] not in (b"1", b"2", b"3", b"4", b"5", b"6"):
        return None
    kind, values, i = head[1:2], [], 2
    while len(values) < (2 if kind in b"14" else 3):
        if i >= len(head):
            return None
        if head[i : i + 1] == b"#":  # comment to the end of the line
            i = len(head) if head.find(b"\n", i) < 0 else head.find(b"\n", i) + 1
        elif head[i : i + 1].isspace():
            i += 1
        elif head[i : i + 1].isdigit():
            j = i
            while j < len(head) and head[j : j + 1].isdigit():
                j += 1
            values.append(int(head[i:j]))
            i = j
        else:
            return None
    width, height = values[0], values[1]
    sample = 1 if kind in b"4" or values[-1] < 256 else 2
    pixel_bytes = {b"4": ((width + 7) // 8) * height, b"5": width * height * sample}
    pixel_bytes[b"6"] = 3 * width * height * sample
    needed = (i + 1 + pixel_bytes[kind]) if kind in pixel_bytes else 0
    maxval = 0 if kind in b"14" else values[-1]
    # OpenCV stretches 8-bit ASCII samples (P2, P3) to 0..255 itself; it returns binary
    # ones (P5, P6) and 16-bit ASCII ones as stored: only those need the maxval
    raw = kind in b"56" or maxval > 255
    return width, height, needed, maxval if raw else 0


def _decode_png(data: np.ndarray, path: Path) -> np.ndarray:
    """PNG via Pillow, which reports a damaged file as an exception (no stderr noise)."""
    import io

    from PIL import Image

    try:
        with Image.open(io.BytesIO(data.tobytes())) as im:
            im.load()
            if im.mode in ("I;16", "I;16B", "I"):
                arr = np.asarray(im, dtype=np.uint16 if im.mode.startswith("I;16") else np.int32)
                return np.clip(arr, 0, 65535).astype(np.uint16)
            if im.mode not in ("L", "RGB", "RGBA", "LA"):
                im = im.convert("RGBA" if "transparency" in im.info else "RGB")
            arr = np.asarray(im)
    except Exception as exc:  # Pillow raises OSError, SyntaxError, ValueError, ...
        raise MapLoadError(f"{path}: damaged PNG ({exc})") from None
    return np.ascontiguousarray(arr)  # RGB(A) or LA: alpha last, as in cv2's BGRA


def _read_image(path: Path, mode: str = "trinary") -> np.ndarray:
    """Greyscale of an image file as map_server reads it: uint8, or float on the 0..255
    scale where the value is not a whole grey level (a colour mean, a 16-bit sample).

    Colour pixels take the mean of their channels; an alpha channel (opacity) counts
    as one more channel in ``trinary`` mode and is left out otherwise, as in
    map_server (ROS 1 and nav2). PNM samples are scaled by the header's maxval.
    """
    if path.is_dir():
        raise MapLoadError(f"{path}: is a folder, not an image file")
    if not path.is_file():
        raise MapLoadError(f"{path}: no such image file")
    if path.stat().st_size == 0:
        raise MapLoadError(f"{path}: file is empty (0 bytes)")
    if path.stat().st_size > 4 * MAX_PIXELS:
        raise MapLoadError(f"{path}: {path.stat().st_size} bytes is too large for a map")
    data = np.fromfile(str(path), dtype=np.uint8)
    header = _header_size(data[:4096].tobytes())
    maxval = 0
    if header is not None:
        width, height, needed, maxval = header
        if width * height > MAX_PIXELS:
            raise MapLoadError(
                f"{path}: {width}x{height} px exceeds the limit of {MAX_PIXELS} px; "
                "crop or downsample the map"
            )
        if data.size < needed:
            raise MapLoadError(
                f"{path}: truncated image: its header says {width}x{height} px, which needs "
                f"{needed} bytes, but the file has {data.size}"
            )
    if data[:8].tobytes() == b"\x89PNG\r\n\x1a\n":
        img = _decode_png(data, path)  # libpng would print its own errors on stderr
    else:
        img = cv2.imdecode(data, cv2.IMREAD_UNCHANGED)
    if img is None:
        raise MapLoadError(f"{path}: not a readable image (expected PGM, PNG, ...)")
    full_scale = maxval or (255 if img.dtype == np.uint8 else float(np.iinfo(img.dtype).max))
    if img.ndim == 3:
        channels = img.shape[2]
        colour = img[:, :, : 3 if channels >= 3 else 1].astype(np.float32)
        total = colour.sum(axis=2) * (3.0 if channels < 3 else 1.0)
        count = 3
        if channels in (2, 4) and mode == "trinary":
            total += img[:, :, -1]
            count = 4
            warnings.warn(
                f"{path}: its alpha channel is averaged into the grey, as map_server does in "
                "trinary mode (an opaque grey 205 then reads as free); a map YAML with "
                "mode: scale leaves it out",
                UserWarning,
                stacklevel=3,
            )
        grey = total * np.float32(255.0 / (count * full_scale))
    elif full_scale != 255:
        grey = img.astype(np.float32) * np.float32(255.0 / full_scale)
    else:
        return img
    whole = np.rint(grey)
    if np.array_equal(whole, grey):  # whole grey levels: the uint8 table path
        return whole.astype(np.uint8)
    return grey


def _check_pixels(shape: tuple[int, ...], source: str) -> None:
    if len(shape) != 2 or shape[0] < 3 or shape[1] < 3:
        raise MapLoadError(f"{source}: map must be a 2-D image of at least 3x3 px, got {shape}")
    if shape[0] * shape[1] > MAX_PIXELS:
        raise MapLoadError(
            f"{source}: {shape[1]}x{shape[0]} px exceeds the limit of {MAX_PIXELS} px; "
            "crop or downsample the map"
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
    image_path = Path(name) if os.path.isabs(name) else path.parent / name
    if image_path.is_dir():
        raise MapLoadError(f"{path}: field 'image' names {image_path}, a folder, not an image")
    if not image_path.is_file():
        raise MapLoadError(f"{path}: field 'image' names {image_path}, which does not exist")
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
        if not isinstance(source, (str, os.PathLike)):
            raise MapLoadError(
                "map source must be a map YAML or image path or a numpy array, "
                f"got {type(source).__name__}"
            )
        path = Path(os.fspath(source))
        label = str(path)
        if path.suffix.lower() in (".yaml", ".yml"):
            image_path, yaml_meta = read_map_yaml(path, image)
            meta.update(yaml_meta)
        elif path.suffix.lower() in IMAGE_SUFFIXES or path.is_file():
            image_path = path
        else:
            raise MapLoadError(f"{path}: no such map file")
        grey = _read_image(image_path, meta["mode"])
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
