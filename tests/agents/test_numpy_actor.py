"""NumpyActor: a deterministic model's actions in numpy, the same as SB3's predict."""

from __future__ import annotations

import pytest

pytest.importorskip("sb3_contrib")

import torch.nn as nn  # noqa: E402
from sb3_contrib import MaskablePPO  # noqa: E402

from agents.strategies.learned import ModelPolicy, NumpyActor  # noqa: E402
from topo_gym.env import TopoPatrolEnv  # noqa: E402


@pytest.mark.parametrize(
    "kwargs",
    [
        {"net_arch": [16, 8]},
        {"net_arch": [32], "activation_fn": nn.ReLU},
        {"net_arch": {"pi": [12, 12], "vf": [4]}, "activation_fn": nn.ELU},
        {"net_arch": [8], "activation_fn": nn.LeakyReLU},
    ],
)
def test_numpy_actions_are_predicts(kwargs):
    env = TopoPatrolEnv(map="lab", n_agents=3, horizon=600)
    model = MaskablePPO("MultiInputPolicy", env, seed=4, policy_kwargs=kwargs, device="cpu")
    policy = ModelPolicy(model)
    assert policy.actor is not None
    obs, info = env.reset(seed=1)
    for step in range(400):
        mine = policy.act(obs, info)
        theirs, _ = model.predict(obs, action_masks=info["action_mask"], deterministic=True)
        assert mine == int(theirs), step
        obs, _, _, truncated, info = env.step(mine)
        if truncated:
            obs, info = env.reset(seed=step)


def test_other_shapes_and_sampling_go_through_predict():
    env = TopoPatrolEnv(map="lab", n_agents=2)
    model = MaskablePPO("MultiInputPolicy", env, seed=0, device="cpu")
    assert ModelPolicy(model, deterministic=False).actor is None
    model.policy.mlp_extractor.policy_net.append(nn.Softplus())
    assert NumpyActor.of(model.policy) is None


@pytest.mark.parametrize("observation", ["teammates", "regions", "voronoi"])
def test_a_model_plays_with_its_observation(tmp_path, observation):
    from agents.evaluation.grid import evaluate
    from agents.strategies import make_policy

    env = TopoPatrolEnv(map="lab", n_agents=2, observation=observation)
    model = MaskablePPO("MultiInputPolicy", env, seed=0, device="cpu")
    model.save(tmp_path / "m.zip")
    assert make_policy("ppo", path=str(tmp_path / "m.zip")).observation == observation
    spec = f"ppo:{tmp_path / 'm.zip'}"
    rows = evaluate(["office"], [3], [spec], seeds=1, horizon=60, workers=1, progress=False)
    assert len(rows) == 1 and rows[0]["agi"] > 0
