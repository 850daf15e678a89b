"""What the AEC and the Parallel patrol_v0 envs share: one composed TopoPatrolEnv, the
agent names and spaces, and the per-agent views (observation, info) of the team.

An agent stands at a vertex (it decides: its current view, the legal directions as the
``action_mask``, ``info["deciding"]`` True) or is in transit along an edge (the
observation it chose on, an all-zero ``action_mask``, ``info["deciding"]`` False and
its ``destination`` and ``arrival_time``). Building a view is O(1) in the number of
vertices (O(V) with ``observation="global"``, as the Gymnasium env's step).
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
from gymnasium import logger, spaces

from extraction.graph import DIRECTIONS

from ..env import RESET_OPTIONS, TopoPatrolEnv
from ..layout import ACTION_RULE, N_SLOTS, Layout, action_index
from ..sim import PatrolSim

NAME = "patrol_v0"
AGENT_PREFIX = "agent_"


class PatrolTeam:
    """The team of a composed :class:`~topo_gym.env.TopoPatrolEnv` as named agents.

    ``gym_env`` is the composed env (read-only for users); ``layout``, ``sim``,
    ``seconds_per_tick`` and the other properties are its own, so the strategies of
    ``agents.strategies`` read ``env.unwrapped`` as they read the Gymnasium env.
    """

    metadata = {
        "name": NAME,
        "render_modes": list(TopoPatrolEnv.metadata["render_modes"]),
        "render_fps": TopoPatrolEnv.metadata["render_fps"],
        # the AEC env's turns follow arrivals, not a cycle: PettingZoo's aec_to_parallel
        # would be wrong; use patrol_v0.parallel_env
        "is_parallelizable": False,
    }

    def __init__(self, **kwargs: Any):
        self.gym_env = TopoPatrolEnv(**kwargs)  # its own checks: the same ValueErrors
        n = self.gym_env.n_agents
        self.possible_agents: list[str] = [f"{AGENT_PREFIX}{i}" for i in range(n)]
        self.agents: list[str] = []
        self._index = {name: i for i, name in enumerate(self.possible_agents)}
        inner = self.gym_env.observation_space
        mask = spaces.Box(0, 1, (N_SLOTS,), np.int8)
        self.observation_spaces = {
            name: spaces.Dict({"observation": copy.deepcopy(inner), "action_mask": mask})
            for name in self.possible_agents
        }
        self.action_spaces = {name: spaces.Discrete(N_SLOTS) for name in self.possible_agents}
        self.render_mode = self.gym_env.render_mode
        self._started = False
        # per agent, the "observation" part of the view it last decided on
        self._last_obs: list[dict[str, np.ndarray]] = [{} for _ in range(n)]

    # ---- PettingZoo spaces --------------------------------------------------------
    def observation_space(self, agent: str) -> spaces.Dict:
        """``Dict(observation=<TopoPatrol-v0's observation space>, action_mask=Box int8 (8,))``."""
        self.agent_index(agent)
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        """``Discrete(8)``: the compass directions N NE E SE S SW W NW."""
        self.agent_index(agent)
        return self.action_spaces[agent]

    def agent_index(self, agent: str) -> int:
        """The simulator's index of ``agent`` ("agent_3" -> 3); ValueError for unknown names."""
        index = self._index.get(agent) if isinstance(agent, str) else None
        if index is None:
            shown = ", ".join(self.possible_agents[:4]) + (
                ", ..." if len(self.possible_agents) > 4 else ""
            )
            raise ValueError(f"{NAME}: unknown agent {agent!r} (agents: {shown})")
        return index

    # ---- the composed env's state, as the strategies read it ----------------------
    @property
    def layout(self) -> Layout:
        return self.gym_env.layout

    @property
    def sim(self) -> PatrolSim:
        return self.gym_env.sim

    @property
    def seconds_per_tick(self) -> float:
        return self.gym_env.seconds_per_tick

    @property
    def speed(self) -> float:
        return self.gym_env.speed

    @property
    def map_name(self) -> str:
        return self.gym_env.map_name

    @property
    def keep_log(self) -> bool:
        return self.gym_env.keep_log

    @property
    def horizon(self) -> float:
        return self.gym_env.horizon

    @property
    def n_agents(self) -> int:
        return self.gym_env.n_agents

    @property
    def np_random(self) -> np.random.Generator:
        """The generator seeded by ``reset(seed=...)`` (the composed env's)."""
        return self.gym_env.np_random

    def metrics(self) -> dict[str, float]:
        """Every metric over [warmup, now] (see ``TopoPatrolEnv.metrics``)."""
        return self.gym_env.metrics()

    def render(self):
        """The composed env's frame (``render_mode`` "rgb_array" or "ansi")."""
        return self.gym_env.render()

    def close(self) -> None:
        self.gym_env.close()

    # ---- episode helpers --------------------------------------------------------------
    def _reset_gym(self, seed: int | None, options: dict[str, Any] | None) -> None:
        """Reset the composed env; reset options it does not know are left out with a
        warning (PettingZoo's api_test passes ``options={"options": 1}``)."""
        if isinstance(options, dict):
            unknown = [k for k in options if k not in RESET_OPTIONS]
            if unknown:
                logger.warn(
                    f"{NAME}: reset options {unknown} ignored (known: {', '.join(RESET_OPTIONS)})"
                )
                options = {k: v for k, v in options.items() if k in RESET_OPTIONS}
        self.gym_env.reset(seed=seed, options=options)
        self._started = True
        self.agents = self.possible_agents[:]

    def _require_started(self) -> None:
        if not self._started:
            raise RuntimeError(f"{NAME}: the episode is not started; call reset()")

    def _standing_view(
        self, agent: int, obs: dict | None = None, info: dict | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """(observation, info) of an agent at a vertex; ``obs``/``info`` the composed env's
        for it if already computed. Remembers the observation for its transit."""
        env = self.gym_env
        obs = env._observation(agent) if obs is None else obs
        info = env._info(agent) if info is None else info
        mask = info["action_mask"].astype(np.int8)
        info["action_mask"] = mask
        info["deciding"] = True
        self._last_obs[agent] = obs
        return {"observation": obs, "action_mask": mask}, info

    def _transit_view(self, agent: int) -> tuple[dict[str, Any], dict[str, Any]]:
        """(observation, info) of an agent on its way: the observation it chose on, no
        legal action; ``info["vertex"]`` is the vertex it left."""
        sim = self.gym_env.sim
        mask = np.zeros(N_SLOTS, dtype=np.int8)
        info = self.gym_env._info(agent)
        info["action_mask"] = mask
        info["deciding"] = False
        info["destination"] = sim.destination[agent]
        info["arrival_time"] = sim.arrival[agent] * self.gym_env.seconds_per_tick
        return {"observation": self._last_obs[agent], "action_mask": mask}, info

    def _check_action(self, name: str, action: Any, vertex: int) -> None:
        """The composed env's checks of ``action`` at ``vertex``, before anything moves."""
        a = action_index(action)
        if a is None:
            raise ValueError(f"{NAME}: the action of {name} must be {ACTION_RULE}, got {action!r}")
        mask = self.gym_env.layout.mask[vertex]
        if 0 <= a < N_SLOTS and (mask[a] or self.gym_env.illegal_action == "nearest"):
            return
        legal = [k for k in range(N_SLOTS) if mask[k]]
        raise ValueError(
            f"{NAME}: action {action!r} of {name} is not a legal direction at vertex {vertex}; "
            f"legal: {', '.join(DIRECTIONS[k] for k in legal)} (indices {legal})"
        )
