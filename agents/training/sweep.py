"""``topo-train CONFIG --sweep SWEEP.yaml``: a Ray Tune search over a training config's
values, each trial one topo-train run (:func:`agents.training.train.train_config`).

The sweep file is plain YAML (never evaluated)::

    metric: agi            # what the trials are compared by (:data:`METRICS`)
    mode: min              # min or max (default min)
    num_samples: 4         # samples of the space (each grid point as often; default 1)
    seed: 0                # the seed of the sampling (default 0)
    max_concurrent_trials: 2   # optional; default: as many as the CPUs take
    max_failures: 0        # retries of a failed trial (each resumes its run folder)
    space:                 # dotted keys of the config, as --set names them
      ppo.learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
      ppo.ent_coef: {grid: [0.0, 0.01]}

A value is one of :data:`DOMAINS`: ``grid`` (every value, ``tune.grid_search``),
``choice`` (one at random), ``uniform`` / ``loguniform`` ``[low, high]`` and ``randint``
``[low, high)``. Every key and every value the space can give (a grid's or choice's
values, a range's ends) is checked against the config before anything is written,
with errors naming the sweep file and key. Relative map paths in the space are read
from the sweep file's folder.

The folder ``-o DIR`` holds ``sweep.yaml`` and ``config.yaml`` (the resolved sweep
and base config), ``tune/`` (Ray Tune's experiment state), ``runs/<trial id>/`` (each
trial's run folder: config.yaml, SB3 checkpoints, model.zip, best_model.zip, its
report) and ``results.csv`` (one row per trial: status, values, metrics, run folder;
written atomically when the sweep stops). ``--resume`` restores Tune's state
(``Tuner.restore``) with the same sweep and config: finished trials are kept, the
unfinished and failed ones run again, each resuming its own run folder from its
newest checkpoint. On a cluster DIR must be on a file system every node sees at the
same path (docs/ray.md).
"""

from __future__ import annotations

import csv
import io
import tempfile
from collections.abc import Iterable
from pathlib import Path

import yaml

from agents.evaluation.ray_backend import connect, import_ray
from topo_base.atomic import atomic_write_bytes, atomic_write_text
from topo_base.config import finite_number, is_integer, read_mapping, unknown_key
from topo_gym.env import TopoPatrolEnv

from .callbacks import read_best
from .config import PATH_ARGUMENTS, env_kwargs, env_paths, load_config
from .train import train_config

__all__ = ["DOMAINS", "METRICS", "SweepIncomplete", "load_sweep", "run_sweep"]

#: what a trial reports that a sweep may optimise: name -> what it is
METRICS = {"agi": "the mean AGI (s) of best_model.zip on the validation seeds (lower is better)"}
DOMAINS = ("grid", "choice", "uniform", "loguniform", "randint")
SWEEP_KEYS = (
    "description",
    "metric",
    "mode",
    "num_samples",
    "seed",
    "max_concurrent_trials",
    "max_failures",
    "space",
)
SWEEP_DEFAULTS = {
    "description": "",
    "mode": "min",
    "num_samples": 1,
    "seed": 0,
    "max_concurrent_trials": None,
    "max_failures": 0,
}
BLOCKS = ("defaults", "env", "ppo")
#: set by the sweep for every trial: Tune's own progress replaces the bar
FORCED = {"defaults.progress_bar": False}


class SweepIncomplete(Exception):
    """The sweep stopped with trials unfinished (``interrupted``: by Ctrl-C) or failed."""

    def __init__(self, message: str, interrupted: bool):
        super().__init__(message)
        self.interrupted = interrupted


# --- the sweep file ------------------------------------------------------------------


def load_sweep(path: str | Path) -> dict:
    """The checked sweep of a YAML file, defaults filled in (see the module docstring);
    ValueError naming the file and key otherwise."""
    path = Path(path)
    doc = read_mapping(path, "sweep file")
    for key in doc:
        if key not in SWEEP_KEYS:
            raise unknown_key(str(path), key, SWEEP_KEYS)
    sweep = {**SWEEP_DEFAULTS, **doc}
    if "metric" not in doc:
        raise ValueError(f"{path}: metric is missing; give one of {', '.join(METRICS)}")
    if sweep["metric"] not in METRICS:
        raise unknown_key(f"{path}: metric", str(sweep["metric"]), METRICS)
    if sweep["mode"] not in ("min", "max"):
        raise ValueError(f"{path}: mode must be min or max, got {sweep['mode']!r}")
    if not isinstance(sweep["description"], str):
        raise ValueError(f"{path}: description must be text, got {sweep['description']!r}")
    for key, least in (("num_samples", 1), ("seed", 0), ("max_failures", 0)):
        if not (is_integer(sweep[key]) and sweep[key] >= least):
            raise ValueError(f"{path}: {key} must be an integer >= {least}, got {sweep[key]!r}")
    limit = sweep["max_concurrent_trials"]
    if limit is not None and not (is_integer(limit) and limit >= 1):
        raise ValueError(f"{path}: max_concurrent_trials must be an integer >= 1, got {limit!r}")
    space = doc.get("space")
    if not isinstance(space, dict) or not space:
        raise ValueError(
            f"{path}: space must be a mapping of config keys to values, e.g. "
            "ppo.learning_rate: {loguniform: [1.0e-4, 1.0e-3]}"
        )
    for key, domain in space.items():
        _check_domain(f"{path}: space: {key}", key, domain)
    sweep["space"] = {key: _beside(key, domain, path.parent) for key, domain in space.items()}
    return sweep


def _beside(key: str, domain: dict, folder: Path) -> dict:
    """A domain whose values are paths of the env (``env.map``, ``env.initial_poses``)
    with the relative ones read from ``folder``, the sweep file's, as a config's are."""
    name = key.partition(".")[2]
    if not key.startswith("env.") or name not in PATH_ARGUMENTS:
        return domain
    ((kind, values),) = domain.items()
    return {kind: [env_paths({name: v}, folder)[name] for v in values]}


def _check_domain(where: str, key, domain) -> None:
    parts = key.split(".") if isinstance(key, str) else []
    if len(parts) < 2 or parts[0] not in BLOCKS or not all(parts):
        raise ValueError(f"{where}: a key is BLOCK.KEY with BLOCK one of {', '.join(BLOCKS)}")
    if key in FORCED:
        raise ValueError(f"{where}: the sweep sets {key} itself; leave it out of the space")
    if not (isinstance(domain, dict) and len(domain) == 1):
        raise ValueError(
            f"{where}: give one of {', '.join(DOMAINS)} as a mapping, e.g. {{grid: [1, 2]}}, "
            f"got {domain!r}"
        )
    ((kind, args),) = domain.items()
    if kind not in DOMAINS:
        raise unknown_key(where, str(kind), DOMAINS)
    if kind in ("grid", "choice"):
        if not (isinstance(args, list) and args):
            raise ValueError(f"{where}: {kind} must be a list of values, got {args!r}")
        return
    pair = isinstance(args, list) and len(args) == 2
    if kind == "randint":
        if not (pair and all(map(is_integer, args)) and args[0] < args[1]):
            raise ValueError(
                f"{where}: randint must be [low, high] integers, low < high (high left "
                f"out), got {args!r}"
            )
        return
    if not (pair and all(map(finite_number, args)) and args[0] < args[1]):
        raise ValueError(f"{where}: {kind} must be [low, high] numbers, low < high, got {args!r}")
    if kind == "loguniform" and args[0] <= 0:
        raise ValueError(f"{where}: loguniform needs low > 0, got {args!r}")


def candidates(domain: dict) -> list:
    """The values a domain can give that are checked: all of a list, a range's ends."""
    ((kind, args),) = domain.items()
    if kind == "randint":
        return [args[0], args[1] - 1]
    return list(args)


def check_space(sweep: dict, sweep_path: Path, cfg: dict, where: str) -> None:
    """Each value the space can give, set alone in the base config ``cfg``, must make a
    valid config (and, for an env key, env); ValueError naming the sweep key."""
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "config.yaml"
        base.write_text(yaml.safe_dump(cfg, sort_keys=False))
        for key, domain in sweep["space"].items():
            for value in candidates(domain):
                try:
                    trial = load_config(base, {key: value})
                    if key.startswith("env."):
                        TopoPatrolEnv(**{**env_kwargs(trial["env"]), "keep_log": False}).close()
                except ValueError as exc:
                    text = str(exc).replace(f"{base} with --set: ", "")
                    text = text.replace(f"--set {key}: ", "")
                    raise ValueError(
                        f"{sweep_path}: space: {key}: {value!r} does not make a config of "
                        f"{where}: {text}"
                    ) from None


# --- Ray Tune --------------------------------------------------------------------------


def _param_space(space: dict, tune) -> dict:
    make = {
        "grid": tune.grid_search,
        "choice": tune.choice,
        "uniform": lambda a: tune.uniform(*a),
        "loguniform": lambda a: tune.loguniform(*a),
        "randint": lambda a: tune.randint(*a),
    }
    return {key: make[kind](args) for key, d in space.items() for kind, args in d.items()}


def _cpus_per_trial(cfg: dict, space: dict) -> int:
    """One CPU, or ``n_envs`` of them for a subprocess vector env (the most the space gives)."""
    envs = [cfg["defaults"]["n_envs"]]
    vec = [cfg["defaults"]["vec_env"]]
    if "defaults.n_envs" in space:
        envs = candidates(space["defaults.n_envs"])
    if "defaults.vec_env" in space:
        vec = candidates(space["defaults.vec_env"])
    return max(envs) if "subproc" in vec else 1


def trial(params: dict, config_file: str, runs_dir: str) -> None:
    """One Tune trial: train the base config with the trial's values in
    ``runs_dir/<trial id>`` (resumed if a failed or interrupted try left it), then report
    :data:`METRICS` and the run folder."""
    from ray import tune

    trial_id = tune.get_context().get_trial_id()
    run_dir = Path(runs_dir) / trial_id
    cfg = load_config(config_file, {**params, **FORCED})
    train_config(cfg, f"trial {trial_id}", run_dir, resume=run_dir.exists())
    best = read_best(run_dir / "best_model.json")
    if best is None:
        raise RuntimeError(f"{run_dir}: training wrote no best_model.json to score the trial")
    tune.report({"agi": float(best["agi"]), "best_steps": int(best["steps"]), "run": str(run_dir)})


def run_sweep(
    cfg: dict,
    where: str,
    sweep_path: str | Path,
    out_dir: str | Path,
    resume: bool = False,
    address: str | None = None,
    callbacks: Iterable = (),
    verbose: int = 1,
) -> Path:
    """Run (or with ``resume`` continue) the sweep of ``sweep_path`` over the checked base
    config ``cfg`` (``where`` names its source) in ``out_dir``; returns results.csv.
    ``callbacks`` are Tune callbacks; raises :class:`SweepIncomplete` if trials did not
    finish."""
    ray = import_ray("topo-train --sweep")
    from ray import tune

    sweep_path, out = Path(sweep_path), Path(out_dir).resolve()
    sweep = load_sweep(sweep_path)
    check_space(sweep, sweep_path, cfg, where)
    experiment = out / "tune"
    restoring = _check_folder(out, experiment, sweep, cfg, resume, tune)
    started = connect(ray, address, None)  # before anything is written
    try:
        out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out / "sweep.yaml", yaml.safe_dump(sweep, sort_keys=False))
        atomic_write_text(out / "config.yaml", yaml.safe_dump(cfg, sort_keys=False))
        trainable = tune.with_resources(  # with_parameters puts them in Ray's object store
            tune.with_parameters(
                trial, config_file=str(out / "config.yaml"), runs_dir=str(out / "runs")
            ),
            {"cpu": _cpus_per_trial(cfg, sweep["space"])},
        )
        if restoring:
            tuner = tune.Tuner.restore(str(experiment), trainable, resume_errored=True)
        else:
            tuner = tune.Tuner(
                trainable,
                param_space=_param_space(sweep["space"], tune),
                tune_config=tune.TuneConfig(
                    metric=sweep["metric"],
                    mode=sweep["mode"],
                    num_samples=sweep["num_samples"],
                    search_alg=tune.search.BasicVariantGenerator(
                        random_state=sweep["seed"],
                        max_concurrent=sweep["max_concurrent_trials"] or 0,
                    ),
                ),
                run_config=tune.RunConfig(
                    name=experiment.name,
                    storage_path=str(out),
                    failure_config=tune.FailureConfig(max_failures=sweep["max_failures"]),
                    callbacks=list(callbacks),
                    verbose=verbose,
                ),
            )
        tuner.fit()
        trials = tune.ExperimentAnalysis(str(experiment)).trials
    finally:
        if started:
            ray.shutdown()
    results = out / "results.csv"
    atomic_write_bytes(results, _results_csv(trials, sweep, out).encode())
    _raise_unless_finished(trials, results)
    return results


def _check_folder(out: Path, experiment: Path, sweep: dict, cfg: dict, resume: bool, tune) -> bool:
    """Whether Tune's state in ``out`` is restored; ValueError for a folder that holds
    another sweep, or none to resume."""
    held = (out / "sweep.yaml").is_file() or experiment.exists()
    if not resume:
        if held:
            raise ValueError(f"{out} already holds a sweep; pass --resume or another -o folder")
        return False
    if not held:
        raise ValueError(f"--resume: no sweep to resume in {out} (no sweep.yaml, no tune/)")
    for name, now in (("sweep.yaml", sweep), ("config.yaml", cfg)):
        saved = read_mapping(out / name) if (out / name).is_file() else now
        changed = _differences(now, saved)
        if changed:
            raise ValueError(
                f"--resume: the {'sweep' if name == 'sweep.yaml' else 'config'} differs from "
                f"{out / name} in {', '.join(changed)}; resume with the same one or use "
                "another -o folder"
            )
    return tune.Tuner.can_restore(str(experiment))


def _differences(now: dict, saved: dict, prefix: str = "") -> list[str]:
    """The dotted keys whose values differ between two mappings."""
    out = []
    for key in sorted(now.keys() | saved.keys(), key=str):
        a, b = now.get(key), saved.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            out += _differences(a, b, f"{prefix}{key}.")
        elif a != b:
            out.append(f"{prefix}{key}")
    return out


def _results_csv(trials, sweep: dict, out: Path) -> str:
    keys = list(sweep["space"])
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["trial", "status", *keys, *METRICS, "best_steps", "run", "error"])
    for t in sorted(trials, key=lambda t: t.trial_id):
        last = t.last_result or {}
        run = out / "runs" / t.trial_id
        writer.writerow(
            [
                t.trial_id,
                t.status,
                *(t.config.get(k) for k in keys),
                *(last.get(m, "") for m in METRICS),
                last.get("best_steps", ""),
                run.relative_to(out) if run.is_dir() else "",
                _error_line(t),
            ]
        )
    return buffer.getvalue()


def _error_line(t) -> str:
    """The last line of a failed trial's traceback ('' if it did not fail)."""
    if t.status != "ERROR" or not t.error_file or not Path(t.error_file).is_file():
        return ""
    lines = [line for line in Path(t.error_file).read_text().splitlines() if line.strip()]
    return lines[-1].strip() if lines else "failed"


def _raise_unless_finished(trials, results: Path) -> None:
    failed = [t for t in trials if t.status == "ERROR"]
    unfinished = [t for t in trials if t.status not in ("TERMINATED", "ERROR")]
    if failed:
        first = failed[0]
        raise SweepIncomplete(
            f"{len(failed)} of {len(trials)} trials failed (trial {first.trial_id}: "
            f"{_error_line(first)}); see {results}",
            interrupted=False,
        )
    if unfinished:
        raise SweepIncomplete(
            f"{len(unfinished)} of {len(trials)} trials did not finish; see {results}",
            interrupted=True,
        )
