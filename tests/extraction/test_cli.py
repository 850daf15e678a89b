"""``topo-extract``: success writes the outputs and one summary line; bad input exits 2.

Bad input gives exit code 2, exactly one line on stderr (no traceback, no
stray library messages: stderr is captured at the file-descriptor level), and
no output file; a pre-existing output file is left untouched.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
from conftest import png_header_only

from extraction import STAGES, cli, extract, load_graph, save_graph
from extraction.bundled import bundled_graph
from topo_base.cli import parse_set

TOPO_EXTRACT = Path(sys.executable).with_name("topo-extract")
# the summary names every stage with its time, in order, then the total
SUMMARY = re.compile(
    r"^(?P<map>\S+): (?P<v>\d+) vertices, (?P<e>\d+) edges, (?P<m>\d+\.\d) m of edges; "
    + "".join(rf"{stage.name}=\d+ms " for stage in STAGES)
    + r"total=\d+ms$"
)
CONFIGS = Path(__file__).resolve().parents[2] / "configs" / "maps"


@pytest.fixture
def grid_map(anchors_dir: Path) -> Path:
    return anchors_dir / "maps" / "grid" / "grid.yaml"


def run_main(capfd, argv: list[str]) -> tuple[int, list[str], list[str]]:
    """main(argv) in-process; (exit code, stdout lines, stderr lines) seen at the fd level."""
    code = cli.main([str(a) for a in argv])
    out, err = capfd.readouterr()
    return code, out.splitlines(), err.splitlines()


def write_pgm(path: Path, image: np.ndarray) -> Path:
    h, w = image.shape
    path.write_bytes(b"P5\n%d %d\n255\n" % (w, h) + image.astype(np.uint8).tobytes())
    return path


def room_image() -> np.ndarray:
    img = np.zeros((40, 50), dtype=np.uint8)
    img[4:36, 4:46] = 254
    return img


# ---- success ----------------------------------------------------------------------------------
def test_success_writes_graph_json_png(capfd, tmp_path, grid_map):
    out, js, png = tmp_path / "grid.graph", tmp_path / "grid.json", tmp_path / "grid.png"
    code, stdout, stderr = run_main(
        capfd,
        [grid_map, "-o", out, "--config", CONFIGS / "grid.yaml", "--json", js, "--png", png],
    )
    assert code == 0, stderr
    assert stderr == []
    assert len(stdout) == 1
    m = SUMMARY.match(stdout[0])
    assert m, stdout[0]
    ex = extract(grid_map, CONFIGS / "grid.yaml")
    g = ex.graph
    assert int(m["v"]) == g.n_vertices and int(m["e"]) == g.n_edges
    assert float(m["m"]) == pytest.approx(g.total_length_m(), abs=0.05)
    # the files hold that graph
    from_file = load_graph(out)
    assert from_file.n_vertices == g.n_vertices and from_file.n_edges == g.n_edges
    assert [v.neighbors for v in from_file.vertices] == [v.neighbors for v in g.vertices]
    from_json = load_graph(js)
    assert [(v.col, v.row) for v in from_json.vertices] == [(v.col, v.row) for v in g.vertices]
    assert all(e.path is not None for e in from_json.edges)
    picture = cv2.imread(str(png))
    assert picture is not None and picture.ndim == 3 and picture.shape[0] >= 344
    # nothing else was left behind (no temporary files)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid.graph", "grid.json", "grid.png"]


def test_success_graph_matches_save_graph(capfd, tmp_path, grid_map):
    out = tmp_path / "cli.graph"
    code, _, _ = run_main(capfd, [grid_map, "-o", out])
    assert code == 0
    ref = tmp_path / "ref.graph"
    save_graph(extract(grid_map).graph, ref)
    assert out.read_text() == ref.read_text()


def test_json_as_main_output(capfd, tmp_path, grid_map):
    out = tmp_path / "only.json"
    code, stdout, _ = run_main(capfd, [grid_map, "-o", out])
    assert code == 0 and len(stdout) == 1
    assert load_graph(out).n_vertices == extract(grid_map).graph.n_vertices


def test_success_overwrites_an_old_output(capfd, tmp_path, grid_map):
    out = tmp_path / "old.graph"
    out.write_text("stale\n")
    code, _, _ = run_main(capfd, [grid_map, "-o", out])
    assert code == 0
    assert out.read_text() != "stale\n"
    assert load_graph(out).n_vertices > 0


def test_bare_image_with_resolution(capfd, tmp_path):
    src = write_pgm(tmp_path / "room.pgm", room_image())
    out = tmp_path / "room.graph"
    code, stdout, stderr = run_main(capfd, [src, "-o", out, "--resolution", "0.1"])
    assert code == 0, stderr
    assert SUMMARY.match(stdout[0])
    g = load_graph(out)
    assert g.map.resolution == pytest.approx(0.1)
    assert (g.map.width, g.map.height) == (50, 40)


def test_console_script(tmp_path, grid_map):
    """The installed ``topo-extract`` entry point, in a fresh process."""
    assert TOPO_EXTRACT.is_file(), f"{TOPO_EXTRACT} is not installed"
    out = tmp_path / "grid.graph"
    ok = subprocess.run(
        [str(TOPO_EXTRACT), str(grid_map), "-o", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert ok.returncode == 0, ok.stderr
    assert ok.stderr == ""
    lines = ok.stdout.splitlines()
    assert len(lines) == 1 and SUMMARY.match(lines[0]), ok.stdout
    assert load_graph(out).n_vertices > 0
    bad = tmp_path / "x.pgm"
    bad.write_text("not an image\n")
    fail = subprocess.run(
        [str(TOPO_EXTRACT), str(bad), "-o", str(tmp_path / "x.graph")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert fail.returncode == 2
    assert fail.stdout == ""
    assert len(fail.stderr.splitlines()) == 1, fail.stderr
    assert fail.stderr.startswith("topo-extract: error: ") and "x.pgm" in fail.stderr
    assert "Traceback" not in fail.stderr
    assert not (tmp_path / "x.graph").exists()


# ---- bad input ----------------------------------------------------------------------------------
def _setup_bad(kind: str, tmp: Path) -> tuple[list, str]:
    """(argv without -o, a word the error line must contain) for one bad-input case."""
    room = write_pgm(tmp / "room.pgm", room_image())
    if kind == "not_an_image":
        (tmp / "x.pgm").write_text("hello, I am text\n")
        return [tmp / "x.pgm"], "x.pgm"
    if kind == "yaml_missing_image":
        (tmp / "m.yaml").write_text("image: gone.pgm\nresolution: 0.05\n")
        return [tmp / "m.yaml"], "gone.pgm"
    if kind == "yaml_no_resolution":
        (tmp / "m.yaml").write_text("image: room.pgm\n")
        return [tmp / "m.yaml"], "resolution"
    if kind == "zero_bytes":
        (tmp / "empty.pgm").write_bytes(b"")
        return [tmp / "empty.pgm"], "empty.pgm"
    if kind == "zero_byte_yaml":
        (tmp / "empty.yaml").write_text("")
        return [tmp / "empty.yaml"], "empty.yaml"
    if kind == "all_occupied":
        write_pgm(tmp / "solid.pgm", np.zeros((40, 40), np.uint8))
        return [tmp / "solid.pgm"], "no free space"
    if kind == "no_free_space":
        write_pgm(tmp / "fog.pgm", np.full((40, 40), 205, np.uint8))
        return [tmp / "fog.pgm"], "no free space"
    if kind == "malformed_yaml":
        (tmp / "m.yaml").write_text("image: [room.pgm\nresolution: 0.05\n")
        return [tmp / "m.yaml"], "not valid YAML"
    if kind == "malformed_config":
        (tmp / "p.yaml").write_text("min_distance: [1,\n")
        return [room, "--config", tmp / "p.yaml"], "p.yaml"
    if kind == "unknown_parameter":
        (tmp / "p.yaml").write_text("min_distanse: 2\n")
        return [room, "--config", tmp / "p.yaml"], "did you mean 'min_distance'"
    if kind == "unknown_set":
        return [room, "--set", "spur_minm=1"], "did you mean 'spur_min_m'"
    if kind == "huge_pgm":
        (tmp / "huge.pgm").write_bytes(b"P5\n20000 20000\n255\n\x00\x00\x00\x00")
        return [tmp / "huge.pgm"], "20000x20000"
    if kind == "huge_png":
        (tmp / "huge.png").write_bytes(png_header_only(20000, 20000))
        return [tmp / "huge.png"], "20000x20000"
    if kind == "truncated_pgm":
        (tmp / "short.pgm").write_bytes(b"P5\n30 30\n255\n" + b"\xfe" * 100)
        return [tmp / "short.pgm"], "truncated"
    if kind == "missing_map":
        return [tmp / "nowhere.yaml"], "nowhere.yaml"
    if kind == "missing_config":
        return [room, "--config", tmp / "nope.yaml"], "nope.yaml"
    if kind == "bad_set_no_equals":
        return [room, "--set", "min_distance"], "key=value"
    if kind == "bad_set_no_key":
        return [room, "--set", "=3"], "key=value"
    if kind == "bad_set_yaml":
        return [room, "--set", "robot_loc=[1, 2"], "robot_loc"
    if kind == "bad_set_type":
        return [room, "--set", "min_distance=far"], "min_distance"
    if kind == "bad_set_choice":
        return [room, "--set", "keep=nowhere"], "keep"
    if kind == "bad_resolution":
        return [room, "--resolution", "-1"], "resolution"
    if kind == "bad_resolution_text":
        return [room, "--resolution", "fine"], "resolution"
    if kind == "unknown_option":
        return [room, "--frobnicate"], "frobnicate"
    if kind == "yaml_infinite_resolution":
        (tmp / "m.yaml").write_text("image: room.pgm\nresolution: .inf\n")
        return [tmp / "m.yaml"], "m.yaml: field 'resolution' must be a finite number"
    if kind == "yaml_nan_origin":
        (tmp / "m.yaml").write_text("image: room.pgm\nresolution: 0.05\norigin: [.nan, 0, 0]\n")
        return [tmp / "m.yaml"], "m.yaml: field 'origin'"
    if kind == "nan_resolution":
        return [room, "--resolution", "nan"], "--resolution must be a number > 0"
    if kind == "bad_set_beside_config":
        (tmp / "p.yaml").write_text("min_distance: 2\n")
        return [room, "--config", tmp / "p.yaml", "--set", "spur_min_m=-1"], "--set: 'spur_min_m'"
    if kind == "bad_config_value":
        (tmp / "p.yaml").write_text("spur_min_m: -1\n")
        return [room, "--config", tmp / "p.yaml", "--set", "min_distance=2"], "p.yaml: 'spur_min_m'"
    raise AssertionError(kind)


BAD_CASES = [
    "not_an_image",
    "yaml_missing_image",
    "yaml_no_resolution",
    "zero_bytes",
    "zero_byte_yaml",
    "all_occupied",
    "no_free_space",
    "malformed_yaml",
    "malformed_config",
    "unknown_parameter",
    "unknown_set",
    "huge_pgm",
    "huge_png",
    "truncated_pgm",
    "missing_map",
    "missing_config",
    "bad_set_no_equals",
    "bad_set_no_key",
    "bad_set_yaml",
    "bad_set_type",
    "bad_set_choice",
    "bad_resolution",
    "bad_resolution_text",
    "unknown_option",
    "yaml_infinite_resolution",
    "yaml_nan_origin",
    "nan_resolution",
    "bad_set_beside_config",
    "bad_config_value",
]


def assert_one_error_line(code: int, stdout: list[str], stderr: list[str], word: str) -> None:
    assert code == 2
    assert stdout == []
    assert len(stderr) == 1, stderr
    assert stderr[0].startswith("topo-extract: error: ")
    assert word in stderr[0], stderr[0]
    assert "Traceback" not in stderr[0]


@pytest.mark.parametrize("kind", BAD_CASES)
def test_bad_input_exits_2_with_one_line(capfd, tmp_path, kind):
    argv, word = _setup_bad(kind, tmp_path)
    outs = [tmp_path / "out.graph", tmp_path / "out.json", tmp_path / "out.png"]
    before = set(tmp_path.iterdir())
    code, stdout, stderr = run_main(
        capfd, [*argv, "-o", outs[0], "--json", outs[1], "--png", outs[2]]
    )
    assert_one_error_line(code, stdout, stderr, word)
    assert set(tmp_path.iterdir()) == before  # no output, no temporary file
    for out in outs:
        assert not out.exists()


# (--set items or a config file's text, words the error line must contain)
PARAMETER_CASES = [
    (["occupied_thresh=[1, 2]"], "--set: 'occupied_thresh' must be a number"),
    (["occupied_thresh=abc"], "--set: 'occupied_thresh' must be a number"),
    (["occupied_thresh=1.5"], "'occupied_thresh' must be between 0 and 1"),
    (["free_thresh=0.7", "occupied_thresh=0.6"], "'free_thresh' must be <= occupied_thresh"),
    (["min_unknown=[1]"], "--set: 'min_unknown' must be an integer grey level"),
    (["min_unknown=true"], "'min_unknown' must be an integer"),
    (["min_unknown=100.7"], "'min_unknown' must be an integer"),
    (["min_unknown=200", "max_unknown=100"], "'min_unknown' must be <= max_unknown"),
    (["speck_area_m2=.inf"], "--set: 'speck_area_m2' must be finite"),
    (["hole_area_m2=1e400"], "'hole_area_m2' must be finite"),
    (["dead_end_extension_m=.inf"], "'dead_end_extension_m' must be finite"),
    (["negate=abc"], "--set: 'negate' must be 0 or 1"),
    (["negate=2"], "'negate' must be 0 or 1"),
    (["image=5"], "--set: 'image' must be a file name"),
    (["direction_lookahead=true"], "'direction_lookahead' must be an integer"),
    ("max_unknown: 300\n", "p.yaml: 'max_unknown' must be an integer grey level"),
    ("negate: maybe\n", "p.yaml: 'negate'"),
    ("direction_lookahead: true\n", "p.yaml: 'direction_lookahead'"),
]


@pytest.mark.parametrize(("given", "words"), PARAMETER_CASES)
def test_bad_parameter_values_name_the_source_and_field(capfd, tmp_path, given, words):
    room = write_pgm(tmp_path / "room.pgm", room_image())
    if isinstance(given, str):
        (tmp_path / "p.yaml").write_text(given)
        argv = [room, "--config", tmp_path / "p.yaml"]
    else:
        argv = [room] + [arg for item in given for arg in ("--set", item)]
    before = set(tmp_path.iterdir())
    code, stdout, stderr = run_main(capfd, [*argv, "-o", tmp_path / "out.graph"])
    assert_one_error_line(code, stdout, stderr, words)
    assert set(tmp_path.iterdir()) == before


def test_a_tiny_resolution_cannot_overflow_the_pixel_conversions(capfd, tmp_path):
    """1e-300 m/px makes every length in metres astronomically many pixels: they are
    capped at the map's size (all spurs pruned, specks up to the whole map filled; at
    the defaults hole filling and the robot's clearance fill the map: said in one line)."""
    room = write_pgm(tmp_path / "room.pgm", room_image())
    code, stdout, stderr = run_main(
        capfd, [room, "-o", tmp_path / "o.graph", "--resolution", "1e-300", "--config", "plan"]
    )
    assert code == 0, stderr
    assert load_graph(tmp_path / "o.graph").n_vertices >= 1
    code, stdout, stderr = run_main(
        capfd, [room, "-o", tmp_path / "d.graph", "--resolution", "1e-300"]
    )
    assert_one_error_line(code, stdout, stderr, "no free space")


def test_warnings_are_one_line_each(capfd, tmp_path):
    """A map cropped at its walls: the summary on stdout, one warning line on stderr."""
    image = np.zeros((30, 30), np.uint8)
    image[0:20, :] = 254
    image[23:27, 3:7] = 254
    code, stdout, stderr = run_main(
        capfd,
        [write_pgm(tmp_path / "cut.pgm", image), "-o", tmp_path / "o.graph", "--config", "plan"],
    )
    assert code == 0 and len(stdout) == 1
    assert len(stderr) == 1 and stderr[0].startswith("topo-extract: warning: the largest free")
    assert "keep: all" in stderr[0] and "taking that one" in stderr[0]


def test_corrupt_png_body_gives_one_line(capfd, tmp_path):
    png = png_header_only(60, 60)  # IHDR for 60x60, but only one row of pixel data
    (tmp_path / "cut.png").write_bytes(png)
    code, stdout, stderr = run_main(capfd, [tmp_path / "cut.png", "-o", tmp_path / "o.graph"])
    assert not (tmp_path / "o.graph").exists()
    assert_one_error_line(code, stdout, stderr, "cut.png")


@pytest.mark.parametrize("kind", ["not_an_image", "all_occupied", "huge_png", "bad_set_type"])
def test_bad_input_leaves_existing_outputs_untouched(capfd, tmp_path, kind):
    argv, word = _setup_bad(kind, tmp_path)
    out, js = tmp_path / "keep.graph", tmp_path / "keep.json"
    out.write_text("old graph\n")
    js.write_text('{"old": true}\n')
    os.utime(out, (1_000_000_000, 1_000_000_000))
    code, stdout, stderr = run_main(capfd, [*argv, "-o", out, "--json", js])
    assert_one_error_line(code, stdout, stderr, word)
    assert out.read_text() == "old graph\n"
    assert js.read_text() == '{"old": true}\n'
    assert out.stat().st_mtime == 1_000_000_000


@pytest.mark.parametrize(
    ("extra", "word"),
    [
        (["-o", "out.txt"], "out.txt"),
        (["-o", "out.graph", "--json", "side.txt"], "side.txt"),
        (["-o", "out.graph", "--json", "nodir/side.json"], "nodir"),
        (["-o", "out.graph", "--png", "nodir/pic.png"], "nodir"),
        (["-o", "nodir/out.graph"], "nodir"),
        ([], "-o/--output"),
    ],
)
def test_bad_outputs_write_nothing(capfd, tmp_path, grid_map, monkeypatch, extra, word):
    monkeypatch.chdir(tmp_path)
    code, stdout, stderr = run_main(capfd, [grid_map, *extra])
    assert_one_error_line(code, stdout, stderr, word)
    assert list(tmp_path.iterdir()) == []


def test_outputs_that_are_inputs_or_each_other_are_refused(capfd, tmp_path):
    """``--png map.png`` beside ``image: map.png`` would overwrite the map with its own
    overlay; the same file for two outputs would keep only the last."""
    cv2.imwrite(str(tmp_path / "map.png"), room_image())
    (tmp_path / "map.yaml").write_text("image: map.png\nresolution: 0.05\n")
    (tmp_path / "p.yaml").write_text("min_distance: 1\n")
    (tmp_path / "link.png").symlink_to("map.png")
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    cases = [
        (["--png", tmp_path / "map.png"], "is an input"),
        (["--json", tmp_path / "p.json", "--png", tmp_path / "link.png"], "link.png: is an input"),
        (["--config", tmp_path / "p.yaml", "--json", tmp_path / "p.yaml"], "must end in .json"),
        (["--png", tmp_path / "o.jpg"], "must end in .png"),
    ]
    for extra, word in cases:
        argv = [tmp_path / "map.yaml", "-o", tmp_path / "o.graph", *extra]
        code, stdout, stderr = run_main(capfd, argv)
        assert_one_error_line(code, stdout, stderr, word)
        assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
    code, stdout, stderr = run_main(
        capfd, [tmp_path / "map.yaml", "-o", tmp_path / "o.json", "--json", tmp_path / "o.json"]
    )
    assert_one_error_line(code, stdout, stderr, "given for two outputs")
    code, stdout, stderr = run_main(
        capfd, [tmp_path / "map.png", "-o", tmp_path / "o.graph", "--png", tmp_path / "map.png"]
    )
    assert_one_error_line(code, stdout, stderr, "is an input")
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_a_folder_in_the_way_of_a_side_output_writes_nothing(capfd, tmp_path, grid_map):
    (tmp_path / "side.json").mkdir()
    code, stdout, stderr = run_main(
        capfd, [grid_map, "-o", tmp_path / "o.graph", "--json", tmp_path / "side.json"]
    )
    assert_one_error_line(code, stdout, stderr, "side.json: is a folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["side.json"]


def test_output_into_a_directory_path_fails_cleanly(capfd, tmp_path, grid_map):
    target = tmp_path / "taken.graph"
    target.mkdir()
    code, stdout, stderr = run_main(capfd, [grid_map, "-o", target])
    assert code == 2 and stdout == [] and len(stderr) == 1
    assert target.is_dir() and list(target.iterdir()) == []
    assert [p.name for p in tmp_path.iterdir()] == ["taken.graph"]


# ---- --set -------------------------------------------------------------------------------------
def test_parse_set_values():
    got = parse_set(
        [
            "min_distance=2",
            "spur_min_m=0.25",
            "pruning=true",
            "robot_close=False",
            "robot_loc=[1.5, -2]",
            "keep=all",
            "max_edge_length_m=1.5e+1",
            " junction_merge_factor =1",
            "description=a=b",
        ]
    )
    assert got == {
        "min_distance": 2,
        "spur_min_m": 0.25,
        "pruning": True,
        "robot_close": False,
        "robot_loc": [1.5, -2],
        "keep": "all",
        "max_edge_length_m": 15.0,
        "junction_merge_factor": 1,
        "description": "a=b",
    }
    assert isinstance(got["min_distance"], int) and isinstance(got["spur_min_m"], float)


@pytest.mark.parametrize("item", ["min_distance", "=2", "robot_loc=[1, 2", "keep={a"])
def test_parse_set_rejects(item):
    with pytest.raises(ValueError, match="--set"):
        parse_set([item])


def test_set_reaches_the_extractor(capfd, tmp_path, grid_map):
    out = tmp_path / "set.graph"
    code, stdout, stderr = run_main(
        capfd,
        [
            grid_map,
            "-o",
            out,
            "--set",
            "max_edge_length_m=2",
            "--set",
            "spur_min_m=0.25",
            "--set",
            "pruning=false",
            "--set",
            "keep=largest",
        ],
    )
    assert code == 0, stderr
    ref = tmp_path / "ref.graph"
    ex = extract(grid_map, max_edge_length_m=2, spur_min_m=0.25, pruning=False, keep="largest")
    save_graph(ex.graph, ref)
    assert out.read_text() == ref.read_text()
    # and the subdivision really happened
    assert ex.graph.n_vertices > extract(grid_map).graph.n_vertices


def test_set_overrides_config(capfd, tmp_path, grid_map):
    cfg = tmp_path / "p.yaml"
    cfg.write_text("max_edge_length_m: 100\n")
    out = tmp_path / "o.graph"
    code, _, _ = run_main(
        capfd, [grid_map, "-o", out, "--config", cfg, "--set", "max_edge_length_m=2"]
    )
    assert code == 0
    ref = tmp_path / "ref.graph"
    save_graph(extract(grid_map, max_edge_length_m=2).graph, ref)
    assert out.read_text() == ref.read_text()


# ---- image headers and OpenCV's messages ------------------------------------------------------
def test_a_long_comment_in_a_huge_pgm_header_gives_one_line(capfd, tmp_path):
    """The comment pushed the size past the 4096 bytes read: cv2.error's traceback."""
    big = tmp_path / "h.pgm"
    big.write_bytes(b"P5\n#" + b"x" * 5000 + b"\n100000 100000\n255\n" + b"\xfe" * 1000)
    code, stdout, stderr = run_main(capfd, [big, "-o", tmp_path / "o.graph"])
    assert_one_error_line(code, stdout, stderr, "h.pgm")
    assert stderr == [
        f"topo-extract: error: {big}: 100000x100000 px exceeds the limit of 100000000 px; "
        "crop or downsample the map"
    ]
    assert not (tmp_path / "o.graph").exists()


def run_cli(tmp_path: Path, *argv, driver: str | None = None) -> subprocess.CompletedProcess:
    """``python -m extraction.cli ARGV`` (or ``python -c DRIVER ARGV``) in a fresh process."""
    head = ["-m", "extraction.cli"] if driver is None else ["-c", driver]
    return subprocess.run(
        [sys.executable, *head, *map(str, argv)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )


@pytest.mark.parametrize(
    ("data", "problem"),
    [
        (b"P5\n80 ", "truncated image: the file ends inside its header"),
        # reaches OpenCV, which printed "[ERROR:0@0.7] global loadsave.cpp:1377 imdecode_ ..."
        (b"P5\n80 x60\n255\n" + b"\0" * 100, "not a readable image (expected PGM, PNG, ...)"),
    ],
    ids=["truncated", "garbled"],
)
def test_opencv_prints_nothing_on_stderr(tmp_path, data, problem):
    (tmp_path / "t.pgm").write_bytes(data)
    done = run_cli(tmp_path, "t.pgm", "-o", "o.graph")
    assert (done.returncode, done.stdout) == (2, "")
    assert done.stderr == f"topo-extract: error: t.pgm: {problem}\n"


def test_codec_libraries_print_nothing_on_stderr(capfd, tmp_path):
    """libjpeg printed "Corrupt JPEG data: 20 extraneous bytes before marker 0xd9" and
    libtiff (through OpenCV's log) "TIFF_Error ..." on stderr, beside our line."""
    ok, jpeg = cv2.imencode(".jpg", room_image())
    jpeg = jpeg.tobytes()
    end = jpeg.rfind(b"\xff\xd9")
    (tmp_path / "extra.jpg").write_bytes(jpeg[:end] + b"\0" * 20 + jpeg[end:])
    code, stdout, stderr = run_main(capfd, [tmp_path / "extra.jpg", "-o", tmp_path / "o.graph"])
    assert (code, stderr, len(stdout)) == (0, [], 1)
    ok, tiff = cv2.imencode(".tif", room_image())
    (tmp_path / "cut.tif").write_bytes(tiff.tobytes()[:60])
    code, stdout, stderr = run_main(capfd, [tmp_path / "cut.tif", "-o", tmp_path / "t.graph"])
    assert_one_error_line(code, stdout, stderr, "cut.tif")
    assert stderr == [
        f"topo-extract: error: {tmp_path / 'cut.tif'}: not a readable image (expected PGM, PNG, ...)"
    ]


# ---- symbolic link loops -------------------------------------------------------------------------
def make_loop(folder: Path, name: str) -> Path:
    (folder / name).symlink_to(f"other-{name}")
    (folder / f"other-{name}").symlink_to(name)
    return folder / name


LOOP = "is a symbolic link loop (it leads back to itself)"


def test_a_map_in_a_symlink_loop_gives_one_line(capfd, tmp_path):
    """Path.resolve raised RuntimeError("Symlink loop from ...")."""
    loop = make_loop(tmp_path, "a.pgm")
    code, stdout, stderr = run_main(capfd, [loop, "-o", tmp_path / "o.graph"])
    assert_one_error_line(code, stdout, stderr, "a.pgm")
    assert stderr == [f"topo-extract: error: {loop}: {LOOP}; point it at an image file"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.pgm", "other-a.pgm"]


@pytest.mark.parametrize("option", ["-o", "--json", "--png"])
def test_an_output_in_a_symlink_loop_gives_one_line(capfd, tmp_path, option):
    room = write_pgm(tmp_path / "room.pgm", room_image())
    suffix = {"-o": ".graph", "--json": ".json", "--png": ".png"}[option]
    loop = make_loop(tmp_path, f"out{suffix}")
    argv = [room, option, loop] + ([] if option == "-o" else ["-o", tmp_path / "o.graph"])
    code, stdout, stderr = run_main(capfd, argv)
    assert_one_error_line(code, stdout, stderr, f"out{suffix}")
    assert stderr == [f"topo-extract: error: {loop}: {LOOP}; remove it or give another output file"]
    assert os.readlink(loop) == f"other-out{suffix}"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["room.pgm", f"out{suffix}", f"other-out{suffix}"]
    )


# ---- Ctrl-C ----------------------------------------------------------------------------------------
# The child sends itself SIGINT at a known point (no timing): inside a pipeline stage,
# or while the second of two outputs is being synced.
INTERRUPT_IN_STAGE = """
import os, signal, sys
from extraction import cli
from extraction.stages import vertices

def detect_vertices(*args, **kwargs):
    os.kill(os.getpid(), signal.SIGINT)  # KeyboardInterrupt at the next bytecode
    raise AssertionError("SIGINT was not delivered")

vertices.detect_vertices = detect_vertices
sys.exit(cli.main(sys.argv[1:]))
"""

INTERRUPT_IN_WRITE = """
import os, signal, sys
from extraction import cli

real_fsync, calls = os.fsync, []

def fsync(fd):
    calls.append(fd)
    if len(calls) == 2:  # the first output is staged, the second half done
        os.kill(os.getpid(), signal.SIGINT)
        raise AssertionError("SIGINT was not delivered")
    real_fsync(fd)

os.fsync = fsync
sys.exit(cli.main(sys.argv[1:]))
"""


@pytest.mark.parametrize("driver", [INTERRUPT_IN_STAGE, INTERRUPT_IN_WRITE], ids=["stage", "write"])
def test_ctrl_c_gives_one_line_exit_130_and_no_output(tmp_path, driver):
    """A 30-line KeyboardInterrupt traceback was printed."""
    write_pgm(tmp_path / "room.pgm", room_image())
    (tmp_path / "keep.json").write_text("old\n")
    done = run_cli(tmp_path, "room.pgm", "-o", "o.graph", "--json", "keep.json", driver=driver)
    assert (done.returncode, done.stdout, done.stderr) == (130, "", "topo-extract: interrupted\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.json", "room.pgm"]
    assert (tmp_path / "keep.json").read_text() == "old\n"


def test_a_run_removes_the_stale_temporaries_of_its_outputs(capfd, tmp_path):
    """A run killed with kill -9 left .o.graph.<pid>.XXXXXXXX.tmp; the next run of the
    same command removes it (its PID is dead) but not a live writer's."""
    room = write_pgm(tmp_path / "room.pgm", room_image())
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    dead_pid = int(dead.stdout)
    try:
        os.kill(dead_pid, 0)
        pytest.skip(f"PID {dead_pid} was reused at once")
    except ProcessLookupError:
        pass
    (tmp_path / f".o.graph.{dead_pid}.abcd1234.tmp").write_text("half")
    live = tmp_path / f".o.graph.{os.getpid()}.abcd1234.tmp"
    live.write_text("in progress")
    code, stdout, stderr = run_main(capfd, [room, "-o", tmp_path / "o.graph"])
    assert code == 0, stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([live.name, "o.graph", "room.pgm"])


# ---- --set values the fuzzer broke ---------------------------------------------------------------
@pytest.mark.parametrize(
    ("item", "message"),
    [
        # RecursionError traceback
        (
            "robot_loc=" + "[" * 3000 + "]" * 3000,
            "--set 'robot_loc=[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[...': value is not "
            "a number, list, bool or string",
        ),
        # "Exceeds the limit (4300 digits) for integer string conversion", naming nothing
        (
            "spur_min_m=1" + "0" * 5000,
            "--set 'spur_min_m=1000000000000000000000000000000000000000000000...': value is not "
            "a number, list, bool or string",
        ),
        # OverflowError traceback from math.isnan
        (
            "spur_min_m=1" + "0" * 400,
            f"--set: 'spur_min_m' must be a number of at most 1.8e308, got {10**400}",
        ),
    ],
    ids=["nested", "digits", "beyond-float"],
)
def test_set_values_that_broke_the_parser_give_one_line(capfd, tmp_path, item, message):
    room = write_pgm(tmp_path / "room.pgm", room_image())
    code, stdout, stderr = run_main(capfd, [room, "-o", tmp_path / "o.graph", "--set", item])
    assert_one_error_line(code, stdout, stderr, "--set")
    assert stderr == [f"topo-extract: error: {message}"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["room.pgm"]


def test_a_bundled_map_by_name_is_extracted_as_the_plan_it_is(capfd, tmp_path):
    """`topo-extract office` gives the bundled graph (the plan preset); a config given
    explicitly wins."""
    code, stdout, stderr = run_main(capfd, ["office", "-o", tmp_path / "o.graph"])
    assert code == 0, stderr
    ours, shipped = load_graph(tmp_path / "o.graph"), load_graph(bundled_graph("office"))
    assert (ours.n_vertices, ours.n_edges) == (shipped.n_vertices, shipped.n_edges)
    robot = tmp_path / "robot.yaml"
    robot.write_text("description: the defaults, the robot-map rules\n")
    code, stdout, stderr = run_main(
        capfd, ["office", "-o", tmp_path / "r.graph", "--config", robot]
    )
    assert code == 0, stderr
    assert load_graph(tmp_path / "r.graph").n_vertices != shipped.n_vertices


# ---- map names -----------------------------------------------------------------------------
def test_a_misspelt_bundled_name_gets_a_did_you_mean(capfd, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, stdout, stderr = run_main(capfd, ["offce", "-o", tmp_path / "x.graph"])
    assert code == 2 and stdout == [] and len(stderr) == 1
    assert "unknown map 'offce'; did you mean 'office'?" in stderr[0]
    assert "campus, lab, office" in stderr[0]
    # a path (a folder or a map file's suffix) is a missing file, not a name
    code, _, stderr = run_main(capfd, ["maps/offce.yaml", "-o", tmp_path / "x.graph"])
    assert code == 2 and "did you mean" not in stderr[0] and "offce.yaml" in stderr[0]
    assert not (tmp_path / "x.graph").exists()
