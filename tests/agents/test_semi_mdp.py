"""MaskablePPO with a discount per simulated second (agents.training.semi_mdp)."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th

pytest.importorskip("sb3_contrib")

from gymnasium import spaces  # noqa: E402
from sb3_contrib.common.maskable.buffers import MaskableDictRolloutBuffer  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

from agents.training.semi_mdp import (  # noqa: E402
    SemiMDPMaskablePPO,
    TimeDiscountedDictRolloutBuffer,
    step_discounts,
)
from topo_gym.env import TopoPatrolEnv  # noqa: E402

OBS = spaces.Dict({"x": spaces.Box(0.0, 1.0, (3,), np.float32)})
ACT = spaces.Discrete(8)


def _fill(buffer, rng, discounts=None):
    """The same random rollout in ``buffer``; episode starts at steps 0 and 4."""
    for t in range(buffer.buffer_size):
        extra = {} if discounts is None else {"discount": discounts[t]}
        buffer.add(
            {"x": rng.random((2, 3)).astype(np.float32)},
            rng.integers(0, 8, (2, 1)),
            rng.normal(size=2).astype(np.float32),
            np.array([t in (0, 4), t == 0], dtype=np.float32),
            th.tensor(rng.normal(size=(2, 1)), dtype=th.float32),
            th.tensor(rng.normal(size=2), dtype=th.float32),
            action_masks=np.ones((2, 8), dtype=bool),
            **extra,
        )


def _buffers(n_steps=7, gamma=0.9, lam=0.8):
    kw = dict(gamma=gamma, gae_lambda=lam, n_envs=2)
    return (
        MaskableDictRolloutBuffer(n_steps, OBS, ACT, "cpu", **kw),
        TimeDiscountedDictRolloutBuffer(n_steps, OBS, ACT, "cpu", **kw),
    )


def test_a_constant_discount_is_sb3s_gae():
    plain, timed = _buffers()
    _fill(plain, np.random.default_rng(3))
    _fill(timed, np.random.default_rng(3), np.full((7, 2), 0.9, np.float32))
    last, dones = th.tensor([[0.5], [-1.0]]), np.array([False, True])
    plain.compute_returns_and_advantage(last, dones)
    timed.compute_returns_and_advantage(last, dones)
    np.testing.assert_allclose(timed.advantages, plain.advantages, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(timed.returns, plain.returns, rtol=1e-6, atol=1e-6)


def test_the_discount_of_each_step_is_its_own():
    # one env, no episode boundary, lambda 1: the return is sum_t r_t * prod_{s<t} g_s
    buf = TimeDiscountedDictRolloutBuffer(3, OBS, ACT, "cpu", gamma=0.0, gae_lambda=1.0, n_envs=1)
    rewards, g = [1.0, 2.0, 4.0], [0.5, 0.25, 0.1]
    for t in range(3):
        buf.add(
            {"x": np.zeros((1, 3), np.float32)},
            np.zeros((1, 1)),
            np.array([rewards[t]], np.float32),
            np.array([t == 0], np.float32),
            th.zeros(1, 1),
            th.zeros(1),
            action_masks=np.ones((1, 8), dtype=bool),
            discount=np.array([g[t]], np.float32),
        )
    buf.compute_returns_and_advantage(th.tensor([[10.0]]), np.array([False]))
    expected0 = 1.0 + 0.5 * (2.0 + 0.25 * (4.0 + 0.1 * 10.0))
    assert buf.returns[0, 0] == pytest.approx(expected0, rel=1e-6)
    assert buf.returns[2, 0] == pytest.approx(4.0 + 0.1 * 10.0, rel=1e-6)


def test_step_discounts_read_info_dt():
    np.testing.assert_allclose(step_discounts([{"dt": 2.0}, {"dt": 0.0}], 0.5), [0.25, 1.0])
    with pytest.raises(ValueError, match="info\\['dt'\\]"):
        step_discounts([{}], 0.9)


def test_env_reports_the_seconds_each_step_advanced():
    env = TopoPatrolEnv("office", n_agents=2, horizon=120.0)
    _, info = env.reset(seed=0)
    t, total, truncated = info["time"], 0.0, False
    while not truncated:
        _, _, _, truncated, info = env.step(int(np.flatnonzero(info["action_mask"])[0]))
        assert info["dt"] == pytest.approx(info["time"] - t)
        assert info["dt"] >= 0
        total += info["dt"]
        t = info["time"]
    assert total == pytest.approx(120.0)


@pytest.mark.parametrize("bad", [0, 1.5, -0.1, "0.9"])
def test_gamma_per_s_is_checked(bad):
    with pytest.raises(ValueError, match="gamma_per_s"):
        SemiMDPMaskablePPO(
            "MultiInputPolicy", DummyVecEnv([lambda: TopoPatrolEnv()]), gamma_per_s=bad
        )


def test_learns_saves_and_loads_with_its_discount(tmp_path):
    def make():
        return TopoPatrolEnv("office", n_agents=2, horizon=60.0)

    venv = DummyVecEnv([make, make])  # short episodes: auto-resets inside the rollout
    model = SemiMDPMaskablePPO(
        "MultiInputPolicy", venv, gamma_per_s=0.99, n_steps=64, batch_size=64, seed=0
    )
    assert isinstance(model.rollout_buffer, TimeDiscountedDictRolloutBuffer)
    model.learn(256)
    d = model.rollout_buffer.discounts
    assert ((d > 0) & (d <= 1)).all() and d.min() < 1.0
    model.save(tmp_path / "m.zip")
    loaded = SemiMDPMaskablePPO.load(tmp_path / "m.zip", env=venv)
    assert loaded.gamma_per_s == 0.99
    assert isinstance(loaded.rollout_buffer, TimeDiscountedDictRolloutBuffer)


def test_topo_train_takes_gamma_per_s_from_the_config(tmp_path):
    import yaml

    from agents.strategies import make_policy
    from agents.training.cli import main

    config = tmp_path / "c.yaml"
    config.write_text(
        yaml.safe_dump(
            {
                "defaults": {
                    "total_timesteps": 128,
                    "n_envs": 2,
                    "eval_every": 128,
                    "eval_episodes": 1,
                    "baselines": ["CR"],
                },
                "env": {"map": "office", "n_agents": 2, "horizon": 60},
                "ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 1, "gamma_per_s": 0.98},
            }
        )
    )
    assert main([str(config), "-o", str(tmp_path / "run")]) == 0
    model = make_policy("ppo", path=str(tmp_path / "run" / "model.zip")).model
    assert model.gamma_per_s == 0.98
    assert isinstance(model.rollout_buffer, TimeDiscountedDictRolloutBuffer)
