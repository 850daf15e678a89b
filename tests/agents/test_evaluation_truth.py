"""Numbers that tell the truth: results.csv rounding, the never-visited mark in the tables,
whiskers clipped at 0, the notes publish appends to docs/baselines.md, and plots written
atomically."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from agents.evaluation import report
from agents.evaluation.publish import main as publish_main
from agents.evaluation.publish import sanity
from agents.evaluation.report import NEVER_VISITED_MARK, markdown, whiskers
from agents.evaluation.store import CSV_COLUMNS, csv_row
from topo_gym.metrics import METRIC_NAMES


def row(policy: str, seed: int, agi: float, never: int = 0) -> dict:
    r = {k: 0.0 for k in METRIC_NAMES}
    r.update(
        map="m",
        n_agents=1,
        policy=policy,
        seed=seed,
        agi=agi,
        wi=1800.0 if never else 90.0,
        never_visited=never,
        speed=1.0,
        horizon=1800.0,
        warmup=0.0,
        wall_s=0.123456,
    )
    return r


def test_csv_row_rounds_to_what_is_measured():
    r = row("RAND", 0, 33.916666666) | {"visits": 12.0, "avg_visits": 1.23456, "wi": 148.275}
    out = csv_row(r)
    assert set(out) == set(r) and set(CSV_COLUMNS) <= set(out)
    assert out["agi"] == 33.92 and out["wi"] == 148.28 and out["wall_s"] == 0.12
    assert out["avg_visits"] == 1.23
    assert out["visits"] == 12 and isinstance(out["visits"], int)
    assert out["never_visited"] == 0 and isinstance(out["never_visited"], int)
    # names, seed and the settings naming the run are left as they are
    for k in ("map", "n_agents", "policy", "seed", "speed", "horizon", "warmup"):
        assert out[k] == r[k]
    assert r["agi"] == 33.916666666  # the row handed in is not changed


def test_whiskers_are_clipped_at_zero():
    yerr = whiskers([(1.0, 3.0), (5.0, 2.0), (0.0, 0.0)])
    assert yerr.tolist() == [[1.0, 2.0, 0.0], [3.0, 2.0, 0.0]]
    nan = whiskers([(math.nan, math.nan)])  # an empty cell stays empty
    assert np.isnan(nan).all()


def test_tables_mark_cells_with_a_never_visited_vertex():
    rows = [row("RAND", 0, 600.0, never=25), row("RAND", 1, 500.0), row("TSP", 0, 157.0)]
    rows.append(row("TSP", 1, 157.0))
    md = markdown(rows, ["m"], [1], ["RAND", "TSP"], {}, 1800.0)
    agi_table = md.split("| AGI (s)", 1)[1].split("| WI (s)", 1)[0]
    cells = {
        line.split("|")[1].strip(): line.split("|")[2].strip()
        for line in agi_table.splitlines()
        if line.startswith("| RAND") or line.startswith("| TSP")
    }
    assert cells["RAND"].endswith(f" {NEVER_VISITED_MARK}")
    assert NEVER_VISITED_MARK not in cells["TSP"] and cells["TSP"] == "**157.0 ± 0.0**"
    # rows of an older evaluation, without the column, are not marked
    old = [{k: v for k, v in r.items() if k != "never_visited"} for r in rows]
    assert NEVER_VISITED_MARK + " |" not in markdown(old, ["m"], [1], ["RAND"], {}, 1800.0)


def test_sanity_counts_runs_with_a_never_visited_vertex():
    rows = [row("RAND", 0, 600.0, never=3), row("RAND", 1, 500.0), row("CR", 0, 150.0)]
    line = [s for s in sanity(rows) if s.startswith("Some vertex")]
    assert line == [
        "Some vertex was never visited in 1 of the 3 runs (RAND 1); their cells are marked †."
    ]


def folder(tmp_path):
    """A minimal evaluation folder (results.json, results.md) for publish."""
    out = tmp_path / "eval"
    out.mkdir()
    rows = [row("RAND", 0, 600.0, never=1), row("CR", 0, 150.0)]
    record = {
        "provenance": {"commit": "abc", "python": "3.11"},
        "config": {"horizon": 1800, "warmup": 0, "seeds": 1, "speed": 1.0},
        "bounds": [],
        "rows": rows,
    }
    (out / "results.json").write_text(json.dumps(record))
    (out / "results.md").write_text("# Evaluation results\n\n## m\n\n| AGI (s) |\n")
    return out


def test_publish_appends_the_notes_beside_the_output(tmp_path, capsys):
    out = folder(tmp_path)
    doc = tmp_path / "doc" / "baselines.md"
    doc.parent.mkdir()
    (doc.parent / "baselines-notes.md").write_text("## Notes\n\nkept across regenerations\n")
    assert publish_main([str(out), "-o", str(doc)]) == 0
    text = doc.read_text()
    assert "## Notes\n\nkept across regenerations\n\n## Plots" in text
    assert "Some vertex was never visited in 1 of the 2 runs (RAND 1)" in text
    # another notes file, or none at all
    other = tmp_path / "other.md"
    other.write_text("## Other notes\n")
    assert publish_main([str(out), "-o", str(doc), "--notes", str(other)]) == 0
    assert "## Other notes\n" in doc.read_text() and "kept across" not in doc.read_text()
    (doc.parent / "baselines-notes.md").unlink()
    assert publish_main([str(out), "-o", str(doc)]) == 0
    assert "## Notes" not in doc.read_text()
    capsys.readouterr()


def test_publish_refuses_a_missing_notes_file(tmp_path, capsys):
    out = folder(tmp_path)
    missing = tmp_path / "nope.md"
    assert publish_main([str(out), "-o", str(tmp_path / "b.md"), "--notes", str(missing)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"agents.evaluation.publish: error: --notes {missing}: no such file"]
    assert not (tmp_path / "b.md").exists()


@pytest.mark.parametrize("name", ["never_visited"])
def test_never_visited_is_a_csv_column(name):
    assert name in CSV_COLUMNS and CSV_COLUMNS.index(name) < CSV_COLUMNS.index("speed")


def test_plots_are_rendered_in_memory_and_written_atomically(tmp_path, monkeypatch):
    rows = [
        {**row(p, s, agi), "n_agents": k}
        for p, agi in (("CR", 80.0), ("RAND", 120.0))
        for k in (1, 2)
        for s in (0, 1)
    ]
    curves = {("m", k, p): np.linspace(10.0, 60.0, 5) for p in ("CR", "RAND") for k in (1, 2)}
    written: dict = {}
    real = report.atomic_write_bytes

    def spy(path, data):
        written[path] = data
        real(path, data)

    monkeypatch.setattr(report, "atomic_write_bytes", spy)
    report.plots(tmp_path, rows, curves, ["m"], [1, 2], ["CR", "RAND"], 1800.0)
    names = ["m-bars.png", "m-idleness.png"]
    assert sorted(p.name for p in written) == names
    for name in names:
        data = (tmp_path / name).read_bytes()
        assert data == written[tmp_path / name] and data.startswith(b"\x89PNG\r\n\x1a\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == names  # no temporary left
