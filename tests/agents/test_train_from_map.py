"""topo-train --map M --agents K: a tiny budget on the bundled office map writes the
model, best_model.zip and the report (README.md with the scores table, graph.png,
team.gif); the line it prints runs topo-eval on the run's map and team; --set
overrides are typed and their errors name the key; config paths are read relative to
the YAML."""

from __future__ import annotations

import contextlib
import io
import json
import re

import pytest
import yaml

from agents.evaluation.cli import main as eval_main
from agents.training.cli import main
from agents.training.config import DEFAULT_CONFIG, config_for_map, load_config
from agents.training.scores import TRAINING_BASE
from extraction import save_graph
from topo_gym.env import TopoPatrolEnv
from topo_gym.maps import resolve

#: a budget of a few rollouts: 2 envs x 64 steps a rollout, 60 s episodes
TINY = [
    "--steps",
    "256",
    "--set",
    "defaults.n_envs=2",
    "--set",
    "ppo.n_steps=64",
    "--set",
    "ppo.batch_size=64",
    "--set",
    "ppo.n_epochs=1",
    "--set",
    "ppo.policy_kwargs.net_arch=[16]",
    "--set",
    "env.horizon=60",
    "--set",
    "defaults.eval_every=128",
    "--set",
    "defaults.eval_episodes=2",
]


@pytest.fixture(scope="module")
def office_run(tmp_path_factory):
    """A tiny ``--map office --agents 2`` run: (its folder, exit code, stdout, stderr)."""
    run = tmp_path_factory.mktemp("train") / "office"
    out, err = io.StringIO(), io.StringIO()
    RESET_SEEDS.clear()
    reset = TopoPatrolEnv.reset

    def recording_reset(self, *, seed=None, options=None):
        if seed is not None:
            RESET_SEEDS.append(seed)
        return reset(self, seed=seed, options=options)

    with (
        pytest.MonkeyPatch.context() as mp,
        contextlib.redirect_stdout(out),
        contextlib.redirect_stderr(err),
    ):
        mp.setattr(TopoPatrolEnv, "reset", recording_reset)
        code = main(["--map", "office", "--agents", "2", "-o", str(run), *TINY])
    return run, code, out.getvalue(), err.getvalue()


#: every seed an env was reset with during the office_run fixture
RESET_SEEDS: list[int] = []


def test_a_map_run_writes_the_model_card_and_its_pictures(office_run):
    run, code, out, err = office_run
    assert code == 0, err
    for name in ("model.zip", "best_model.zip", "config.yaml", "graph.png", "team.gif"):
        assert (run / name).is_file(), name
    assert (run / "graph.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    gif = (run / "team.gif").read_bytes()
    assert gif[:6] == b"GIF89a"
    from PIL import Image

    with Image.open(run / "team.gif") as im:
        assert im.n_frames > 10
    card = (run / "README.md").read_text()
    table = (run / "scores.md").read_text()
    assert table in card
    rows = [line for line in table.splitlines() if line.startswith("| ")]
    assert rows[0] == "| policy | episodes | AGI (s) | WI (s) |"
    assert [r.split(" | ")[0][2:] for r in rows[1:]] == [
        "ppo (model.zip)",
        "ppo (best_model.zip)",
        "CR",
        "SEBS",
        "TSP",
    ]
    assert all(r.split(" | ")[1] == "2" for r in rows[1:])  # eval_episodes
    for words in ("steps | 256", "steps/s", "wall time", "torch", "stable-baselines3"):
        assert words in card, words
    assert "gymnasium" in card and "topopatrol | 0." in card
    cfg = load_config(run / "config.yaml")
    assert cfg["env"]["map"] == "office" and cfg["env"]["n_agents"] == 2
    assert cfg["defaults"]["total_timesteps"] == 256


def test_evaluation_seeds_are_disjoint_from_training_seeds(office_run):
    run, *_ = office_run
    report = json.loads((run / "report.json").read_text())
    seeds = report["seeds"]
    assert seeds["training"] == [TRAINING_BASE, TRAINING_BASE + 1]
    assert len(seeds["validation"]) == len(seeds["report"]) == 2
    # every env reset during the run (training, validation, report) used one of these,
    # and none is one of topo-eval's seeds 0..N-1
    assert set(RESET_SEEDS) == set().union(*map(set, seeds.values()))
    assert min(RESET_SEEDS) >= 1000
    assert len(set().union(*map(set, seeds.values()))) == 6
    best = json.loads((run / "best_model.json").read_text())
    assert best["seeds"] == seeds["validation"] and best["steps"] in (128, 256)
    # the table's means are the means of the episodes recorded
    agi = [r["agi"] for r in report["scores"]["CR"]]
    assert f"{sum(agi) / len(agi):.1f} ±" in (run / "scores.md").read_text().splitlines()[4]


def test_the_printed_next_step_evaluates_on_the_runs_map_and_team(office_run, tmp_path):
    run, _, out, err = office_run
    assert err == ""  # the statistics of each rollout and evaluation are on stdout
    assert re.search(r"^topo-train: 256/256 steps, \d+ steps/s, \d+ episodes: mean AGI ", out, re.M)
    assert re.search(r"^topo-train: evaluation at 128 steps: mean AGI .*best_model.zip$", out, re.M)
    line = out.strip().splitlines()[-1]
    command = line[line.index("topo-eval ") : -1].split()[1:]
    assert command[:2] == ["--policies", f"ppo:{run / 'model.zip'}"]
    out_dir = tmp_path / "eval"
    argv = [command[1], "--seeds", "1", "--horizon", "30", "--no-progress", "-o", str(out_dir)]
    assert eval_main(["--policies", *argv]) == 0
    header, row = (out_dir / "results.csv").read_text().splitlines()[:2]
    fields = dict(zip(header.split(","), row.split(","), strict=True))
    assert fields["map"] == "office" and fields["n_agents"] == "2"


def test_set_values_are_typed_yaml():
    cfg = config_for_map(
        "lab",
        3,
        {
            "ppo.learning_rate": 1e-4,
            "ppo.policy_kwargs.net_arch": [32, 32],
            "defaults.progress_bar": True,
            "env.horizon": 600,
            "description": "mine",
        },
    )
    assert cfg["ppo"]["learning_rate"] == 1e-4
    assert cfg["ppo"]["policy_kwargs"] == {"net_arch": [32, 32]}
    assert cfg["defaults"]["progress_bar"] is True and cfg["env"]["horizon"] == 600
    assert cfg["env"]["map"] == "lab" and cfg["env"]["n_agents"] == 3
    assert cfg["description"] == "mine"
    # the committed default is the base: everything not overridden is its value
    default = load_config(DEFAULT_CONFIG)
    assert cfg["ppo"]["n_steps"] == default["ppo"]["n_steps"]


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--set", "ppo.learnin_rate=1"], "--set ppo.learnin_rate: unknown key 'learnin_rate'"),
        (["--set", "ppo.learnin_rate=1"], "did you mean 'learning_rate'"),
        (["--set", "pp.n_steps=1"], "unknown key 'pp'; did you mean 'ppo'"),
        (["--set", "defaults.seeed=1"], "did you mean 'seed'"),
        (["--set", "ppo=3"], "name a key of the 'ppo' block"),
        (["--set", "description.x=3"], "'description' is a value"),
        (["--set", "n_steps"], "expected key=value"),
        (["--set", "ppo.n_steps=[1"], "value is not a number"),
        (
            ["--set", "ppo.learning_rate=-1"],
            "ppo: learning_rate must be a number > 0, or {linear: [START, END]} (from START at the first step to END at the last, START > 0 and END >= 0), got -1",
        ),
        (["--set", "defaults.n_envs=x"], "defaults: n_envs must be a positive integer, got 'x'"),
        (
            ["--set", "env.horizn=5"],
            "--set env.horizn: unknown key 'horizn'; did you mean 'horizon'",
        ),
        (["--set", "defaults.baselines=[CR, TPS]"], "unknown strategy 'TPS'; did you mean 'TSP'"),
        (["--steps", "0"], "total_timesteps must be a positive integer, got 0"),
        (["--set", "ppo.policy_kwargs=3", "--set", "ppo.policy_kwargs.net_arch=[8]"], "not a"),
    ],
)
def test_bad_overrides_exit_2_naming_the_key(tmp_path, capfd, args, words):
    run = tmp_path / "run"
    code = main(["--map", "office", "--agents", "2", "-o", str(run), *args])
    err = capfd.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and words in err, err
    assert not run.exists()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--map", "office"], "give a CONFIG.yaml, or --map MAP and --agents K"),
        (["--agents", "2"], "give a CONFIG.yaml, or --map MAP and --agents K"),
        ([], "give a CONFIG.yaml, or --map MAP and --agents K"),
        ([str(DEFAULT_CONFIG), "--map", "office", "--agents", "2"], "not both"),
        (["--map", "offce", "--agents", "2"], "did you mean 'office'"),
        (["--map", "office", "--agents", "0"], "--map/--agents: env: "),
    ],
)
def test_bad_map_arguments_exit_2(tmp_path, capfd, args, words):
    code = main([*args, "-o", str(tmp_path / "run")])
    err = capfd.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and words in err, err


def test_set_applies_to_a_config_file_too(tmp_path, capfd):
    path = tmp_path / "cfg.yaml"
    path.write_text(yaml.safe_dump({"env": {"map": "lab", "n_agents": 2}}))
    cfg = load_config(path, {"ppo.gamma": 0.9, "defaults.seed": 4})
    assert cfg["ppo"]["gamma"] == 0.9 and cfg["defaults"]["seed"] == 4
    assert main([str(path), "--set", "ppo.gamma=2", "-o", str(tmp_path / "run")]) == 2
    err = capfd.readouterr().err
    assert f"{path} with --set: ppo: gamma must be a number in (0, 1], got 2" in err


def test_env_paths_are_read_relative_to_the_yaml(tmp_path, monkeypatch):
    folder = tmp_path / "configs"
    folder.mkdir()
    save_graph(resolve("lab").graph, folder / "lab_copy.graph")
    (folder / "a.yaml").write_text("env:\n  map: lab_copy.graph\n")
    (folder / "b.yaml").write_text("env:\n  map: lab\n")
    (folder / "c.yaml").write_text("env:\n  map: data:maps/x/x.yaml\n")
    (folder / "d.yaml").write_text("env:\n  map: ../elsewhere/m.yaml\n")
    monkeypatch.chdir(tmp_path)  # not the YAML's folder
    assert load_config(folder / "a.yaml")["env"]["map"] == str(folder / "lab_copy.graph")
    assert load_config(folder / "b.yaml")["env"]["map"] == "lab"  # a bundled name
    assert load_config(folder / "c.yaml")["env"]["map"] == "data:maps/x/x.yaml"
    assert load_config(folder / "d.yaml")["env"]["map"] == str(tmp_path / "elsewhere" / "m.yaml")
    # a run's config.yaml (absolute paths) reads back the same from anywhere
    cfg = load_config(folder / "a.yaml")
    (tmp_path / "saved.yaml").write_text(yaml.safe_dump(cfg))
    assert load_config(tmp_path / "saved.yaml") == cfg
    # --map is read from the working folder
    assert config_for_map("configs/lab_copy.graph", 1)["env"]["map"] == str(
        folder / "lab_copy.graph"
    )


def test_eval_suites_read_map_and_model_paths_relative_to_the_yaml(tmp_path, monkeypatch):
    from agents.evaluation.cli import load_suite

    folder = tmp_path / "suites"
    folder.mkdir()
    (folder / "suite.yaml").write_text(
        "maps: [later.graph, lab, offce]\nagents: [1]\npolicies: [CR, 'ppo:runs/a/model.zip']\n"
    )
    monkeypatch.chdir(tmp_path)
    suite = load_suite(folder / "suite.yaml")
    # a file not there yet is still the suite's (an error then names that path)
    assert suite["maps"] == [str(folder / "later.graph"), "lab", "offce"]
    assert suite["policies"] == ["CR", f"ppo:{folder / 'runs' / 'a' / 'model.zip'}"]
