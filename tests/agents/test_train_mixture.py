"""topo-train on several maps and team sizes: ``--map office --map lab --agents 1 2``
trains one policy on TopoPatrolMix-v0 from the training seeds, keeps best_model.zip on
the mean AGI of every (map, team size) pair, reports one block of rows per pair, and
``topo-eval --policies ppo:RUN/model.zip`` evaluates on the run's maps x team sizes;
lists in a config YAML are checked and their map paths read relative to the YAML."""

from __future__ import annotations

import contextlib
import io
import json

import pytest
import yaml

from agents.evaluation.cli import main as eval_main
from agents.evaluation.cli import runs_grid
from agents.seeds import EVALUATION_SEEDS
from agents.training.cli import main
from agents.training.config import config_for_map, is_mixture, load_config
from agents.training.scores import TRAINING_BASE
from extraction import save_graph
from topo_gym.env import TopoPatrolEnv
from topo_gym.maps import resolve
from topo_gym.mixture import PatrolMixture

#: a budget of two rollouts of 2 envs x 64 steps, 60 s episodes, one baseline
TINY = [
    "--steps",
    "256",
    *("--set", "defaults.n_envs=2"),
    *("--set", "ppo.n_steps=64"),
    *("--set", "ppo.batch_size=64"),
    *("--set", "ppo.n_epochs=1"),
    *("--set", "ppo.policy_kwargs.net_arch=[16]"),
    *("--set", "env.horizon=60"),
    *("--set", "defaults.eval_every=128"),
    *("--set", "defaults.eval_episodes=1"),
    *("--set", "defaults.baselines=[CR]"),
]
PAIRS = [("office", 1), ("office", 2), ("lab", 1), ("lab", 2)]


@pytest.fixture(scope="module")
def mixed_run(tmp_path_factory):
    """A tiny ``--map office --map lab --agents 1 2`` run: (folder, exit code, stdout,
    stderr, the seeds the mixtures and the single envs were reset with)."""
    run = tmp_path_factory.mktemp("train") / "mixed"
    out, err = io.StringIO(), io.StringIO()
    seeds: dict[str, list[int]] = {"mixture": [], "env": []}

    def recording(cls, kind):
        reset = cls.reset

        def recording_reset(self, *, seed=None, options=None):
            if seed is not None:
                seeds[kind].append(seed)
            return reset(self, seed=seed, options=options)

        return recording_reset

    with (
        pytest.MonkeyPatch.context() as mp,
        contextlib.redirect_stdout(out),
        contextlib.redirect_stderr(err),
    ):
        mp.setattr(PatrolMixture, "reset", recording(PatrolMixture, "mixture"))
        mp.setattr(TopoPatrolEnv, "reset", recording(TopoPatrolEnv, "env"))
        argv = ["--map", "office", "--map", "lab", "--agents", "1", "2", "-o", str(run), *TINY]
        code = main(argv)
    return run, code, out.getvalue(), err.getvalue(), seeds


def test_a_mixed_run_trains_and_reports_every_pair(mixed_run):
    run, code, out, err, seeds = mixed_run
    assert code == 0, err
    for name in ("model.zip", "best_model.zip", "best_model.json", "README.md", "team.gif"):
        assert (run / name).is_file(), name
    cfg = load_config(run / "config.yaml")
    assert cfg["env"]["map"] == ["office", "lab"] and cfg["env"]["n_agents"] == [1, 2]
    # the training envs are mixtures reset from the training seeds only
    assert set(seeds["mixture"]) == {TRAINING_BASE, TRAINING_BASE + 1}
    report = json.loads((run / "report.json").read_text())
    assert set(seeds["env"]) >= set(report["seeds"]["validation"]) | set(report["seeds"]["report"])
    assert min(seeds["env"]) >= EVALUATION_SEEDS  # no episode starts as topo-eval's do
    # best_model.zip: the mean AGI over the four pairs' validation episodes
    best = json.loads((run / "best_model.json").read_text())
    assert [(p["map"], p["n_agents"]) for p in best["pairs"]] == PAIRS
    assert best["agi"] == pytest.approx(sum(p["agi"] for p in best["pairs"]) / 4)
    assert "on 4 episodes (4 map x team pairs)" in out
    # the table: one block of rows per (map, team size), the model and CR in each
    table = (run / "scores.md").read_text()
    assert table in (run / "README.md").read_text()
    rows = [line.split(" | ") for line in table.splitlines()[2:]]
    assert table.splitlines()[0].startswith("| map | agents | policy | episodes | AGI (s)")
    blocks = [(r[0][2:], int(r[1]), r[2]) for r in rows]
    models = ["ppo (model.zip)"] + (["ppo (best_model.zip)"] if len(rows) == 12 else [])
    assert blocks == [(m, k, p) for m, k in PAIRS for p in [*models, "CR"]]
    assert [(p["map"], p["n_agents"]) for p in report["pairs"]] == PAIRS
    cr = report["pairs"][3]["scores"]["CR"][0]["agi"]  # lab with 2 agents
    assert rows[-1][4].startswith(f"{cr:.1f} ±") or rows[-1][4].startswith(f"**{cr:.1f} ±")


def test_topo_eval_of_the_run_plays_its_maps_and_team_sizes(mixed_run, tmp_path):
    run, *_ = mixed_run
    model = f"ppo:{run / 'model.zip'}"
    assert runs_grid([model]) == {"maps": ["office", "lab"], "agents": [1, 2]}
    out_dir = tmp_path / "eval"
    argv = ["--policies", model, "--seeds", "1", "--horizon", "30", "--workers", "1"]
    assert eval_main([*argv, "--no-progress", "-o", str(out_dir)]) == 0
    header, *rows = (out_dir / "results.csv").read_text().splitlines()
    fields = header.split(",")
    got = [dict(zip(fields, r.split(","), strict=True)) for r in rows]
    assert sorted((g["map"], int(g["n_agents"])) for g in got) == sorted(PAIRS)


def test_lists_in_a_config_resolve_relative_to_the_yaml(tmp_path):
    (tmp_path / "maps").mkdir()
    save_graph(resolve("lab").graph, tmp_path / "maps" / "lab2.graph")
    path = tmp_path / "mix.yaml"
    env = {"map": ["office", "maps/lab2.graph"], "n_agents": [1, 3]}
    path.write_text(yaml.safe_dump({"env": env}))
    cfg = load_config(path)
    assert cfg["env"]["map"] == ["office", str((tmp_path / "maps" / "lab2.graph").resolve())]
    assert is_mixture(cfg["env"])
    # a list of one is that value: a single-pair run, as before
    one = config_for_map(["lab"], [2])
    assert one["env"]["map"] == "lab" and one["env"]["n_agents"] == 2
    assert not is_mixture(one["env"])
    path.write_text(yaml.safe_dump({"env": {"map": ["lab"], "n_agents": [2]}}))
    assert load_config(path)["env"]["n_agents"] == 2


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--map", "office", "--map", "labb", "--agents", "1"], "did you mean 'lab'"),
        (
            ["--map", "office", "--map", "lab", "--agents", "1", "60"],
            "a team of 60 does not fit map 'lab' (42 vertices)",
        ),
        (["--map", "lab", "--agents", "2", "2"], "env: n_agents: 2 is given twice"),
        (["--map", "lab", "--map", "lab", "--agents", "2"], "env: map: 'lab' is given twice"),
        (
            ["--map", "lab", "--agents", "1", "2", "--set", "env.observation=global"],
            "observation='global'",
        ),
        (["--map", "lab", "--agents", "1", "--set", "env.n_agents=[]"], "non-empty list"),
    ],
)
def test_bad_lists_exit_2_naming_them(tmp_path, capfd, args, words):
    run = tmp_path / "run"
    code = main([*args, "-o", str(run)])
    err = capfd.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and words in err, err
    assert not run.exists()
