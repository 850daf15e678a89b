"""``topo-train CONFIG.yaml [-o RUN_DIR] [--resume]``: MaskablePPO on TopoPatrol-v0.

The config is plain YAML (never evaluated): a ``defaults`` block (seed,
total_timesteps, n_envs, vec_env, checkpoint_every, device, progress_bar), an
``env`` block (keyword arguments of TopoPatrol-v0) and a ``ppo`` block (keyword
arguments of sb3-contrib's MaskablePPO; ``policy_kwargs.net_arch`` as a list or
a dict, ``activation_fn`` by name); see :mod:`agents.train_config`.
A run folder holds ``config.yaml`` (the resolved config), ``checkpoints/``,
``tb/`` (TensorBoard logs) and ``model.zip``; ``--resume`` continues from
model.zip or the newest checkpoint, whichever holds more steps, up to
``total_timesteps``, with the run's config (only ``RESUMABLE_CHANGES`` may
differ). Ctrl-C saves the model so far as a checkpoint.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import zipfile
from pathlib import Path

import yaml

from extraction.atomic import atomic_write_text
from extraction.yamlio import read_mapping

from .train_config import load_config, policy_arguments

__all__ = ["load_config", "main", "newest_checkpoint", "resume_point", "saved_steps", "train"]


def _make_env(env_kwargs: dict, seed: int):
    def thunk():
        import gymnasium as gym
        from stable_baselines3.common.monitor import Monitor

        import topo_gym  # noqa: F401

        env = Monitor(gym.make("TopoPatrol-v0", **env_kwargs))
        env.reset(seed=seed)
        return env

    return thunk


def newest_checkpoint(run_dir: Path) -> Path | None:
    best, best_steps = None, -1
    for p in (run_dir / "checkpoints").glob("model_*_steps.zip"):
        m = re.search(r"_(\d+)_steps\.zip$", p.name)
        if m and int(m.group(1)) > best_steps:
            best, best_steps = p, int(m.group(1))
    return best


def saved_steps(model_zip: Path) -> int:
    """The ``num_timesteps`` an SB3 model file was saved at (read from its ``data`` entry)."""
    with zipfile.ZipFile(model_zip) as z:
        return int(json.loads(z.read("data"))["num_timesteps"])


def resume_point(run_dir: Path) -> Path | None:
    """What ``--resume`` continues from: model.zip or the newest checkpoint, whichever
    was saved at more steps (a checkpoint is taken mid-rollout, model.zip at the end)."""
    found = [p for p in (run_dir / "model.zip", newest_checkpoint(run_dir)) if p and p.is_file()]
    return max(found, key=saved_steps) if found else None


# defaults a resumed run may change; everything else must match the run's config.yaml
RESUMABLE_CHANGES = ("total_timesteps", "progress_bar", "checkpoint_every", "device")


def _changes(cfg: dict, saved: dict) -> list[str]:
    """Dotted keys whose values differ between ``cfg`` and the run's ``saved`` config."""
    out = []
    for block in ("defaults", "env", "ppo"):
        new, old = cfg.get(block) or {}, saved.get(block) or {}
        for key in sorted(new.keys() | old.keys()):
            if block == "defaults" and key in RESUMABLE_CHANGES:
                continue
            if new.get(key) != old.get(key):
                out.append(f"{block}.{key} ({old.get(key)!r} in the run, {new.get(key)!r} now)")
    return out


def train(config_path: Path, run_dir: Path, resume: bool = False) -> Path:
    """Train as the config says; returns the path of the saved model."""
    try:
        import torch
        from sb3_contrib import MaskablePPO
        from stable_baselines3.common.callbacks import CheckpointCallback
        from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv
    except ImportError as exc:
        raise ImportError(f"topo-train needs {exc.name}: pip install 'topopatrol[train]'") from exc

    cfg = load_config(config_path)
    d = cfg["defaults"]
    try:  # the env arguments are checked by making one env, before anything else
        _make_env(cfg["env"], d["seed"])().close()
    except ValueError as exc:
        raise ValueError(f"{config_path}: env: {exc}") from None
    # a run is a saved model or a checkpoint (config.yaml alone: a start cut short)
    held = resume_point(run_dir)
    if not resume and held is not None:
        raise ValueError(
            f"{run_dir} already holds a run ({held.relative_to(run_dir)}); "
            "pass --resume or another -o folder"
        )
    checkpoint = held if resume else None
    if resume and checkpoint is None:
        raise ValueError(f"--resume: nothing to resume in {run_dir} (no model.zip, no checkpoint)")
    if resume and (run_dir / "config.yaml").is_file():
        changed = _changes(cfg, read_mapping(run_dir / "config.yaml"))
        if changed:
            raise ValueError(
                f"--resume: {config_path} differs from {run_dir / 'config.yaml'} in "
                f"{'; '.join(changed)}; a resumed run may change only "
                f"{', '.join(RESUMABLE_CHANGES)} (start another -o folder for the rest)"
            )
    if d["device"].startswith("cuda") and not torch.cuda.is_available():
        raise ValueError(f"{config_path}: defaults: device {d['device']}: no CUDA device here")
    torch.set_num_threads(1)
    vec_cls = SubprocVecEnv if d["vec_env"] == "subproc" else DummyVecEnv
    venv = vec_cls([_make_env(cfg["env"], d["seed"] + i) for i in range(d["n_envs"])])
    if checkpoint is not None:
        model = MaskablePPO.load(
            checkpoint, env=venv, device=d["device"], tensorboard_log=str(run_dir / "tb")
        )
    else:
        try:
            model = MaskablePPO(
                cfg["ppo"]["policy"],
                venv,
                seed=d["seed"],
                device=d["device"],
                tensorboard_log=str(run_dir / "tb"),
                verbose=0,
                **policy_arguments(cfg["ppo"]),
            )
        except (TypeError, ValueError) as exc:  # what SB3 refuses (the policy, its kwargs)
            venv.close()
            raise ValueError(f"{config_path}: ppo: {exc}") from None
    # the run folder is made only once the model exists: a bad config leaves nothing behind
    run_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_text(run_dir / "config.yaml", yaml.safe_dump(cfg, sort_keys=False))
    remaining = d["total_timesteps"] - model.num_timesteps
    out = run_dir / "model.zip"
    if remaining <= 0:
        venv.close()
        if checkpoint != out:  # never replace a newer model.zip with an older model
            model.save(out)
        return out
    callback = CheckpointCallback(
        max(1, d["checkpoint_every"] // d["n_envs"]),
        str(run_dir / "checkpoints"),
        name_prefix="model",
    )
    try:
        model.learn(
            remaining,
            callback=callback,
            reset_num_timesteps=checkpoint is None,
            progress_bar=bool(d["progress_bar"]),
            tb_log_name="ppo",
        )
    except KeyboardInterrupt:
        kept = run_dir / "checkpoints" / f"model_{model.num_timesteps}_steps.zip"
        kept.parent.mkdir(parents=True, exist_ok=True)
        model.save(kept)
        venv.close()
        raise Interrupted(f"interrupted at {model.num_timesteps} steps; saved {kept}") from None
    model.save(out)
    venv.close()
    return out


class Interrupted(Exception):
    """Training stopped by Ctrl-C; the model so far was saved as a checkpoint."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        raise ValueError(message)


def main(argv: list[str] | None = None) -> int:
    p = _Parser(prog="topo-train", description=__doc__.split("\n\n")[0])
    p.add_argument("config", type=Path)
    p.add_argument("-o", "--output", type=Path, help="run folder (default runs/<config name>)")
    p.add_argument("--resume", action="store_true", help="continue from the newest checkpoint")
    try:
        args = p.parse_args(argv)
        run_dir = args.output or Path("runs") / args.config.stem
        model = train(args.config, run_dir, args.resume)
    except (ValueError, OSError, ImportError) as exc:
        print(f"topo-train: error: {exc}", file=sys.stderr)
        return 2
    except Interrupted as exc:
        print(f"topo-train: {exc} (continue with --resume)", file=sys.stderr)
        return 130
    print(f"saved {model} (evaluate it: topo-eval --policies ppo:{model} ...)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
