"""topo-train --sweep: the sweep file is checked (one line naming the file and key, nothing
written); a tiny Ray Tune sweep whose trial is lost mid-training resumes from Tune's
state and finishes, the lost trial continuing its own run folder, and writes its
results."""

from __future__ import annotations

import csv
import logging
import re
import sys
from pathlib import Path

import pytest
import yaml

from agents.training.cli import main
from agents.training.config import load_config
from agents.training.sweep import SweepIncomplete, check_space, load_sweep, run_sweep
from agents.training.train import saved_steps

ray = pytest.importorskip("ray", reason="ray is not installed (pip install 'topopatrol[ray]')")
from ray import tune  # noqa: E402 - needs ray

ROOT = Path(__file__).resolve().parents[2]
#: a line a Ray worker of an earlier test prints while it shuts down ("(trial pid=N) ...",
#: maybe coloured): not the CLI's, which shares the captured stderr with it
RAY_WORKER_LINE = re.compile(r"^(\x1b\[[0-9;]*m)?\((\w+ )?pid=\d+")


def cli_lines(err: str) -> list[str]:
    """The lines of ``err`` that the CLI printed."""
    return [line for line in err.strip().splitlines() if not RAY_WORKER_LINE.match(line)]


TINY = {
    "defaults": {
        "seed": 0,
        "total_timesteps": 512,
        "n_envs": 1,
        "checkpoint_every": 64,
        "progress_bar": False,
        "eval_every": 512,
        "eval_episodes": 1,
        "baselines": [],
    },
    "env": {"map": "lab", "n_agents": 2, "horizon": 60},
    "ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 1, "policy_kwargs": {"net_arch": [16]}},
}
SWEEP = {
    "metric": "agi",
    "mode": "min",
    "seed": 0,
    "max_concurrent_trials": 2,
    "space": {"ppo.learning_rate": {"grid": [1.0e-3, 3.0e-4]}},
}


def write(path: Path, doc: dict) -> str:
    path.write_text(yaml.safe_dump(doc))
    return str(path)


@pytest.fixture(scope="module")
def local_ray():
    """A local Ray of two CPUs for this module's tests, shut down after them."""
    ray.init(address="local", num_cpus=2, include_dashboard=False, logging_level=logging.WARNING)
    yield
    ray.shutdown()


class KillAtCheckpoint(tune.Callback):
    """Kills a trial's Ray actor (a worker lost mid-training) once the trial has saved
    its first SB3 checkpoint. Tune keeps its callbacks in the sweep's state and runs
    them again on resume: the file ``fired`` (naming the checkpoint seen) makes it fire
    once."""

    def __init__(self, runs: Path, fired: Path):
        self.runs, self.fired = runs, fired

    def on_step_begin(self, iteration, trials, **info):
        if self.fired.exists():
            return
        for t in trials:
            checkpoint = self.runs / t.trial_id / "checkpoints" / "model_64_steps.zip"
            actor = t.temporary_state.ray_actor
            if checkpoint.is_file() and actor is not None:
                self.fired.write_text(str(checkpoint))
                ray.kill(actor, no_restart=True)
                return


def rows(out: Path) -> list[dict]:
    with (out / "results.csv").open(newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_a_sweep_with_a_lost_trial_resumes_and_finishes(local_ray, tmp_path, capfd):
    config, sweep = write(tmp_path / "tiny.yaml", TINY), write(tmp_path / "s.yaml", SWEEP)
    out = tmp_path / "sweep"
    fired = tmp_path / "fired"
    kill = KillAtCheckpoint(out / "runs", fired)
    with pytest.raises(SweepIncomplete, match="1 of 2 trials failed") as info:
        run_sweep(load_config(config), config, sweep, out, callbacks=[kill], verbose=0)
    assert not info.value.interrupted
    checkpoint = Path(fired.read_text())
    lost = checkpoint.parents[1]
    assert not (lost / "model.zip").exists()  # killed mid-training
    kept = checkpoint.stat()
    first = {r["trial"]: r for r in rows(out)}
    assert first[lost.name]["status"] == "ERROR" and first[lost.name]["error"]
    (other,) = set(first) - {lost.name}
    assert first[other]["status"] == "TERMINATED"
    # Tune's own state is resumed: the finished trial is kept, the lost one runs again
    # and goes on from its newest checkpoint (the checkpoint seen is not written again)
    assert main([config, "--sweep", sweep, "-o", str(out), "--resume"]) == 0
    assert "sweep finished" in capfd.readouterr().out
    done = {r["trial"]: r for r in rows(out)}
    assert [r["status"] for r in done.values()] == ["TERMINATED", "TERMINATED"]
    assert done[other] == first[other]
    assert sorted(float(r["ppo.learning_rate"]) for r in done.values()) == [3.0e-4, 1.0e-3]
    for r in done.values():
        assert float(r["agi"]) > 0 and r["error"] == ""
        run = out / r["run"]
        assert saved_steps(run / "model.zip") == TINY["defaults"]["total_timesteps"]
        assert load_config(run / "config.yaml")["ppo"]["learning_rate"] == float(
            r["ppo.learning_rate"]
        )
    again = checkpoint.stat()
    assert (again.st_ino, again.st_mtime_ns) == (kept.st_ino, kept.st_mtime_ns)
    # a sweep's folder is not started again without --resume
    assert main([config, "--sweep", sweep, "-o", str(out)]) == 2
    assert "already holds a sweep" in capfd.readouterr().err


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"metric": "agj"}, "metric: unknown key 'agj'; did you mean 'agi'?"),
        ({"mode": "lowest"}, "mode must be min or max"),
        ({"num_samples": 0}, "num_samples must be an integer >= 1"),
        ({"seed": "x"}, "seed must be an integer >= 0"),
        ({"space": {}}, "space must be a mapping of config keys"),
        ({"space": {"learning_rate": {"grid": [1]}}}, "space: learning_rate: a key is BLOCK.KEY"),
        ({"space": {"ppo.learning_rate": [1e-3]}}, "give one of grid, choice, uniform"),
        ({"space": {"ppo.learning_rate": {"gird": [1]}}}, "did you mean 'grid'?"),
        ({"space": {"ppo.learning_rate": {"uniform": [2, 1]}}}, "low < high"),
        ({"space": {"ppo.learning_rate": {"loguniform": [0, 1]}}}, "loguniform needs low > 0"),
        ({"space": {"ppo.n_steps": {"randint": [8, 8]}}}, "randint must be [low, high]"),
        ({"space": {"ppo.learning_rate": {"grid": [1e-3, -1]}}}, "-1 does not make a config"),
        ({"space": {"ppo.learnin_rate": {"grid": [1e-3]}}}, "did you mean 'learning_rate'?"),
        ({"space": {"env.n_agents": {"choice": [2, 500]}}}, "space: env.n_agents: 500"),
        ({"space": {"defaults.progress_bar": {"grid": [True]}}}, "the sweep sets"),
        ({"evaluate": 1}, "unknown key 'evaluate'"),
    ],
)
def test_a_bad_sweep_is_one_line_naming_file_and_key(tmp_path, capfd, change, words):
    config = write(tmp_path / "tiny.yaml", TINY)
    sweep = write(tmp_path / "s.yaml", {**SWEEP, **change})
    out = tmp_path / "sweep"
    assert main([config, "--sweep", sweep, "-o", str(out)]) == 2
    err = cli_lines(capfd.readouterr().err)
    assert len(err) == 1
    assert err[0].startswith(f"topo-train: error: {sweep}")
    assert words in err[0]
    assert not out.exists()


def test_resume_needs_a_sweep_and_address_needs_sweep(tmp_path, capfd):
    config, sweep = write(tmp_path / "tiny.yaml", TINY), write(tmp_path / "s.yaml", SWEEP)
    assert main([config, "--sweep", sweep, "-o", str(tmp_path / "none"), "--resume"]) == 2
    assert "no sweep to resume" in capfd.readouterr().err
    assert main([config, "--address", "auto", "-o", str(tmp_path / "run")]) == 2
    assert "--address is for --sweep" in capfd.readouterr().err


def test_resume_refuses_another_sweep_or_config(tmp_path, capfd):
    config, sweep = write(tmp_path / "tiny.yaml", TINY), write(tmp_path / "s.yaml", SWEEP)
    out = tmp_path / "sweep"
    out.mkdir()
    (out / "sweep.yaml").write_text(yaml.safe_dump(load_sweep(sweep)))
    (out / "config.yaml").write_text(yaml.safe_dump(load_config(config)))
    other = write(tmp_path / "other.yaml", {**SWEEP, "seed": 1})
    assert main([config, "--sweep", other, "-o", str(out), "--resume"]) == 2
    err = capfd.readouterr().err
    assert f"the sweep differs from {out / 'sweep.yaml'} in seed" in err
    args = [config, "--sweep", sweep, "-o", str(out), "--resume", "--set", "ppo.gamma=0.5"]
    assert main(args) == 2
    assert f"the config differs from {out / 'config.yaml'} in ppo.gamma" in capfd.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["config.yaml", "sweep.yaml"]


def test_a_missing_ray_is_one_line(tmp_path, capfd, monkeypatch):
    config, sweep = write(tmp_path / "tiny.yaml", TINY), write(tmp_path / "s.yaml", SWEEP)
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now raises ImportError
    assert main([config, "--sweep", sweep, "-o", str(tmp_path / "x")]) == 2
    err = cli_lines(capfd.readouterr().err)
    assert err == ["topo-train: error: topo-train --sweep needs Ray: pip install 'topopatrol[ray]'"]
    assert not (tmp_path / "x").exists()


#: each sweep in configs/sweeps and the training config it searches over
REPO_SWEEPS = {"office_lr.yaml": "office_2agents.yaml"}


def test_the_sweeps_in_the_repo_load():
    found = sorted(p.name for p in (ROOT / "configs" / "sweeps").glob("*.yaml"))
    assert found == sorted(REPO_SWEEPS)
    for name, config in REPO_SWEEPS.items():
        path, base = ROOT / "configs" / "sweeps" / name, ROOT / "configs" / "train" / config
        check_space(load_sweep(path), path, load_config(base), str(base))
