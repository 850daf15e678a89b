"""``--set block.key=value`` on a training config: dotted keys into its blocks.

``defaults.total_timesteps=5000``, ``ppo.learning_rate=1e-4``, ``env.horizon=600``,
``ppo.policy_kwargs.net_arch=[32, 32]`` (a key inside a mapping value),
``description=...``. Values are typed YAML (:func:`topo_base.cli.parse_set`); the
keys are checked here (unknown ones get a did-you-mean, naming the ``--set`` item),
the values by the config's own checks.
"""

from __future__ import annotations

import copy
import inspect

from topo_base.config import did_you_mean
from topo_gym.env import TopoPatrolEnv

__all__ = ["apply_overrides", "env_arguments"]


def env_arguments() -> list[str]:
    """The keyword arguments of TopoPatrol-v0 an ``env`` block may give."""
    params = inspect.signature(TopoPatrolEnv.__init__).parameters
    return [p for p in params if p not in ("self", "unknown")]


def _unknown(item: str, key: str, known) -> ValueError:
    known = list(known)
    return ValueError(
        f"--set {item}: unknown key '{key}'{did_you_mean(key, known)} (known: {', '.join(known)})"
    )


def apply_overrides(doc: dict, overrides: dict, blocks: dict) -> dict:
    """A copy of the config mapping ``doc`` with ``overrides`` ({dotted key: value}) set.

    ``blocks`` maps each block name to the keys it may hold (None: any, checked later);
    a key naming no block, or no key of its block, is a ValueError naming the item."""
    out = copy.deepcopy(doc)
    for dotted, value in overrides.items():
        parts = dotted.split(".")
        block = parts[0]
        if block not in blocks:
            raise _unknown(dotted, block, blocks)
        if blocks[block] is False:  # a plain value, not a block
            if len(parts) > 1:
                raise ValueError(f"--set {dotted}: '{block}' is a value; give --set {block}=...")
            out[block] = value
            continue
        if len(parts) < 2 or not all(parts[1:]):
            raise ValueError(
                f"--set {dotted}: name a key of the '{block}' block, e.g. --set {block}.KEY=VALUE"
            )
        known = blocks[block]
        if known is not None and parts[1] not in known:
            raise _unknown(dotted, parts[1], known)
        target = out.get(block)
        if target is None:
            target = out[block] = {}
        if not isinstance(target, dict):
            raise ValueError(f"--set {dotted}: '{block}' is not a mapping in the config")
        for depth, key in enumerate(parts[1:-1], start=1):
            inner = target.get(key)
            if inner is None:
                inner = target[key] = {}
            if not isinstance(inner, dict):
                shown = ".".join(parts[: depth + 1])
                raise ValueError(
                    f"--set {dotted}: {shown} is {inner!r}, not a mapping; set {shown} instead"
                )
            target = inner
        target[parts[-1]] = value
    return out
