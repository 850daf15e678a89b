"""topo-train: a tiny budget trains, checkpoints, saves, resumes; bad configs exit 2."""

from __future__ import annotations

import pytest
import yaml

from agents.train import load_config, main, newest_checkpoint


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
    },
    "env": {"map": "lab", "n_agents": 2, "horizon": 60},
    "ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 1, "policy_kwargs": {"net_arch": [16]}},
}


def test_train_checkpoint_and_resume(tmp_path):
    run = tmp_path / "run"
    assert main([write(tmp_path, TINY), "-o", str(run)]) == 0
    assert (run / "model.zip").is_file() and (run / "config.yaml").is_file()
    assert newest_checkpoint(run) is not None
    assert any((run / "tb").iterdir())
    longer = {**TINY, "defaults": {**TINY["defaults"], "total_timesteps": 256}}
    assert main([write(tmp_path, longer), "-o", str(run), "--resume"]) == 0
    from sb3_contrib import MaskablePPO

    assert MaskablePPO.load(run / "model.zip").num_timesteps >= 256


@pytest.mark.parametrize(
    ("doc", "words"),
    [
        ({"defaults": {"total_timestep": 5}}, "did you mean 'total_timesteps'"),
        ({"enviroment": {}}, "unknown key 'enviroment'"),
        ({"env": {"n_agent": 2}}, "did you mean 'n_agents'"),
        ({"defaults": {"vec_env": "threads"}}, "dummy or subproc"),
    ],
)
def test_bad_config_one_line_exit_2(tmp_path, capfd, doc, words):
    assert main([write(tmp_path, doc), "-o", str(tmp_path / "run")]) == 2
    err = capfd.readouterr().err
    assert len(err.strip().splitlines()) == 1 and words in err


def test_configs_in_the_repo_load():
    from pathlib import Path

    for path in (Path(__file__).resolve().parents[1] / "configs" / "train").glob("*.yaml"):
        cfg = load_config(path)
        assert cfg["env"]["map"] and cfg["defaults"]["total_timesteps"] > 0
