"""SB3 callbacks of a training run: episode statistics per rollout (console and
TensorBoard) and the evaluation that keeps ``best_model.zip``.

Both are built by factories (stable-baselines3 is imported when one is made: it is the
``train`` extra). The evaluation scores the model being trained, deterministic and
masked, on the validation seeds (:func:`agents.training.scores.validation_seeds`,
disjoint from training's) on every (map, team size) pair of the run, every
``eval_every`` steps and once more when training ends; a lower mean AGI (over every
pair's episodes) than the best so far saves ``best_model.zip`` and ``best_model.json``
(its steps, AGI and seeds, and each pair's AGI), which a resumed run starts from.
"""

from __future__ import annotations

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

__all__ = ["STATS_WINDOW", "best_model_callback", "episode_stats_callback", "read_best"]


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
    envs = env if isinstance(env, list) else [env]

    class BestModel(BaseCallback):
        def __init__(self):
            super().__init__()
            self.best = read_best(record_path)
            self.next_at = 0
            self.scored_at = -1

        def _on_training_start(self) -> None:
            self.next_at = (self.model.num_timesteps // every + 1) * every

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
                    [(zip_path, serialise(self.model, zip_path)), (record_path, record)]
                )
                self.best = best
                line += ", the best yet: saved best_model.zip"
            else:
                line += f" (best {self.best['agi']:.1f} s at {self.best['steps']} steps)"
            say(line)

    return BestModel()
