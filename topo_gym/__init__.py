"""TopoPatrol-v0: the Gymnasium environment for patrolling a topological graph.

``import topo_gym`` registers the env; ``gym.make("TopoPatrol-v0", map=...,
n_agents=...)`` builds it (see :class:`topo_gym.env.TopoPatrolEnv`).
"""

from gymnasium.envs.registration import register, registry

from .metrics import METRIC_NAMES, compute_metrics

if "TopoPatrol-v0" not in registry:
    register(id="TopoPatrol-v0", entry_point="topo_gym.env:TopoPatrolEnv")


def __getattr__(name: str):
    if name == "TopoPatrolEnv":  # lazy: keeps `import topo_gym` light
        from .env import TopoPatrolEnv

        return TopoPatrolEnv
    raise AttributeError(name)


__all__ = ["METRIC_NAMES", "TopoPatrolEnv", "compute_metrics"]
