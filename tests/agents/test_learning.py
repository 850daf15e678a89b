"""Training that learns: PPO reaches a known optimum on a tiny graph in a fixed step
budget; the time-aware discount against returns worked out by hand; a model trained on
one map plays another map and team size through topo-eval; the learning curve."""

from __future__ import annotations

import csv

import numpy as np
import pytest
import torch as th

pytest.importorskip("sb3_contrib")

from graphs import cycle_graph, four_vertex_line  # noqa: E402

from agents.evaluation.cli import main as eval_main  # noqa: E402
from agents.strategies import make_policy, run_episode  # noqa: E402
from agents.training.callbacks import CURVE_COLUMNS, read_curve  # noqa: E402
from agents.training.cli import main as train_main  # noqa: E402
from agents.training.semi_mdp import TimeDiscountedDictRolloutBuffer, step_discounts  # noqa: E402
from extraction import save_graph  # noqa: E402
from topo_gym.env import TopoPatrolEnv  # noqa: E402

#: the learning test's budget: steps, not seconds
BUDGET = 8192
HORIZON = 160.0  # ten laps of the 5-cycle


def _clockwise(graph) -> dict[int, int]:
    """Each vertex's successor round the cycle 0 -> 1 -> ... -> 4 -> 0."""
    return {v: (v + 1) % graph.n_vertices for v in range(graph.n_vertices)}


def test_ppo_reaches_the_optimum_of_a_cycle_within_10_percent(tmp_path):
    # one agent on a cycle: going round it is optimal (every closed walk through every
    # vertex is at least a lap); its AGI, measured in the env, is the optimum
    graph = cycle_graph()
    path = tmp_path / "cycle.json"
    save_graph(graph, path)
    env = TopoPatrolEnv(map=path, n_agents=1, horizon=HORIZON)
    succ = _clockwise(graph)
    optimum = []
    for seed in range(5):
        obs, info = env.reset(seed=seed)
        done = False
        while not done:
            v = int(env.sim.position[info["agent"]])
            action = env.layout.slot_neighbor[v].index(succ[v])
            obs, _, _, done, info = env.step(action)
        optimum.append(info["metrics"]["agi"])
    run = tmp_path / "run"
    code = train_main(
        [
            "--map",
            str(path),
            "--agents",
            "1",
            "--steps",
            str(BUDGET),
            "-o",
            str(run),
            *("--set", f"env.horizon={HORIZON}"),
            *("--set", "ppo.gamma_per_s=0.98"),  # per decision, 0.9 settles at 1.6x the optimum
            *("--set", "ppo.n_steps=128"),  # 4 envs: 16 updates in the budget
            *("--set", "ppo.batch_size=128"),
            *("--set", "defaults.eval_every=4096"),
            *("--set", "defaults.baselines=[CR]"),
        ]
    )
    assert code == 0
    policy = make_policy("ppo", path=str(run / "model.zip"))
    learned = [run_episode(env, policy, seed)["agi"] for seed in range(5)]
    assert np.mean(learned) <= 1.10 * np.mean(optimum), (learned, optimum)
    # the learning curve: every evaluation logged, steps increasing
    rows = read_curve(run / "evaluations.csv")
    assert [r["steps"] for r in rows] == [4096.0, 8192.0]
    with (run / "evaluations.csv").open() as f:
        assert next(csv.reader(f))[: len(CURVE_COLUMNS)] == list(CURVE_COLUMNS)


def test_the_time_aware_discount_matches_returns_by_hand():
    # 0 -10- 1 -20- 2 -5- 3 at 0.1 m/px, 1 m/s, from vertex 0 eastward: the steps last
    # 1, 2 and 0.5 s and the horizon is 3.5 s. The idleness reward is minus the
    # integral of the mean idleness over the step / (horizon x 3.5 s, the edges' time):
    # [0, 1] all four idle t: 0.5; [1, 3] v1 idle t - 1: int (t - 1/4) = 3.5;
    # [3, 3.5] v1 t - 1, v2 t - 3: int (t - 1) = 1.125
    env = TopoPatrolEnv(map=four_vertex_line(), start=[0], horizon=3.5, reward="idleness")
    obs, info = env.reset(seed=0)
    rewards, infos, observations = [], [], []
    for _ in range(3):
        observations.append(obs)
        obs, r, _, truncated, info = env.step(2)  # east
        rewards.append(r)
        infos.append(info)
    assert truncated
    assert [i["dt"] for i in infos] == pytest.approx([1.0, 2.0, 0.5])
    r = [-0.5 / 12.25, -3.5 / 12.25, -1.125 / 12.25]
    assert rewards == pytest.approx(r)
    assert info["metrics"]["agi"] == pytest.approx((0.5 + 3.5 + 1.125) / 3.5)
    g = 0.5  # per second
    discounts = [step_discounts([i], g) for i in infos]
    by_hand = [
        r[0] + 0.5**1 * r[1] + 0.5**3 * r[2],  # from t = 0
        r[1] + 0.5**2 * r[2],  # from t = 1
        r[2],  # from t = 3
    ]
    buf = TimeDiscountedDictRolloutBuffer(
        3, env.observation_space, env.action_space, "cpu", gamma=0.0, gae_lambda=1.0, n_envs=1
    )
    for t in range(3):
        buf.add(
            {k: v[None] for k, v in observations[t].items()},
            np.array([[2]]),
            np.array([rewards[t]], np.float32),
            np.array([t == 0], np.float32),
            th.zeros(1, 1),
            th.zeros(1),
            action_masks=np.ones((1, 8), dtype=bool),
            discount=discounts[t],
        )
    buf.compute_returns_and_advantage(th.tensor([[0.0]]), np.array([True]))
    assert buf.returns[:, 0] == pytest.approx(by_hand, rel=1e-6)


def test_a_model_of_one_map_plays_another_map_and_team_size(tmp_path, capfd):
    run = tmp_path / "office"
    tiny = [
        *("--set", "defaults.n_envs=2"),
        *("--set", "ppo.n_steps=64"),
        *("--set", "ppo.batch_size=64"),
        *("--set", "env.horizon=60"),
        *("--set", "defaults.eval_every=128"),
        *("--set", "defaults.eval_episodes=1"),
        *("--set", "defaults.baselines=[CR]"),
    ]
    argv = ["--map", "office", "--agents", "2", "--steps", "128", "-o", str(run), *tiny]
    assert train_main(argv) == 0
    capfd.readouterr()
    out = tmp_path / "eval"
    code = eval_main(
        [
            *("--maps", "lab"),
            *("--agents", "3"),
            *("--policies", f"ppo:{run / 'model.zip'}"),
            *("--seeds", "2"),
            *("--horizon", "60"),
            *("-o", str(out)),
        ]
    )
    assert code == 0, capfd.readouterr().err
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert {(r["map"], r["n_agents"]) for r in rows} == {("lab", "3")}
    assert len(rows) == 2 and all(float(r["agi"]) > 0 for r in rows)
