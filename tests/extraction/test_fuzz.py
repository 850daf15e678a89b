"""Fuzzing ``extract()`` and ``load_graph()`` with broken and odd input.

Random bytes, image headers with valid magic and random, huge, negative or garbled
sizes, comments and maxvals (PGM/PPM, PNG, BMP), damaged JPEG/TIFF/WebP files,
small valid images, and the bundled office graph (``.graph`` and JSON) mutated by
byte edits, truncation, line shuffles and numbers replaced with huge, negative,
NaN or infinite values. The only acceptable outcomes are a result or a ValueError
whose one-line message starts with the file's name; any other exception, a warning
other than the map's UserWarnings, or a byte on stderr (OpenCV's, libjpeg's, ...)
fails the test, which names the case and keeps its file (``tmp_path``) to rerun.

Seeded (``random.Random``), so every run tries the same cases, and bounded (a few
seconds in all). The crashes it found are pinned by named regression tests in
test_errors.py, test_graph_io.py and test_cli.py.
"""

from __future__ import annotations

import os
import random
import re
import struct
import warnings
import zlib
from pathlib import Path

import cv2
import numpy as np
import pytest

from extraction import TopoGraph, extract, load_graph, save_graph
from extraction.bundled import MAPS_DIR

OFFICE = MAPS_DIR / "office"
# Fixed, so that every run tries the same cases; TOPO_FUZZ_SEED=... tries others.
SEED = int(os.environ.get("TOPO_FUZZ_SEED", "20240611"))


def attempt(capfd, call, path: Path, case: str):
    """``call(path)``: its result, or None for a ValueError naming ``path`` in one line.

    Anything else fails: another exception, a warning that is not a UserWarning (the
    map's problems), a ValueError not naming the file, output on stderr.
    """
    result = None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = call(path)
        except ValueError as exc:
            message = str(exc)
            assert message.startswith(f"{path}: "), f"{case}: message {message!r}"
            assert "\n" not in message, f"{case}: message {message!r}"
        except Exception as exc:  # noqa: BLE001 - the finding
            pytest.fail(f"{case} ({path}): {type(exc).__name__}: {exc}")
    # the map's problems are UserWarnings (one line each from the CLI); nothing else
    others = [w for w in caught if not issubclass(w.category, UserWarning)]
    others = [f"{w.category.__name__}: {w.message}" for w in others]
    assert others == [], f"{case}: {others}"
    out, err = capfd.readouterr()
    assert err == "", f"{case}: stderr {err!r}"
    return result


def chunk(kind: bytes, data: bytes, crc_ok: bool = True) -> bytes:
    crc = zlib.crc32(kind + data) & 0xFFFFFFFF
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc ^ (not crc_ok))


# ---- generators -----------------------------------------------------------------------------
def pnm_number(rng: random.Random) -> str:
    return rng.choice(
        [
            str(rng.randint(0, 40)),
            str(rng.randint(1, 10 ** rng.randint(1, 30))),
            f"-{rng.randint(1, 100)}",
            "0",
            "2147483647",
            "2147483648",
            "9" * rng.choice([20, 5000]),
            "12a",
            "",
            "1e3",
            "0x10",
            "+5",
            "3.5",
        ]
    )


def pnm_gap(rng: random.Random, good: bool = False) -> str:
    """Whitespace and comments between header numbers (``good``: ones OpenCV accepts)."""
    gaps = [" ", "\n", "\t", "\r", "\r\n", "\v", "\f", " #c\n", "\n#c\r", "\n# GIMP\n"]
    gaps += ["\n#" + "x" * rng.choice([10, 5000]) + "\n"]
    return rng.choice(gaps if good else [*gaps, "", "#c\n", "#no end"])


def random_pnm(rng: random.Random) -> bytes:
    """A PNM header of random numbers, gaps and comments, and a random body."""
    kind = rng.choice("123456")
    consistent = rng.random() < 0.5
    if consistent:  # small sizes, a body of about the right length
        width, height = rng.randint(1, 30), rng.randint(1, 30)
        maxval = rng.choice([1, 100, 255, 256, 1000, 65535])
        fields = [str(width), str(height)] + ([] if kind in "14" else [str(maxval)])
    else:
        fields = [pnm_number(rng), pnm_number(rng)]
        if kind not in "14":
            fields.append(rng.choice([pnm_number(rng), "255", "65535", "65536", "256", "1"]))
    head = "P" + kind + "".join(pnm_gap(rng, consistent) + f for f in fields)
    head += rng.choice([" ", "\n", "", "#", "\r", "\t"])
    if consistent and kind in "56":
        channels = 3 if kind == "6" else 1
        size = width * height * channels * (2 if maxval > 255 else 1)
        body = rng.randbytes(max(0, size + rng.choice([0, 0, 0, -1, -size // 2, 5])))
    elif consistent and kind == "4":
        body = rng.randbytes(((width + 7) // 8) * height + rng.choice([0, 0, -1]))
    elif consistent:
        count = width * height * (3 if kind == "3" else 1) + rng.choice([0, 0, 0, -1, 1])
        top = 1 if kind == "1" else maxval + rng.choice([0, 0, 1])
        body = " ".join(str(rng.randint(0, top)) for _ in range(max(count, 0))).encode()
        body += rng.choice([b"\n", b"", b" #end\n"])
    else:
        body = rng.randbytes(rng.choice([0, 1, 10, 100, 1000, 3000]))
    return head.encode() + body


def random_png(rng: random.Random) -> bytes:
    """PNG chunks: an IHDR of random fields, IDAT of random or fitting data, truncations."""
    if rng.random() < 0.5:  # fields that fit together
        width, height = rng.randint(1, 40), rng.randint(1, 40)
        colour, depth = rng.choice([(0, 8), (0, 16), (0, 1), (2, 8), (3, 8), (4, 8), (6, 8)])
    else:
        width = rng.choice([0, 1, 3, 17, 40, 2**16, 2**31 - 1, 2**32 - 1, rng.randint(1, 64)])
        height = rng.choice([0, 1, 3, 25, 40, 2**20, 2**31 - 1, rng.randint(1, 64)])
        depth = rng.choice([1, 2, 4, 8, 16, 3, 0, 255])
        colour = rng.choice([0, 2, 3, 4, 6, 1, 7])
    tail = [rng.choice([0, 0, 1]), rng.choice([0, 0, 1]), rng.choice([0, 0, 1, 2])]
    if width <= 40 and height <= 40:  # fields that fit together
        tail = [0, 0, rng.choice([0, 1])]
    ihdr = struct.pack(">IIBBBBB", width, height, depth, colour, *tail)
    crc_ok = rng.random() < 0.8
    row = 1 + (width * max(depth, 1) * 4 + 7) // 8 if width < 100 else 64
    raw = rng.randbytes(min(row * min(height, 64), 20000))
    idat = zlib.compress(raw) if rng.random() < 0.7 else rng.randbytes(100)
    chunks = [chunk(b"IHDR", ihdr, crc_ok)]
    if colour == 3 and rng.random() < 0.7:
        chunks.append(chunk(b"PLTE", rng.randbytes(3 * rng.choice([1, 2, 16, 256]))))
    if rng.random() < 0.2:
        chunks.append(chunk(b"tRNS", rng.randbytes(rng.choice([1, 2, 6]))))
    chunks += [chunk(b"IDAT", idat, crc_ok), chunk(b"IEND", b"")]
    data = b"\x89PNG\r\n\x1a\n" + b"".join(chunks)
    if rng.random() < 0.25:
        data = data[: rng.randrange(8, len(data))]
    return data


def random_bmp(rng: random.Random) -> bytes:
    """BMP headers: random header size, width, height (negative: top-down), bpp, compression."""
    if rng.random() < 0.5:  # fields that fit together
        header_size, compression = rng.choice([12, 40, 40, 108, 124]), 0
        width, height = rng.randint(1, 40), rng.choice([1, -1]) * rng.randint(1, 40)
        bpp = rng.choice([1, 4, 8, 8, 24, 32])
    else:
        header_size = rng.choice([12, 40, 40, 56, 108, 124, 0, 1000])
        width = rng.choice([0, 1, 5, 30, -4, 100000, 2**31 - 1, rng.randint(1, 40)])
        height = rng.choice([0, 1, 5, 30, -30, -(2**31), 100000, rng.randint(1, 40)])
        bpp = rng.choice([1, 4, 8, 16, 24, 32, 0, 7, 64])
        compression = rng.choice([0, 0, 1, 2, 3, 4, 99])
    if header_size == 12:
        info = struct.pack("<IHHHH", 12, width & 0xFFFF, height & 0xFFFF, 1, bpp)
    else:
        colours = rng.choice([0, 0, 2, 256, 2**32 - 1])
        fields = (header_size, width, height, 1, bpp, compression, 0, 2835, 2835, colours, 0)
        info = struct.pack("<IiiHHIIiiII", *fields)
        info = info.ljust(max(header_size, 40), b"\x00")
    palette = rng.randbytes(4 * rng.choice([0, 2, 16, 256]))
    offset = 14 + len(info) + len(palette) + rng.choice([0, 0, 4, -4])
    stride = ((abs(width) * bpp + 31) // 32) * 4 if abs(width) < 100 and bpp < 64 else 0
    size = stride * min(abs(height), 64)
    body = rng.randbytes(rng.choice([0, 10, 200, 4000, size, size, max(size - 1, 0)]))
    file_size = 14 + len(info) + len(palette) + len(body)
    head = b"BM" + struct.pack("<IHHI", file_size, 0, 0, max(offset, 0))
    data = head + info + palette + body
    if rng.random() < 0.2:
        data = data[: rng.randrange(2, len(data))]
    return data


MAGICS = [
    b"",
    b"P5",
    b"P5\n",
    b"P7\n",
    b"PF\n",
    b"Pf\n",
    b"\x89PNG\r\n\x1a\n",
    b"BM",
    b"\xff\xd8\xff\xe0",
    b"II*\x00",
    b"MM\x00*",
    b"RIFF\x00\x01\x00\x00WEBPVP8 ",
    b"GIF89a",
    b"\x59\xa6\x6a\x95",
    b"#?RADIANCE\n",
    b"\x00\x00\x00\x0cjP  \r\n\x87\n",
]


def room(rng: random.Random) -> np.ndarray:
    """A small random map: walls, free rooms and unknown cells."""
    h, w = rng.randint(3, 32), rng.randint(3, 32)
    img = np.zeros((h, w), np.uint8)
    img[1:-1, 1:-1] = rng.choice([254, 254, 254, 205, 0])
    for _ in range(rng.randint(0, 4)):
        r0, c0 = rng.randrange(h), rng.randrange(w)
        r1, c1 = rng.randint(r0, h), rng.randint(c0, w)
        img[r0:r1, c0:c1] = rng.choice([254, 254, 205, 0, 128])
    if rng.random() < 0.2:
        img = np.random.default_rng(rng.randrange(2**32)).integers(0, 256, (h, w), np.uint8)
    return img


def encoded(rng: random.Random, img: np.ndarray) -> tuple[bytes, str]:
    """``img`` as a PGM, PNG, BMP, JPEG, TIFF, WebP, colour or 16-bit file."""
    kind = rng.choice(["pgm", "png", "bmp", "jpg", "tif", "webp", "png16", "rgba", "bgr"])
    if kind == "pgm":
        h, w = img.shape
        return b"P5\n%d %d\n255\n" % (w, h) + img.tobytes(), ".pgm"
    if kind == "png16":
        img, kind = img.astype(np.uint16) * 257, "png"
    elif kind == "rgba":
        img, kind = np.dstack([img, img, img, np.full_like(img, 255)]), "png"
    elif kind == "bgr":
        img, kind = np.dstack([img, img, 255 - img]), rng.choice(["png", "bmp", "tif"])
    ok, buf = cv2.imencode(f".{kind}", img)
    assert ok
    return buf.tobytes(), f".{kind}"


def mutate_bytes(rng: random.Random, data: bytes) -> bytes:
    data = bytearray(data)
    for _ in range(rng.randint(1, 8)):
        if not data:
            break
        data[rng.randrange(len(data))] = rng.randrange(256)
    if rng.random() < 0.3:
        data = data[: rng.randrange(len(data) + 1)]
    return bytes(data)


NUMBERS = re.compile(rb"-?[0-9]+(?:\.[0-9]+)?(?:e-?[0-9]+)?")
ODD_NUMBERS = [
    b"1e309",
    b"-1e309",
    b"-1",
    b"-0",
    b"0",
    b"nan",
    b"NaN",
    b"inf",
    b"-inf",
    b"Infinity",
    b"-Infinity",
    b"1e400",
    b"99999999999999999999999",
    b"2147483648",
    b"9223372036854775808",
    b"1" + b"0" * 5000,
    b"1" + b"0" * 400,
    b"-1" + b"0" * 400,
    b"1" + b"0" * 400 + b".5",
    b"1.5",
    b"1e-320",
    b"0x10",
    b"1_000",
    b"+3",
    b"null",
    b"true",
    b'"3"',
    b"[]",
    b"{}",
]


def mutate_graph_text(rng: random.Random, data: bytes, deep: int = 3000) -> bytes:
    """One of: byte edits, truncation, line shuffles/deletions/copies, odd numbers, and
    arrays nested ``deep`` levels (past Python's recursion limit)."""
    how = rng.choice(["bytes", "truncate", "lines", "numbers", "numbers", "nest"])
    if how == "bytes":
        return mutate_bytes(rng, data)
    if how == "truncate":
        return data[: rng.randrange(len(data) + 1)]
    if how == "lines":
        lines = data.split(b"\n")
        for _ in range(rng.randint(1, 4)):
            i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
            op = rng.choice(["swap", "delete", "copy"])
            if op == "swap":
                lines[i], lines[j] = lines[j], lines[i]
            elif op == "delete" and len(lines) > 1:
                del lines[i]
            else:
                lines.insert(i, lines[j])
        return b"\n".join(lines)
    if how == "nest":
        depth = rng.choice([10, deep])
        at = rng.randrange(len(data))
        return data[:at] + b"[" * depth + b"1" + b"]" * depth + data[at:]
    spans = [m.span() for m in NUMBERS.finditer(data)]
    for start, end in sorted(rng.sample(spans, min(len(spans), rng.randint(1, 5))), reverse=True):
        data = data[:start] + rng.choice(ODD_NUMBERS) + data[end:]
    return data


# ---- the fuzz tests ---------------------------------------------------------------------------
def test_fuzz_random_bytes(capfd, tmp_path):
    rng = random.Random(SEED)
    for k in range(200):
        suffix = rng.choice([".pgm", ".png", ".bmp", ".jpg", ".tif", ".ppm", ".webp", ""])
        data = rng.choice(MAGICS) + rng.randbytes(rng.choice([0, 1, 5, 40, 500, 5000]))
        path = tmp_path / f"bytes{k}{suffix or '.img'}"
        path.write_bytes(data)
        attempt(capfd, extract, path, f"random bytes {k}")


@pytest.mark.parametrize("kind", ["pnm", "png", "bmp"])
def test_fuzz_image_headers(capfd, tmp_path, kind):
    rng = random.Random(f"{SEED}-{kind}")
    make, suffix = {
        "pnm": (random_pnm, ".pgm"),
        "png": (random_png, ".png"),
        "bmp": (random_bmp, ".bmp"),
    }[kind]
    for k in range(250):
        path = tmp_path / f"{kind}{k}{suffix}"
        path.write_bytes(make(rng))
        result = attempt(capfd, extract, path, f"{kind} header {k}")
        assert result is None or isinstance(result.graph, TopoGraph)


def test_fuzz_damaged_images(capfd, tmp_path):
    """Valid small images of every format with random bytes changed or cut off."""
    rng = random.Random(f"{SEED}-damaged")
    for k in range(250):
        data, suffix = encoded(rng, room(rng))
        path = tmp_path / f"damaged{k}{suffix}"
        path.write_bytes(mutate_bytes(rng, data))
        attempt(capfd, extract, path, f"damaged image {k}")


def test_fuzz_small_valid_images(capfd, tmp_path):
    rng = random.Random(f"{SEED}-valid")
    for k in range(100):
        data, suffix = encoded(rng, room(rng))
        path = tmp_path / f"valid{k}{suffix}"
        path.write_bytes(data)
        result = attempt(capfd, extract, path, f"valid image {k}")
        assert result is None or result.graph.problems() == []


@pytest.mark.parametrize("suffix", [".graph", ".json"])
def test_fuzz_graph_files(capfd, tmp_path, suffix):
    """The office graph mutated; a graph that loads can be saved and loads back the same."""
    original = (OFFICE / f"office{suffix}").read_bytes()
    rng = random.Random(f"{SEED}-{suffix}")
    for k in range(400 if suffix == ".graph" else 150):
        path = tmp_path / f"mutant{k}{suffix}"
        path.write_bytes(mutate_graph_text(rng, original))
        graph = attempt(capfd, load_graph, path, f"{suffix} mutant {k}")
        if graph is not None:
            again = tmp_path / f"again{k}{suffix}"
            save_graph(graph, again)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # uneven costs, read again
                assert load_graph(again).n_vertices == graph.n_vertices


def map_yaml(rng: random.Random, image: str) -> bytes:
    mode = rng.choice(["trinary", "scale", "raw"])
    return (
        f"image: {image}\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\n"
        f"negate: {rng.choice([0, 1])}\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
        f"mode: {mode}\n"
    ).encode()


def test_fuzz_map_yaml(capfd, tmp_path):
    """A map YAML, beside a small valid image of any format, mutated like the graph files."""
    rng = random.Random(f"{SEED}-yaml")
    for k in range(150):
        data, suffix = encoded(rng, room(rng))
        (tmp_path / f"map{k}{suffix}").write_bytes(data)
        path = tmp_path / f"map{k}.yaml"
        text = map_yaml(rng, f"map{k}{suffix}")
        path.write_bytes(mutate_graph_text(rng, text, deep=600) if rng.random() < 0.8 else text)
        attempt(capfd, extract, path, f"map YAML mutant {k}")
