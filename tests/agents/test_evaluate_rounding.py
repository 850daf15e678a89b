"""A grid's numbers are rounded once: run at once or resumed, the same results."""

from __future__ import annotations

import csv
import json

from agents.evaluation.grid import evaluate


def strip(rows: list[dict]) -> list[dict]:
    """Rows without their wall times (the one figure a rerun changes)."""
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]


def test_a_resumed_grid_gives_the_numbers_of_one_run(tmp_path):
    kw = dict(maps=["office"], teams=[1, 2], policies=["CR"], horizon=120.0, workers=1)
    whole = evaluate(seeds=2, out_dir=tmp_path / "whole", progress=False, **kw)
    evaluate(seeds=1, out_dir=tmp_path / "cut", progress=False, **kw)  # the first half
    resumed = evaluate(seeds=2, out_dir=tmp_path / "cut", resume=True, progress=False, **kw)
    assert strip(resumed) == strip(whole)
    for folder in ("whole", "cut"):
        record = json.loads((tmp_path / folder / "results.json").read_text())
        assert strip(record["rows"]) == strip(json.loads(json.dumps(whole)))
    with open(tmp_path / "whole" / "results.csv", newline="") as f:
        agi = [float(r["agi"]) for r in csv.DictReader(f)]
    assert agi == [r["agi"] for r in whole] and all(a == round(a, 2) for a in agi)
