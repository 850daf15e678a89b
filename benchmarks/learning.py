"""The learning-formulation experiment: reward x discount x observation variants of MaskablePPO.

Each variant trains one shared policy with :class:`agents.training.semi_mdp.SemiMDPMaskablePPO`
on one map and team for a fixed number of steps, once per training seed, then plays
it deterministically from the evaluation seeds' start positions; CR is scored on the
same seeds. Training envs are reset with topo-train's training seeds
(:func:`agents.training.scores.training_seeds`, from 3,000,000 up), so no training
episode starts from an evaluated start (the evaluation seeds are 0..N-1, as topo-eval's). Writes a Markdown table (AGI mean +- 95 % CI over training seeds,
each seed's AGI the mean over the evaluation seeds; ratio to CR; wall time per run)::

    python benchmarks/learning.py --only 0 1 2 3 4 5 6 7 -o docs/learning.md   # reward x discount
    python benchmarks/learning.py --map cycle --agents 1 --horizon 160 --steps 16384 \
        --n-steps 128 --batch-size 128 --only 1 4 5 --append -o docs/learning.md  # unequal edges
    python benchmarks/learning.py --agents 4 --only 5 8 9 10 --append -o docs/learning.md  # features
    python benchmarks/learning.py --steps 3000 --seeds 1 --eval-seeds 2 -o /tmp/l.md  # smoke

``--map cycle`` is a 5-cycle of unequal edges (2, 3, 3, 5 and 3 s): one agent going
round it is optimal (every closed walk through all five vertices is at least a lap),
so the table also gives each variant's ratio to that optimum, measured in the env.
``--append`` adds the table to the output as a section instead of replacing it.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from agents.evaluation.report import mean_ci  # noqa: E402
from agents.strategies import Policy, make_policy, run_episode  # noqa: E402
from agents.strategies.learned import ModelPolicy  # noqa: E402
from topo_base.atomic import atomic_write_text  # noqa: E402
from topo_gym.env import TopoPatrolEnv  # noqa: E402
from topo_gym.maps import resolve  # noqa: E402


@dataclass(frozen=True)
class Variant:
    name: str
    reward: str
    gamma: float  # per decision (used when gamma_per_s is None)
    gamma_per_s: float | None
    observation: str = "local"
    net_arch: tuple[int, ...] | None = None  # hidden layers, when not PPO's [64, 64]


VARIANTS = [
    Variant("idleness, gamma 0.99 / decision", "idleness", 0.99, None),
    Variant("visit, gamma 0.9 / decision", "visit", 0.9, None),
    Variant("idleness, gamma 0.99 / s", "idleness", 0.99, 0.99),
    Variant("idleness, gamma 0.995 / s", "idleness", 0.99, 0.995),
    Variant("visit, gamma 0.97 / s", "visit", 0.99, 0.97),
    Variant("visit, gamma 0.98 / s", "visit", 0.99, 0.98),
    Variant("visit, gamma 0.99 / s", "visit", 0.99, 0.99),
    Variant("visit, gamma 0.995 / s", "visit", 0.99, 0.995),
    # observation features (topo_gym.teammates, topo_gym.regions, topo_gym.voronoi), with
    # the default reward and discount
    Variant("visit, gamma 0.98 / s, teammates", "visit", 0.99, 0.98, "teammates"),
    Variant("visit, gamma 0.98 / s, regions", "visit", 0.99, 0.98, "regions"),
    Variant(
        "visit, gamma 0.98 / s, regions, 128 x 128", "visit", 0.99, 0.98, "regions", (128, 128)
    ),
    Variant(
        "visit, gamma 0.98 / s, voronoi, 128 x 128", "visit", 0.99, 0.98, "voronoi", (128, 128)
    ),
]

PPO = dict(
    learning_rate=3e-4,
    n_steps=512,
    batch_size=256,
    n_epochs=10,
    ent_coef=0.01,
    policy_kwargs={"net_arch": [64, 64]},
)


#: the 5-cycle of ``--map cycle`` (pixel corners at 0.1 m/px; edges 20, 30, 30, 50, 30 px)
CYCLE = [(10, 10), (30, 10), (60, 10), (60, 40), (10, 40)]


def cycle_graph():
    """The graph of ``--map cycle``."""
    from extraction.graph import MapInfo, build_graph, pixel_line

    n = len(CYCLE)
    edges = [(i, (i + 1) % n, pixel_line(CYCLE[i], CYCLE[(i + 1) % n])) for i in range(n)]
    return build_graph(CYCLE, edges, MapInfo(120, 120, 0.1))


class RoundTheCycle(Policy):
    """Each agent to the next vertex of the cycle (the optimum on ``--map cycle``)."""

    name = "round"

    def reset(self, env, seed: int) -> None:
        super().reset(env, seed)
        self.env = env

    def act(self, obs: dict, info: dict) -> int:
        layout = self.env.unwrapped.layout
        v = int(self.env.unwrapped.sim.position[info["agent"]])
        return layout.slot_neighbor[v].index((v + 1) % layout.n_vertices)


def mean_agi(
    policy: Policy, source, n_agents: int, horizon: float, seeds: list[int], observation="local"
) -> float:
    """Mean AGI of ``policy`` over episodes from ``seeds``."""
    env = TopoPatrolEnv(
        source, n_agents=n_agents, horizon=horizon, keep_log=False, observation=observation
    )
    return float(np.mean([run_episode(env, policy, s)["agi"] for s in seeds]))


def ppo_settings(v: Variant) -> dict:
    """PPO's settings for variant ``v``: :data:`PPO` with the variant's hidden layers."""
    if v.net_arch is None:
        return PPO
    return {**PPO, "policy_kwargs": {"net_arch": list(v.net_arch)}}


def train_variant(v: Variant, source, n_agents, horizon, steps, seed, n_envs):
    from stable_baselines3.common.vec_env import DummyVecEnv

    from agents.training.scores import training_seeds
    from agents.training.semi_mdp import SemiMDPMaskablePPO

    def make():
        return TopoPatrolEnv(
            source,
            n_agents=n_agents,
            horizon=horizon,
            reward=v.reward,
            keep_log=False,
            observation=v.observation,
        )

    seeds = training_seeds({"seed": 100 * seed, "n_envs": n_envs})
    venv = DummyVecEnv([make] * n_envs)
    model = SemiMDPMaskablePPO(
        "MultiInputPolicy",
        venv,
        gamma=v.gamma,
        gamma_per_s=v.gamma_per_s,
        seed=seed,
        device="cpu",
        verbose=0,
        **ppo_settings(v),
    )
    venv.seed(seeds[0])  # after SB3's own seeding (env k: seed + k): the training seeds
    start = time.perf_counter()
    model.learn(steps)
    return model, time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", default="office")
    ap.add_argument("--agents", type=int, default=2)
    ap.add_argument("--horizon", type=float, default=1800.0)
    ap.add_argument("--steps", type=int, default=100_000, help="per run (default 100000)")
    ap.add_argument("--seeds", type=int, default=3, help="training seeds (default 3)")
    ap.add_argument("--eval-seeds", type=int, default=10, help="evaluation seeds 0..N-1")
    ap.add_argument("--envs", type=int, default=4, help="envs per run (default 4)")
    ap.add_argument("--only", type=int, nargs="*", help="variant indices to run")
    ap.add_argument("--n-steps", type=int, default=PPO["n_steps"], help="PPO's rollout per env")
    ap.add_argument("--batch-size", type=int, default=PPO["batch_size"])
    ap.add_argument("--append", action="store_true", help="add a section to the output")
    ap.add_argument("-o", "--output", type=Path, required=True)
    args = ap.parse_args(argv)
    import torch

    torch.set_num_threads(1)
    PPO.update(n_steps=args.n_steps, batch_size=args.batch_size)
    source = resolve(cycle_graph() if args.map == "cycle" else args.map)
    eval_seeds = list(range(args.eval_seeds))
    load_start = os.getloadavg()[0]
    cr = mean_agi(make_policy("CR"), source, args.agents, args.horizon, eval_seeds)
    optimum = None
    if args.map == "cycle" and args.agents == 1:
        optimum = mean_agi(RoundTheCycle(), source, 1, args.horizon, eval_seeds)
    rows = []
    bad = [k for k in args.only or [] if not 0 <= k < len(VARIANTS)]
    if bad:
        ap.error(f"--only {bad[0]}: the variants are 0..{len(VARIANTS) - 1}")
    chosen = VARIANTS if not args.only else [VARIANTS[k] for k in args.only]
    for v in chosen:
        agis, walls = [], []
        for seed in range(args.seeds):
            model, wall = train_variant(
                v, source, args.agents, args.horizon, args.steps, seed, args.envs
            )
            played = ModelPolicy(model)  # deterministic masked actions, as ppo:model.zip
            agis.append(
                mean_agi(played, source, args.agents, args.horizon, eval_seeds, v.observation)
            )
            walls.append(wall)
            print(f"{v.name}, seed {seed}: AGI {agis[-1]:.1f} s, {wall:.0f} s", flush=True)
        mean, half = mean_ci(agis)
        rows.append((v, mean, half, agis, float(np.mean(walls))))
    command = (
        f"python benchmarks/learning.py --map {args.map} --agents {args.agents} "
        f"--horizon {args.horizon:g} --steps {args.steps} --seeds {args.seeds} "
        f"--eval-seeds {args.eval_seeds} --envs {args.envs}"
    )
    if (args.n_steps, args.batch_size) != (512, 256):
        command += f" --n-steps {args.n_steps} --batch-size {args.batch_size}"
    if args.only:
        command += f" --only {' '.join(map(str, args.only))}"
    opt = (
        f"; going round the cycle, the optimum: AGI {optimum:.1f} s" if optimum is not None else ""
    )
    lines = [
        f"## On `{args.map}`, {args.agents} agents"
        if args.append
        else "# The learning formulation",
        "",
        f"`{command}{' --append' if args.append else ''}`: MaskablePPO ({', '.join(f'{k} {v}' for k, v in PPO.items())}) "
        f"on `{args.map}`, {args.agents} agents, horizon {args.horizon:g} s, "
        f"{args.steps} steps per run, {args.seeds} training seeds, each scored by its "
        f"deterministic policy's mean AGI over evaluation seeds 0..{args.eval_seeds - 1} "
        f"(training envs reset from seeds >= 3,000,000). CR on the same seeds: "
        f"AGI {cr:.1f} s{opt}."
        + (
            " A variant named with `N x N` has those hidden layers instead."
            if any(v.net_arch for v, *_ in rows)
            else ""
        ),
        "",
        "| variant | AGI (s), mean +- 95 % CI | per seed | ratio to CR | "
        + ("ratio to the optimum | " if optimum is not None else "")
        + "wall per run (s) |",
        "|---|---|---|---|" + ("---|" if optimum is not None else "") + "---|",
    ]
    for v, mean, half, agis, wall in rows:
        to_opt = f" {mean / optimum:.2f} |" if optimum is not None else ""
        lines.append(
            f"| {v.name} | {mean:.1f} +- {half:.1f} | {', '.join(f'{a:.1f}' for a in agis)} "
            f"| {mean / cr:.2f} |{to_opt} {wall:.0f} |"
        )
    best = min(rows, key=lambda r: r[1])
    lines += [
        "",
        f"Lowest mean AGI: **{best[0].name}** ({best[1]:.1f} s, {best[1] / cr:.2f} x CR). "
        f"Wall times are of one training process (one thread) on a 2-core machine; the "
        f"1-minute load average was {load_start:.1f} when the runs started and "
        f"{os.getloadavg()[0]:.1f} when they ended.",
    ]
    text = "\n".join(lines) + "\n"
    if args.append and args.output.is_file():
        text = args.output.read_text().rstrip("\n") + "\n\n" + text
    atomic_write_text(args.output, text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
