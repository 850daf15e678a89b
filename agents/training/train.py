"""Training MaskablePPO on TopoPatrol-v0 (``topo-train``, :mod:`agents.training.cli`).

The config is plain YAML (never evaluated): a ``defaults`` block (seed,
total_timesteps, n_envs, vec_env, checkpoint_every, device, progress_bar), an
``env`` block (keyword arguments of TopoPatrol-v0) and a ``ppo`` block (keyword
arguments of sb3-contrib's MaskablePPO, plus ``gamma_per_s``, the discount per simulated
second that replaces the per-decision ``gamma``: :mod:`agents.training.semi_mdp`;
``policy_kwargs.net_arch`` as a list or
a dict, ``activation_fn`` by name); see :mod:`agents.training.config`. Every value
is checked, and one env made, before the run folder is created.

The map is resolved once (a ROS YAML or image extracted once) and handed to every
env. With a list of maps and/or team sizes (``env.map``, ``env.n_agents``) the
training envs are TopoPatrolMix-v0 (:class:`topo_gym.mixture.PatrolMixture`: a pair
drawn at each reset, from the training seeds), each map resolved once for all of them;
best_model.zip and the report score every (map, team size) pair. A run folder holds ``config.yaml`` (the resolved config), ``checkpoints/``,
``tb/`` (TensorBoard logs), ``model.zip``, ``best_model.zip`` (the best of the
evaluations on validation seeds, :mod:`agents.training.callbacks`) and the report
(``README.md``, the model card, with the scores against the baselines:
:mod:`agents.training.report`); ``--resume`` continues from
model.zip or the newest checkpoint, whichever holds more steps, up to
``total_timesteps``, with the run's config (only ``RESUMABLE_CHANGES`` may
differ). A model file that is not a readable SB3 zip (empty, cut short by a
crash of an older version) is skipped with a warning; with none usable the run
starts again from 0 steps. Every save is atomic (serialised in memory,
written to a temporary file ``.NAME.PID.XXXXXXXX.tmp`` beside the target, fsync'ed,
then renamed onto it: :mod:`topo_base.atomic`); the temporaries a killed topo-train
leaves are removed by the next one in that folder, once their PID is no longer
running.

Ctrl-C saves the model so far as a checkpoint. Checkpoints and that save hold
the policy of the last PPO update (a Ctrl-C during an update: the weights part
way through it): the steps collected since (the rollout under way, at most
``n_steps * n_envs``) are counted in the saved step count, and so toward
``total_timesteps``, but ``--resume`` neither collects nor trains on them again
(the Ctrl-C message says how many). Each interruption, or crash resumed from a
checkpoint, thus trains on up to one rollout fewer than ``total_timesteps``.
"""

from __future__ import annotations

import io
import json
import os
import re
import sys
import time
import zipfile
from pathlib import Path

import gymnasium as gym
import yaml

import topo_gym  # noqa: F401 - registers TopoPatrol-v0
from topo_base.atomic import atomic_write_bytes, atomic_write_text, remove_stale_temporaries
from topo_base.config import read_mapping
from topo_gym.maps import MapSource, resolve

from .callbacks import best_model_callback, episode_stats_callback, read_best
from .config import DEFAULTS, env_grid, env_kwargs, load_config, policy_arguments
from .floors import floor_sources
from .report import write_report
from .scores import eval_envs, training_seeds, validation_seeds

__all__ = [
    "Interrupted",
    "newest_checkpoint",
    "resume_point",
    "saved_steps",
    "train",
    "train_config",
]


def map_sources(cfg: dict, say=print) -> tuple[list[MapSource], list[MapSource]]:
    """The resolved maps a checked config trains on and those its evaluations and report
    score: the ``env.map`` list both times, or the ``floors`` block's training and
    validation floors (:mod:`agents.training.floors`)."""
    if cfg.get("floors") is not None:
        return floor_sources(cfg["floors"], say)
    sources = [resolve(m) for m in env_grid(env_kwargs(cfg["env"]))[0]]
    return sources, sources


def _make_env(env: dict, seed: int, source: MapSource | list[MapSource] | None = None):
    """A thunk making one monitored training env of a checked ``env`` block, on the
    resolved map(s) ``source`` if given (a list: the block's maps, in order); several
    (map, team size) pairs make a TopoPatrolMix-v0 (a pair drawn at each
    reset). Training reads no visit log, so the env keeps only the O(V) state its metrics
    need unless the config's env block says otherwise."""
    kwargs = {"keep_log": False, **env_kwargs(env)}
    sources = source if isinstance(source, list) else None if source is None else [source]
    env_id = "TopoPatrol-v0"
    maps, sizes = env_grid(kwargs)
    if sources is not None:
        maps = sources
    if len(maps) * len(sizes) > 1:
        kwargs.pop("map", None)
        kwargs["n_agents"] = sizes
        kwargs["maps"] = maps
        env_id = "TopoPatrolMix-v0"
    elif sources is not None:
        kwargs["map"] = sources[0]

    def thunk():
        from stable_baselines3.common.monitor import Monitor

        made = Monitor(gym.make(env_id, **kwargs))
        made.reset(seed=seed)
        return made

    return thunk


# --- atomic saves -------------------------------------------------------------------

#: the files topo-train writes: (folder inside the run folder, name pattern)
_OUTPUTS = (
    (
        "",
        r"model\.zip|config\.yaml|best_model\.zip|best_model\.json|README\.md|scores\.md"
        r"|report\.json|graph\.png|team\.gif|evaluations\.csv",
    ),
    ("checkpoints", r"model_\d+_steps\.zip"),
)


def _model_bytes(model, path: Path) -> bytes:
    """An SB3 model's zip, serialised in memory (errors name ``path``, its target)."""
    buffer = io.BytesIO()
    try:
        model.save(buffer)
    except OSError as exc:  # torch writing through a temporary file of its own, ...
        raise OSError(f"{path}: cannot write ({exc.strerror or exc})") from None
    return buffer.getvalue()


def _save_model(model, path: Path) -> None:
    """Save an SB3 model atomically: serialised in memory, then written beside ``path``,
    fsync'ed and renamed onto it (:mod:`topo_base.atomic`)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(path, _model_bytes(model, path))


def _remove_stale_temporaries(run_dir: Path) -> None:
    """Remove the temporary files of saves by topo-trains that are gone (kill -9, power
    loss) for every file topo-train writes there, checkpoints never written included."""
    for sub, names in _OUTPUTS:
        remove_stale_temporaries(run_dir / sub, names)


def _checkpoint_callback(every: int, folder: Path):
    """A CheckpointCallback (``model_<steps>_steps.zip`` every ``every`` calls) whose saves
    are atomic; it also keeps ``trained_at``, the step count of the last PPO update."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Checkpoints(BaseCallback):
        def __init__(self):
            super().__init__()
            self.trained_at = 0

        def _on_training_start(self) -> None:
            self.trained_at = self.model.num_timesteps

        def _on_rollout_start(self) -> None:  # the previous rollout was just trained on
            self.trained_at = self.model.num_timesteps

        def _on_step(self) -> bool:
            if self.n_calls % every == 0:
                _save_model(self.model, folder / f"model_{self.num_timesteps}_steps.zip")
            return True

    return Checkpoints()


# --- what a run folder holds ----------------------------------------------------------


def newest_checkpoint(run_dir: Path) -> Path | None:
    """The checkpoint with the most steps by its name (whether readable or not)."""
    found = _checkpoints(run_dir)
    return found[0] if found else None


def _checkpoints(run_dir: Path) -> list[Path]:
    """``checkpoints/model_<steps>_steps.zip``, the most steps first."""
    found = []
    for p in (run_dir / "checkpoints").glob("model_*_steps.zip"):
        m = re.fullmatch(r"model_(\d+)_steps\.zip", p.name)
        if m and p.is_file():
            found.append((int(m.group(1)), p))
    return [p for _, p in sorted(found, key=lambda sp: -sp[0])]


def _model_files(run_dir: Path) -> list[Path]:
    """Every model file of a run: the checkpoints, the most steps first, then model.zip."""
    model = run_dir / "model.zip"
    return _checkpoints(run_dir) + ([model] if model.is_file() else [])


def saved_steps(model_zip: Path) -> int:
    """The ``num_timesteps`` an SB3 model file was saved at (read from its ``data`` entry);
    ValueError naming what is wrong if it is not a readable SB3 model zip."""
    try:
        if model_zip.stat().st_size == 0:
            raise ValueError("empty file")
        with zipfile.ZipFile(model_zip) as z:
            names = set(z.namelist())
            for entry in ("data", "policy.pth"):
                if entry not in names:
                    raise ValueError(f"no '{entry}' entry")
            damaged = z.testzip()  # reads every entry, checking its CRC
            if damaged is not None:
                raise ValueError(f"entry '{damaged}' is damaged")
            steps = json.loads(z.read("data"))["num_timesteps"]
    except ValueError:
        raise
    except Exception as exc:  # zipfile, zlib, json, key errors of a damaged file
        raise ValueError(str(exc) or type(exc).__name__) from None
    if not isinstance(steps, int) or isinstance(steps, bool) or steps < 0:
        raise ValueError(f"num_timesteps {steps!r} is not a step count")
    return steps


def resume_point(run_dir: Path, warn=None) -> Path | None:
    """What ``--resume`` continues from: model.zip or the newest checkpoint, whichever
    was saved at more steps (a checkpoint is taken mid-rollout, model.zip at the end),
    among the readable ones; ``warn(message)`` is told of each unreadable one."""
    best, best_steps = None, -1
    for p in _model_files(run_dir):
        try:
            steps = saved_steps(p)
        except ValueError as exc:
            if warn is not None:
                warn(f"--resume: skipped {p}: not a readable SB3 model ({exc})")
            continue
        if steps > best_steps or (steps == best_steps and p.name == "model.zip"):
            best, best_steps = p, steps
    return best


# defaults a resumed run may change; everything else must match the run's config.yaml
RESUMABLE_CHANGES = (
    "total_timesteps",
    "progress_bar",
    "checkpoint_every",
    "device",
    "eval_every",
    "baselines",
)


def _changes(cfg: dict, saved: dict) -> list[str]:
    """Dotted keys whose values differ between ``cfg`` and the run's ``saved`` config (a
    default the saved config lacks, written by an older version, is its default)."""
    out = []
    for block in ("defaults", "env", "ppo", "floors"):
        new, old = cfg.get(block) or {}, dict(saved.get(block) or {})
        if block == "defaults":
            old = {**DEFAULTS, **old}
        for key in sorted(new.keys() | old.keys()):
            if block == "defaults" and key in RESUMABLE_CHANGES:
                continue
            if new.get(key) != old.get(key):
                out.append(f"{block}.{key} ({old.get(key)!r} in the run, {new.get(key)!r} now)")
    return out


def _warn(message: str) -> None:
    print(f"topo-train: warning: {message}", file=sys.stderr)


def train(
    config_path: Path, run_dir: Path, resume: bool = False, overrides: dict | None = None
) -> Path:
    """Train as the config file (with the ``--set`` ``overrides``) says; returns the path
    of the saved model."""
    cfg = load_config(config_path, overrides)
    where = f"{config_path} with --set" if overrides else str(config_path)
    return train_config(cfg, where, run_dir, resume)


def train_config(cfg: dict, where: str, run_dir: Path, resume: bool = False) -> Path:
    """Train as the checked config ``cfg`` says (``where`` names its source in errors),
    then write the run's report; returns the path of the saved model."""
    try:
        import torch
        from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

        from .semi_mdp import SemiMDPMaskablePPO
    except ImportError as exc:
        raise ImportError(f"topo-train needs {exc.name}: pip install 'topopatrol[train]'") from exc

    d = cfg["defaults"]
    # a run is a model file, readable or not (config.yaml alone: a start cut short)
    held = _model_files(run_dir)
    if not resume and held:
        shown = min(held, key=lambda p: p.name != "model.zip")  # model.zip if there
        raise ValueError(
            f"{run_dir} already holds a run ({shown.relative_to(run_dir)}); "
            "pass --resume or another -o folder"
        )
    block = "floors" if cfg.get("floors") is not None else "env"
    try:  # each map is resolved once; the env arguments checked by making one env
        sources, scored = map_sources(cfg, lambda m: print(f"topo-train: {m}", flush=True))
        block = "env"
        _make_env(cfg["env"], training_seeds(d)[0], sources)().close()
    except ValueError as exc:
        raise ValueError(f"{where}: {block}: {exc}") from None
    checkpoint = None
    if resume:
        started = (run_dir / "config.yaml").is_file()
        if not held and not started:
            raise ValueError(
                f"--resume: nothing to resume in {run_dir} (no model.zip, no checkpoint)"
            )
        if started:
            changed = _changes(cfg, read_mapping(run_dir / "config.yaml"))
            if changed:
                raise ValueError(
                    f"--resume: {where} differs from {run_dir / 'config.yaml'} in "
                    f"{'; '.join(changed)}; a resumed run may change only "
                    f"{', '.join(RESUMABLE_CHANGES)} (start another -o folder for the rest)"
                )
        checkpoint = resume_point(run_dir, warn=_warn)
        if checkpoint is None and held:
            _warn(f"--resume: nothing usable to resume in {run_dir}: starting from 0 steps")
        elif checkpoint is None:
            _warn(
                f"--resume: nothing to resume in {run_dir} yet (no model.zip, no checkpoint): "
                "starting from 0 steps"
            )
    if d["device"].startswith("cuda") and not torch.cuda.is_available():
        raise ValueError(f"{where}: defaults: device {d['device']}: no CUDA device here")
    torch.set_num_threads(1)
    vec_cls = SubprocVecEnv if d["vec_env"] == "subproc" else DummyVecEnv
    venv = vec_cls([_make_env(cfg["env"], seed, sources) for seed in training_seeds(d)])
    try:
        model, session = _learn(SemiMDPMaskablePPO, cfg, where, run_dir, venv, scored, checkpoint)
    finally:
        try:
            venv.close()
        except (OSError, EOFError):  # subprocess workers already gone (Ctrl-C reaches them too)
            pass
    write_report(run_dir, cfg, scored, session, read_best(run_dir / "best_model.json"))
    return model


def _learn(
    MaskablePPO, cfg: dict, where: str, run_dir: Path, venv, sources: list[MapSource], checkpoint
) -> tuple[Path, dict]:
    """Train and save model.zip (evaluations on the maps ``sources``); returns its path
    and the session's {steps_from, steps_to, wall_s}."""
    d = cfg["defaults"]
    if checkpoint is not None:
        try:
            model = MaskablePPO.load(
                checkpoint, env=venv, device=d["device"], tensorboard_log=str(run_dir / "tb")
            )
        except Exception as exc:  # readable, yet not a model for this env
            raise ValueError(f"--resume: {checkpoint}: cannot load it ({exc})") from None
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
            raise ValueError(f"{where}: ppo: {exc}") from None
    # SB3 seeds the vector env with the model's seed (env i: seed + i) for its next reset:
    # training starts from the training seeds instead, never from an evaluated one
    venv.seed(training_seeds(d)[0])
    # the run folder is made only once the model exists: a bad config leaves nothing behind
    run_dir.mkdir(parents=True, exist_ok=True)
    _remove_stale_temporaries(run_dir)
    text = yaml.safe_dump(cfg, sort_keys=False)
    atomic_write_text(run_dir / "config.yaml", text)
    start = model.num_timesteps
    remaining = d["total_timesteps"] - start
    out = run_dir / "model.zip"
    if remaining <= 0:
        if checkpoint != out:  # never replace a newer model.zip with an older model
            _save_model(model, out)
        return out, {"steps_from": start, "steps_to": start, "wall_s": 0.0}
    checkpoints = _checkpoint_callback(
        max(1, d["checkpoint_every"] // d["n_envs"]), run_dir / "checkpoints"
    )
    envs = eval_envs(cfg["env"], sources)  # one per (map, team size) pair
    callbacks = [
        checkpoints,
        episode_stats_callback(d["total_timesteps"]),
        best_model_callback(envs, validation_seeds(d), d["eval_every"], run_dir, _model_bytes),
    ]
    t0, load0 = time.perf_counter(), os.getloadavg()[0]
    try:
        model.learn(
            remaining,
            callback=callbacks,
            reset_num_timesteps=checkpoint is None,
            progress_bar=bool(d["progress_bar"]),
            tb_log_name="ppo",
        )
    except KeyboardInterrupt:
        steps = model.num_timesteps
        kept = run_dir / "checkpoints" / f"model_{steps}_steps.zip"
        _save_model(model, kept)
        untrained = steps - checkpoints.trained_at
        note = (
            f" (the last {untrained}, collected since the last PPO update, are counted "
            "but not trained on)"
            if untrained > 0
            else ""
        )
        raise Interrupted(f"interrupted at {steps} steps{note}; saved {kept}") from None
    finally:
        for env in envs:
            env.close()
    wall = time.perf_counter() - t0
    _save_model(model, out)
    load = [round(load0, 2), round(os.getloadavg()[0], 2)]  # the 1-minute load average
    return out, {
        "steps_from": start,
        "steps_to": model.num_timesteps,
        "wall_s": round(wall, 3),
        "load_average": load,
    }


class Interrupted(Exception):
    """Training stopped by Ctrl-C; the model so far was saved as a checkpoint."""
