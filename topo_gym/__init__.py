"""TopoPatrol-v0: the Gymnasium environment for patrolling a topological graph.

``import topo_gym`` registers the env; ``gym.make("TopoPatrol-v0", map=...,
n_agents=...)`` builds it (see :class:`topo_gym.env.TopoPatrolEnv`).
"""

from gymnasium.envs.registration import WrapperSpec, register, registry

from . import patrol_v0  # PettingZoo's AEC and Parallel APIs: patrol_v0.env(), .parallel_env()
from .env import TopoPatrolEnv
from .metrics import METRIC_NAMES, compute_metrics
from .mixture import PatrolMixture

if "TopoPatrol-v0" not in registry:
    # info["metrics"] on gym.make's TimeLimit cuts too: applied outside the TimeLimit
    register(
        id="TopoPatrol-v0",
        entry_point="topo_gym.env:TopoPatrolEnv",
        additional_wrappers=(
            WrapperSpec("TruncationMetrics", "topo_gym.wrappers:TruncationMetrics", {}),
        ),
    )
if "TopoPatrolMix-v0" not in registry:
    # a map and a team size drawn at each reset (topo_gym.mixture.PatrolMixture)
    register(
        id="TopoPatrolMix-v0",
        entry_point="topo_gym.mixture:PatrolMixture",
        additional_wrappers=(
            WrapperSpec("TruncationMetrics", "topo_gym.wrappers:TruncationMetrics", {}),
        ),
    )

__all__ = ["METRIC_NAMES", "PatrolMixture", "TopoPatrolEnv", "compute_metrics", "patrol_v0"]
