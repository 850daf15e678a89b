"""Reading a map image file as map_server reads it: its header checked before decoding
(size, truncation), the decoders kept quiet on stderr, the grey of colour, alpha and
16-bit pixels computed as map_server computes it."""

from __future__ import annotations

import contextlib
import importlib
import logging
import os
import re
import stat
import struct
import sys
import threading
import warnings
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from topo_base.paths import path_problem

from .errors import MapLoadError

# Refuse maps that would not fit the documented memory bound (see docs/extraction.md):
# benchmarks/memory.py measures 30-38 bytes per pixel at the peak, 3.5-3.8 GB here.
MAX_PIXELS = 100_000_000

IMAGE_SUFFIXES = (".pgm", ".png", ".bmp", ".jpg", ".jpeg", ".tif", ".tiff", ".ppm")

_STDERR_LOCK = threading.Lock()  # fd 2 is redirected by one decoding thread at a time


# OpenCV's PNM reader (grfmt_pxm.cpp, ReadNumber): before each header number any run of
# whitespace and '#' comments (to the end of the line, the CR or LF included).
_PNM_GAP = re.compile(rb"(?:[ \t\n\v\f\r]+|#[^\n\r]*[\n\r])*")
_DIGITS = re.compile(rb"[0-9]+")
_EOL = re.compile(rb"[\n\r]")
_INT_MAX = 2**31 - 1  # OpenCV refuses larger header numbers


@dataclass
class _Header:
    """What an image header claims: size, the bytes the file needs at least (0: not
    known), the PNM maxval to scale the decoded samples by (0: none)."""

    width: int
    height: int
    needed: int = 0
    maxval: int = 0
    at_least: bool = False  # ``needed`` is a lower bound (ASCII samples)


def check_pixel_count(width: int, height: int, source) -> None:
    """A MapLoadError naming ``source`` for a map of more than MAX_PIXELS pixels."""
    if width * height > MAX_PIXELS:
        raise MapLoadError(
            f"{source}: {width}x{height} px exceeds the limit of {MAX_PIXELS} px; "
            "crop or downsample the map"
        )


def _pnm_header(data: bytes, path: Path) -> _Header | None:
    """PNM P1-P6 as OpenCV reads them (comments anywhere between the numbers); None
    where OpenCV would refuse a byte (it says "not a readable image")."""
    kind = data[1:2]
    values, i = [], 2
    for field in ("width", "height", "maxval")[: 2 if kind in b"14" else 3]:
        i = _PNM_GAP.match(data, i).end()
        digits = _DIGITS.match(data, i)
        if digits is None or digits.end() == len(data):
            rest = data[i:]  # nothing, a number or a comment cut short: the file ends here
            if not rest or rest.isdigit() or (rest[:1] == b"#" and not _EOL.search(rest)):
                raise MapLoadError(f"{path}: truncated image: the file ends inside its header")
            return None
        if digits.end() - i > 10 or int(digits.group()) > _INT_MAX:
            raise MapLoadError(
                f"{path}: image header: {field} {digits.group()[:20].decode()}"
                f"{'...' if digits.end() - i > 20 else ''} is too large"
            )
        values.append(int(digits.group()))
        i = digits.end() + 1  # OpenCV takes the byte after a number as its end, whatever it is
    if values[0] == 0 or values[1] == 0:
        raise MapLoadError(f"{path}: image header says {values[0]}x{values[1]} px")
    if len(values) == 3 and not 1 <= values[2] <= 65535:
        raise MapLoadError(f"{path}: image header: maxval {values[2]} is not in 1..65535")
    width, height = values[0], values[1]
    maxval = 1 if kind in b"14" else values[2]
    channels = 3 if kind in b"36" else 1
    sample = 1 if maxval < 256 else 2
    samples = width * height * channels
    needed = {
        b"1": samples,  # one digit each, separators optional
        b"2": 2 * samples - 1,  # a digit and a separator each
        b"3": 2 * samples - 1,
        b"4": ((width + 7) // 8) * height,
        b"5": samples * sample,
        b"6": samples * sample,
    }[kind]
    # OpenCV stretches 8-bit ASCII samples (P2, P3) to 0..255 itself; it returns binary
    # ones (P5, P6) and 16-bit ASCII ones as stored: only those need the maxval
    raw = kind in b"56" or (kind in b"23" and maxval > 255)
    return _Header(width, height, i + needed, maxval if raw else 0, kind in b"123")


def _pam_header(data: bytes) -> _Header | None:
    """PAM (P7): ``WIDTH w`` and ``HEIGHT h`` lines before ``ENDHDR``."""
    end = data.find(b"ENDHDR")
    head = data[: end if end >= 0 else 4096]
    fields = {}
    for line in head.splitlines():
        words = line.split()
        if len(words) >= 2 and words[0] in (b"WIDTH", b"HEIGHT") and words[1].isdigit():
            fields[words[0]] = int(words[1][:12])
    if b"WIDTH" not in fields or b"HEIGHT" not in fields:
        return None
    return _Header(fields[b"WIDTH"], fields[b"HEIGHT"])


# The formats OpenCV decodes besides PNM, PNG and BMP that Pillow can size up
_PILLOW_FORMATS = ("JPEG", "TIFF", "WEBP", "JPEG2000", "SUN", "GIF", "AVIF")
_PILLOW_PLUGINS = (
    "JpegImagePlugin",
    "TiffImagePlugin",
    "WebPImagePlugin",
    "Jpeg2KImagePlugin",
    "SunImagePlugin",
    "GifImagePlugin",
    "AvifImagePlugin",
)


@contextlib.contextmanager
def _records_dropped(loggers: list[logging.Logger]):
    """Drop the records logged on ``loggers`` meanwhile."""

    def drop(record: logging.LogRecord) -> bool:
        return False

    for logger in loggers:
        logger.addFilter(drop)
    try:
        yield
    finally:
        for logger in loggers:
            logger.removeFilter(drop)


def _other_header(data: bytes, path: Path) -> _Header | None:
    """The size in a JPEG, TIFF, WebP, ... header, as Pillow reads it (no pixels decoded)."""
    import io

    from PIL import Image

    for module in _PILLOW_PLUGINS:  # registers the format (Image.init() would load all 40)
        try:
            importlib.import_module(f"PIL.{module}")
        except ImportError:  # an older Pillow (AVIF came in 11.2)
            pass
    formats = [name for name in _PILLOW_FORMATS if name in Image.OPEN]
    # Pillow's complaints about a damaged header: warnings, and log records (the TIFF
    # plugin logs an error, which Python prints on stderr when logging is not set up)
    modules = {Image.OPEN[name][0].__module__ for name in formats} | {"PIL.Image", "PIL.ImageFile"}
    loggers = [logging.getLogger(module) for module in sorted(modules)]
    try:
        with warnings.catch_warnings(), _records_dropped(loggers):
            warnings.simplefilter("ignore")
            with Image.open(io.BytesIO(data), formats=formats) as im:
                width, height = im.size
    except Image.DecompressionBombError as exc:  # over twice Pillow's limit
        claimed = re.search(r"\((\d+) pixels\)", str(exc))
        if claimed and int(claimed[1]) > MAX_PIXELS:
            raise MapLoadError(
                f"{path}: its header says {claimed[1]} px, which exceeds the limit of "
                f"{MAX_PIXELS} px; crop or downsample the map"
            ) from None
        return None
    except Exception:  # not a format Pillow knows (OpenCV may), or damaged: OpenCV decides
        return None
    return _Header(int(width), int(height))


def _header_size(data: bytes, path: Path) -> _Header | None:
    """What the header of an image file claims, else None (an unknown format).

    Read before decoding, so that a small file claiming a huge image (a PNG of
    zeros compresses ~1000:1) is refused without allocating it.
    """
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        if data[12:16] != b"IHDR" or len(data) < 24:
            return None
        width, height = struct.unpack(">II", data[16:24])
        return _Header(width, height)
    if len(data) >= 3 and data[:1] == b"P" and data[2:3].isspace():
        if data[1:2] in (b"1", b"2", b"3", b"4", b"5", b"6"):
            return _pnm_header(data, path)
        if data[1:2] == b"7":
            return _pam_header(data)
        if data[1:2] in (b"F", b"f"):  # PFM: "PF w h scale"
            numbers = re.match(rb"P[Ff]\s+([0-9]{1,12})\s+([0-9]{1,12})\s", data)
            return _Header(int(numbers[1]), int(numbers[2])) if numbers else None
    if data[:2] == b"BM" and len(data) >= 26:
        (size,) = struct.unpack("<I", data[14:18])
        if size == 12:  # OS/2 BITMAPCOREHEADER
            width, height = struct.unpack("<HH", data[18:22])
        else:
            width, height = struct.unpack("<ii", data[18:26])
        return _Header(abs(width), abs(height))  # a negative height: rows top-down
    return _other_header(data, path)


def _decode_png(data: bytes, path: Path) -> np.ndarray:
    """PNG via Pillow, which reports a damaged file as an exception (no stderr noise)."""
    import io

    from PIL import Image

    try:
        with Image.open(io.BytesIO(data)) as im:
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


@contextlib.contextmanager
def _native_stderr_silenced():
    """OpenCV and the codec libraries under it (libjpeg, libtiff, ...) report a damaged
    file on the process's stderr (file descriptor 2), before our one-line error: send
    fd 2 to the null device while they decode, and OpenCV's log level to silent.

    Another thread's writes to fd 2 are lost meanwhile (decoding takes milliseconds).
    """
    cv_log = getattr(getattr(cv2, "utils", None), "logging", None)
    with _STDERR_LOCK:
        level = cv_log.getLogLevel() if cv_log else None
        if cv_log:
            cv_log.setLogLevel(cv_log.LOG_LEVEL_SILENT)
        saved = None
        try:
            if sys.stderr is not None:
                sys.stderr.flush()
            saved = os.dup(2)
            null = os.open(os.devnull, os.O_WRONLY)
            try:
                os.dup2(null, 2)
            finally:
                os.close(null)
        except (OSError, ValueError):  # no fd 2 (a daemon) or no null device: as is
            if saved is not None:
                os.close(saved)
                saved = None
        try:
            yield
        finally:
            if saved is not None:
                os.dup2(saved, 2)
                os.close(saved)
            if cv_log:
                cv_log.setLogLevel(level)


def _decode(buffer: np.ndarray, path: Path) -> np.ndarray | None:
    """cv2.imdecode, quietly; OpenCV's refusals (too wide, ...) as a MapLoadError."""
    try:
        with _native_stderr_silenced():
            return cv2.imdecode(buffer, cv2.IMREAD_UNCHANGED)
    except cv2.error as exc:
        reason = (exc.err or str(exc)).strip().splitlines()[0]
        raise MapLoadError(
            f"{path}: not a readable image: OpenCV refused it ({reason}); "
            "re-save it as an 8-bit greyscale PGM or PNG"
        ) from None


def read_image(path: Path, mode: str = "trinary") -> np.ndarray:
    """Greyscale of an image file as map_server reads it: uint8, or float on the 0..255
    scale where the value is not a whole grey level (a colour mean, a 16-bit sample).

    Colour pixels take the mean of their channels; an alpha channel (opacity) counts
    as one more channel in ``trinary`` mode and is left out otherwise, as in
    map_server (ROS 1 and nav2). PNM samples are scaled by the header's maxval.
    """
    try:
        st = path.stat()
        if stat.S_ISDIR(st.st_mode):
            raise MapLoadError(f"{path}: is a folder, not an image file")
        if not stat.S_ISREG(st.st_mode):
            raise MapLoadError(f"{path}: is not a regular file (a pipe or a device?)")
        if st.st_size == 0:
            raise MapLoadError(f"{path}: file is empty (0 bytes)")
        if st.st_size > 4 * MAX_PIXELS:
            raise MapLoadError(f"{path}: {st.st_size} bytes is too large for a map")
        data = path.read_bytes()
    except OSError as exc:
        raise MapLoadError(path_problem(path, exc, "image file")) from None
    header = _header_size(data, path)
    maxval = 0
    if header is not None:
        width, height, needed, maxval = header.width, header.height, header.needed, header.maxval
        check_pixel_count(width, height, path)
        if len(data) < needed:
            raise MapLoadError(
                f"{path}: truncated image: its header says {width}x{height} px, which needs "
                f"{'at least ' if header.at_least else ''}{needed} bytes, but the file has "
                f"{len(data)}"
            )
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        img = _decode_png(data, path)  # libpng would print its own errors on stderr
    else:
        img = _decode(np.frombuffer(data, dtype=np.uint8), path)
    if img is None:
        raise MapLoadError(f"{path}: not a readable image (expected PGM, PNG, ...)")
    if img.dtype.kind not in "ui":
        raise MapLoadError(
            f"{path}: {img.dtype} samples (a PFM or HDR image?) are not supported; "
            "save the map as an 8-bit greyscale PGM or PNG"
        )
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
