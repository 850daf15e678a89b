"""topo-eval against bad input: repeated grid values, a damaged results.csv on --resume,
horizons the env cannot simulate."""

from __future__ import annotations

import csv
import json

import pytest

from agents.evaluation import CSV_COLUMNS, evaluate
from agents.evaluation.cli import main as eval_main
from extraction.bundled import bundled_graph, bundled_map

GRID = ["--maps", "lab", "--agents", "1", "--policies", "RAND", "CR"]
ROW_KEYS = ("map", "n_agents", "policy", "seed")


def grid_argv(out, *args: str) -> list[str]:
    """topo-eval argv: seeds 0 and 1, a 30 s horizon, one process, no progress bar."""
    argv = [*args, "--seeds", "2", "--horizon", "30", "--workers", "1", "--no-progress"]
    return [*argv, "-o", str(out)]


def read_rows(path) -> list[dict]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def without_wall(rows: list[dict]) -> list[dict]:
    """The rows minus their wall-clock time (the one field a rerun changes)."""
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]


def one_error_line(capfd) -> str:
    err = capfd.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    return err.strip()


@pytest.fixture
def finished(tmp_path, capfd):
    """A finished 4-run grid (lab, 1 agent, RAND and CR, seeds 0-1): its folder and the
    text of its results.csv."""
    out = tmp_path / "run"
    assert eval_main(grid_argv(out, *GRID)) == 0
    capfd.readouterr()
    return out, (out / "results.csv").read_bytes()


# ---- 1. repeated maps, team sizes, policies, seeds ---------------------------------


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--maps", "lab", "lab", "--agents", "1", "--policies", "RAND"],
            "topo-eval: error: --maps gives 'lab' twice; give each map once",
        ),
        (
            ["--maps", "lab", "--agents", "1", "1", "--policies", "RAND"],
            "topo-eval: error: --agents gives 1 twice; give each team size once",
        ),
        (
            ["--maps", "lab", "--agents", "1", "--policies", "RAND", "CR", "RAND"],
            "topo-eval: error: --policies gives 'RAND' twice; give each policy once",
        ),
        (
            ["--maps", "lab", str(bundled_map("lab")), "--agents", "1", "--policies", "RAND"],
            f"topo-eval: error: --maps gives 'lab' and '{bundled_map('lab')}', the same map; "
            "give it once",
        ),
        (
            ["--maps", str(bundled_graph("lab")), "lab", "--agents", "1", "--policies", "RAND"],
            f"topo-eval: error: --maps gives '{bundled_graph('lab')}' and 'lab', the same map; "
            "give it once",
        ),
    ],
)
def test_cli_refuses_repeated_grid_values(tmp_path, capfd, args, message):
    out = tmp_path / "run"
    assert eval_main(grid_argv(out, *args)) == 2
    assert one_error_line(capfd) == message
    assert not out.exists()


@pytest.mark.parametrize(
    ("suite", "message"),
    [
        (
            "maps: [lab, lab]\nagents: [1]\npolicies: [RAND]\n",
            "maps gives 'lab' twice; give each map once",
        ),
        (
            "maps: [lab]\nagents: [1, 2, 1]\npolicies: [RAND]\n",
            "agents gives 1 twice; give each team size once",
        ),
        (
            "maps: [lab]\nagents: [1]\npolicies: [CR, CR]\n",
            "policies gives 'CR' twice; give each policy once",
        ),
    ],
)
def test_suite_refuses_repeated_grid_values(tmp_path, capfd, suite, message):
    path = tmp_path / "suite.yaml"
    path.write_text(suite)
    out = tmp_path / "run"
    assert eval_main(["--config", str(path), "--no-progress", "-o", str(out)]) == 2
    assert one_error_line(capfd) == f"topo-eval: error: {path}: {message}"
    assert not out.exists()


def test_suite_refuses_two_spellings_of_one_map_file(tmp_path, capfd):
    from extraction import save_graph
    from topo_gym.maps import resolve

    save_graph(resolve("lab").graph, tmp_path / "copy.graph")
    path = tmp_path / "suite.yaml"
    path.write_text("maps: [copy.graph, ./copy.graph]\nagents: [1]\npolicies: [RAND]\n")
    out = tmp_path / "run"
    assert eval_main(["--config", str(path), "--no-progress", "-o", str(out)]) == 2
    assert one_error_line(capfd) == (
        f"topo-eval: error: {path}: maps gives 'copy.graph' and './copy.graph', the same map; "
        "give it once"
    )


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        ((["lab", "lab"], [1], ["RAND"], 1), "maps gives 'lab' twice; give each map once"),
        (
            (["lab"], [2, 1, 2], ["RAND"], 1),
            "agents gives 2 twice; give each team size once",
        ),
        ((["lab"], [1], ["CR", "CR"], 1), "policies gives 'CR' twice; give each policy once"),
        ((["lab"], [1], ["CR"], [0, 1, 0]), "seeds gives 0 twice; give each seed once"),
    ],
)
def test_evaluate_refuses_repeated_grid_values(tmp_path, grid, message):
    maps, teams, policies, seeds = grid
    out = tmp_path / "run"
    with pytest.raises(ValueError) as info:
        evaluate(maps, teams, policies, seeds=seeds, horizon=30, out_dir=out, progress=False)
    assert str(info.value) == message
    assert not out.exists()


# ---- 2-3. a damaged results.csv on --resume -----------------------------------------


def test_resume_redoes_a_truncated_last_row(finished, capfd):
    out, before = finished
    csv_path = out / "results.csv"
    csv_path.write_bytes(before[:-60])
    assert eval_main(grid_argv(out, *GRID, "--resume")) == 0
    assert capfd.readouterr().err == ""
    old, new = read_rows_of(before), read_rows(csv_path)
    assert new[:3] == old[:3]  # the whole rows are kept as they were
    assert without_wall(new) == without_wall(old)  # and the cut one is redone
    assert csv_path.read_bytes().endswith(b"\r\n")
    record = json.loads((out / "results.json").read_text())
    assert [[r[k] for k in ROW_KEYS] for r in record["rows"]] == [
        ["lab", 1, "RAND", 0],
        ["lab", 1, "RAND", 1],
        ["lab", 1, "CR", 0],
        ["lab", 1, "CR", 1],
    ]
    assert len(record["curves"]) == 4


def read_rows_of(data: bytes) -> list[dict]:
    return list(csv.DictReader(data.decode().splitlines()))


def test_resume_twice_after_an_unterminated_row(finished, capfd):
    """The last line cut to ``lab,1,CR,`` (no newline): the rerun row must not be glued
    onto it, on the first resume or the next."""
    out, before = finished
    csv_path = out / "results.csv"
    lines = before.split(b"\r\n")
    assert lines[-1] == b"" and lines[-2].startswith(b"lab,1,CR,1,")
    csv_path.write_bytes(b"\r\n".join(lines[:-2]) + b"\r\nlab,1,CR,")
    for _ in range(2):
        assert eval_main(grid_argv(out, *GRID, "--resume")) == 0
        rows = read_rows(csv_path)
        assert without_wall(rows) == without_wall(read_rows_of(before))
        assert rows[:3] == read_rows_of(before)[:3]
        assert all(len(r) == len(CSV_COLUMNS) and None not in r for r in rows)
    assert capfd.readouterr().err == ""
    assert len(json.loads((out / "results.json").read_text())["rows"]) == 4


def test_resume_repairs_a_header_without_its_newline(tmp_path, capfd):
    out = tmp_path / "run"
    out.mkdir()
    (out / "results.csv").write_text(",".join(CSV_COLUMNS))
    assert eval_main(grid_argv(out, *GRID, "--resume")) == 0
    rows = read_rows(out / "results.csv")
    assert [[r[k] for k in ROW_KEYS] for r in rows] == [
        ["lab", "1", "RAND", "0"],
        ["lab", "1", "RAND", "1"],
        ["lab", "1", "CR", "0"],
        ["lab", "1", "CR", "1"],
    ]


def test_resume_keeps_curves_after_a_cut_curve_line(finished, capfd):
    """curves.jsonl cut inside its last line: the redone run's curve must not be glued
    onto the cut line (the next resume would lose it from results.json)."""
    out, before = finished
    (out / "results.csv").write_bytes(before[:-60])
    curves = (out / "curves.jsonl").read_bytes()
    (out / "curves.jsonl").write_bytes(curves[:-10])
    for _ in range(2):  # the second resume reads the redone run's curve from the file
        assert eval_main(grid_argv(out, *GRID, "--resume")) == 0
    record = json.loads((out / "results.json").read_text())
    assert [[c[k] for k in ROW_KEYS] for c in record["curves"]] == [
        ["lab", 1, "RAND", 0],
        ["lab", 1, "RAND", 1],
        ["lab", 1, "CR", 0],
        ["lab", 1, "CR", 1],
    ]
    assert (out / "curves.jsonl").read_bytes().endswith(b"\n")


def bad_value(lines: list[bytes]) -> list[bytes]:
    return [*lines[:2], b"lab,1,RAND,oops", *lines[3:]]


def two_rows_glued(lines: list[bytes]) -> list[bytes]:
    return [*lines[:2], lines[2] + lines[3], *lines[4:]]


def repeated_row(lines: list[bytes]) -> list[bytes]:
    return [*lines[:5], lines[2], *lines[5:]]


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (bad_value, "line 3 is not a whole row"),
        (two_rows_glued, "line 3 is not a whole row"),
        (repeated_row, "line 6 repeats the run of line 3 (lab, 1 agents, RAND, seed 1)"),
    ],
)
def test_resume_refuses_a_damaged_row_inside_the_file(finished, capfd, damage, message):
    out, before = finished
    csv_path = out / "results.csv"
    damaged = b"\r\n".join(damage(before.split(b"\r\n")))
    csv_path.write_bytes(damaged)
    assert eval_main(grid_argv(out, *GRID, "--resume")) == 2
    err = one_error_line(capfd)
    assert err.startswith(f"topo-eval: error: {csv_path}: {message}"), err
    assert csv_path.read_bytes() == damaged  # nothing dropped


@pytest.mark.parametrize(
    "header",
    [b"map,n_agents,polic", b"", b"map;n_agents;policy", b"\xff\xfe"],
    ids=["cut", "empty-line", "other-separator", "binary"],
)
def test_resume_refuses_a_damaged_header(finished, capfd, header):
    out, before = finished
    csv_path = out / "results.csv"
    damaged = header + b"\r\n" + before.split(b"\r\n", 1)[1]
    csv_path.write_bytes(damaged)
    assert eval_main(grid_argv(out, *GRID, "--resume")) == 2
    err = one_error_line(capfd)
    assert err.startswith(
        f"topo-eval: error: {csv_path}: line 1 is not the header of a topo-eval results.csv"
    ), err
    assert csv_path.read_bytes() == damaged


# ---- 4. horizons the env cannot simulate ---------------------------------------------


@pytest.mark.parametrize(
    ("setting", "words"),
    [
        (["--horizon", "1e-12"], "map lab, 1 agents: horizon=1e-12 s"),
        (["--horizon", "1e300"], "map lab, 1 agents: horizon=1e+300 s"),
        (["--speed", "1e-300"], "map lab, 1 agents: horizon=30 s, speed=1e-300 m/s"),
    ],
)
def test_cli_refuses_a_horizon_the_env_cannot_run(tmp_path, capfd, setting, words):
    out = tmp_path / "run"
    argv = [*GRID, "--seeds", "1", "--horizon", "30", *setting, "--no-progress", "-o", str(out)]
    assert eval_main(argv) == 2
    err = one_error_line(capfd)
    assert err.startswith(f"topo-eval: error: {words}"), err
    assert not out.exists()
