"""Bad input to the extractor: a ValueError (or subclass) naming the file and the problem.

docs/design.md, "Pipeline" (bad input): unreadable image, wrong YAML, empty free space, ...
raise a clear ``ValueError`` that names the file/field. Huge maps are refused
from their header, before anything is decoded or allocated.
"""

from __future__ import annotations

import struct
from pathlib import Path

import cv2
import numpy as np
import pytest
from conftest import png_header_only

import extraction
from extraction import ExtractionError, MapLoadError, extract, images, load, load_map, make_params


def write_pgm(path: Path, image: np.ndarray) -> Path:
    h, w = image.shape
    path.write_bytes(b"P5\n%d %d\n255\n" % (w, h) + image.astype(np.uint8).tobytes())
    return path


def write_yaml(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


@pytest.fixture
def free_map(tmp_path: Path) -> Path:
    """A valid 30x30 map: a walled room (YAML + PGM)."""
    img = np.zeros((30, 30), dtype=np.uint8)
    img[3:27, 3:27] = 254
    write_pgm(tmp_path / "room.pgm", img)
    return write_yaml(tmp_path / "room.yaml", "image: room.pgm\nresolution: 0.05\n")


def raises(source, *words: str, config=None, error=ValueError, **params) -> str:
    """Run extract(); assert it raises ``error`` whose message has every word; the message."""
    with pytest.raises(error) as info:
        extract(source, config, **params)
    message = str(info.value)
    assert isinstance(info.value, ValueError)
    for word in words:
        assert word in message, f"{word!r} not in {message!r}"
    assert "\n" not in message
    return message


def test_valid_map_extracts(free_map):
    ex = extract(free_map)
    assert ex.graph.n_vertices >= 1 and ex.graph.problems() == []


# ---- unreadable images ----------------------------------------------------------------------
def test_text_file_named_pgm(tmp_path):
    bad = tmp_path / "x.pgm"
    bad.write_text("this is not an image\n")
    raises(bad, str(bad), "not a readable image", error=MapLoadError)


def test_yaml_naming_a_text_file(tmp_path):
    (tmp_path / "x.pgm").write_text("P5 is not enough\n")
    cfg = write_yaml(tmp_path / "x.yaml", "image: x.pgm\nresolution: 0.05\n")
    raises(cfg, "x.pgm", "not a readable image", error=MapLoadError)


def test_zero_byte_image(tmp_path):
    empty = tmp_path / "empty.pgm"
    empty.write_bytes(b"")
    raises(empty, str(empty), "empty", "0 bytes", error=MapLoadError)


def test_zero_byte_yaml(tmp_path):
    empty = write_yaml(tmp_path / "empty.yaml", "")
    raises(empty, str(empty), "image", "resolution", error=MapLoadError)


def test_truncated_pgm(tmp_path):
    bad = tmp_path / "short.pgm"
    bad.write_bytes(b"P5\n# a comment\n10 10\n255\n" + b"\xfe" * 40)
    raises(bad, str(bad), "truncated", "10x10", error=MapLoadError)


def test_missing_map_file(tmp_path):
    raises(tmp_path / "nowhere.yaml", "nowhere.yaml", "no such", error=MapLoadError)
    raises(tmp_path / "nowhere.pgm", "nowhere.pgm", "no such", error=MapLoadError)


# ---- map YAML ---------------------------------------------------------------------------------
def test_yaml_naming_a_missing_image(tmp_path):
    cfg = write_yaml(tmp_path / "m.yaml", "image: gone.pgm\nresolution: 0.05\n")
    msg = raises(cfg, str(cfg), "gone.pgm", "does not exist", error=MapLoadError)
    assert "image" in msg


def test_yaml_without_resolution(tmp_path, free_map):
    cfg = write_yaml(tmp_path / "nores.yaml", "image: room.pgm\norigin: [0, 0, 0]\n")
    raises(cfg, str(cfg), "resolution", "missing", error=MapLoadError)


def test_yaml_without_image(tmp_path):
    cfg = write_yaml(tmp_path / "noimg.yaml", "resolution: 0.05\n")
    raises(cfg, str(cfg), "image", "missing", error=MapLoadError)


@pytest.mark.parametrize(
    ("extra", "field"),
    [
        ("resolution: fine\n", "resolution"),
        ("resolution: -0.05\n", "resolution"),
        ("resolution: .inf\n", "resolution"),
        ("resolution: 0.05\norigin: [.nan, 0, 0]\n", "origin"),
        ("resolution: 0.05\noccupied_thresh: .nan\n", "occupied_thresh"),
        ("resolution: 0.05\norigin: 3\n", "origin"),
        ("resolution: 0.05\nnegate: 2\n", "negate"),
        ("resolution: 0.05\nmode: colour\n", "mode"),
        ("resolution: 0.05\noccupied_thresh: high\n", "occupied_thresh"),
        ("resolution: 0.05\nfree_thresh: 0.9\n", "free_thresh"),
    ],
)
def test_yaml_bad_fields(tmp_path, free_map, extra, field):
    cfg = write_yaml(tmp_path / "bad_field.yaml", "image: room.pgm\n" + extra)
    raises(cfg, str(cfg), field, error=MapLoadError)


@pytest.mark.parametrize(
    "text",
    ["image: [room.pgm\nresolution: 0.05\n", "image: room.pgm\n  resolution: : 0.05\n\t- x\n"],
)
def test_malformed_map_yaml(tmp_path, free_map, text):
    cfg = write_yaml(tmp_path / "broken.yaml", text)
    raises(cfg, str(cfg), "not valid YAML", error=MapLoadError)


def test_yaml_that_is_not_a_mapping(tmp_path):
    cfg = write_yaml(tmp_path / "list.yaml", "- image\n- resolution\n")
    raises(cfg, str(cfg), "mapping", error=MapLoadError)


# ---- extraction parameters ------------------------------------------------------------------
def test_malformed_config_yaml(tmp_path, free_map):
    cfg = write_yaml(tmp_path / "params.yaml", "min_distance: [1,\n")
    raises(free_map, str(cfg), "not valid YAML", config=cfg)


def test_unknown_parameter_in_config(tmp_path, free_map):
    cfg = write_yaml(tmp_path / "params.yaml", "min_distanse: 2\n")
    raises(
        free_map,
        str(cfg),
        "unknown parameter 'min_distanse'",
        "did you mean 'min_distance'",
        config=cfg,
    )


def test_unknown_parameter_as_keyword(free_map):
    raises(free_map, "unknown parameter 'spur_min'", "did you mean 'spur_min_m'", spur_min=1)


def test_unknown_parameter_without_a_close_match(free_map):
    msg = raises(free_map, "unknown parameter 'zzz'", "known:", zzz=1)
    assert "did you mean" not in msg


def test_missing_config_file(tmp_path, free_map):
    raises(free_map, "nope.yaml", "no such config", config=tmp_path / "nope.yaml")


@pytest.mark.parametrize(
    ("params", "words"),
    [
        ({"keep": "nowhere"}, ("keep", "nowhere")),
        ({"min_distance": -1}, ("min_distance", ">= 0")),
        ({"max_distance": 0}, ("max_distance", "> 0")),
        ({"speck_area_m2": "big"}, ("speck_area_m2", "number")),
        ({"direction_lookahead": 0}, ("direction_lookahead",)),
        ({"robot_loc": "here"}, ("robot_loc",)),
        ({"keep": "robot"}, ("robot_loc",)),
        ({"pruning": True, "resolution": 0}, ("resolution",)),
        ({"pruning": "yes"}, ("pruning", "true or false")),
        ({"relocate_junctions": 1}, ("relocate_junctions", "true or false")),
        ({"dead_end_extension_m": -0.1}, ("dead_end_extension_m", ">= 0")),
        ({"min_distance": float("nan")}, ("min_distance", "number")),
        ({"robot_loc": [float("inf"), 0.0]}, ("robot_loc",)),
        ({"origin": [float("nan"), 0.0]}, ("origin",)),
        ({"resolution": float("inf")}, ("resolution", "finite")),
    ],
)
def test_bad_parameter_values(free_map, params, words):
    raises(free_map, *words, **params)
    with pytest.raises(ValueError):
        make_params(params)


def test_a_bad_value_is_blamed_on_where_it_came_from(tmp_path):
    cfg = write_yaml(tmp_path / "params.yaml", "spur_min_m: -1\nmin_distance: 2\n")
    with pytest.raises(ValueError, match=r"params\.yaml: 'spur_min_m'"):
        make_params(cfg, min_distance=3)
    good = write_yaml(tmp_path / "good.yaml", "min_distance: 2\n")
    with pytest.raises(ValueError, match=r"^extract\(\): 'spur_min_m'"):
        make_params(good, spur_min_m=-1)
    with pytest.raises(ValueError, match=r"^--set: 'spur_min_m'"):
        make_params(good, overrides_label="--set", spur_min_m=-1)


# ---- no free space ------------------------------------------------------------------------------
def test_all_occupied_map(tmp_path):
    src = write_pgm(tmp_path / "solid.pgm", np.zeros((40, 40), dtype=np.uint8))
    raises(src, str(src), "no free space", error=ExtractionError)


def test_all_unknown_map(tmp_path):
    src = write_pgm(tmp_path / "fog.pgm", np.full((40, 40), 205, dtype=np.uint8))
    raises(src, str(src), "no free space", error=ExtractionError)


def test_free_space_only_in_specks(tmp_path):
    img = np.zeros((40, 40), dtype=np.uint8)
    img[10, 10] = img[20:22, 20:22] = 254  # holes smaller than hole_area_m2 = 8 px
    src = write_pgm(tmp_path / "specks.pgm", img)
    raises(src, str(src), "no free space", error=ExtractionError)


def test_no_free_space_after_bleeding(free_map):
    raises(free_map, str(free_map), "min_distance", error=ExtractionError, min_distance=20)


def test_no_free_space_in_an_array():
    raises(np.zeros((30, 30), dtype=bool), "<array>", "no free space", error=ExtractionError)


def test_robot_outside_the_map(free_map):
    raises(
        free_map, str(free_map), "robot_loc", "outside", error=ExtractionError, robot_loc=[50, 50]
    )


def test_robot_close_refuses_a_robot_far_from_the_skeleton(tmp_path):
    img = np.zeros((40, 60), dtype=np.uint8)
    img[5:35, 5:55] = 254
    img[5:35, 28:32] = 0  # a wall splits the room in two ...
    img[18:22, 28:32] = 254  # ... with a door
    src = write_pgm(tmp_path / "two.pgm", img)
    # the robot inside the wall at pixel (30, 10): no skeleton cell's clearance disc reaches it
    raises(
        src, str(src), "robot_close", error=ExtractionError, robot_loc=[1.5, 1.45], robot_close=True
    )
    # a robot in the room is fine
    assert extract(src, robot_loc=[0.8, 1.0], robot_close=True).graph.n_vertices >= 1


# ---- arrays ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("metadata", "word"),
    [
        ({"origin": 5}, "origin"),
        ({"origin": [1.0]}, "origin"),
        ({"origin": ["a", 2]}, "origin"),
        ({"origin": [0.0, float("inf")]}, "origin"),
        ({"resolution": float("nan")}, "resolution"),
        ({"resolution": 0.0}, "resolution"),
        ({"resolution": 10**400}, "resolution"),  # OverflowError
        # TypeError or OverflowError from float()/int(), or "could not convert" naming nothing
        ({"occupied_thresh": [1]}, "occupied_thresh"),
        ({"occupied_thresh": "x"}, "occupied_thresh"),
        ({"free_thresh": 10**400}, "free_thresh"),
        ({"free_thresh": 1.5}, "free_thresh"),
        ({"min_unknown": [1]}, "min_unknown"),
        ({"max_unknown": 300}, "max_unknown"),
        ({"negate": "yes"}, "negate"),
    ],
)
def test_load_map_checks_its_metadata_arguments(metadata, word):
    room = np.zeros((20, 20), dtype=bool)
    room[3:17, 3:17] = True
    with pytest.raises(MapLoadError, match=rf"^<array>: {word} must be"):
        load_map(room, **metadata)
    assert load_map(room, origin=np.array([1, 2]), resolution=0.1).info.origin == (1.0, 2.0)


@pytest.mark.parametrize(
    ("array", "word"),
    [
        (np.zeros((30, 30), dtype=np.float32), "float32"),
        (np.ones((2, 30), dtype=bool), "3x3"),
        (np.ones((30, 30, 3), dtype=np.uint8), "2-D"),
    ],
)
def test_bad_arrays(array, word):
    raises(array, "<array>", word, error=MapLoadError)


# ---- huge maps: refused from the header, never decoded --------------------------------------------
@pytest.fixture
def no_decoding(monkeypatch):
    """Fail the test if the loader ever decodes (and so allocates) the image."""

    def boom(*args, **kwargs):
        raise AssertionError("cv2.imdecode called on a map that the header already refuses")

    monkeypatch.setattr(images.cv2, "imdecode", boom)
    monkeypatch.setattr(images.cv2, "imread", boom)


def test_huge_pgm_is_refused_from_its_header(tmp_path, no_decoding):
    big = tmp_path / "huge.pgm"
    big.write_bytes(b"P5\n20000 20000\n255\n" + b"\x00" * 16)
    assert big.stat().st_size < 100
    msg = raises(big, str(big), "20000x20000", str(load.MAX_PIXELS), error=MapLoadError)
    assert "limit" in msg


def test_huge_pgm_with_comments_in_the_header(tmp_path, no_decoding):
    big = tmp_path / "huge_c.pgm"
    big.write_bytes(b"P5\n# CREATOR: GIMP\n20000 # w\n20000\n# depth\n255\n" + b"\x00" * 16)
    raises(big, str(big), "20000x20000", "limit", error=MapLoadError)


def test_huge_png_is_refused_from_its_header(tmp_path, no_decoding):
    big = tmp_path / "huge.png"
    big.write_bytes(png_header_only(20000, 20000))
    assert big.stat().st_size < 1000
    raises(big, str(big), "20000x20000", str(load.MAX_PIXELS), error=MapLoadError)


def test_huge_map_through_a_yaml(tmp_path, no_decoding):
    (tmp_path / "huge.pgm").write_bytes(b"P5\n20000 20000\n255\n\x00\x00")
    cfg = write_yaml(tmp_path / "huge.yaml", "image: huge.pgm\nresolution: 0.05\n")
    raises(cfg, "huge.pgm", "20000x20000", "limit", error=MapLoadError)


def test_map_just_under_the_limit_header_is_not_refused_early(tmp_path, monkeypatch):
    """The header check refuses only what is over MAX_PIXELS (a small limit to test with)."""
    monkeypatch.setattr(images, "MAX_PIXELS", 40 * 40)  # the one limit, read by every check
    img = np.full((40, 40), 254, dtype=np.uint8)
    ok = write_pgm(tmp_path / "ok.pgm", img)
    assert load_map(ok).classes.shape == (40, 40)
    png = tmp_path / "ok.png"
    assert cv2.imwrite(str(png), np.full((40, 41), 254, dtype=np.uint8))
    with pytest.raises(MapLoadError, match="40x41|41x40"):
        load_map(png)


def test_valid_png_and_pgm_still_load(tmp_path):
    img = np.zeros((33, 47), dtype=np.uint8)
    img[4:29, 4:43] = 254
    png = tmp_path / "room.png"
    assert cv2.imwrite(str(png), img)
    pgm = write_pgm(tmp_path / "room.pgm", img)
    a, b = load_map(png), load_map(pgm)
    assert a.classes.shape == b.classes.shape == (33, 47)
    assert np.array_equal(a.classes, b.classes)


def test_public_error_types_are_value_errors():
    assert issubclass(extraction.MapLoadError, ValueError)
    assert issubclass(extraction.ExtractionError, ValueError)
    assert issubclass(extraction.GraphFormatError, ValueError)


# ---- image headers: every format, comments anywhere ---------------------------------------------
def test_a_long_comment_does_not_hide_a_huge_pgm_header(tmp_path, no_decoding):
    """The header was read from the first 4096 bytes only: a longer comment hid the size
    from the check and OpenCV's own limit raised cv2.error."""
    big = tmp_path / "h.pgm"
    big.write_bytes(b"P5\n#" + b"x" * 5000 + b"\n100000 100000\n255\n" + b"\xfe" * 1000)
    msg = raises(big, error=MapLoadError)
    assert msg == (
        f"{big}: 100000x100000 px exceeds the limit of {load.MAX_PIXELS} px; "
        "crop or downsample the map"
    )


@pytest.mark.parametrize("end", [b"\r", b"\r\n", b"\n"], ids=["CR", "CRLF", "LF"])
def test_pgm_comments_may_end_with_a_carriage_return(tmp_path, end):
    """OpenCV ends a header comment at CR or LF; the maxval (here 100) after a comment
    ended by CR was missed, and the samples were not scaled."""
    img = np.array([[0, 50, 100]] * 3, np.uint8)
    plain = tmp_path / "plain.pgm"
    plain.write_bytes(b"P5\n3 3\n100\n" + img.tobytes())
    commented = tmp_path / "commented.pgm"
    commented.write_bytes(
        b"P5\n#c" + end + b"3 #w" + end + b"3\n#m" + end + b"100\n" + img.tobytes()
    )
    assert images.read_image(commented).tolist() == images.read_image(plain).tolist()
    assert images.read_image(plain).tolist() == [[0, 127.5, 255]] * 3


@pytest.mark.parametrize(
    ("header", "size"),
    [
        (struct.pack("<IiiHHI", 40, 20000, 20000, 1, 8, 0), "20000x20000"),
        (struct.pack("<IiiHHI", 124, 30000, -4000, 1, 24, 0), "30000x4000"),  # top-down rows
        (struct.pack("<IHHHH", 12, 65535, 65535, 1, 8), "65535x65535"),  # OS/2 core header
    ],
    ids=["info", "top-down", "core"],
)
def test_huge_bmp_is_refused_from_its_header(tmp_path, no_decoding, header, size):
    big = tmp_path / "huge.bmp"
    big.write_bytes(
        b"BM" + struct.pack("<IHHI", 0, 0, 0, 14 + len(header)) + header.ljust(40, b"\0")
    )
    msg = raises(big, error=MapLoadError)
    assert (
        msg
        == f"{big}: {size} px exceeds the limit of {load.MAX_PIXELS} px; crop or downsample the map"
    )


@pytest.mark.parametrize(
    ("data", "problem"),
    [
        (b"P5\n80 ", "truncated image: the file ends inside its header"),
        (b"P5\n80 60", "truncated image: the file ends inside its header"),
        (b"P5\n80 60\n# maxval follows", "truncated image: the file ends inside its header"),
        (b"P5 99999999999 5 255\n", "image header: width 99999999999 is too large"),
        (
            b"P2 5 " + b"9" * 5000 + b" 255\n",
            "image header: height 99999999999999999999... is too large",
        ),
        (b"P5 0 5 255\n\0", "image header says 0x5 px"),
        (b"P5 5 5 70000\n" + b"\0" * 50, "image header: maxval 70000 is not in 1..65535"),
        (
            b"P2 9000 9000 255\n1 2 3\n",
            "truncated image: its header says 9000x9000 px, which needs at least 162000016 bytes, but the file has 23",
        ),
    ],
    ids=["no-height", "no-maxval", "in-comment", "wide", "digits", "zero", "maxval", "ascii"],
)
def test_bad_pnm_headers_say_what_is_wrong(tmp_path, data, problem):
    bad = tmp_path / "bad.pgm"
    bad.write_bytes(data)
    assert raises(bad, error=MapLoadError) == f"{bad}: {problem}"


def test_opencv_refusing_an_image_is_a_map_load_error(tmp_path):
    """Under our pixel limit but wider than OpenCV's 2**20 px: cv2.imdecode raised cv2.error."""
    wide = tmp_path / "wide.pbm"
    wide.write_bytes(b"P4\n1100000 3\n" + b"\0" * (137500 * 3))
    msg = raises(wide, error=MapLoadError)
    assert msg.startswith(f"{wide}: not a readable image: OpenCV refused it (")
    assert msg.endswith("); re-save it as an 8-bit greyscale PGM or PNG")


def test_float_samples_are_refused_naming_the_file(tmp_path):
    """A PFM decodes to float32 samples: np.iinfo raised a ValueError naming no file."""
    pfm = tmp_path / "m.pfm"
    pfm.write_bytes(b"Pf\n4 4\n-1.0\n" + np.ones((4, 4), "<f4").tobytes())
    assert raises(pfm, error=MapLoadError) == (
        f"{pfm}: float32 samples (a PFM or HDR image?) are not supported; "
        "save the map as an 8-bit greyscale PGM or PNG"
    )


# ---- symbolic link loops, odd paths and arguments ------------------------------------------------
@pytest.fixture
def loop(tmp_path: Path):
    """``loop(name)``: a symbolic link ``name`` in a two-link loop."""

    def make(name: str) -> Path:
        other = tmp_path / f"other-{name}"
        (tmp_path / name).symlink_to(other.name)
        other.symlink_to(name)
        return tmp_path / name

    return make


LOOP = "is a symbolic link loop (it leads back to itself)"


def test_a_map_image_in_a_symlink_loop(loop):
    image = loop("a.pgm")
    assert raises(image, error=MapLoadError) == f"{image}: {LOOP}; point it at an image file"


def test_a_map_yaml_or_config_in_a_symlink_loop(loop, free_map):
    cfg = loop("m.yaml")
    assert raises(cfg, error=MapLoadError) == f"{cfg}: {LOOP}; point it at a map file"
    params = loop("p.yaml")
    assert raises(free_map, config=params) == f"{params}: {LOOP}; point it at a config file"


def test_a_yaml_image_field_naming_a_symlink_loop(tmp_path, loop):
    loop("m.pgm")
    cfg = write_yaml(tmp_path / "m.yaml", "image: m.pgm\nresolution: 0.05\n")
    assert raises(cfg, error=MapLoadError) == (
        f"{cfg}: field 'image' names {tmp_path / 'm.pgm'}, {LOOP[3:]}; point it at the map image"
    )


def test_a_yaml_image_field_naming_an_impossible_path(tmp_path):
    """A name longer than the file system allows: pathlib raised OSError (not ValueError)."""
    cfg = write_yaml(tmp_path / "m.yaml", f"image: {'x' * 300}.pgm\nresolution: 0.05\n")
    msg = raises(cfg, error=MapLoadError)
    assert msg == (
        f"{cfg}: field 'image' names {tmp_path / ('x' * 300 + '.pgm')}, which cannot be read "
        "(File name too long)"
    )


@pytest.mark.parametrize(
    ("source", "message"),
    [
        (None, "map source must be a map YAML or image path or a numpy array, got NoneType"),
        (b"room.pgm", "map source must be a map YAML or image path or a numpy array, got bytes"),
        ("a\0b.pgm", "map source 'a\\x00b.pgm' contains a NUL byte; give a file path"),
    ],
    ids=["None", "bytes", "NUL"],
)
def test_extract_source_that_is_not_a_path(source, message):
    assert raises(source, error=MapLoadError) == message


def test_extract_config_path_with_a_nul_byte(free_map):
    assert (
        raises(free_map, config="p\0.yaml")
        == "'p\\x00.yaml': contains a NUL byte; give a file path"
    )


# ---- map YAML and parameters the fuzzer broke (tests/test_fuzz.py) --------------------------------
@pytest.mark.parametrize(
    ("text", "problem"),
    [
        # an int beyond the float range: math.isfinite raised OverflowError
        ("origin: [-1" + "0" * 400 + ", 0, 0]\n", "field 'origin' must be a list [x, y, yaw], got"),
        ("resolution: 1" + "0" * 400 + "\n", "field 'resolution' must be a finite number, got"),
        # an int of over 4300 digits: PyYAML's int() raised a ValueError naming no file
        (
            "origin: [1" + "0" * 5000 + ", 0, 0]\n",
            "not valid YAML (Exceeds the limit (4300 digits)",
        ),
        # nested past the recursion limit: RecursionError
        ("origin: " + "[" * 600 + "]" * 600 + "\n", "not valid YAML (nested too deeply)"),
    ],
    ids=["huge-origin", "huge-resolution", "digits", "nested"],
)
def test_map_yaml_numbers_and_nesting_found_by_the_fuzzer(tmp_path, free_map, text, problem):
    cfg = write_yaml(tmp_path / "m.yaml", "image: room.pgm\nresolution: 0.05\n" + text)
    msg = raises(cfg, error=MapLoadError)
    assert msg.startswith(f"{cfg}: {problem}"), msg


@pytest.mark.parametrize(
    ("name", "must"),
    [
        ("speck_area_m2", "finite"),
        ("spur_min_m", "a number of at most 1.8e308"),  # may be .inf, not beyond
        ("max_distance", "a number of at most 1.8e308"),
    ],
)
def test_a_parameter_beyond_the_float_range(free_map, name, must):
    """math.isnan(10**400) raised OverflowError."""
    huge = 10**400
    assert raises(free_map, **{name: huge}) == f"extract(): '{name}' must be {must}, got {huge!r}"


def test_load_map_image_argument_must_be_a_file_name(free_map):
    """image=5 read as "missing required field 'image'"."""
    with pytest.raises(MapLoadError) as info:
        load_map(free_map, image=5)
    assert str(info.value) == f"{free_map}: image must be a file name (relative to it), got 5"
