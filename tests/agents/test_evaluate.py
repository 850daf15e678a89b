"""The evaluation harness: grid, CSV as rows finish, resume, reports, CLI errors."""

from __future__ import annotations

import csv
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents import evaluate, make_policy, run_episode
from agents.evaluation import CSV_COLUMNS, mean_ci, t975
from agents.evaluation import grid as grid_module
from agents.evaluation.cli import main as eval_main
from agents.evaluation.grid import CURVE_POINTS
from agents.evaluation.store import csv_row
from extraction.bundled import bundled_map
from extraction.graph import TopoGraph
from topo_base import data
from topo_gym import env as env_module
from topo_gym.env import TopoPatrolEnv
from topo_gym.maps import MapSource
from topo_gym.metrics import METRIC_NAMES

ROOT = Path(__file__).resolve().parents[2]

COLUMNS = ("map", "n_agents", "policy", "seed", *METRIC_NAMES, "speed", "horizon", "warmup")


def read_csv(path):
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def key(r) -> tuple:
    return (r["map"], int(r["n_agents"]), r["policy"], int(r["seed"]))


def mean_of(rows, m, k, p, metric="agi") -> float:
    return float(
        np.mean([r[metric] for r in rows if (r["map"], r["n_agents"], r["policy"]) == (m, k, p)])
    )


def table_cells(md: str, title: str, label: str) -> dict[str, list[str]]:
    """The cells of one results.md table: policy -> its row's cells."""
    lines = md.split(f"## {title}\n", 1)[1].splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(f"| {label} |"))
    out = {}
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        out[cells[0]] = cells[1:]
    return out


@pytest.mark.slow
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
    # in the grid's order: maps, team sizes, policies as given, then seeds
    assert [key(r) for r in rows] == [
        (m, k, p, s)
        for m in ("office", "lab")
        for k in (1, 2)
        for p in ("RAND", "CR")
        for s in (0, 1)
    ]
    assert (*COLUMNS, "wall_s") == CSV_COLUMNS
    on_disk = read_csv(tmp_path / "results.csv")
    assert list(on_disk[0]) == list(CSV_COLUMNS)
    assert sorted(map(key, on_disk)) == sorted(map(key, rows))
    record = json.loads((tmp_path / "results.json").read_text())
    head = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True
    )
    assert record["provenance"]["commit"] == (head.stdout.strip() or None)
    assert record["provenance"]["packages"]["numpy"] == np.__version__
    assert record["rows"] == rows
    assert sorted(map(key, record["curves"])) == sorted(map(key, rows))
    assert {len(c["igi"]) for c in record["curves"]} == {CURVE_POINTS}
    md = (tmp_path / "results.md").read_text()
    assert [line for line in md.splitlines() if line.startswith("## ")] == ["## office", "## lab"]
    for m in ("office", "lab"):
        for metric, label in (("agi", "AGI (s)"), ("wi", "WI (s)")):
            cells = table_cells(md, m, label)
            assert list(cells) == ["RAND", "CR"] + (["lower bound"] if metric == "wi" else [])
            for i, k in enumerate((1, 2)):
                stats = {
                    p: mean_ci([r[metric] for r in rows if key(r)[:3] == (m, k, p)])
                    for p in ("RAND", "CR")
                }
                best = min(mu for mu, _ in stats.values())  # ties: both in bold
                for p, (mu, ci) in stats.items():
                    text = f"{mu:.1f} ± {ci:.1f}"
                    text = f"**{text}**" if mu == best else text
                    # † : some vertex was never visited in one of the cell's runs
                    unseen = any(r["never_visited"] for r in rows if key(r)[:3] == (m, k, p))
                    assert cells[p][i] == text + (" †" if unseen else "")
    # docs/baselines.md is made from such a folder
    from agents.evaluation.publish import main as publish

    code = publish(
        [str(tmp_path), "--compare", str(tmp_path), "-o", str(tmp_path / "doc" / "baselines.md")]
    )
    assert code == 0
    doc = (tmp_path / "doc" / "baselines.md").read_text()
    worst = sum(
        max(("RAND", "CR"), key=lambda p, m=m, k=k: mean_of(rows, m, k, p)) == "RAND"
        for m in ("office", "lab")
        for k in (1, 2)
    )
    assert f"- RAND has the highest mean AGI in {worst} of 4 (map, team size) cells.\n" in doc
    lb = {(b["map"], b["n_agents"]): b["wi_lower_bound"] for b in record["bounds"]}
    applies = sum(2 * lb[(r["map"], r["n_agents"])] <= 120 for r in rows)
    assert f"- The WI lower bound exceeds the WI of 0 of the {applies} runs where it applies" in doc
    pictures = sorted(p.name for p in (tmp_path / "doc" / "baselines").iterdir())
    assert pictures == [
        f"{m}-{kind}.png" for m in ("lab", "office") for kind in ("bars", "idleness")
    ]
    assert "| map | 1 agent: shipped / ours | 2 agents: shipped / ours |" in doc
    for m in ("office", "lab"):
        best = [min(("RAND", "CR"), key=lambda p, k=k, m=m: mean_of(rows, m, k, p)) for k in (1, 2)]
        cells = [f"{mean_of(rows, m, k, p):.1f} ({p})" for k, p in zip((1, 2), best, strict=True)]
        assert f"| {m} | " + " | ".join(f"{c} / {c}" for c in cells) + " |" in doc
    # same seed -> same start positions for every policy and the same result on a rerun
    again = evaluate(["office"], [2], ["RAND"], seeds=[1], horizon=120, workers=1, progress=False)
    first = [
        r
        for r in rows
        if r["map"] == "office" and r["n_agents"] == 2 and r["policy"] == "RAND" and r["seed"] == 1
    ][0]
    assert again[0]["agi"] == first["agi"] and again[0]["wi"] == first["wi"]


@pytest.mark.slow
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
    assert all(len(c["igi"]) == CURVE_POINTS for c in curves)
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


@pytest.mark.slow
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
    from agents.evaluation.cli import load_suite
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
    from agents.evaluation.cli import load_suite

    paths = sorted((ROOT / "configs" / "eval").glob("*.yaml"))
    assert [p.name for p in paths] == ["extracted.yaml", "patrolling_sim.yaml"]
    for path in paths:
        doc = yaml.safe_load(path.read_text())
        suite = load_suite(path)
        assert suite["agents"] == doc["agents"] and suite["policies"] == doc["policies"]
        # a map path is read relative to the suite (whether the file is there yet or
        # not: an error then names it), a data: path under the data root
        beside = [
            data.data_root() / m[len("data:") :]
            if m.startswith("data:")
            else (path.parent / m).resolve()
            for m in doc["maps"]
        ]
        assert suite["maps"] == [str(b) for b in beside]
        assert sum(m.startswith("data:") for m in doc["maps"]) == (
            7 if path.name == "patrolling_sim.yaml" else 0
        )
        assert {k: suite[k] for k in doc["defaults"]} == doc["defaults"]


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


@pytest.mark.slow
def test_learned_policy_plugs_in(tmp_path):
    """A saved MaskablePPO model evaluates through `ppo:PATH` like any strategy."""
    import torch
    from sb3_contrib import MaskablePPO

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
    # the same episodes as the policies played directly on the env (seed 0, spread starts)
    policies = [make_policy("ppo", path=str(path)), make_policy("RAND")]
    for row, policy in zip(rows, policies, strict=True):
        direct = run_episode(TopoPatrolEnv(map="lab", n_agents=2, horizon=120), policy, 0)
        assert {k: row[k] for k in METRIC_NAMES} == csv_row(direct)
    with pytest.raises(ValueError, match="no such model"):
        evaluate(
            ["lab"], [2], [f"ppo:{tmp_path / 'missing.zip'}"], seeds=1, horizon=60, progress=False
        )


@pytest.mark.slow
def test_models_evaluate_on_two_workers(tmp_path):
    """A grid with a model on a process pool: the parent loads the model to check it
    (starting torch's threads), so forked workers would deadlock in torch; the run must
    finish (here in a child process with a time limit, so that a hang fails the test)."""
    import subprocess
    import sys

    import torch
    from sb3_contrib import MaskablePPO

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
    run = tmp_path / "run"
    assert done.stdout == f"4 runs -> {run}/results.csv, results.json, results.md\n"
    assert len(read_csv(run / "results.csv")) == 4


def test_a_model_with_global_observations_is_evaluated_with_them(tmp_path):
    """A model trained with observation="global" (every vertex's idleness) gets those
    observations; on a map of another size it is refused before anything runs."""
    import torch
    from sb3_contrib import MaskablePPO

    torch.set_num_threads(1)
    env = TopoPatrolEnv(map="lab", n_agents=2, horizon=60, observation="global")
    model = MaskablePPO("MultiInputPolicy", env, n_steps=64, batch_size=64, seed=0, device="cpu")
    model.learn(64)
    path = tmp_path / "model.zip"
    model.save(path)
    rows = evaluate(["lab"], [2], [f"ppo:{path}"], seeds=1, horizon=60, workers=1, progress=False)
    direct = run_episode(
        TopoPatrolEnv(map="lab", n_agents=2, horizon=60, observation="global"),
        make_policy("ppo", path=str(path)),
        0,
    )
    assert {k: rows[0][k] for k in METRIC_NAMES} == csv_row(direct)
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
    from agents.evaluation.publish import main as publish

    if content is not None:
        (tmp_path / "results.json").write_text(content)
        (tmp_path / "results.md").write_text("# results\n")
    out = tmp_path / "doc" / "baselines.md"
    assert publish([str(tmp_path), "-o", str(out)]) == 2
    err = capfd.readouterr().err
    assert (
        err.startswith("agents.evaluation.publish: error: ") and len(err.strip().splitlines()) == 1
    )
    assert not out.exists() and not (tmp_path / "doc").exists()


def test_each_map_is_resolved_once_per_evaluation(tmp_path, monkeypatch):
    """A map (here a ROS YAML, extracted) is resolved once for the whole grid: the
    checks, every run and the bounds use that one resolution; the rows are those of
    envs made from the map itself."""
    lab_yaml = str(bundled_map("lab"))
    calls, env_calls = [], []
    real = grid_module.resolve
    monkeypatch.setattr(grid_module, "resolve", lambda m: calls.append(m) or real(m))
    monkeypatch.setattr(env_module, "resolve", lambda m: env_calls.append(m) or real(m))
    rows = evaluate(
        ["office", lab_yaml],
        [1, 2],
        ["RAND", "CR"],
        seeds=2,
        horizon=30,
        out_dir=tmp_path,
        workers=1,
        progress=False,
    )
    assert calls == ["office", lab_yaml]
    assert len(env_calls) == 2 * 2 + 16  # one env per map and team size checked, one per run
    assert all(isinstance(m, (MapSource, TopoGraph)) for m in env_calls)
    monkeypatch.undo()
    row = next(r for r in rows if key(r) == (lab_yaml, 2, "CR", 1))
    direct = run_episode(TopoPatrolEnv(map=lab_yaml, n_agents=2, horizon=30), make_policy("CR"), 1)
    assert {k: row[k] for k in METRIC_NAMES} == csv_row(direct)
