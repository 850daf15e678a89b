"""Evaluation of the strategies: the grid of runs (:mod:`.grid`), its files of finished
runs (:mod:`.store`), the reports (:mod:`.report`), the WI lower bounds
(:mod:`.bounds`), docs/baselines.md (:mod:`.publish`) and ``topo-eval`` (:mod:`.cli`).
"""

from __future__ import annotations

from .grid import DEFAULTS, Job, evaluate, run_job
from .report import mean_ci, t975
from .store import CSV_COLUMNS

__all__ = ["CSV_COLUMNS", "DEFAULTS", "Job", "evaluate", "mean_ci", "run_job", "t975"]
