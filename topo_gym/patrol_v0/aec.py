"""patrol_v0's AEC env: the semi-MDP of TopoPatrol-v0 with named agents taking turns."""

from __future__ import annotations

from typing import Any

from pettingzoo import AECEnv

from .team import NAME, PatrolTeam


class PatrolAECEnv(PatrolTeam, AECEnv):
    """TopoPatrol-v0 as a PettingZoo AEC env (``patrol_v0.env()`` wraps it in
    PettingZoo's OrderEnforcingWrapper; ``patrol_v0.raw_env`` is this class).

    Turns follow the simulation, not a cycle: ``agent_selection`` is the agent
    standing at a vertex that must decide now (the simulator's ``current()``, the
    lowest id among agents arriving at the same tick). ``step(action)`` sends it
    along that direction and runs the clock to the next arrival of any agent, as
    ``TopoPatrolEnv.step`` does (same checks, same errors); each step's reward,
    the team's reward for the time that passed, goes to every agent.

    ``observe(agent)`` and ``infos[agent]`` are fresh for ``agent_selection``; for
    every other agent they are those of its last turn (``reset()`` counts as one):
    once it has left its vertex (in transit), the observation it chose on with an all-zero
    ``action_mask``, and an info with ``deciding`` False, its ``destination`` and
    ``arrival_time`` (seconds). A step costs O(1) in the vertices and O(agents) for
    the reward dicts PettingZoo asks for.

    At the horizon every agent is truncated at once and its info carries
    ``"metrics"``; each then takes its final ``step(None)`` (agents in id order).
    See :mod:`topo_gym.patrol_v0` for the spaces, rewards and arguments.
    """

    def __init__(self, **kwargs: Any):
        PatrolTeam.__init__(self, **kwargs)

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> None:
        """Reset the composed env (same seed, same episode); every agent stands at its start."""
        self._reset_gym(seed, options)
        self.rewards = dict.fromkeys(self.agents, 0.0)
        self._cumulative_rewards = dict.fromkeys(self.agents, 0.0)
        self.terminations = dict.fromkeys(self.agents, False)
        self.truncations = dict.fromkeys(self.agents, False)
        self.infos = {}
        self._views = []
        for a, name in enumerate(self.possible_agents):
            view, self.infos[name] = self._standing_view(a)
            self._views.append(view)
        self.agent_selection = self.possible_agents[self.gym_env.sim.current()]

    def observe(self, agent: str) -> dict[str, Any]:
        """``{"observation": ..., "action_mask": ...}`` of ``agent`` (see the class doc)."""
        self._require_started()
        return self._views[self.agent_index(agent)]

    def step(self, action: Any) -> None:
        """Act for ``agent_selection``; ``None`` (only) once it is truncated."""
        self._require_started()
        if not self.agents:
            raise RuntimeError(f"{NAME}: the episode is over; call reset()")
        agent = self.agent_selection
        if self.terminations[agent] or self.truncations[agent]:
            self._was_dead_step(action)
            return
        a = self.agent_index(agent)
        obs, reward, _, truncated, info = self.gym_env.step(action)  # checks the action
        self._views[a], self.infos[agent] = self._transit_view(a)
        self._cumulative_rewards[agent] = 0.0
        self.rewards = dict.fromkeys(self.agents, reward)
        self._accumulate_rewards()
        if truncated:
            metrics = info["metrics"]
            for name in self.agents:
                i = self.agent_index(name)
                self._views[i], self.infos[name] = self._transit_view(i)
                self.infos[name]["metrics"] = dict(metrics)
                self.truncations[name] = True
            self.agent_selection = self.agents[0]
            return
        nxt = info["agent"]
        self._views[nxt], self.infos[self.possible_agents[nxt]] = self._standing_view(
            nxt, obs, info
        )
        self.agent_selection = self.possible_agents[nxt]
