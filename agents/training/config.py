"""topo-train's YAML config: defaults, then the file's blocks, every value checked.

Blocks: ``defaults`` (seed, total_timesteps, n_envs, vec_env, checkpoint_every,
device, progress_bar, eval_every, eval_episodes, baselines), ``env`` (keyword arguments of TopoPatrol-v0, checked by
making the env) and ``ppo`` (keyword arguments of sb3-contrib's MaskablePPO, and
``gamma_per_s``: a discount per simulated second that replaces the per-decision
``gamma``, see :mod:`agents.training.semi_mdp`).
YAML is never evaluated: ``policy_kwargs.activation_fn`` is a name from
:data:`ACTIVATIONS`, a decaying ``learning_rate`` is ``{linear: [START, END]}``. The
``ppo`` values MaskablePPO would refuse only once training runs, or would train into
NaN with, are checked here (:data:`_PPO_RULES`, and the
minibatches of a rollout against ``defaults.n_envs``). Errors are ValueErrors naming
the file, the block and the key.

Paths in the ``env`` block (``map``, ``initial_poses``) are read relative to the
YAML's folder (a bundled map's name stays a name unless a file of that name is
there; ``data:`` paths stay as written, read under the data root when the env is
made). :func:`config_for_map` builds the same config for ``topo-train --map M
--agents K``: the committed :data:`DEFAULT_CONFIG` with ``env.map`` and
``env.n_agents`` set; both take ``--set`` overrides (:mod:`.overrides`).

``env.map`` may be a list of maps and ``env.n_agents`` a list of team sizes: with more
than one (map, team size) pair the training envs are TopoPatrolMix-v0
(:class:`topo_gym.mixture.PatrolMixture`, a pair drawn at each reset) and the
evaluations and the report score every pair (:func:`env_grid`, :func:`is_mixture`).
A ``floors`` block instead of ``env.map`` trains on generated floors and scores on
further ones (:mod:`agents.training.floors`).
"""

from __future__ import annotations

import inspect
import re
from pathlib import Path

from agents.seeds import EVALUATION_SEEDS, VALIDATION_BASE
from agents.strategies import POLICIES
from topo_base import data
from topo_base.config import (
    did_you_mean,
    finite_number,
    is_integer,
    read_mapping,
    unknown_key,
)
from topo_gym.maps import reads_as_name

from .floors import FLOOR_KEYS, check_floors
from .overrides import apply_overrides, env_arguments

DEFAULTS = {
    "seed": 0,
    "total_timesteps": 100_000,
    "n_envs": 2,
    "vec_env": "dummy",  # or "subproc"
    "checkpoint_every": 10_000,
    "device": "cpu",
    "progress_bar": True,
    "eval_every": 10_000,  # steps between the evaluations that keep best_model.zip
    "eval_episodes": 3,  # episodes of each evaluation (and of each policy in the report)
    "baselines": ["CR", "SEBS", "TSP"],  # the strategies the report compares the model with
}
#: the config ``topo-train --map M --agents K`` starts from
DEFAULT_CONFIG = Path(__file__).resolve().parents[2] / "configs" / "train" / "default.yaml"
#: most envs (and evaluation episodes) a run may use: the seeds of training, evaluation
#: and report episodes stay in disjoint ranges (agents.training.scores)
MAX_ENVS = 1024
MAX_EPISODES = 10_000
MAX_SEED = VALIDATION_BASE - EVALUATION_SEEDS
#: env arguments that are paths, read relative to the config's folder
PATH_ARGUMENTS = ("map", "initial_poses")
PPO_DEFAULTS = {
    "policy": "MultiInputPolicy",
    "learning_rate": 3e-4,
    "n_steps": 512,
    "batch_size": 256,
    "n_epochs": 10,
    "gamma": 0.9,  # per decision, for a config naming no discount (ours set gamma_per_s)
    "gae_lambda": 0.95,
    "ent_coef": 0.01,
    "clip_range": 0.2,
}
TOP_KEYS = ("defaults", "env", "ppo", "floors", "description")
#: MaskablePPO arguments topo-train sets itself, so a config may not.
SET_BY_TRAIN = ("env", "seed", "device", "tensorboard_log", "verbose", "_init_setup_model")
#: policy_kwargs.activation_fn names -> torch.nn class names
ACTIVATIONS = {"tanh": "Tanh", "relu": "ReLU", "elu": "ELU", "leaky_relu": "LeakyReLU"}
#: ppo keys whose values are checked: (what they must be, the test). These are what
#: MaskablePPO would refuse only once training runs, or would train into NaN with.
_PPO_RULES = {
    **dict.fromkeys(
        ("n_steps", "batch_size", "n_epochs", "stats_window_size"),
        ("a positive integer", lambda v: is_integer(v) and v > 0),
    ),
    **dict.fromkeys(
        ("clip_range", "max_grad_norm"),
        ("a number > 0", lambda v: finite_number(v) and v > 0),
    ),
    "learning_rate": (
        "a number > 0, or {linear: [START, END]} (from START at the first step to END at the "
        "last, START > 0 and END >= 0)",
        lambda v: (finite_number(v) and v > 0) or _is_linear(v),
    ),
    **dict.fromkeys(
        ("ent_coef", "vf_coef"),
        ("a number >= 0", lambda v: finite_number(v) and v >= 0),
    ),
    "gamma": ("a number in (0, 1]", lambda v: finite_number(v) and 0 < v <= 1),
    "gamma_per_s": (
        "a number in (0, 1] (the discount per simulated second) or null",
        lambda v: v is None or (finite_number(v) and 0 < v <= 1),
    ),
    "gae_lambda": ("a number in [0, 1]", lambda v: finite_number(v) and 0 <= v <= 1),
    **dict.fromkeys(
        ("clip_range_vf", "target_kl"),
        ("a number > 0 or null", lambda v: v is None or (finite_number(v) and v > 0)),
    ),
    "normalize_advantage": ("true or false", lambda v: isinstance(v, bool)),
    "rollout_buffer_class": (
        "null (topo-train picks the masked rollout buffer)",
        lambda v: v is None,
    ),
    "rollout_buffer_kwargs": ("a mapping or null", lambda v: v is None or isinstance(v, dict)),
}


def _is_linear(value) -> bool:
    """Whether ``value`` is a linear schedule ``{linear: [start, end]}`` (start > 0, end >= 0)."""
    if not (isinstance(value, dict) and list(value) == ["linear"]):
        return False
    ends = value["linear"]
    return (
        isinstance(ends, list)
        and len(ends) == 2
        and all(finite_number(e) for e in ends)
        and ends[0] > 0
        and ends[1] >= 0
    )


def _block(doc: dict, name: str, where: str) -> dict:
    value = doc.get(name)
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ValueError(f"{where}: '{name}' must be a mapping of key: value, got {value!r}")
    return dict(value)


def ppo_arguments() -> tuple[str, ...] | None:
    """MaskablePPO's keyword arguments a config may set (None without the train extra)."""
    try:
        from sb3_contrib import MaskablePPO
    except ImportError:
        return None
    names = inspect.signature(MaskablePPO.__init__).parameters
    own = tuple(n for n in names if n != "self" and n not in SET_BY_TRAIN)
    return (*own, "gamma_per_s")  # SemiMDPMaskablePPO's (agents.training.semi_mdp)


def _check_defaults(d: dict, where: str) -> None:
    if d["vec_env"] not in ("dummy", "subproc"):
        raise ValueError(f"{where}: vec_env must be dummy or subproc, got {d['vec_env']!r}")
    for key in ("total_timesteps", "n_envs", "checkpoint_every", "eval_every", "eval_episodes"):
        if not is_integer(d[key]) or d[key] < 1:
            raise ValueError(f"{where}: {key} must be a positive integer, got {d[key]!r}")
    for key, most in (("n_envs", MAX_ENVS), ("eval_episodes", MAX_EPISODES)):
        if d[key] > most:
            raise ValueError(f"{where}: {key} must be at most {most}, got {d[key]!r}")
    baselines = d["baselines"]
    names = [n for n in POLICIES if n != "ppo"]
    if not isinstance(baselines, list) or not all(isinstance(b, str) for b in baselines):
        raise ValueError(f"{where}: baselines must be a list of strategy names, got {baselines!r}")
    for b in baselines:
        if b not in names:
            raise ValueError(
                f"{where}: baselines: unknown strategy '{b}'{did_you_mean(b, names)} "
                f"(strategies: {', '.join(names)})"
            )
    if not is_integer(d["seed"]) or not 0 <= d["seed"] < MAX_SEED:
        raise ValueError(
            f"{where}: seed must be an integer 0..{MAX_SEED - 1} (the training, validation "
            f"and report seeds it starts stay apart: agents/seeds.py), got {d['seed']!r}"
        )
    device = d["device"]
    if not isinstance(device, str) or not re.fullmatch(r"cpu|auto|cuda(:\d+)?|mps", device):
        raise ValueError(f"{where}: device must be cpu, cuda, cuda:N, mps or auto, got {device!r}")
    if not isinstance(d["progress_bar"], bool):
        raise ValueError(f"{where}: progress_bar must be true or false, got {d['progress_bar']!r}")


def _check_net_arch(arch, where: str) -> None:
    def layers(value) -> bool:
        return isinstance(value, list) and all(is_integer(n) and n > 0 for n in value)

    if layers(arch):
        return
    if isinstance(arch, dict) and set(arch) <= {"pi", "vf"} and all(map(layers, arch.values())):
        return
    raise ValueError(
        f"{where}: net_arch must be a list of layer sizes ([64, 64]) or "
        f"{{pi: [64, 64], vf: [64, 64]}}, got {arch!r}"
    )


def _check_ppo(ppo: dict, where: str) -> None:
    known = ppo_arguments()
    if known is not None:
        for key in ppo:
            if key not in known:
                raise unknown_key(where, key, known)
    if not isinstance(ppo["policy"], str):
        raise ValueError(f"{where}: policy must be a policy name, got {ppo['policy']!r}")
    for key, value in ppo.items():
        if key in _PPO_RULES and not _PPO_RULES[key][1](value):
            raise ValueError(f"{where}: {key} must be {_PPO_RULES[key][0]}, got {value!r}")
    if ppo.get("normalize_advantage", True) and ppo.get("batch_size") == 1:
        raise ValueError(
            f"{where}: batch_size must be >= 2 with normalize_advantage (the advantages of "
            "a batch of one have no spread), got 1"
        )
    kwargs = ppo.get("policy_kwargs")
    if kwargs is None:
        return
    if not isinstance(kwargs, dict):
        raise ValueError(f"{where}: policy_kwargs must be a mapping, got {kwargs!r}")
    if "net_arch" in kwargs:
        _check_net_arch(kwargs["net_arch"], f"{where}: policy_kwargs")
    act = kwargs.get("activation_fn")
    if act is not None and act not in ACTIVATIONS:
        raise ValueError(
            f"{where}: policy_kwargs: activation_fn must be one of "
            f"{', '.join(ACTIVATIONS)}, got {act!r}"
        )


def _check_rollout(ppo: dict, n_envs: int, where: str) -> None:
    """The minibatches of a rollout (``n_steps * n_envs`` steps, cut into ``batch_size``
    pieces, the last one the remainder): none larger than the rollout, and with
    normalize_advantage none of one step (SB3 divides by the advantages' std, NaN for
    one value, and the policy's logits turn NaN at the next rollout)."""
    n_steps, batch = ppo["n_steps"], ppo["batch_size"]
    rollout = n_steps * n_envs
    sizes = f"n_steps * defaults.n_envs (the rollout, {n_steps} * {n_envs} = {rollout})"
    normalize = ppo.get("normalize_advantage", True)
    if normalize and rollout < 2:
        raise ValueError(
            f"{where}: {sizes} must be >= 2 with normalize_advantage (advantages normalised "
            "over one step are NaN); raise n_steps or n_envs, or set normalize_advantage: false"
        )
    if batch > rollout:
        raise ValueError(
            f"{where}: batch_size must be at most {sizes}, got {batch}; lower batch_size or "
            "raise n_steps"
        )
    if normalize and rollout % batch == 1:
        raise ValueError(
            f"{where}: batch_size {batch} leaves a last minibatch of one step of each rollout "
            f"of n_steps * defaults.n_envs = {n_steps} * {n_envs} = {rollout} (advantages "
            f"normalised over one step are NaN); pick a batch_size that divides {rollout} "
            "or leaves at least 2"
        )


def load_config(path: str | Path, overrides: dict | None = None) -> dict:
    """The resolved config of a YAML file: defaults, then the file's blocks, then the
    ``--set`` ``overrides`` ({dotted key: value}); unknown keys refused, env paths read
    relative to the file."""
    path = Path(path)
    doc = read_mapping(path)
    where = f"{path} with --set" if overrides else str(path)
    return _resolved(apply_overrides(doc, overrides or {}, _blocks()), where, path.parent)


def run_config(policy: str) -> tuple[Path, dict] | None:
    """The config of the run a ``ppo:PATH`` model was saved in (``config.yaml`` in its
    folder), loaded and checked, with its file; None for a strategy or a model saved
    without one."""
    if not policy.startswith("ppo:"):
        return None
    path = Path(policy[len("ppo:") :]).parent / "config.yaml"
    return (path, load_config(path)) if path.is_file() else None


def config_for_map(
    map_arg: str | list[str], n_agents: int | list[int], overrides: dict | None = None
) -> dict:
    """The config of ``topo-train --map MAP [--map MAP2 ...] --agents K [K2 ...]``:
    :data:`DEFAULT_CONFIG` with ``env.map`` (relative to the working folder) and
    ``env.n_agents`` set (a list each when several are given), then the ``--set``
    ``overrides``. Errors name the options."""
    maps = map_arg if isinstance(map_arg, list) else [map_arg]
    sizes = n_agents if isinstance(n_agents, list) else [n_agents]
    doc = read_mapping(DEFAULT_CONFIG)
    env = dict(doc.get("env") or {})
    env["map"] = maps[0] if len(maps) == 1 else list(maps)
    env["n_agents"] = sizes[0] if len(sizes) == 1 else list(sizes)
    doc["env"] = env
    names = ", ".join(Path(m).stem for m in maps)
    teams = ", ".join(map(str, sizes))
    doc["description"] = f"MaskablePPO, {teams} agents on {names} (--map)"
    where = "--map/--agents/--set" if overrides else "--map/--agents"
    return _resolved(apply_overrides(doc, overrides or {}, _blocks()), where, Path.cwd())


def env_paths(env: dict, folder: Path) -> dict:
    """``env`` with its relative paths (:data:`PATH_ARGUMENTS`, each map of a list of
    maps too) made absolute from ``folder``; ``data:`` paths, absolute ones and bundled
    map names stay as given (a file of a bundled map's name in ``folder`` wins over the
    bundled map)."""
    out = dict(env)
    for key in PATH_ARGUMENTS:
        if key not in out:
            continue
        value = out[key]
        if isinstance(value, list) and key == "map":
            out[key] = [_path_from(key, m, folder) for m in value]
        else:
            out[key] = _path_from(key, value, folder)
    return out


def _path_from(key: str, text, folder: Path):
    """One path argument read from ``folder`` (see :func:`env_paths`)."""
    if not isinstance(text, str) or text.startswith(data.PREFIX) or Path(text).is_absolute():
        return text
    candidate = folder / text
    if key == "map" and not candidate.exists() and reads_as_name(text):
        return text  # a bundled map's name (or a misspelt one: the env has a did-you-mean)
    return str(candidate.resolve())


def env_kwargs(env: dict) -> dict:
    """Keyword arguments for TopoPatrol-v0 from a checked ``env`` block: ``data:`` paths
    (each map of a list of maps too) read under the data root."""
    out = dict(env)
    for key in PATH_ARGUMENTS:
        value = out.get(key)
        if isinstance(value, str):
            out[key] = data.expand(value)
        elif isinstance(value, list):
            out[key] = [data.expand(v) if isinstance(v, str) else v for v in value]
    return out


def env_grid(env: dict) -> tuple[list, list]:
    """The maps and team sizes of an ``env`` block, each as a list (a single value, or
    none: the env's default, as a list of one)."""
    maps, sizes = env.get("map"), env.get("n_agents", 1)
    return (maps if isinstance(maps, list) else [maps]), (
        sizes if isinstance(sizes, list) else [sizes]
    )


def is_mixture(env: dict) -> bool:
    """Whether an ``env`` block trains on more than one (map, team size) pair: its envs
    are then TopoPatrolMix-v0 (:class:`topo_gym.mixture.PatrolMixture`)."""
    maps, sizes = env_grid(env)
    return len(maps) * len(sizes) > 1


def _check_lists(env: dict, where: str) -> dict:
    """``env`` with ``env.map`` and ``env.n_agents`` checked where they are lists:
    non-empty, of names or paths and of team sizes, each once (the values themselves are
    checked by making the envs); a list of one becomes its value (a single-pair run)."""
    env = dict(env)
    for key, what, ok in (
        ("map", "map names or paths", lambda v: isinstance(v, str)),
        ("n_agents", "team sizes", lambda v: is_integer(v) and v >= 1),
    ):
        value = env.get(key)
        if not isinstance(value, list):
            continue
        if not value or not all(map(ok, value)):
            raise ValueError(
                f"{where}: env: {key} must be one value or a non-empty list of {what}, "
                f"got {value!r}"
            )
        for v in value:
            if value.count(v) > 1:
                raise ValueError(f"{where}: env: {key}: {v!r} is given twice; give it once")
        if len(value) == 1:
            env[key] = value[0]
    return env


def _blocks() -> dict:
    """The blocks ``--set`` may name and their keys (None: MaskablePPO's, unknown without
    the train extra), False for a plain value."""
    return {
        "defaults": tuple(DEFAULTS),
        "env": env_arguments(),
        "ppo": ppo_arguments(),
        "floors": FLOOR_KEYS,
        "description": False,
    }


def _resolved(doc: dict, where: str, folder: Path) -> dict:
    """The checked config of a mapping; ``where`` names its source in errors."""
    for key in doc:
        if key not in TOP_KEYS:
            raise unknown_key(where, key, TOP_KEYS)
    defaults = {**DEFAULTS, "baselines": list(DEFAULTS["baselines"])}
    for key, value in _block(doc, "defaults", where).items():
        if key not in DEFAULTS:
            raise unknown_key(f"{where}: defaults", key, DEFAULTS)
        defaults[key] = value
    _check_defaults(defaults, f"{where}: defaults")
    ppo = dict(PPO_DEFAULTS)
    ppo.update(_block(doc, "ppo", where))
    _check_ppo(ppo, f"{where}: ppo")
    _check_rollout(ppo, defaults["n_envs"], f"{where}: ppo")
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise ValueError(f"{where}: description must be text, got {description!r}")
    env = _block(doc, "env", where)
    for key in env:
        if key not in env_arguments():
            raise unknown_key(f"{where}: env", key, env_arguments())
    env = _check_lists(env, where)
    out = {"description": description, "defaults": defaults, "env": env_paths(env, folder)}
    if doc.get("floors") is not None:
        if "map" in env:
            raise ValueError(f"{where}: env: map and floors both give the training maps; keep one")
        out["floors"] = check_floors(doc["floors"], where, folder)
    out["ppo"] = ppo
    return out


def policy_arguments(ppo: dict) -> dict:
    """MaskablePPO keyword arguments from a checked ``ppo`` block (activation names and
    ``learning_rate: {linear: [start, end]}`` resolved: SB3's LinearSchedule over the run's
    steps, which a resumed run continues where it stopped)."""
    args = {k: v for k, v in ppo.items() if k != "policy"}
    if isinstance(args.get("learning_rate"), dict):
        from stable_baselines3.common.utils import LinearSchedule

        start, end = args["learning_rate"]["linear"]
        args["learning_rate"] = LinearSchedule(float(start), float(end), 1.0)
    kwargs = args.get("policy_kwargs")
    if kwargs and kwargs.get("activation_fn") is not None:
        import torch.nn

        kwargs = dict(kwargs)
        kwargs["activation_fn"] = getattr(torch.nn, ACTIVATIONS[kwargs["activation_fn"]])
        args["policy_kwargs"] = kwargs
    return args
