"""SB3 callbacks of a training run: episode statistics per rollout (console and
TensorBoard) and the evaluation that keeps ``best_model.zip``.

Both are built by factories (stable-baselines3 is imported when one is made: it is the
``train`` extra). The evaluation scores the model being trained, deterministic and
masked, on the validation seeds (:func:`agents.training.scores.validation_seeds`,
disjoint from training's) on every (map, team size) pair of the run, every
``eval_every`` steps and once more when training ends; a lower mean AGI (over every
pair's episodes) than the best so far saves ``best_model.zip`` and ``best_model.json``
(its steps, AGI and seeds, and each pair's AGI), which a resumed run starts from.
Every evaluation also adds a row to ``evaluations.csv`` (:data:`CURVE_COLUMNS`: steps,
training seconds so far, mean AGI, then one column per pair), the run's learning curve
(:func:`read_curve`); a resumed run keeps the rows before its first step.
"""

from __future__ import annotations

import csv
import io
import json
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path

from agents.strategies.learned import ModelPolicy
from topo_base.atomic import atomic_write_many
from topo_gym.env import TopoPatrolEnv

from .scores import mean_metrics, score

#: episodes the console statistics average over (the newest ones)
STATS_WINDOW = 20

#: the first columns of evaluations.csv (the per-pair AGI columns follow, ``agi:MAP:K``)
CURVE_COLUMNS = ("steps", "wall_s", "agi")

__all__ = [
    "CURVE_COLUMNS",
    "STATS_WINDOW",
    "best_model_callback",
    "episode_stats_callback",
    "read_best",
    "read_curve",
]


def _say(message: str) -> None:
    print(f"topo-train: {message}", flush=True)


def episode_stats_callback(total_timesteps: int, say: Callable[[str], None] = _say):
    """A callback printing, after each rollout, the steps so far, steps/s since training
    started and the mean AGI and return of the newest :data:`STATS_WINDOW` episodes;
    the same figures go to TensorBoard (``rollout/agi_mean``, ``time/steps_per_s``)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class EpisodeStats(BaseCallback):
        def __init__(self):
            super().__init__()
            self.agi: deque[float] = deque(maxlen=STATS_WINDOW)
            self.returns: deque[float] = deque(maxlen=STATS_WINDOW)
            self.episodes = 0

        def _on_training_start(self) -> None:
            self.start_steps, self.start_time = self.model.num_timesteps, time.perf_counter()

        def _on_step(self) -> bool:
            for done, info in zip(self.locals["dones"], self.locals["infos"], strict=True):
                if done and "episode" in info:  # Monitor's record of the finished episode
                    self.returns.append(float(info["episode"]["r"]))
                    self.agi.append(float(info["metrics"]["agi"]))
                    self.episodes += 1
            return True

        def _on_rollout_end(self) -> None:
            steps = self.model.num_timesteps
            rate = (steps - self.start_steps) / max(time.perf_counter() - self.start_time, 1e-9)
            self.logger.record("time/steps_per_s", rate)
            line = f"{steps}/{total_timesteps} steps, {rate:.0f} steps/s"
            if self.agi:
                agi, ret = sum(self.agi) / len(self.agi), sum(self.returns) / len(self.returns)
                self.logger.record("rollout/agi_mean", agi)
                line += (
                    f", {self.episodes} episodes: mean AGI {agi:.1f} s, return {ret:.3f} "
                    f"(last {len(self.agi)})"
                )
            else:
                line += ", no episode finished yet"
            say(line)

    return EpisodeStats()


def read_best(path: Path) -> dict | None:
    """The record of ``best_model.json`` ({steps, agi, seeds}), None if it is missing or
    unreadable (the next evaluation then saves a best model again)."""
    try:
        record = json.loads(path.read_text())
        float(record["agi"]), int(record["steps"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return record


def read_curve(path: Path) -> list[dict[str, float]]:
    """The rows of an ``evaluations.csv`` (each column as a float), [] if it is missing;
    ValueError naming the file if a row is not numbers."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        return []
    try:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(io.StringIO(text))]
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: not a learning curve of topo-train ({exc})") from None


def _curve_text(rows: list[dict[str, float]], columns: list[str]) -> str:
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: (int(v) if k == "steps" else round(v, 3)) for k, v in row.items()})
    return out.getvalue()


def best_model_callback(
    env: TopoPatrolEnv | list[TopoPatrolEnv],
    seeds: list[int],
    every: int,
    folder: Path,
    serialise: Callable[[object, Path], bytes],
    say: Callable[[str], None] = _say,
):
    """A callback scoring the model on ``env`` (or on each env of a list: one per (map,
    team size) pair) from ``seeds`` every ``every`` steps and when training ends; its
    score is the mean AGI over every episode of every env. When it is the lowest yet, ``folder/best_model.zip``
    (``serialise(model, path)``) and ``folder/best_model.json`` (which steps, what AGI) are
    written together, atomically."""
    from stable_baselines3.common.callbacks import BaseCallback

    record_path = folder / "best_model.json"
    curve_path = folder / "evaluations.csv"
    envs = env if isinstance(env, list) else [env]
    columns = [*CURVE_COLUMNS, *(f"agi:{e.map_name}:{e.n_agents}" for e in envs)]

    class BestModel(BaseCallback):
        def __init__(self):
            super().__init__()
            self.best = read_best(record_path)
            self.next_at = 0
            self.scored_at = -1

        def _on_training_start(self) -> None:
            self.next_at = (self.model.num_timesteps // every + 1) * every
            start = self.model.num_timesteps
            try:
                self.curve = [r for r in read_curve(curve_path) if r["steps"] <= start]
            except ValueError:
                self.curve = []  # not ours to read: started again from this session
            if self.curve and set(self.curve[0]) != set(columns):
                self.curve = []
            self.wall0 = (self.curve[-1]["wall_s"] if self.curve else 0.0) - time.perf_counter()

        def _on_step(self) -> bool:
            if self.model.num_timesteps >= self.next_at:
                self._evaluate()
                self.next_at = (self.model.num_timesteps // every + 1) * every
            return True

        def _on_training_end(self) -> None:
            if self.scored_at != self.model.num_timesteps:
                self._evaluate()

        def _evaluate(self) -> None:
            steps = self.model.num_timesteps
            policy = ModelPolicy(self.model)
            pairs = [mean_metrics(score(e, policy, seeds), "agi") for e in envs]
            agi = sum(pairs) / len(pairs)  # as many episodes of each pair
            self.scored_at = steps
            wall = self.wall0 + time.perf_counter()
            self.curve.append(dict(zip(columns, [steps, wall, agi, *pairs], strict=True)))
            curve = _curve_text(self.curve, columns).encode()
            self.logger.record("eval/agi_mean", agi)
            line = (
                f"evaluation at {steps} steps: mean AGI {agi:.1f} s on "
                f"{len(seeds) * len(envs)} episodes"
            )
            if len(envs) > 1:
                line += f" ({len(envs)} map x team pairs)"
            if self.best is None or agi < self.best["agi"]:
                best = {"steps": steps, "agi": agi, "seeds": list(seeds)}
                if len(envs) > 1:
                    best["pairs"] = [
                        {"map": e.map_name, "n_agents": e.n_agents, "agi": a}
                        for e, a in zip(envs, pairs, strict=True)
                    ]
                record = (json.dumps(best, indent=2) + "\n").encode()
                zip_path = folder / "best_model.zip"
                atomic_write_many(
                    [
                        (zip_path, serialise(self.model, zip_path)),
                        (record_path, record),
                        (curve_path, curve),
                    ]
                )
                self.best = best
                line += ", the best yet: saved best_model.zip"
            else:
                atomic_write_many([(curve_path, curve)])
                line += f" (best {self.best['agi']:.1f} s at {self.best['steps']} steps)"
            say(line)

    return BestModel()
