"""The evaluation harness: grid, CSV as rows finish, resume, reports, CLI errors."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from agents import evaluate
from agents.cli import main as eval_main
from agents.evaluate import CSV_COLUMNS, mean_ci, t975

REQUIRED = (
    "map",
    "n_agents",
    "policy",
    "seed",
    "agi",
    "wi",
    "avg_idleness",
    "worst_avg_idleness",
    "stddev_idleness",
    "visits",
    "cycles",
    "speed",
    "horizon",
)


def read_csv(path):
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def test_grid_rows_and_reports(tmp_path):
    rows = evaluate(
        ["office", "lab"],
        [1, 2],
        ["RAND", "CR"],
        seeds=2,
        horizon=120,
        out_dir=tmp_path,
        workers=2,
        progress=False,
    )
    assert len(rows) == 2 * 2 * 2 * 2
    assert set(REQUIRED) <= set(CSV_COLUMNS)
    on_disk = read_csv(tmp_path / "results.csv")
    assert len(on_disk) == len(rows)
    assert set(REQUIRED) <= set(on_disk[0])
    record = json.loads((tmp_path / "results.json").read_text())
    assert record["provenance"]["commit"] is None or len(record["provenance"]["commit"]) == 40
    assert "numpy" in record["provenance"]["packages"]
    assert len(record["rows"]) == len(rows) and len(record["curves"]) == len(rows)
    md = (tmp_path / "results.md").read_text()
    assert "## office" in md and "## lab" in md and "**" in md
    # docs/baselines.md is made from such a folder
    from agents.publish import main as publish

    code = publish(
        [str(tmp_path), "--compare", str(tmp_path), "-o", str(tmp_path / "doc" / "baselines.md")]
    )
    assert code == 0
    doc = (tmp_path / "doc" / "baselines.md").read_text()
    assert (
        "RAND has the highest mean AGI in" in doc
        and "lower bound exceeds the WI of 0 of the" in doc
    )
    assert (tmp_path / "doc" / "baselines" / "office-bars.png").is_file()
    assert "| office | " in doc and "shipped / ours" in doc
    # same seed -> same start positions for every policy and the same result on a rerun
    again = evaluate(["office"], [2], ["RAND"], seeds=[1], horizon=120, workers=1, progress=False)
    first = [
        r
        for r in rows
        if r["map"] == "office" and r["n_agents"] == 2 and r["policy"] == "RAND" and r["seed"] == 1
    ][0]
    assert again[0]["agi"] == first["agi"] and again[0]["wi"] == first["wi"]


def test_resume_skips_finished_rows(tmp_path):
    def run(seeds: int, **kw) -> list[dict]:
        return evaluate(
            ["lab"], [1], ["RAND"], seeds=seeds, horizon=60, out_dir=tmp_path, progress=False, **kw
        )

    run(2, workers=1)
    before = read_csv(tmp_path / "results.csv")
    with pytest.raises(ValueError, match="resume"):
        run(3)
    rows = run(3, resume=True, workers=1)
    after = read_csv(tmp_path / "results.csv")
    assert len(rows) == 3 and len(after) == 3
    assert after[:2] == before  # the finished rows are kept as they were
    # the finished rows' IGI curves are kept too (results.json and the plots use them)
    curves = json.loads((tmp_path / "results.json").read_text())["curves"]
    assert sorted(c["seed"] for c in curves) == [0, 1, 2]
    assert all(len(c["igi"]) > 0 for c in curves)
    # a resume with nothing left to run keeps all three
    run(3, resume=True, workers=1)
    assert len(json.loads((tmp_path / "results.json").read_text())["curves"]) == 3


def test_mean_ci():
    assert mean_ci([2.0]) == (2.0, 0.0)
    mu, half = mean_ci([1.0, 2.0, 3.0])
    assert mu == 2.0 and half == pytest.approx(t975(2) * 1.0 / 3**0.5)
    assert t975(1) == 12.706 and t975(100) == 1.96


def quick_run(out, *args: str) -> list[str]:
    """topo-eval argv: one seed, a 30 s horizon, no progress bar, into ``out``."""
    return [*args, "--seeds", "1", "--horizon", "30", "--no-progress", "-o", str(out)]


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--maps", "office", "--agents", "1", "--policies", "HRC"], "unknown policy"),
        (["--maps", "nowhere.graph", "--agents", "1", "--policies", "RAND"], "no such file"),
        (["--maps", "office", "--agents", "10000", "--policies", "RAND"], "does not fit"),
        (["--maps", "office", "--policies", "RAND"], "missing --agents"),
        (["--maps", "lab", "--agents", "1", "--policies", "CR", "--speed", "0"], "speed must be"),
        (["--maps", "lab", "--agents", "1", "--policies", "CR", "--speed", "nan"], "speed must"),
        (["--maps", "lab", "--agents", "1", "--policies", "CR", "--warmup", "40"], "warmup must"),
        (["--maps", "lab", "--agents", "1", "--policies", "ppo:"], "give a saved MaskablePPO"),
        (["--maps", "lab", "--agents", "1", "--policies", "CR", "--workers", "0"], "workers"),
    ],
)
def test_cli_bad_input_one_line_exit_2(tmp_path, capfd, args, words):
    out = tmp_path / "run"
    code = eval_main(quick_run(out, *args))
    err = capfd.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and words in err
    assert not out.exists()  # checked before anything is written


def test_a_file_that_is_not_a_model_writes_nothing(tmp_path, capfd):
    fake = tmp_path / "fake.zip"
    fake.write_bytes(b"PK not really a zip")
    out = tmp_path / "run"
    code = eval_main(quick_run(out, "--maps", "lab", "--agents", "1", "--policies", f"ppo:{fake}"))
    err = capfd.readouterr().err
    assert code == 2 and "not a MaskablePPO model" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_resume_refuses_runs_made_with_other_settings(tmp_path, capfd):
    out = tmp_path / "run"
    grid = ["--maps", "lab", "--agents", "1", "--policies", "CR"]
    assert eval_main(quick_run(out, *grid)) == 0
    before = (out / "results.csv").read_text()
    capfd.readouterr()
    longer = [*quick_run(out, *grid)[:-2], "--horizon", "60", "-o", str(out), "--resume"]
    assert eval_main(longer) == 2
    err = capfd.readouterr().err
    assert "its runs used horizon 30 s" in err and "not 60 s" in err
    assert (out / "results.csv").read_text() == before
    # the same settings resume, and a smaller grid reports only its own rows
    assert eval_main([*quick_run(out, *grid), "--resume"]) == 0
    two_seeds = [*grid, "--seeds", "2", "--horizon", "30", "--no-progress", "-o", str(out)]
    assert eval_main([*two_seeds, "--resume"]) == 0
    assert eval_main([*quick_run(out, *grid), "--resume"]) == 0
    assert len(json.loads((out / "results.json").read_text())["rows"]) == 1


GOOD_SUITE = "maps: [lab]\nagents: [1]\npolicies: [RAND]\n"


@pytest.mark.parametrize(
    ("suite", "words"),
    [
        ("maps: [lab]\nagents: 2\npolicies: [RAND]\n", "suite.yaml: agents must be a list"),
        ("maps: [lab]\nagents: [0]\npolicies: [RAND]\n", "agents must be a list of team sizes"),
        ("maps: [lab]\nagents: [1]\npolicies: RAND\n", "policies must be a list"),
        ("maps: lab\nagents: [1]\npolicies: [RAND]\n", "maps must be a list"),
        ("maps: [3]\nagents: [1]\npolicies: [RAND]\n", "maps must be a list"),
        (GOOD_SUITE + "seeds: 1.5\n", "seeds must be an integer >= 1"),
        (GOOD_SUITE + "speed: fast\n", "speed must be a number"),
        (GOOD_SUITE + "defaults: 3\n", "'defaults' must be a mapping"),
        (GOOD_SUITE + "defaults:\n  horizn: 5\n", "defaults: unknown key 'horizn'; did you mean"),
        (GOOD_SUITE + "defaults:\n  seeds: 0\n", "suite.yaml: defaults: seeds must be"),
        (GOOD_SUITE + "polices: [CR]\n", "unknown key 'polices'; did you mean 'policies'"),
    ],
)
def test_bad_suite_one_line_exit_2(tmp_path, capfd, suite, words):
    (tmp_path / "suite.yaml").write_text(suite)
    out = tmp_path / "run"
    code = eval_main(["--config", str(tmp_path / "suite.yaml"), "--no-progress", "-o", str(out)])
    err = capfd.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and words in err, err
    assert not out.exists()


def test_suite_map_files_are_found_beside_the_suite(tmp_path, monkeypatch):
    from agents.cli import load_suite
    from extraction import save_graph
    from topo_gym.maps import resolve

    folder = tmp_path / "suites"
    folder.mkdir()
    save_graph(resolve("lab").graph, folder / "lab_copy.graph")
    (folder / "suite.yaml").write_text("maps: [lab_copy.graph, lab]\nagents: [1]\npolicies: [CR]\n")
    monkeypatch.chdir(tmp_path)
    suite = load_suite(folder / "suite.yaml")
    assert suite["maps"] == [str((folder / "lab_copy.graph").resolve()), "lab"]


def test_suites_in_the_repo_load():
    from agents.cli import load_suite

    for path in (Path(__file__).resolve().parents[1] / "configs" / "eval").glob("*.yaml"):
        suite = load_suite(path)
        assert suite["maps"] and suite["agents"] and suite["policies"]


def test_cli_bad_input_keeps_finished_rows(tmp_path, capfd):
    out = tmp_path / "run"
    grid = ["--maps", "lab", "--agents", "1", "--policies", "RAND"]
    assert eval_main(quick_run(out, *grid)) == 0
    before = (out / "results.csv").read_text()
    code = eval_main(quick_run(out, *grid, "NOPE", "--resume"))
    assert code == 2 and "unknown policy" in capfd.readouterr().err
    assert (out / "results.csv").read_text() == before


def test_unknown_policy_suggests_a_name():
    from agents import make_policy

    with pytest.raises(ValueError, match="did you mean 'HCR'"):
        make_policy("hcr")


def test_learned_policy_plugs_in(tmp_path):
    """A saved MaskablePPO model evaluates through `ppo:PATH` like any strategy."""
    import torch
    from sb3_contrib import MaskablePPO

    from topo_gym.env import TopoPatrolEnv

    torch.set_num_threads(1)
    env = TopoPatrolEnv(map="lab", n_agents=2, horizon=120)
    model = MaskablePPO("MultiInputPolicy", env, n_steps=64, batch_size=64, seed=0, device="cpu")
    model.learn(128)
    path = tmp_path / "model.zip"
    model.save(path)
    rows = evaluate(
        ["lab"], [2], [f"ppo:{path}", "RAND"], seeds=1, horizon=120, workers=1, progress=False
    )
    assert [r["policy"] for r in rows] == [f"ppo:{path}", "RAND"]
    assert all(r["visits"] > 0 for r in rows)
    with pytest.raises(ValueError, match="no such model"):
        evaluate(
            ["lab"], [2], [f"ppo:{tmp_path / 'missing.zip'}"], seeds=1, horizon=60, progress=False
        )


def test_models_evaluate_on_two_workers(tmp_path):
    """A grid with a model on a process pool: the parent loads the model to check it
    (starting torch's threads), so forked workers would deadlock in torch; the run must
    finish (here in a child process with a time limit, so that a hang fails the test)."""
    import subprocess
    import sys

    import torch
    from sb3_contrib import MaskablePPO

    from topo_gym.env import TopoPatrolEnv

    torch.set_num_threads(1)
    env = TopoPatrolEnv(map="lab", n_agents=2, horizon=60)
    model = MaskablePPO("MultiInputPolicy", env, n_steps=64, batch_size=64, seed=0, device="cpu")
    model.learn(64)
    model.save(tmp_path / "model.zip")
    topo_eval = Path(sys.executable).with_name("topo-eval")
    argv = [str(topo_eval), "--maps", "lab", "--agents", "2", "--seeds", "2", "--horizon", "60"]
    argv += ["--policies", f"ppo:{tmp_path / 'model.zip'}", "CR", "--workers", "2"]
    done = subprocess.run(
        [*argv, "--no-progress", "-o", str(tmp_path / "run")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("4 runs")


def test_a_model_with_global_observations_is_evaluated_with_them(tmp_path):
    """A model trained with observation="global" (every vertex's idleness) gets those
    observations; on a map of another size it is refused before anything runs."""
    import torch
    from sb3_contrib import MaskablePPO

    from topo_gym.env import TopoPatrolEnv

    torch.set_num_threads(1)
    env = TopoPatrolEnv(map="lab", n_agents=2, horizon=60, observation="global")
    model = MaskablePPO("MultiInputPolicy", env, n_steps=64, batch_size=64, seed=0, device="cpu")
    model.learn(64)
    path = tmp_path / "model.zip"
    model.save(path)
    rows = evaluate(["lab"], [2], [f"ppo:{path}"], seeds=1, horizon=60, workers=1, progress=False)
    assert rows[0]["visits"] > 0
    # a model plays any team size (only the observations' shapes must fit)
    rows = evaluate(
        ["lab"], [1, 3], [f"ppo:{path}"], seeds=1, horizon=60, workers=1, progress=False
    )
    assert [r["n_agents"] for r in rows] == [1, 3]
    out = tmp_path / "office"
    with pytest.raises(
        ValueError, match=r"other observations than map office with 2 agents.*idleness"
    ):
        evaluate(["office"], [2], [f"ppo:{path}"], seeds=1, horizon=60, out_dir=out, progress=False)
    assert not out.exists()


@pytest.mark.parametrize("content", [None, "{", '{"rows": []}'])
def test_publish_bad_folder_one_line_exit_2(tmp_path, capfd, content):
    from agents.publish import main as publish

    if content is not None:
        (tmp_path / "results.json").write_text(content)
        (tmp_path / "results.md").write_text("# results\n")
    out = tmp_path / "doc" / "baselines.md"
    assert publish([str(tmp_path), "-o", str(out)]) == 2
    err = capfd.readouterr().err
    assert err.startswith("agents.publish: error: ") and len(err.strip().splitlines()) == 1
    assert not out.exists() and not (tmp_path / "doc").exists()


def test_figures_without_anchor_maps_one_line_exit_2(tmp_path, capfd):
    from extraction.figures import main as figures

    assert figures(["--anchors", str(tmp_path), "-o", str(tmp_path / "figs")]) == 2
    assert "no maps under" in capfd.readouterr().err
    assert not (tmp_path / "figs").exists()
