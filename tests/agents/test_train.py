"""topo-train: a tiny budget trains, checkpoints, saves, resumes; bad configs exit 2."""

from __future__ import annotations

import pytest
import yaml

from agents.training.cli import main
from agents.training.config import PPO_DEFAULTS, load_config
from agents.training.train import newest_checkpoint


def write(tmp_path, doc) -> str:
    path = tmp_path / "cfg.yaml"
    path.write_text(yaml.safe_dump(doc))
    return str(path)


TINY = {
    "defaults": {
        "seed": 0,
        "total_timesteps": 128,
        "n_envs": 1,
        "checkpoint_every": 64,
        "progress_bar": False,
        "eval_episodes": 1,  # the report: one episode per policy
        "baselines": ["CR"],
    },
    "env": {"map": "lab", "n_agents": 2, "horizon": 60},
    "ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 1, "policy_kwargs": {"net_arch": [16]}},
}


def test_a_finished_run_is_not_overwritten_without_resume(tmp_path, capfd):
    no_checkpoints = {**TINY, "defaults": {**TINY["defaults"], "checkpoint_every": 1000}}
    no_checkpoints["defaults"]["total_timesteps"] = 64
    run = tmp_path / "run"
    assert main([write(tmp_path, no_checkpoints), "-o", str(run)]) == 0
    saved = (run / "model.zip").read_bytes()
    capfd.readouterr()
    assert main([write(tmp_path, no_checkpoints), "-o", str(run)]) == 2
    assert "already holds a run (model.zip)" in capfd.readouterr().err
    assert (run / "model.zip").read_bytes() == saved
    # a start cut short before anything was saved (config.yaml alone) can start again
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "config.yaml").write_text("seed: 0\n")
    assert main([write(tmp_path, no_checkpoints), "-o", str(cut)]) == 0


def test_train_checkpoint_and_resume(tmp_path):
    run = tmp_path / "run"
    assert main([write(tmp_path, TINY), "-o", str(run)]) == 0
    assert (run / "model.zip").is_file()
    assert load_config(run / "config.yaml") == load_config(tmp_path / "cfg.yaml")
    # one env, a checkpoint every 64 steps: at 64 and 128
    assert sorted(p.name for p in (run / "checkpoints").iterdir()) == [
        "model_128_steps.zip",
        "model_64_steps.zip",
    ]
    assert newest_checkpoint(run) == run / "checkpoints" / "model_128_steps.zip"
    assert [p.name for p in (run / "tb").iterdir()] == ["ppo_1"]
    longer = {**TINY, "defaults": {**TINY["defaults"], "total_timesteps": 256}}
    assert main([write(tmp_path, longer), "-o", str(run), "--resume"]) == 0
    from sb3_contrib import MaskablePPO

    assert MaskablePPO.load(run / "model.zip").num_timesteps == 256  # two more rollouts


@pytest.mark.parametrize(
    ("doc", "words"),
    [
        ({"defaults": {"total_timestep": 5}}, "did you mean 'total_timesteps'"),
        ({"enviroment": {}}, "unknown key 'enviroment'"),
        ({"env": {"n_agent": 2}}, "did you mean 'n_agents'"),
        ({"defaults": {"vec_env": "threads"}}, "dummy or subproc"),
        ({"env": [1]}, "'env' must be a mapping"),
        ({"ppo": 3}, "'ppo' must be a mapping"),
        ({"defaults": [1, 2]}, "'defaults' must be a mapping"),
        ({"description": [1]}, "description must be text"),
        ({"defaults": {"seed": "x"}}, "defaults: seed must be an integer 0..899999"),
        ({"defaults": {"seed": -1}}, "defaults: seed must be an integer 0..899999"),
        ({"defaults": {"total_timesteps": 2e5}}, "total_timesteps must be a positive integer"),
        ({"defaults": {"device": "gpu"}}, "device must be cpu"),
        ({"defaults": {"progress_bar": "yes2"}}, "progress_bar must be true or false"),
        ({"env": {"n_agents": 0}}, "cfg.yaml: env: n_agents"),
        (
            {"ppo": {"learning_rat": 1}},
            "ppo: unknown key 'learning_rat'; did you mean 'learning_rate'",
        ),
        ({"ppo": {"seed": 3}}, "ppo: unknown key 'seed'"),
        ({"ppo": {"learning_rate": "fast"}}, "ppo: learning_rate must be a number > 0"),
        ({"ppo": {"learning_rate": {"linear": [0, 1e-4]}}}, "{linear: [START, END]}"),
        ({"ppo": {"learning_rate": {"linear": [1e-3]}}}, "learning_rate must be a number > 0"),
        ({"ppo": {"learning_rate": {"lin": [1e-3, 0]}}}, "learning_rate must be a number > 0"),
        ({"ppo": {"n_steps": 0}}, "ppo: n_steps must be a positive integer"),
        ({"ppo": {"gamma": 1.5}}, "ppo: gamma must be a number in (0, 1]"),
        ({"ppo": {"target_kl": -1}}, "ppo: target_kl must be a number > 0 or null"),
        ({"ppo": {"normalize_advantage": 1}}, "normalize_advantage must be true or false"),
        ({"ppo": {"policy": "MlpPolicy"}}, "cfg.yaml: ppo: You must use `MultiInputPolicy`"),
        ({"ppo": {"policy_kwargs": [64]}}, "policy_kwargs must be a mapping"),
        ({"ppo": {"policy_kwargs": {"net_arch": "big"}}}, "net_arch must be a list of layer sizes"),
        ({"ppo": {"policy_kwargs": {"net_arch": {"pi": [8], "q": [8]}}}}, "net_arch must be"),
        ({"ppo": {"policy_kwargs": {"activation_fn": "nn.Tanh"}}}, "activation_fn must be one of"),
        (
            {"ppo": {"policy_kwargs": {"net_arch": [8], "foo": 1}}},
            "unexpected keyword argument 'foo'",
        ),
    ],
)
def test_bad_config_one_line_exit_2(tmp_path, capfd, doc, words):
    run = tmp_path / "run"
    assert main([write(tmp_path, doc), "-o", str(run)]) == 2
    err = capfd.readouterr().err
    assert len(err.strip().splitlines()) == 1 and words in err, err
    assert "Traceback" not in err
    assert not run.exists()  # nothing written for a config that cannot train


def test_activation_by_name_and_net_arch_dict(tmp_path):
    import torch.nn

    from agents.training.config import policy_arguments

    doc = {"ppo": {"policy_kwargs": {"net_arch": {"pi": [8], "vf": [8]}, "activation_fn": "tanh"}}}
    args = policy_arguments(load_config(write(tmp_path, doc))["ppo"])
    assert args["policy_kwargs"]["activation_fn"] is torch.nn.Tanh
    assert "policy" not in args and args["policy_kwargs"]["net_arch"] == {"pi": [8], "vf": [8]}


def test_a_linear_learning_rate_decays_over_the_run(tmp_path):
    """``learning_rate: {linear: [START, END]}``: SB3 sets the rate before each update from
    the steps done, so after the last of two rollouts it is END."""
    from sb3_contrib import MaskablePPO

    doc = {**TINY, "ppo": {**TINY["ppo"], "learning_rate": {"linear": [1.0e-3, 1.0e-4]}}}
    run = tmp_path / "run"
    assert main([write(tmp_path, doc), "-o", str(run)]) == 0
    model = MaskablePPO.load(run / "model.zip")
    assert model.policy.optimizer.param_groups[0]["lr"] == pytest.approx(1.0e-4)
    assert model.lr_schedule(1.0) == pytest.approx(1.0e-3)
    assert model.lr_schedule(0.5) == pytest.approx(5.5e-4)


def test_configs_in_the_repo_load():
    from pathlib import Path

    folder = Path(__file__).resolve().parents[2] / "configs" / "train"
    names = {"default.yaml", "office_2agents.yaml", "generalist.yaml"}  # and the models'
    assert names | {f"{m}.yaml" for m in ("office", "cumberland", "example", "grid")} <= {
        p.name for p in folder.glob("*.yaml")
    }
    for path in sorted(folder.glob("*.yaml")):
        doc = yaml.safe_load(path.read_text())
        cfg = load_config(path)
        assert cfg["env"] == doc["env"] and cfg["description"] == doc["description"]
        assert cfg["defaults"] == {**cfg["defaults"], **doc["defaults"]}
        assert cfg["ppo"] == {**cfg["ppo"], **doc["ppo"]}


def with_defaults(doc: dict, **defaults) -> dict:
    return {**doc, "defaults": {**doc["defaults"], **defaults}}


# two envs, checkpoints mid-rollout (100 and 200 steps), the model at 256
BASE = with_defaults(TINY, total_timesteps=256, n_envs=2, checkpoint_every=100)


def test_resume_continues_from_the_newest_of_model_and_checkpoints(tmp_path, capfd):
    """Checkpoints are taken mid-rollout (here at 100 and 200 steps), model.zip at the end
    (256): --resume takes model.zip, never replaces it with an older model, and a run
    without any checkpoint can be extended too."""
    from agents.training.train import resume_point, saved_steps

    run = tmp_path / "run"
    assert main([write(tmp_path, BASE), "-o", str(run)]) == 0
    assert saved_steps(run / "model.zip") == 256 and resume_point(run) == run / "model.zip"
    finished = (run / "model.zip").read_bytes()
    assert main([write(tmp_path, BASE), "-o", str(run), "--resume"]) == 0
    assert (run / "model.zip").read_bytes() == finished
    assert (
        main(
            [write(tmp_path, with_defaults(BASE, total_timesteps=512)), "-o", str(run), "--resume"]
        )
        == 0
    )
    assert saved_steps(run / "model.zip") == 512  # two rollouts of 2 x 64 steps
    lone = tmp_path / "lone"
    quiet = with_defaults(BASE, checkpoint_every=100_000)
    assert main([write(tmp_path, quiet), "-o", str(lone)]) == 0
    assert not any((lone / "checkpoints").glob("*.zip"))
    assert (
        main(
            [
                write(tmp_path, with_defaults(quiet, total_timesteps=384)),
                "-o",
                str(lone),
                "--resume",
            ]
        )
        == 0
    )
    assert saved_steps(lone / "model.zip") == 384


def test_resume_refuses_a_changed_config(tmp_path, capfd):
    run = tmp_path / "run"
    assert main([write(tmp_path, BASE), "-o", str(run)]) == 0
    capfd.readouterr()
    changed = {
        **BASE,
        "ppo": {**BASE["ppo"], "gamma": 0.5},
        "env": {**BASE["env"], "map": "office"},
    }
    assert main([write(tmp_path, changed), "-o", str(run), "--resume"]) == 2
    err = capfd.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "env.map ('lab' in the run, 'office' now)" in err and "ppo.gamma" in err
    assert (
        yaml.safe_load((run / "config.yaml").read_text())["ppo"]["gamma"] == PPO_DEFAULTS["gamma"]
    )  # unchanged


def test_numbers_in_e_notation_and_a_batch_of_one(tmp_path, capfd):
    path = tmp_path / "cfg.yaml"
    path.write_text("ppo:\n  learning_rate: 1e-3\n  ent_coef: 5e-3\n")
    cfg = load_config(path)
    assert cfg["ppo"]["learning_rate"] == 0.001 and cfg["ppo"]["ent_coef"] == 0.005
    path.write_text("ppo:\n  batch_size: 1\n")
    assert main([str(path), "-o", str(tmp_path / "run")]) == 2
    assert "batch_size must be >= 2" in capfd.readouterr().err
    assert not (tmp_path / "run").exists()


def test_ctrl_c_saves_a_checkpoint_to_resume_from(tmp_path, capfd, monkeypatch):
    from sb3_contrib import MaskablePPO

    def interrupted(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(MaskablePPO, "learn", interrupted)
    run = tmp_path / "run"
    assert main([write(tmp_path, BASE), "-o", str(run)]) == 130
    err = capfd.readouterr().err
    kept = run / "checkpoints" / "model_0_steps.zip"
    assert err == f"topo-train: interrupted at 0 steps; saved {kept} (continue with --resume)\n"
    assert newest_checkpoint(run) == kept
    monkeypatch.undo()
    assert main([write(tmp_path, BASE), "-o", str(run), "--resume"]) == 0
