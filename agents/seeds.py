"""The seed ranges that keep learned results honest: no episode is trained on, picked on
and scored on from the same start.

- evaluation (topo-eval, the study): seeds ``0 .. N-1``, ``N <= EVALUATION_SEEDS``;
- validation (the evaluations that keep ``best_model.zip``): ``seed + VALIDATION_BASE + j``;
- report (a training run's model card): ``seed + REPORT_BASE + j``;
- training envs: ``seed + TRAINING_BASE + i`` (``i < n_envs``; their later episodes draw
  their starts from the env's own generator).

``j`` stays below :data:`agents.training.config.MAX_EPISODES` and ``i`` below ``MAX_ENVS``,
so the ranges never meet for a config seed below ``VALIDATION_BASE - EVALUATION_SEEDS``.
"""

from __future__ import annotations

EVALUATION_SEEDS = 100_000
VALIDATION_BASE = 1_000_000
REPORT_BASE = 2_000_000
TRAINING_BASE = 3_000_000


def check_evaluation_seeds(seeds: list[int], name: str = "seeds") -> None:
    """ValueError unless every seed is an evaluation seed (0 .. EVALUATION_SEEDS - 1)."""
    bad = [s for s in seeds if not 0 <= s < EVALUATION_SEEDS]
    if bad:
        raise ValueError(
            f"{name}: evaluation seeds are 0..{EVALUATION_SEEDS - 1} (the seeds above are "
            f"training's, validation's and reports': agents/seeds.py), got {bad[0]}"
        )
