"""topo-train's YAML config: defaults, then the file's blocks, every value checked.

Blocks: ``defaults`` (seed, total_timesteps, n_envs, vec_env, checkpoint_every,
device, progress_bar), ``env`` (keyword arguments of TopoPatrol-v0, checked by
making the env) and ``ppo`` (keyword arguments of sb3-contrib's MaskablePPO).
YAML is never evaluated: ``policy_kwargs.activation_fn`` is a name from
:data:`ACTIVATIONS`. The ``ppo`` values MaskablePPO would refuse only once training
runs, or would train into NaN with, are checked here (:data:`_PPO_RULES`, and the
minibatches of a rollout against ``defaults.n_envs``). Errors are ValueErrors naming
the file, the block and the key.
"""

from __future__ import annotations

import inspect
import re
from pathlib import Path

from topo_base.config import finite_number, is_integer, read_mapping, unknown_key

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
        ("learning_rate", "clip_range", "max_grad_norm"),
        ("a number > 0", lambda v: finite_number(v) and v > 0),
    ),
    **dict.fromkeys(
        ("ent_coef", "vf_coef"),
        ("a number >= 0", lambda v: finite_number(v) and v >= 0),
    ),
    "gamma": ("a number in (0, 1]", lambda v: finite_number(v) and 0 < v <= 1),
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


def _block(doc: dict, name: str, path: Path) -> dict:
    value = doc.get(name)
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ValueError(f"{path}: '{name}' must be a mapping of key: value, got {value!r}")
    return dict(value)


def ppo_arguments() -> tuple[str, ...] | None:
    """MaskablePPO's keyword arguments a config may set (None without the train extra)."""
    try:
        from sb3_contrib import MaskablePPO
    except ImportError:
        return None
    names = inspect.signature(MaskablePPO.__init__).parameters
    return tuple(n for n in names if n != "self" and n not in SET_BY_TRAIN)


def _check_defaults(d: dict, where: str) -> None:
    if d["vec_env"] not in ("dummy", "subproc"):
        raise ValueError(f"{where}: vec_env must be dummy or subproc, got {d['vec_env']!r}")
    for key in ("total_timesteps", "n_envs", "checkpoint_every"):
        if not is_integer(d[key]) or d[key] < 1:
            raise ValueError(f"{where}: {key} must be a positive integer, got {d[key]!r}")
    if not is_integer(d["seed"]) or d["seed"] < 0:
        raise ValueError(f"{where}: seed must be an integer >= 0, got {d['seed']!r}")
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


def load_config(path: str | Path) -> dict:
    """The resolved config: defaults, then the file's blocks; unknown keys refused."""
    path = Path(path)
    doc = read_mapping(path)
    for key in doc:
        if key not in TOP_KEYS:
            raise unknown_key(str(path), key, TOP_KEYS)
    defaults = dict(DEFAULTS)
    for key, value in _block(doc, "defaults", path).items():
        if key not in DEFAULTS:
            raise unknown_key(f"{path}: defaults", key, DEFAULTS)
        defaults[key] = value
    _check_defaults(defaults, f"{path}: defaults")
    ppo = dict(PPO_DEFAULTS)
    ppo.update(_block(doc, "ppo", path))
    _check_ppo(ppo, f"{path}: ppo")
    _check_rollout(ppo, defaults["n_envs"], f"{path}: ppo")
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise ValueError(f"{path}: description must be text, got {description!r}")
    return {
        "description": description,
        "defaults": defaults,
        "env": _block(doc, "env", path),
        "ppo": ppo,
    }


def policy_arguments(ppo: dict) -> dict:
    """MaskablePPO keyword arguments from a checked ``ppo`` block (activation names resolved)."""
    args = {k: v for k, v in ppo.items() if k != "policy"}
    kwargs = args.get("policy_kwargs")
    if kwargs and kwargs.get("activation_fn") is not None:
        import torch.nn

        kwargs = dict(kwargs)
        kwargs["activation_fn"] = getattr(torch.nn, ACTIVATIONS[kwargs["activation_fn"]])
        args["policy_kwargs"] = kwargs
    return args
