"""patrol_v0: TopoPatrol-v0 through PettingZoo's multi-agent APIs.

``from topo_gym import patrol_v0``; ``patrol_v0.env(**kwargs)`` is the AEC env
(:class:`PatrolAECEnv` in PettingZoo's OrderEnforcingWrapper), ``patrol_v0.raw_env``
its class, and ``patrol_v0.parallel_env(**kwargs)`` the Parallel env
(:class:`PatrolParallelEnv`). Both compose one :class:`~topo_gym.env.TopoPatrolEnv`
(``gym_env``) and expose its ``layout``, ``sim``, ``seconds_per_tick`` (and
``speed``, ``map_name``, ``keep_log``, ``horizon``, ``n_agents``) on
``env.unwrapped``, so the strategies of ``agents.strategies`` run through them.

## Agents
``agent_0`` ... ``agent_{n-1}`` (``possible_agents``); ``info["agent"]`` is the
index. The AEC env's ``agent_selection`` is the agent that must decide now (the
next to arrive), not a fixed cycle; the Parallel env's ``step`` takes the actions
of the agents standing at a vertex and ignores those of agents in transit.

## Action Space
``Discrete(8)`` per agent: the compass direction of the edge to take (N NE E SE S
SW W NW), checked and mapped as ``TopoPatrolEnv.step`` does (``illegal_action``).

## Observation Space
``Dict(observation=<TopoPatrol-v0's observation Dict>, action_mask=Box(0, 1, (8,),
int8))``: PettingZoo's action-masking convention (its classic envs, and its
api_test and seed_test sample with ``obs["action_mask"]``, which gymnasium's
``Discrete.sample`` wants as int8). ``info["action_mask"]`` is the same array. An
agent at a vertex sees its current view and its legal directions; an agent in
transit keeps the observation it chose on, with an all-zero mask, and its info has
``deciding`` False, ``destination`` (vertex) and ``arrival_time`` (seconds).

## Rewards
The team shares the reward: every agent gets, at every step, TopoPatrol-v0's
reward for the time that passed (``reward="idleness"`` or ``"visit"``), so the
team's return is the Gymnasium env's.

## Starting State
As TopoPatrol-v0: every vertex has idleness 0, the agents stand on their start
vertices (seeded through ``reset(seed=...)``; same seed, same episode) and all
decide at t = 0.

## Episode End
Truncation at ``horizon`` seconds for every agent at once (never termination);
each agent's last ``infos[agent]["metrics"]`` holds every figure of
:mod:`topo_gym.metrics`, the same as the Gymnasium env's.

## Arguments
TopoPatrol-v0's keyword arguments (``map``, ``n_agents``, ``speed``, ``start``,
``horizon``, ``warmup``, ``observation``, ``reward``, ``illegal_action``,
``initial_poses``, ``render_mode``, ``keep_log``), checked by it with the same
errors. ``reset(options={"start": ...})`` as there; PettingZoo-style unknown
reset options are left out with a warning.

## Version History
* v0: initial version.
"""

from __future__ import annotations

from typing import Any

from pettingzoo.utils.wrappers import OrderEnforcingWrapper

from .aec import PatrolAECEnv
from .parallel import PatrolParallelEnv

raw_env = PatrolAECEnv


def env(**kwargs: Any) -> OrderEnforcingWrapper:
    """The AEC env, in PettingZoo's OrderEnforcingWrapper (``env.unwrapped`` is the raw env)."""
    return OrderEnforcingWrapper(PatrolAECEnv(**kwargs))


def parallel_env(**kwargs: Any) -> PatrolParallelEnv:
    """The Parallel env."""
    return PatrolParallelEnv(**kwargs)


__all__ = ["PatrolAECEnv", "PatrolParallelEnv", "env", "parallel_env", "raw_env"]
