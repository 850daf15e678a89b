"""Patrolling policies (patrolling_sim's strategies, TSP, learned PPO), their evaluation
and training.

- :mod:`agents.strategies`: ``make_policy(name, **params)`` builds one by name;
- :mod:`agents.evaluation`: ``evaluate(...)`` runs a grid of maps x team sizes x
  policies x seeds (``topo-eval``);
- :mod:`agents.training`: MaskablePPO on TopoPatrol-v0 (``topo-train``).
"""

from __future__ import annotations

from .evaluation import evaluate
from .strategies import POLICIES, Policy, make_policy, policy_names, run_episode

__all__ = ["POLICIES", "Policy", "evaluate", "make_policy", "policy_names", "run_episode"]
