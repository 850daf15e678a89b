"""topo-train under damage: atomic saves, --resume past damaged zips, stale temporaries,
PPO settings checked before anything is written, Ctrl-C mid-rollout, bad horizons."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest
import yaml

# 64-step rollouts on one env, a checkpoint every 64 steps (after each rollout's steps)
from test_train import TINY  # the one tiny config of the training tests

from agents.training.cli import main
from agents.training.train import saved_steps


def write(tmp_path, doc, name="cfg.yaml") -> str:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc))
    return str(path)


def with_defaults(doc: dict, **defaults) -> dict:
    return {**doc, "defaults": {**doc["defaults"], **defaults}}


def with_ppo(doc: dict, **ppo) -> dict:
    return {**doc, "ppo": {**doc["ppo"], **ppo}}


def dead_pid() -> int:
    """The PID of a process that has ended (and been reaped)."""
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def files(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir()) if folder.is_dir() else []


# --- 1a: saves are atomic --------------------------------------------------------------


def test_a_failing_checkpoint_save_leaves_no_partial_zip(tmp_path, capfd, monkeypatch):
    """The first checkpoint's write fails half way (the zip's "data" entry is written,
    the weights are not): no file under the checkpoint's name, no temporary left."""
    import torch

    def full_disk(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(torch, "save", full_disk)
    run = tmp_path / "run"
    assert main([write(tmp_path, TINY), "-o", str(run)]) == 2
    err = capfd.readouterr().err
    assert err == (
        f"topo-train: error: {run / 'checkpoints' / 'model_64_steps.zip'}: cannot write "
        "(No space left on device)\n"
    )
    assert files(run / "checkpoints") == []
    assert files(run) == ["checkpoints", "config.yaml", "tb"]


KILLED_MID_SAVE = """
import os, signal, sys
import torch
real_save = torch.save
def save(obj, f, *args, **kwargs):
    real_save(obj, f, *args, **kwargs)
    os.kill(os.getpid(), signal.SIGKILL)  # kill -9 after the first entry of the first save
torch.save = save
from agents.training.cli import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.slow
def test_kill_9_during_the_first_checkpoint_then_resume(tmp_path, capfd):
    """kill -9 in the middle of saving the first checkpoint (it is serialised in memory
    before anything is written) leaves no partial zip under the checkpoint's name and no
    temporary; --resume then trains the run from scratch to its total."""
    run = tmp_path / "run"
    cfg = write(tmp_path, with_defaults(TINY, checkpoint_every=64))
    killed = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(KILLED_MID_SAVE), cfg, "-o", str(run)],
        cwd=Path(__file__).resolve().parents[2],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert killed.returncode == -9, killed.stderr
    assert files(run / "checkpoints") == []
    assert files(run) == ["checkpoints", "config.yaml", "tb"]
    capfd.readouterr()
    assert main([cfg, "-o", str(run), "--resume"]) == 0
    err = capfd.readouterr().err
    assert err == (
        f"topo-train: warning: --resume: nothing to resume in {run} yet (no model.zip, no "
        "checkpoint): starting from 0 steps\n"
    )
    assert files(run / "checkpoints") == ["model_128_steps.zip", "model_64_steps.zip"]
    assert saved_steps(run / "model.zip") == 128


# --- 1b: --resume skips damaged zips ----------------------------------------------------


def no_data_zip(path: Path) -> None:
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("policy.pth", b"weights")


def test_resume_skips_damaged_zips_and_uses_the_next_best(tmp_path, capfd):
    run = tmp_path / "run"
    assert main([write(tmp_path, TINY), "-o", str(run)]) == 0
    ckpts = run / "checkpoints"
    assert files(ckpts) == ["model_128_steps.zip", "model_64_steps.zip"]
    good = (ckpts / "model_64_steps.zip").read_bytes()
    (run / "model.zip").write_bytes(b"")  # 0 bytes
    whole = (ckpts / "model_128_steps.zip").read_bytes()
    (ckpts / "model_128_steps.zip").write_bytes(whole[:100])  # cut short
    no_data_zip(ckpts / "model_192_steps.zip")  # a zip, but no "data" entry
    capfd.readouterr()
    longer = write(tmp_path, with_defaults(TINY, total_timesteps=192))
    assert main([longer, "-o", str(run), "--resume"]) == 0
    err = capfd.readouterr().err.splitlines()
    assert err == [
        f"topo-train: warning: --resume: skipped {ckpts / 'model_192_steps.zip'}: "
        "not a readable SB3 model (no 'data' entry)",
        f"topo-train: warning: --resume: skipped {ckpts / 'model_128_steps.zip'}: "
        "not a readable SB3 model (File is not a zip file)",
        f"topo-train: warning: --resume: skipped {run / 'model.zip'}: "
        "not a readable SB3 model (empty file)",
    ]
    assert saved_steps(run / "model.zip") == 192  # 64 from the checkpoint + two rollouts
    assert (ckpts / "model_64_steps.zip").read_bytes() == good  # nothing good lost


def test_resume_with_only_damaged_zips_starts_again(tmp_path, capfd):
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    (run / "model.zip").write_bytes(b"PK\x03\x04 cut short")
    (run / "checkpoints" / "model_64_steps.zip").write_bytes(b"")
    cfg = write(tmp_path, TINY)
    # without --resume a folder holding model files (damaged or not) is not overwritten
    assert main([cfg, "-o", str(run)]) == 2
    assert capfd.readouterr().err == (
        f"topo-train: error: {run} already holds a run (model.zip); "
        "pass --resume or another -o folder\n"
    )
    assert main([cfg, "-o", str(run), "--resume"]) == 0
    err = capfd.readouterr().err.splitlines()
    assert err == [
        f"topo-train: warning: --resume: skipped {run / 'checkpoints' / 'model_64_steps.zip'}: "
        "not a readable SB3 model (empty file)",
        f"topo-train: warning: --resume: skipped {run / 'model.zip'}: "
        "not a readable SB3 model (File is not a zip file)",
        f"topo-train: warning: --resume: nothing usable to resume in {run}: starting from 0 steps",
    ]
    assert saved_steps(run / "model.zip") == 128
    assert saved_steps(run / "checkpoints" / "model_64_steps.zip") == 64  # replaced


def test_saved_steps_names_what_is_wrong_with_a_model_file(tmp_path):
    run = tmp_path / "run"
    assert main([write(tmp_path, with_defaults(TINY, total_timesteps=64)), "-o", str(run)]) == 0
    whole = (run / "model.zip").read_bytes()
    assert saved_steps(run / "model.zip") == 64
    with zipfile.ZipFile(run / "model.zip") as z:
        info = z.getinfo("policy.pth")
    # the entry's bytes start after its local header (30 bytes, the name, the extra field)
    extra = int.from_bytes(whole[info.header_offset + 28 : info.header_offset + 30], "little")
    start = info.header_offset + 30 + len(info.filename) + extra
    flipped = bytearray(whole)
    flipped[start + info.compress_size // 2] ^= 0xFF
    cases = {
        "empty.zip": (b"", "empty file"),
        "cut.zip": (whole[:100], "File is not a zip file"),
        "flipped.zip": (bytes(flipped), "entry 'policy.pth' is damaged"),
    }
    for name, (data, reason) in cases.items():
        (tmp_path / name).write_bytes(data)
        with pytest.raises(ValueError) as exc:
            saved_steps(tmp_path / name)
        assert str(exc.value) == reason
    no_data_zip(tmp_path / "no_data.zip")
    with pytest.raises(ValueError, match="^no 'data' entry$"):
        saved_steps(tmp_path / "no_data.zip")


# --- 1c: stale temporaries --------------------------------------------------------------


def test_stale_temporaries_of_dead_runs_are_removed(tmp_path):
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    dead, alive = dead_pid(), os.getppid()
    stale = [
        run / f".model.zip.{dead}.k3x_9a0q.tmp",
        run / f".config.yaml.{dead}.00000000.tmp",
        run / "checkpoints" / f".model_64_steps.zip.{dead}.abcdefgh.tmp",  # never written
    ]
    kept = [
        run / f".model.zip.{alive}.k3x_9a0q.tmp",  # another live process may be writing it
        run / ".model.zip.tmp",  # not named as topo-train names its temporaries
        run / f".notes.txt.{dead}.abcdefgh.tmp",  # not a file topo-train writes
        run / "checkpoints" / f".model_64_steps.zip.{dead}.abcdefgh.tmp.bak",
    ]
    for p in stale + kept:
        p.write_bytes(b"partial")
    assert main([write(tmp_path, TINY), "-o", str(run)]) == 0
    assert [p.exists() for p in stale] == [False, False, False]
    assert [p.exists() for p in kept] == [True, True, True, True]
    assert files(run / "checkpoints") == [
        f".model_64_steps.zip.{dead}.abcdefgh.tmp.bak",
        "model_128_steps.zip",
        "model_64_steps.zip",
    ]


# --- 2: PPO settings checked up front ---------------------------------------------------


@pytest.mark.parametrize(
    ("doc", "words"),
    [
        (
            with_ppo(TINY, stats_window_size=-1),
            "cfg.yaml: ppo: stats_window_size must be a positive integer, got -1",
        ),
        (
            with_ppo(TINY, stats_window_size=0),
            "cfg.yaml: ppo: stats_window_size must be a positive integer, got 0",
        ),
        (
            with_ppo(TINY, stats_window_size=2.5),
            "cfg.yaml: ppo: stats_window_size must be a positive integer, got 2.5",
        ),
        (
            with_ppo(TINY, n_steps=1, batch_size=2),
            "cfg.yaml: ppo: n_steps * defaults.n_envs (the rollout, 1 * 1 = 1) must be >= 2 "
            "with normalize_advantage",
        ),
        (
            with_ppo(TINY, batch_size=128),
            "cfg.yaml: ppo: batch_size must be at most n_steps * defaults.n_envs "
            "(the rollout, 64 * 1 = 64), got 128",
        ),
        (
            with_ppo(TINY, n_steps=65),
            "cfg.yaml: ppo: batch_size 64 leaves a last minibatch of one step of each "
            "rollout of n_steps * defaults.n_envs = 65 * 1 = 65",
        ),
        (
            with_ppo(TINY, max_grad_norm=0),
            "cfg.yaml: ppo: max_grad_norm must be a number > 0, got 0",
        ),
        (
            with_ppo(TINY, gae_lambda=-0.1),
            "cfg.yaml: ppo: gae_lambda must be a number in [0, 1], got -0.1",
        ),
        (with_ppo(TINY, gamma=0), "cfg.yaml: ppo: gamma must be a number in (0, 1], got 0"),
        (with_ppo(TINY, n_epochs=0), "cfg.yaml: ppo: n_epochs must be a positive integer, got 0"),
        (
            with_ppo(TINY, learning_rate=0),
            "cfg.yaml: ppo: learning_rate must be a number > 0, or {linear: [START, END]} (from START "
            "at the first step to END at the last, START > 0 and END >= 0), got 0",
        ),
        (with_ppo(TINY, clip_range=0), "cfg.yaml: ppo: clip_range must be a number > 0, got 0"),
        (with_ppo(TINY, ent_coef=-1), "cfg.yaml: ppo: ent_coef must be a number >= 0, got -1"),
        (with_ppo(TINY, vf_coef=-1), "cfg.yaml: ppo: vf_coef must be a number >= 0, got -1"),
        (
            with_ppo(TINY, rollout_buffer_class="RolloutBuffer"),
            "cfg.yaml: ppo: rollout_buffer_class must be null (topo-train picks the "
            "masked rollout buffer), got 'RolloutBuffer'",
        ),
        (
            with_ppo(TINY, rollout_buffer_kwargs=[1]),
            "cfg.yaml: ppo: rollout_buffer_kwargs must be a mapping or null, got [1]",
        ),
        (
            with_defaults(with_ppo(TINY, n_steps=43), n_envs=3),
            "cfg.yaml: ppo: batch_size 64 leaves a last minibatch of one step of each "
            "rollout of n_steps * defaults.n_envs = 43 * 3 = 129",
        ),
    ],
)
def test_bad_ppo_settings_fail_before_the_run_folder(tmp_path, capfd, doc, words):
    run = tmp_path / "run"
    assert main([write(tmp_path, doc), "-o", str(run)]) == 2
    err = capfd.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("topo-train: error: "), err
    assert words in err, err
    assert not run.exists()


def test_settings_at_the_edge_are_accepted(tmp_path):
    from agents.training.config import load_config

    ok = with_defaults(
        with_ppo(
            TINY,
            n_steps=1,
            batch_size=1,
            normalize_advantage=False,
            gae_lambda=0,
            stats_window_size=1,
            rollout_buffer_class=None,
            rollout_buffer_kwargs={},
        ),
        n_envs=1,
    )
    ppo = load_config(write(tmp_path, ok))["ppo"]
    assert (ppo["n_steps"], ppo["batch_size"], ppo["gae_lambda"]) == (1, 1, 0)
    # 64 * 2 = 128 steps in 3 minibatches of 50, 50 and 28: none of one step
    two = with_defaults(with_ppo(TINY, batch_size=50), n_envs=2)
    assert load_config(write(tmp_path, two))["ppo"]["batch_size"] == 50


# --- 3: Ctrl-C mid-rollout --------------------------------------------------------------


def test_ctrl_c_mid_rollout_says_which_steps_are_not_trained_on(tmp_path, capfd, monkeypatch):
    """Ctrl-C at the 100th step: the first rollout (64 steps) was trained on, the 35 steps
    collected since are in the checkpoint's count but not trained on."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    real_step_wait, calls = DummyVecEnv.step_wait, []

    def step_wait(self):
        calls.append(1)
        if len(calls) == 100:
            raise KeyboardInterrupt
        return real_step_wait(self)

    monkeypatch.setattr(DummyVecEnv, "step_wait", step_wait)
    run = tmp_path / "run"
    cfg = write(tmp_path, with_defaults(TINY, checkpoint_every=1000))
    assert main([cfg, "-o", str(run)]) == 130
    kept = run / "checkpoints" / "model_99_steps.zip"
    assert capfd.readouterr().err == (
        f"topo-train: interrupted at 99 steps (the last 35, collected since the last PPO "
        f"update, are counted but not trained on); saved {kept} (continue with --resume)\n"
    )
    assert saved_steps(kept) == 99


def test_ctrl_c_outside_training_is_one_line_and_130(tmp_path, capfd, monkeypatch):
    import gymnasium

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(gymnasium, "make", interrupted)
    run = tmp_path / "run"
    assert main([write(tmp_path, TINY), "-o", str(run)]) == 130
    assert capfd.readouterr().err == "topo-train: interrupted\n"
    assert not run.exists()


# --- 4: horizons the env refuses --------------------------------------------------------


@pytest.mark.parametrize(
    ("horizon", "words"),
    [
        (1e-12, "an episode must last at least one step"),
        (1e300, "at most 1e+10 per episode"),
    ],
)
def test_a_horizon_of_no_tick_or_too_many_ticks_exits_2(tmp_path, capfd, horizon, words):
    run = tmp_path / "run"
    doc = {**TINY, "env": {**TINY["env"], "horizon": horizon}}
    assert main([write(tmp_path, doc), "-o", str(run)]) == 2
    err = capfd.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("topo-train: error: "), err
    assert f"cfg.yaml: env: horizon={horizon:g} s" in err and words in err, err
    assert not run.exists()


@pytest.mark.parametrize("env_block, kept", [({}, False), ({"keep_log": True}, True)])
def test_training_envs_keep_no_visit_log_unless_asked(env_block, kept):
    """Training reads no visit log: its envs keep O(V) state (the memory of a long
    episode stays flat); the config's env block may still ask for the log."""
    from agents.training.train import _make_env

    env = _make_env({"map": "office", "n_agents": 2, "horizon": 60, **env_block}, seed=3)()
    assert env.unwrapped.keep_log is kept
    env.step(int(env.unwrapped.action_masks().argmax()))
    assert (len(env.unwrapped.sim.log) > 0) is kept
