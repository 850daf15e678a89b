"""TopoPatrol-v0: the Gymnasium environment for patrolling a topological graph.

``import topo_gym`` registers the env; ``gym.make("TopoPatrol-v0", map=...,
n_agents=...)`` builds it (see :class:`topo_gym.env.TopoPatrolEnv`).
"""

from gymnasium.envs.registration import register, registry

from .env import TopoPatrolEnv
from .metrics import METRIC_NAMES, compute_metrics

if "TopoPatrol-v0" not in registry:
    register(id="TopoPatrol-v0", entry_point="topo_gym.env:TopoPatrolEnv")

__all__ = ["METRIC_NAMES", "TopoPatrolEnv", "compute_metrics"]
