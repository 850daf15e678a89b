"""``topo-train CONFIG.yaml [-o RUN_DIR] [--resume]``: MaskablePPO on TopoPatrol-v0.

The config is plain YAML (never evaluated): a ``defaults`` block (seed,
total_timesteps, n_envs, vec_env, checkpoint_every, device), an ``env`` block
(keyword arguments of TopoPatrol-v0) and a ``ppo`` block (keyword arguments of
sb3-contrib's MaskablePPO; ``policy_kwargs.net_arch`` as a list or a dict).
A run folder holds ``config.yaml`` (the resolved config), ``checkpoints/``,
``tb/`` (TensorBoard logs) and ``model.zip``; ``--resume`` continues from the
newest checkpoint up to ``total_timesteps``.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import yaml

from extraction.atomic import atomic_write_text
from extraction.yamlio import read_mapping, unknown_key

DEFAULTS = {
    "seed": 0,
    "total_timesteps": 100_000,
    "n_envs": 2,
    "vec_env": "dummy",  # or "subproc"
    "checkpoint_every": 10_000,
    "device": "cpu",
    "progress_bar": True,
}
PPO_DEFAULTS = {
    "policy": "MultiInputPolicy",
    "learning_rate": 3e-4,
    "n_steps": 512,
    "batch_size": 256,
    "n_epochs": 10,
    "gamma": 0.99,
    "gae_lambda": 0.95,
    "ent_coef": 0.01,
    "clip_range": 0.2,
}
TOP_KEYS = ("defaults", "env", "ppo", "description")


def load_config(path: Path) -> dict:
    """The resolved config: defaults, then the file's blocks; unknown keys refused."""
    doc = read_mapping(path)
    for key in doc:
        if key not in TOP_KEYS:
            raise unknown_key(str(path), key, TOP_KEYS)
    defaults = dict(DEFAULTS)
    for key, value in (doc.get("defaults") or {}).items():
        if key not in DEFAULTS:
            raise unknown_key(f"{path}: defaults", key, DEFAULTS)
        defaults[key] = value
    if defaults["vec_env"] not in ("dummy", "subproc"):
        raise ValueError(f"{path}: defaults: vec_env must be dummy or subproc")
    for key in ("total_timesteps", "n_envs", "checkpoint_every"):
        if not isinstance(defaults[key], int) or defaults[key] < 1:
            raise ValueError(f"{path}: defaults: {key} must be a positive integer")
    ppo = dict(PPO_DEFAULTS)
    ppo.update(doc.get("ppo") or {})
    return {
        "description": doc.get("description", ""),
        "defaults": defaults,
        "env": dict(doc.get("env") or {}),
        "ppo": ppo,
    }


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
    # validate the env arguments before any training starts
    _make_env(cfg["env"], d["seed"])().close()
    run_dir.mkdir(parents=True, exist_ok=True)
    if (run_dir / "model.zip").exists() and not resume and newest_checkpoint(run_dir) is not None:
        raise ValueError(f"{run_dir} already holds a run; pass --resume or another -o folder")
    atomic_write_text(run_dir / "config.yaml", yaml.safe_dump(cfg, sort_keys=False))
    torch.set_num_threads(1)
    vec_cls = SubprocVecEnv if d["vec_env"] == "subproc" else DummyVecEnv
    venv = vec_cls([_make_env(cfg["env"], d["seed"] + i) for i in range(d["n_envs"])])
    ppo = dict(cfg["ppo"])
    policy = ppo.pop("policy")
    checkpoint = newest_checkpoint(run_dir) if resume else None
    if resume and checkpoint is None:
        raise ValueError(f"--resume: no checkpoint in {run_dir / 'checkpoints'}")
    if checkpoint is not None:
        model = MaskablePPO.load(
            checkpoint, env=venv, device=d["device"], tensorboard_log=str(run_dir / "tb")
        )
    else:
        model = MaskablePPO(
            policy,
            venv,
            seed=d["seed"],
            device=d["device"],
            tensorboard_log=str(run_dir / "tb"),
            verbose=0,
            **ppo,
        )
    remaining = d["total_timesteps"] - model.num_timesteps
    if remaining > 0:
        callback = CheckpointCallback(
            max(1, d["checkpoint_every"] // d["n_envs"]),
            str(run_dir / "checkpoints"),
            name_prefix="model",
        )
        model.learn(
            remaining,
            callback=callback,
            reset_num_timesteps=checkpoint is None,
            progress_bar=bool(d["progress_bar"]),
            tb_log_name="ppo",
        )
    out = run_dir / "model.zip"
    model.save(out)
    venv.close()
    return out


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
    print(f"saved {model} (evaluate it: topo-eval --policies ppo:{model} ...)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
