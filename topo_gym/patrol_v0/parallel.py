"""patrol_v0's Parallel env: the agents at a vertex decide together, then time runs to
the next arrival(s)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from pettingzoo import ParallelEnv

from .team import NAME, PatrolTeam


class PatrolParallelEnv(PatrolTeam, ParallelEnv):
    """TopoPatrol-v0 as a PettingZoo Parallel env (``patrol_v0.parallel_env()``).

    ``step(actions)`` takes the actions of the agents standing at a vertex (those
    with ``info["deciding"]`` True, all at the same tick), sends them off in id
    order, and runs the clock to the next arrival(s). Every standing agent must
    have an action (checked, like ``TopoPatrolEnv.step`` checks it, before any
    agent moves); the actions of agents in transit are ignored and may be left out.
    The team's reward for the time that passed goes to every agent.

    Every returned dict holds every live agent. A standing agent gets its current
    observation (all standing agents' are taken before any of them departs) with
    the legal directions as ``action_mask``; an agent in transit the observation it
    last chose on with an all-zero ``action_mask``, and ``info["deciding"]`` False
    with its ``destination`` and ``arrival_time`` (seconds). Every info has ``dt``,
    the simulated seconds the step advanced. At the horizon every
    agent is truncated, gets ``info["metrics"]``, and ``agents`` becomes empty.
    A step costs O(agents) (O(1) per agent in the vertices). See
    :mod:`topo_gym.patrol_v0` for the spaces, rewards and arguments.
    """

    def __init__(self, **kwargs: Any):
        PatrolTeam.__init__(self, **kwargs)
        self._deciding: list[int] = []

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, dict], dict[str, dict]]:
        """Reset the composed env (same seed, same episode); every agent stands at its start."""
        self._reset_gym(seed, options)
        self._deciding = list(range(self.n_agents))
        observations, infos = {}, {}
        for a, name in enumerate(self.possible_agents):
            observations[name], infos[name] = self._standing_view(a)
        return observations, infos

    def step(self, actions: Mapping[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        """Decide for the standing agents; returns (observations, rewards, terminations,
        truncations, infos), each keyed by every agent live before the step."""
        self._require_started()
        if not self.agents:
            raise RuntimeError(f"{NAME}: the episode is over; call reset()")
        if not isinstance(actions, Mapping):
            raise ValueError(
                f"{NAME}: step(actions) takes a dict of agent name -> action, got {actions!r}"
            )
        for name in actions:
            self.agent_index(name)
        sim = self.gym_env.sim
        for a in self._deciding:
            name = self.possible_agents[a]
            if name not in actions:
                raise ValueError(
                    f"{NAME}: no action for {name}, which stands at vertex {sim.position[a]} "
                    f"and must decide (agents in transit may be left out)"
                )
            self._check_action(name, actions[name], sim.position[a])
        reward, departed = 0.0, sim.tick
        for a in self._deciding:  # the simulator's current() order: ascending ids
            obs, r, _, truncated, info = self.gym_env.step(actions[self.possible_agents[a]])
            reward += r
        live = self.agents
        self._deciding = [] if truncated else [a for a in range(self.n_agents) if not sim.moving[a]]
        standing = set(self._deciding)
        focus = info["agent"]
        observations, infos = {}, {}
        for name in live:
            a = self.agent_index(name)
            if a not in standing:
                observations[name], infos[name] = self._transit_view(a)
            elif a == focus:  # the composed env's own view of the next agent to decide
                observations[name], infos[name] = self._standing_view(a, obs, info)
            else:
                observations[name], infos[name] = self._standing_view(a)
        dt = (sim.tick - departed) * self.seconds_per_tick
        for name in live:
            infos[name]["dt"] = dt
            if truncated:
                infos[name]["metrics"] = dict(info["metrics"])
        if truncated:
            self.agents = []
        rewards = dict.fromkeys(live, reward)
        terminations = dict.fromkeys(live, False)
        truncations = dict.fromkeys(live, truncated)
        return observations, rewards, terminations, truncations, infos
