"""The patrolling strategies: patrolling_sim's (reactive, Bayesian, DTAG, route
followers), a TSP tour and a learned PPO policy, all behind :class:`Policy`.

``make_policy(name, **params)`` builds one by name (:data:`POLICIES`); every rule is
stated in ``docs/agents.md`` ("Strategies") and in its module's docstring.
"""

from __future__ import annotations

from topo_base.config import did_you_mean

from .base import Policy, run_episode
from .bayesian import ConcurrentBayesianLearning, GreedyBayesian, StateExchangeBayesian
from .dtag import DynamicTaskAssignment
from .learned import PPOPolicy
from .reactive import (
    ConscientiousReactive,
    HeuristicConscientiousReactive,
    HeuristicPathfinderCognitive,
    Random,
)
from .routes import Cyclic, MultilevelSubgraph, SharedTour

#: name -> class (``ppo`` loads a saved model: ``make_policy("ppo", path=...)``)
POLICIES: dict[str, type[Policy]] = {
    "RAND": Random,
    "CR": ConscientiousReactive,
    "HCR": HeuristicConscientiousReactive,
    "HPCC": HeuristicPathfinderCognitive,
    "GBS": GreedyBayesian,
    "SEBS": StateExchangeBayesian,
    "CBLS": ConcurrentBayesianLearning,
    "CGG": Cyclic,
    "MSP": MultilevelSubgraph,
    "TSP": SharedTour,
    "DTAG": DynamicTaskAssignment,
    "ppo": PPOPolicy,
}


def policy_names() -> list[str]:
    return list(POLICIES)


def make_policy(name: str, **params) -> Policy:
    """A fresh policy by name (RAND CR HCR HPCC CGG MSP GBS SEBS CBLS DTAG TSP, ppo with path=)."""
    if name not in POLICIES:
        upper = [n for n in POLICIES if n.lower() == str(name).lower()]
        hint = f"; did you mean '{upper[0]}'?" if upper else did_you_mean(name, POLICIES)
        raise ValueError(f"unknown policy '{name}'{hint} (policies: {', '.join(POLICIES)})")
    return POLICIES[name](**params)


__all__ = ["POLICIES", "Policy", "make_policy", "policy_names", "run_episode"]
