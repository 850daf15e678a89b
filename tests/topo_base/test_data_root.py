"""The data root (topo_base.data) and the shared CLI front (topo_base.cli)."""

from __future__ import annotations

from pathlib import Path

import pytest

from agents.evaluation.cli import load_suite
from topo_base import cli, data

ROOT = Path(__file__).resolve().parents[2]


def test_default_root_is_shared_beside_the_checkout(monkeypatch):
    monkeypatch.delenv(data.ENV_VAR, raising=False)
    assert data.data_root() == ROOT.parent / "shared"
    monkeypatch.setenv(data.ENV_VAR, "")  # empty counts as unset
    assert data.data_root() == ROOT.parent / "shared"


def test_the_environment_variable_moves_the_root(tmp_path, monkeypatch):
    (tmp_path / "anchors" / "patrolling_sim" / "maps").mkdir(parents=True)
    monkeypatch.setenv(data.ENV_VAR, str(tmp_path))
    assert data.data_root() == tmp_path
    assert data.anchors_dir() == tmp_path / "anchors" / "patrolling_sim"
    assert data.expand("data:anchors/patrolling_sim/maps") == str(
        tmp_path / "anchors" / "patrolling_sim" / "maps"
    )
    assert data.expand("maps/office.yaml") == "maps/office.yaml"  # not a data: path


def test_missing_data_is_one_clear_error(tmp_path, monkeypatch):
    monkeypatch.setenv(data.ENV_VAR, str(tmp_path))
    with pytest.raises(data.DataMissingError) as err:
        data.anchors_dir()
    assert str(err.value) == (
        f"{tmp_path / 'anchors' / 'patrolling_sim'}: not found under the data root {tmp_path} "
        "(set TOPOPATROL_DATA to the folder holding anchors/patrolling_sim and maps/; "
        "docs/data.md says where they come from)"
    )
    assert isinstance(err.value, ValueError)
    assert data.anchors_dir(must_exist=False) == tmp_path / "anchors" / "patrolling_sim"


def test_a_suite_naming_missing_data_says_where_it_looked(tmp_path, monkeypatch):
    monkeypatch.setenv(data.ENV_VAR, str(tmp_path))
    suite = tmp_path / "suite.yaml"
    suite.write_text(
        "maps: [data:anchors/patrolling_sim/maps/grid/grid.graph]\nagents: [1]\npolicies: [CR]\n"
    )
    with pytest.raises(ValueError, match=r"grid\.graph: not found under the data root"):
        load_suite(suite)


def test_run_main_turns_errors_and_ctrl_c_into_one_line(capsys):
    def bad() -> str:
        raise ValueError("map.yaml: no such file")

    def interrupted() -> str:
        raise KeyboardInterrupt

    assert cli.run_main("topo-x", lambda: "done") == 0
    assert capsys.readouterr() == ("done\n", "")
    assert cli.run_main("topo-x", bad) == 2
    assert capsys.readouterr() == ("", "topo-x: error: map.yaml: no such file\n")
    assert cli.run_main("topo-x", interrupted, interrupted="stopped") == 130
    assert capsys.readouterr() == ("", "topo-x: stopped\n")
    with pytest.raises(ZeroDivisionError):  # not bad input: a bug shows its traceback
        cli.run_main("topo-x", lambda: str(1 / 0))


def test_parser_errors_are_value_errors():
    p = cli.Parser(prog="topo-x")
    p.add_argument("--n", type=int)
    with pytest.raises(ValueError, match=r"^argument --n: invalid int value: 'x'$"):
        p.parse_args(["--n", "x"])
