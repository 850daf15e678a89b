"""The CLIs' shared front (topo_base.cli): --version on every CLI, help texts in plain
text (no reST markup) with the defaults shown, typed --set items."""

from __future__ import annotations

import re

import pytest

from agents import enjoy
from agents.evaluation import cli as eval_cli
from agents.training import cli as train_cli
from extraction import cli as extract_cli
from topo_base.cli import Parser, package_version, parse_set, plain_text

CLIS = {
    "topo-extract": extract_cli.main,
    "topo-eval": eval_cli.main,
    "topo-train": train_cli.main,
    "python -m agents.enjoy": enjoy.main,
}


def test_plain_text_drops_rest_markup():
    assert plain_text("``topo-eval``: see :mod:`agents.x` and :func:`~a.b`") == (
        "topo-eval: see agents.x and a.b"
    )
    assert plain_text("no markup, `one` backtick") == "no markup, `one` backtick"


@pytest.mark.parametrize("prog", CLIS)
def test_every_cli_prints_its_version(prog, capfd):
    assert CLIS[prog](["--version"]) == 0
    out, err = capfd.readouterr()
    assert out == f"{prog} (topopatrol) {package_version()}\n" and err == ""
    assert re.fullmatch(r"\d+\.\d+\.\d+.*", package_version())


@pytest.mark.parametrize("prog", CLIS)
def test_help_is_plain_text(prog, capfd):
    assert CLIS[prog](["--help"]) == 0
    out, err = capfd.readouterr()
    assert out.startswith("usage: ") and err == ""
    assert "``" not in out and not re.search(r":[a-z]+:`", out), out
    assert "--version" in out


def test_help_shows_the_defaults(capfd):
    assert enjoy.main(["--help"]) == 0
    out = " ".join(capfd.readouterr().out.split())
    assert "output folder (default: out/enjoy)" in out and "(default: 0)" in out
    p = Parser(prog="topo-x")
    p.add_argument("--n", type=int, default=3, help="a count")
    p.add_argument("--flag", action="store_true", help="a switch")
    p.add_argument("--name", help="a name (default 'x')")
    text = " ".join(p.format_help().split())
    assert "a count (default: 3)" in text
    assert "a switch --name" in text  # False and None defaults are not shown
    assert "a name (default 'x')" in text  # said already: not twice


def test_parse_set_reads_typed_values():
    assert parse_set(["a.b=1e-3", "c=[1, 2]", "d=true", "e=text", "f="]) == {
        "a.b": 1e-3,
        "c": [1, 2],
        "d": True,
        "e": "text",
        "f": None,
    }
    with pytest.raises(ValueError, match=r"^--set 'x': expected key=value$"):
        parse_set(["x"])


def test_parse_set_keeps_words_that_float_would_read_as_numbers():
    got = parse_set(["a=nan", "b=inf", "c=Infinity", "d=e5", "e=2E5", "f=.5e1", "g=-3e-2"])
    assert got == {
        "a": "nan",
        "b": "inf",
        "c": "Infinity",
        "d": "e5",
        "e": 2e5,
        "f": 5.0,
        "g": -0.03,
    }
