"""Scoring policies on a training run's envs (one per (map, team size) pair): the episodes of the evaluation callback
(best_model.zip) and of the run's report, each on seeds disjoint from training's.

The seeds of each kind of episode are in disjoint ranges: :mod:`agents.seeds`.
"""

from __future__ import annotations

import numpy as np

from agents.seeds import REPORT_BASE, TRAINING_BASE, VALIDATION_BASE
from agents.strategies import Policy, run_episode
from topo_gym.env import TopoPatrolEnv
from topo_gym.maps import MapSource

from .config import env_grid, env_kwargs

__all__ = [
    "REPORT_BASE",
    "TRAINING_BASE",
    "VALIDATION_BASE",
    "eval_envs",
    "make_eval_env",
    "mean_metrics",
    "report_seeds",
    "score",
    "training_seeds",
    "validation_seeds",
]


def training_seeds(defaults: dict) -> list[int]:
    """The seeds the training envs reset from."""
    return [defaults["seed"] + TRAINING_BASE + i for i in range(defaults["n_envs"])]


def validation_seeds(defaults: dict) -> list[int]:
    """The seeds of the evaluations that keep best_model.zip."""
    return [defaults["seed"] + VALIDATION_BASE + j for j in range(defaults["eval_episodes"])]


def report_seeds(defaults: dict) -> list[int]:
    """The seeds of the report's episodes (every policy on the same ones)."""
    return [defaults["seed"] + REPORT_BASE + j for j in range(defaults["eval_episodes"])]


def make_eval_env(
    env: dict, source: MapSource, render_mode: str | None = None, n_agents: int | None = None
) -> TopoPatrolEnv:
    """The env of a checked ``env`` block on the resolved map ``source`` (with ``n_agents``
    agents if given, else the block's single team size), without a visit log (the
    metrics come from the simulator's counters)."""
    kwargs = {**env_kwargs(env), "map": source, "keep_log": False, "render_mode": render_mode}
    if n_agents is not None:
        kwargs["n_agents"] = n_agents
    return TopoPatrolEnv(**kwargs)


def eval_envs(env: dict, sources: list[MapSource]) -> list[TopoPatrolEnv]:
    """One :func:`make_eval_env` per (map, team size) pair of a checked ``env`` block
    (``sources``: its maps, resolved, in order), map by map, team sizes in order."""
    _, sizes = env_grid(env)
    return [make_eval_env(env, s, n_agents=k) for s in sources for k in sizes]


def score(env: TopoPatrolEnv, policy: Policy, seeds: list[int]) -> list[dict]:
    """The metrics of one episode of ``policy`` on ``env`` from each seed."""
    return [dict(run_episode(env, policy, s)) for s in seeds]


def mean_metrics(runs: list[dict], key: str) -> float:
    """The mean of metric ``key`` over episodes."""
    return float(np.mean([r[key] for r in runs]))
