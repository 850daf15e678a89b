"""Generated floors as training maps (agents.training.floors), the committed-models
publisher (agents.training.models) and the learning curve of a run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

pytest.importorskip("sb3_contrib")

from agents.training.callbacks import read_curve  # noqa: E402
from agents.training.cli import main as train_main  # noqa: E402
from agents.training.config import load_config  # noqa: E402
from agents.training.floors import check_floors, floor_plan, floor_sources  # noqa: E402
from agents.training.models import main as models_main  # noqa: E402
from extraction.floorplan import BUNDLED_SEEDS  # noqa: E402


def test_floor_plan_skips_the_bundled_seeds_and_alternates_styles():
    floors = check_floors({"count": 4, "validation": 2, "first_seed": 0}, "cfg", Path("."))
    plan = floor_plan(floors)
    assert [seed for _, seed in plan] == [0, 4, 5, 6, 7, 8]  # 1, 2, 3: office, campus, lab
    assert not {seed for _, seed in plan} & set(BUNDLED_SEEDS.values())
    assert [style for style, _ in plan] == ["office", "campus", "lab"] * 2
    assert floor_plan(floors) == plan


@pytest.mark.parametrize(
    "block, words",
    [
        ({"count": 0}, "floors: count must be an integer 1..10000"),
        ({"count": 3, "colour": 1}, "floors: unknown key 'colour'"),
        ({"count": 3, "styles": ["barn"]}, "floors: styles must be a non-empty list"),
        ({"count": 3, "scale": [0.5, 1.0]}, "floors: scale must be [low, high]"),
        ({"count": 3, "validation": 0}, "floors: validation must be an integer 1..10000"),
        ([3], "floors: expected a mapping with 'count'"),
    ],
)
def test_bad_floor_blocks_name_the_key(block, words):
    with pytest.raises(ValueError, match=words.replace("[", r"\[")):
        check_floors(block, "cfg.yaml", Path("."))


def test_floors_and_a_map_list_are_refused_together(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump({"env": {"map": "office"}, "floors": {"count": 2}}))
    with pytest.raises(ValueError, match="env: map and floors both give the training maps"):
        load_config(path)


def test_floors_are_extracted_once_into_the_cache(tmp_path):
    floors = check_floors(
        {"count": 2, "validation": 1, "first_seed": 40, "cache": "cache"}, "cfg", tmp_path
    )
    said: list[str] = []
    train, held_out = floor_sources(floors, said.append)
    assert [s.name for s in train] == ["office-40", "campus-41"]
    assert [s.name for s in held_out] == ["lab-42"]
    assert len(said) == 1 and "extracted 3 generated floors" in said[0]
    assert all(s.graph.n_vertices > 10 for s in train + held_out)
    again, _ = floor_sources(floors, said.append)
    assert len(said) == 1  # nothing extracted the second time
    assert [g.graph.n_vertices for g in again] == [g.graph.n_vertices for g in train]


TINY = {
    "defaults": {
        "total_timesteps": 256,
        "n_envs": 2,
        "eval_every": 128,
        "eval_episodes": 1,
        "checkpoint_every": 1000,
        "baselines": ["CR"],
        "progress_bar": False,
    },
    "env": {"n_agents": [1, 2], "horizon": 60},
    "ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 1, "policy_kwargs": {"net_arch": [16]}},
}


def test_a_floors_run_trains_scores_held_out_floors_and_publishes(tmp_path, capfd):
    config = tmp_path / "floors.yaml"
    doc = {**TINY, "floors": {"count": 2, "validation": 1, "first_seed": 60, "cache": "c"}}
    config.write_text(yaml.safe_dump(doc))
    run = tmp_path / "run"
    assert train_main([str(config), "-o", str(run)]) == 0
    out = capfd.readouterr().out
    assert "extracted 3 generated floors" in out
    curve = read_curve(run / "evaluations.csv")
    assert [r["steps"] for r in curve] == [128.0, 256.0]
    # the evaluations score the held-out floor only, every team size
    assert set(curve[0]) == {"steps", "wall_s", "agi", "agi:lab-62:1", "agi:lab-62:2"}
    report = json.loads((run / "report.json").read_text())
    assert {(p["map"], p["n_agents"]) for p in report["pairs"]} == {("lab-62", 1), ("lab-62", 2)}
    models = tmp_path / "models"
    code = models_main([str(run), "tiny", "--config", str(config), "--models", str(models)])
    assert code == 0
    for suffix in ("zip", "yaml", "csv", "json"):
        assert (models / f"tiny.{suffix}").is_file()
    record = json.loads((models / "tiny.json").read_text())
    assert record["model_steps"] in (128, 256) and record["trained_steps"] == 256
    assert record["team_sizes"] == [1, 2]
    assert len(record["load_average"][0]) == 2
    table = (models / "README.md").read_text()
    assert "| `tiny.zip` | 2 generated floors (office, campus, lab) | 1, 2 | " in table


def test_publishing_a_folder_without_a_run_exits_2(tmp_path, capfd):
    code = models_main([str(tmp_path), "x", "--models", str(tmp_path / "m")])
    err = capfd.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "no best_model.zip or model.zip" in err


def test_a_resumed_run_keeps_the_curve_before_it(tmp_path, capfd):
    config = tmp_path / "c.yaml"
    doc = {**TINY, "env": {"map": "office", "n_agents": 1, "horizon": 60}}
    config.write_text(yaml.safe_dump(doc))
    run = tmp_path / "run"
    assert train_main([str(config), "-o", str(run)]) == 0
    first = read_curve(run / "evaluations.csv")
    doc["defaults"]["total_timesteps"] = 384
    config.write_text(yaml.safe_dump(doc))
    assert train_main([str(config), "-o", str(run), "--resume"]) == 0
    capfd.readouterr()
    rows = read_curve(run / "evaluations.csv")
    assert [r["steps"] for r in rows] == [128.0, 256.0, 384.0]
    assert rows[:2] == first
    assert rows[2]["wall_s"] >= rows[1]["wall_s"]
