"""python -m agents.demo: a missing model is one line and exit 2; a tiny model trained
here plays against two strategies and the report holds the table, the graph and the GIF."""

from __future__ import annotations

import csv

import pytest
import yaml
from PIL import Image

from agents.demo import main
from agents.training.cli import main as train

TINY = {
    "defaults": {
        "seed": 0,
        "total_timesteps": 256,
        "n_envs": 1,
        "checkpoint_every": 1000,
        "progress_bar": False,
        "eval_episodes": 1,
        "baselines": ["CR"],
    },
    "env": {"map": "office", "n_agents": 2, "horizon": 60},
    "ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 1, "policy_kwargs": {"net_arch": [16]}},
}


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    """A model trained for a few hundred steps (its moves are near random)."""
    folder = tmp_path_factory.mktemp("tiny")
    (folder / "tiny.yaml").write_text(yaml.safe_dump(TINY))
    assert train([str(folder / "tiny.yaml"), "-o", str(folder / "run")]) == 0
    return folder / "run" / "model.zip"


def one_line_error(capfd) -> str:
    err = capfd.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    return err


def test_a_missing_model_is_one_line_naming_it_and_make_train_all(tmp_path, capfd):
    out = tmp_path / "demo"
    missing = tmp_path / "nowhere" / "generalist.zip"
    assert main(["-o", str(out), "--model", str(missing)]) == 2
    err = one_line_error(capfd)
    assert err.startswith("agents.demo: error: --model ") and str(missing) in err
    assert "make train-all" in err
    assert not out.exists()  # nothing written
    # the default model is named the same way
    assert main(["-o", str(out), "--model", "models/no-such.zip"]) == 2
    assert "models/no-such.zip" in one_line_error(capfd)


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--agents", "0"], "--agents must be an integer >= 1"),
        (["--seeds", "0"], "--seeds must be an integer 1..100000"),
        (["--horizon", "-5"], "--horizon must be a number > 0"),
        (["--horizon", "nan"], "--horizon must be a number > 0"),
        (["--frames", "0"], "--frames must be an integer >= 1"),
        (["--strategies", "CR", "FOO"], "--strategies: unknown strategy 'FOO'"),
        (["--strategies", "ppo"], "--strategies: unknown strategy 'ppo'"),
        (["--strategies", "CR", "CR"], "--strategies: give each strategy once"),
        (["--agents", "two"], "argument --agents: invalid int value"),
    ],
)
def test_bad_arguments_are_one_line_naming_them(tmp_path, capfd, args, words):
    assert main(["-o", str(tmp_path / "demo"), *args]) == 2
    assert words in one_line_error(capfd)
    assert not (tmp_path / "demo").exists()


def test_a_file_that_is_no_model_is_refused(tmp_path, capfd):
    fake = tmp_path / "fake.zip"
    fake.write_text("not a model")
    assert main(["-o", str(tmp_path / "demo"), "--model", str(fake)]) == 2
    assert f"{fake}: not a MaskablePPO model" in one_line_error(capfd)


def test_the_report_compares_the_model_with_the_strategies(tmp_path, capfd, model):
    out = tmp_path / "demo"
    argv = ["-o", str(out), "--model", str(model), "--seeds", "2", "--horizon", "120"]
    argv += ["--strategies", "CR", "TSP", "--frames", "5", "--workers", "1"]
    assert main(argv) == 0
    printed = capfd.readouterr().out.strip().splitlines()
    assert printed[0].startswith("extracted office: ")
    assert printed[-1].startswith("office, 2 agents, 2 seeds: the model's AGI ")
    assert printed[-1].endswith(str(out / "report.md"))
    for name in ("office.graph", "office.json", "office.png", "team.gif", "report.md"):
        assert (out / name).is_file(), name
    with Image.open(out / "team.gif") as gif:
        assert gif.format == "GIF" and gif.n_frames == 5
    with (out / "eval" / "results.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert sorted({r["policy"] for r in rows}) == ["CR", "TSP", f"ppo:{model}"]
    assert sorted({r["seed"] for r in rows}) == ["0", "1"]
    assert (out / "eval" / "results.md").is_file()
    report = (out / "report.md").read_text()
    assert "![the map, its skeleton (red) and graph vertices (blue)](office.png)" in report
    assert "![the learned team patrolling](team.gif)" in report
    assert "| rank | policy | AGI (s) | WI (s) |" in report
    table = [line for line in report.splitlines() if line.startswith("| ") and "rank" not in line]
    assert len(table) == 3
    assert sum("**learned (the model) ◀**" in line for line in table) == 1
    assert any("| CR |" in line for line in table) and any("| TSP |" in line for line in table)
    # sorted by mean AGI
    agis = [float(line.split("|")[3].strip(" *†").split(" ± ")[0]) for line in table]
    assert agis == sorted(agis)
    assert "The model against the best strategy by AGI" in report and "CR's" in report
    assert "topo-train --map office --agents 2 --steps 51200 -o runs/office" in report
    assert "make study" in report and "docs/results.md" in report
    # the GIF is seed 0's episode of the table
    seed0 = next(r for r in rows if r["policy"] == f"ppo:{model}" and r["seed"] == "0")
    assert f"AGI {float(seed0['agi']):.1f} s" in report
    # run again into the same folder: the evaluation is replaced, not refused
    assert main(argv) == 0
    assert len(list((out / "eval").glob("results.csv"))) == 1
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]
