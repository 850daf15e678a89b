"""The seed ranges of evaluation, validation, report and training stay apart."""

from __future__ import annotations

import pytest

from agents.evaluation.grid import evaluate
from agents.seeds import EVALUATION_SEEDS, REPORT_BASE, TRAINING_BASE, VALIDATION_BASE
from agents.training.config import MAX_ENVS, MAX_EPISODES, MAX_SEED, config_for_map
from agents.training.scores import report_seeds, training_seeds, validation_seeds


def test_the_ranges_of_the_largest_allowed_config_do_not_meet():
    d = {"seed": MAX_SEED - 1, "n_envs": MAX_ENVS, "eval_episodes": MAX_EPISODES}
    low = {"seed": 0, "n_envs": MAX_ENVS, "eval_episodes": MAX_EPISODES}
    spans = [range(EVALUATION_SEEDS)]
    for seeds in (validation_seeds, report_seeds, training_seeds):
        lo, hi = min(seeds(low)), max(seeds(d))
        spans.append(range(lo, hi + 1))
    for a, b in zip(spans, spans[1:], strict=False):
        assert a[-1] < b[0]
    assert VALIDATION_BASE < REPORT_BASE < TRAINING_BASE


def test_evaluation_refuses_the_seeds_of_training(tmp_path):
    with pytest.raises(ValueError, match=r"seeds: evaluation seeds are 0\.\.99999"):
        evaluate(["office"], [1], ["CR"], seeds=[TRAINING_BASE], horizon=60, out_dir=tmp_path)
    assert not any(tmp_path.iterdir())


def test_a_config_seed_that_would_reach_the_validation_seeds_is_refused():
    with pytest.raises(ValueError, match="seed must be an integer 0..899999"):
        config_for_map("office", 2, overrides={"defaults.seed": MAX_SEED})
