"""Patrolling policies (patrolling_sim's strategies, TSP, learned PPO) and their evaluation.

``make_policy(name, **params)`` builds one by name; ``evaluate(...)`` runs a grid
of maps x team sizes x policies x seeds (see :mod:`agents.evaluate`).
"""

from __future__ import annotations

import importlib

from extraction.yamlio import did_you_mean

from .base import Policy, run_episode

# name -> "module:Class" (imported on demand so a missing extra only bites its user)
POLICIES: dict[str, str] = {
    "RAND": "agents.reactive:Random",
    "CR": "agents.reactive:ConscientiousReactive",
    "HCR": "agents.reactive:HeuristicConscientiousReactive",
    "HPCC": "agents.reactive:HeuristicPathfinderCognitive",
    "GBS": "agents.bayesian:GreedyBayesian",
    "SEBS": "agents.bayesian:StateExchangeBayesian",
    "CBLS": "agents.bayesian:ConcurrentBayesianLearning",
    "CGG": "agents.routes:Cyclic",
    "MSP": "agents.routes:MultilevelSubgraph",
    "TSP": "agents.routes:SharedTour",
    "DTAG": "agents.dtag:DynamicTaskAssignment",
    "ppo": "agents.learned:PPOPolicy",
}


def policy_names() -> list[str]:
    return list(POLICIES)


def make_policy(name: str, **params) -> Policy:
    """A fresh policy by name (RAND CR HCR HPCC CGG MSP GBS SEBS CBLS DTAG TSP, ppo with path=)."""
    if name not in POLICIES:
        upper = [n for n in POLICIES if n.lower() == str(name).lower()]
        hint = f"; did you mean '{upper[0]}'?" if upper else did_you_mean(name, POLICIES)
        raise ValueError(f"unknown policy '{name}'{hint} (policies: {', '.join(POLICIES)})")
    module, cls = POLICIES[name].split(":")
    try:
        mod = importlib.import_module(module)
    except ImportError as exc:
        raise ImportError(
            f"policy '{name}' needs {exc.name}: pip install 'topopatrol[train]'"
        ) from exc
    return getattr(mod, cls)(**params)


def evaluate(*args, **kwargs):
    """See :func:`agents.evaluate.evaluate`."""
    from .evaluate import evaluate as _evaluate

    return _evaluate(*args, **kwargs)


__all__ = ["POLICIES", "Policy", "evaluate", "make_policy", "policy_names", "run_episode"]
