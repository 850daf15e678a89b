"""The policy interface every strategy implements, learned or hand-written.

A policy acts through the env: at each decision it gets the observation and
info of the agent standing at a vertex (``info["agent"]``, ``info["vertex"]``)
and may read, never write, the simulator's state through ``env.unwrapped``:

- ``env.unwrapped.layout``: the graph as slot tables (``slot_neighbor[v][k]``,
  ``slot_weight[v][k]`` in pixel steps, ``mask``, ``degrees``, ``positions``,
  ``graph`` the TopoGraph), see :mod:`topo_gym.layout` (graph algorithms over it:
  :mod:`topo_gym.algorithms`);
- ``env.unwrapped.sim``: ``tick`` (pixel steps), ``last_visit`` (shared table,
  ticks), ``own_last_visit[agent]`` (the agent's own table), ``position``,
  ``destination`` and ``moving`` per agent (a moving agent has announced its
  destination), ``heading[v]`` (agents on their way to v), ``current()`` (the agent
  deciding now) and ``next_arrival()`` (the agent arriving next);
- ``env.unwrapped.seconds_per_tick`` (idleness in seconds = ticks x that).

Each policy keeps its per-agent state (planned routes) itself and draws every
random choice from the generator seeded in :meth:`Policy.reset`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from topo_gym.algorithms import slot_to


class Policy:
    """Base class: ``reset(env, seed)`` after each ``env.reset``, then ``act`` per decision."""

    name: str = "policy"
    #: True if the strategy uses the shared (communicated) idleness table
    communicates: bool = False

    def __init__(self, **params: Any):
        if params:
            raise ValueError(f"{self.name}: unknown parameters {sorted(params)}")
        self.rng = np.random.default_rng(0)

    def reset(self, env, seed: int | None = None) -> None:
        """Start of an episode: reseed and rebuild per-episode state."""
        self.rng = np.random.default_rng(seed)
        self.env = env.unwrapped
        self.layout = self.env.layout
        self.sim = self.env.sim

    def act(self, obs: dict, info: dict) -> int:
        """The direction slot (0..7) for agent ``info["agent"]`` at ``info["vertex"]``."""
        raise NotImplementedError

    # ---- helpers shared by the strategies ------------------------------------------
    def slot_to(self, v: int, u: int) -> int:
        """The slot of the edge v -> u (the cheapest if several, see
        :func:`topo_gym.algorithms.slot_to`)."""
        k = slot_to(self.layout, v, u)
        if k < 0:
            raise ValueError(f"{self.name}: no edge from vertex {v} to {u}")
        return k


def run_episode(env, policy: Policy, seed: int) -> dict:
    """One episode of ``policy`` on ``env`` from ``env.reset(seed=seed)``; returns the metrics."""
    obs, info = env.reset(seed=seed)
    policy.reset(env, seed)
    truncated = terminated = False
    while not (truncated or terminated):
        obs, _, terminated, truncated, info = env.step(policy.act(obs, info))
    return info["metrics"]


# ---- shared by the strategies -------------------------------------------------------
def pick_best(rng: np.random.Generator, candidates, scores, atol: float = 1e-12):
    """The candidate with the highest score; ties (within ``atol``) uniform with ``rng``."""
    scores = np.asarray(scores, dtype=float)
    tied = np.flatnonzero(np.abs(scores - scores.max()) <= atol)
    if len(tied) == 1:
        return candidates[int(tied[0])]
    return candidates[int(tied[int(rng.integers(len(tied)))])]
