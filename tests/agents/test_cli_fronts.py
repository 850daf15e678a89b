"""The command-line fronts of python -m agents.evaluation.publish and python -m
topo_gym.demo: a bad flag is one line on stderr and exit 2, --version prints the
version, a results.json without a field names it (one line, exit 2)."""

from __future__ import annotations

import json

import pytest

from agents.evaluation import publish
from topo_base.cli import package_version
from topo_gym import demo

FRONTS = [
    (publish.main, "agents.evaluation.publish", "python -m agents.evaluation.publish"),
    (demo.main, "topo_gym.demo", "python -m topo_gym.demo"),
]


@pytest.mark.parametrize(("main", "name", "prog"), FRONTS)
def test_a_bad_flag_is_one_line_and_exit_2(tmp_path, capsys, main, name, prog):
    argv = [str(tmp_path), "--no-such-flag"] if main is publish.main else ["--no-such-flag"]
    assert main([*argv, "-o", str(tmp_path / "out")]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.strip().splitlines() == [f"{name}: error: unrecognized arguments: --no-such-flag"], (
        err
    )
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("main", "name", "prog"), FRONTS)
def test_a_bad_value_is_one_line_and_exit_2(tmp_path, capsys, main, name, prog):
    argv = [str(tmp_path), "--output"] if main is publish.main else ["--agents", "two"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"{name}: error: argument "), err


@pytest.mark.parametrize(("main", "name", "prog"), FRONTS)
def test_version(capsys, main, name, prog):
    assert main(["--version"]) == 0
    out = capsys.readouterr().out.strip()
    assert out == f"{prog} (topopatrol) {package_version()}"


def test_publish_names_a_missing_field(tmp_path, capsys):
    folder = tmp_path / "eval"
    folder.mkdir()
    (folder / "results.json").write_text(json.dumps({"rows": [], "config": {}}))
    (folder / "results.md").write_text("# Evaluation results\n")
    assert publish.main([str(folder), "-o", str(tmp_path / "b.md")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        f"agents.evaluation.publish: error: missing field 'provenance' in "
        f"{folder / 'results.json'}; rerun topo-eval there"
    ]
    assert not (tmp_path / "b.md").exists()
