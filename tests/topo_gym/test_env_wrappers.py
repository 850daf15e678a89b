"""TopoPatrol-v0 under Gymnasium wrappers, vector envs, SB3 vec envs and MaskablePPO,
plus a small learning test (MaskablePPO beats a uniform random policy on a line)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.wrappers import FlattenObservation, RecordEpisodeStatistics, RecordVideo
from sb3_contrib import MaskablePPO
from sb3_contrib.common.maskable.utils import get_action_masks
from sb3_contrib.common.wrappers import ActionMasker
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

import topo_gym  # noqa: F401 - registers TopoPatrol-v0
from extraction.graph import MapInfo, build_graph

ENV_ID = "TopoPatrol-v0"
SHORT = 60.0  # seconds: an episode on the office map is ~20 decisions per agent


@pytest.fixture(autouse=True, scope="module")
def _one_thread():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def make(**kwargs) -> gym.Env:
    kwargs.setdefault("horizon", SHORT)
    return gym.make(ENV_ID, **kwargs)


def make_fn(**kwargs):
    def thunk():
        return make(**kwargs)

    return thunk


def line_graph():
    """0 - 1 - 2, 10 px apart: 1 s per edge at 0.1 m/px and 1 m/s.

    From the middle the best choice is always the end visited longer ago
    (alternate ends); a uniform random walk picks the same end twice half the time.
    """
    positions = [(40, 50), (50, 50), (60, 50)]
    edges = [
        (0, 1, np.array([(40 + s, 50) for s in range(11)])),
        (1, 2, np.array([(50 + s, 50) for s in range(11)])),
    ]
    return build_graph(positions, edges, MapInfo(100, 100, 0.1))


# ---- Gymnasium wrappers ----------------------------------------------------------------


def test_flatten_observation():
    env = FlattenObservation(make(n_agents=2, observation="global"))
    n = env.unwrapped.layout.n_vertices
    size = 2 + 1 + 6 * 8 + n
    assert env.observation_space.shape == (size,)
    obs, info = env.reset(seed=0)
    assert obs.shape == (size,) and obs in env.observation_space
    rng = np.random.default_rng(0)
    for _ in range(100):
        action = int(rng.choice(np.flatnonzero(info["action_mask"])))
        obs, _, _, truncated, info = env.step(action)
        assert obs in env.observation_space
        if truncated:
            obs, info = env.reset()


def test_record_episode_statistics():
    env = RecordEpisodeStatistics(make(n_agents=2, reward="idleness"))
    _, info = env.reset(seed=0)
    rng = np.random.default_rng(0)
    total, steps, episodes = 0.0, 0, []
    while len(episodes) < 2:
        action = int(rng.choice(np.flatnonzero(info["action_mask"])))
        _, reward, terminated, truncated, info = env.step(action)
        total += reward
        steps += 1
        if terminated or truncated:
            stats = info["episode"]
            assert stats["l"] == steps
            assert stats["r"] == pytest.approx(total, rel=1e-5)
            # the idleness reward sums to -AGI / idleness_scale
            agi = info["metrics"]["agi"]
            assert stats["r"] == pytest.approx(-agi / env.unwrapped.idleness_scale, rel=1e-4)
            episodes.append(stats)
            total, steps = 0.0, 0
            _, info = env.reset()
    assert len(env.return_queue) == 2 and len(env.length_queue) == 2


def test_record_video(tmp_path):
    pytest.importorskip("moviepy")
    env = make(n_agents=2, render_mode="rgb_array")
    env = RecordVideo(
        env,
        video_folder=str(tmp_path / "videos"),
        episode_trigger=lambda episode: True,
        name_prefix="patrol",
        disable_logger=True,
    )
    env.reset(seed=0)
    done = False
    steps = 0
    while not done:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        done = terminated or truncated
        steps += 1
    env.close()
    videos = sorted((tmp_path / "videos").iterdir())
    assert [v.name for v in videos] == ["patrol-episode-0.mp4"]
    from moviepy import VideoFileClip

    clip = VideoFileClip(str(videos[0]))
    try:
        # office is 800 x 500 px, drawn 720 px wide, above the 48 px footer (caption,
        # legend, scale bar); a frame at reset and one per step
        assert clip.size == [720, 450 + 48] and clip.fps == 8
        assert clip.reader.n_frames == steps + 1
    finally:
        clip.close()


# ---- Gymnasium vector envs -------------------------------------------------------------


def _drive_gym_vector(envs: gym.vector.VectorEnv, steps: int = 300) -> int:
    """Episodes finished in ``steps`` random steps from seeds 3 and 4 (actions seeded)."""
    obs, infos = envs.reset(seed=[3, 4])
    assert obs in envs.observation_space
    assert infos["action_mask"].shape == (2, 8)
    envs.action_space.seed(0)
    finished = 0
    for _ in range(steps):
        obs, rewards, terminated, truncated, infos = envs.step(envs.action_space.sample())
        assert obs in envs.observation_space
        assert rewards.shape == (2,) and not terminated.any()
        finished += int(truncated.sum())
        if truncated.any():
            assert "metrics" in infos
            assert infos["_metrics"][truncated].all()
    envs.close()
    return finished


#: episodes the seeded 300 random steps of _drive_gym_vector finish (measured; the sync
#: and async vector envs must agree on it)
VECTOR_EPISODES = 14


def test_sync_vector_env():
    envs = gym.vector.SyncVectorEnv([make_fn(n_agents=2), make_fn(n_agents=2)])
    assert _drive_gym_vector(envs) == VECTOR_EPISODES


def test_async_vector_env():
    envs = gym.vector.AsyncVectorEnv([make_fn(n_agents=2), make_fn(n_agents=2)], context="fork")
    assert _drive_gym_vector(envs) == VECTOR_EPISODES


def test_sync_and_async_agree():
    fns = [make_fn(n_agents=3), make_fn(n_agents=3)]
    results = []
    for envs in (
        gym.vector.SyncVectorEnv(fns),
        gym.vector.AsyncVectorEnv(fns, context="fork"),
    ):
        obs, _ = envs.reset(seed=[10, 11])
        trace = [obs]
        rng = np.random.default_rng(0)
        for _ in range(100):
            obs, rewards, _, _, _ = envs.step(rng.integers(8, size=2))
            trace.append((obs, rewards))
        envs.close()
        results.append(trace)
    np.testing.assert_equal(results[0], results[1])


# ---- SB3 vec envs ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "vec_cls, kwargs",
    [(DummyVecEnv, {}), (SubprocVecEnv, {"start_method": "fork"})],
    ids=["DummyVecEnv", "SubprocVecEnv"],
)
def test_sb3_vec_envs(vec_cls, kwargs):
    venv = vec_cls([make_fn(n_agents=2), make_fn(n_agents=2)], **kwargs)
    venv.seed(0)
    obs = venv.reset()
    assert set(obs) == set(venv.observation_space.spaces)
    assert all(v.shape[0] == 2 for v in obs.values())
    rng = np.random.default_rng(0)
    dones = 0
    for _ in range(300):
        masks = get_action_masks(venv)
        assert masks.shape == (2, 8) and masks.any(axis=1).all()
        actions = np.array([rng.choice(np.flatnonzero(m)) for m in masks])
        obs, rewards, done, infos = venv.step(actions)
        for i in np.flatnonzero(done):
            dones += 1
            assert "metrics" in infos[i] and "terminal_observation" in infos[i]
            assert infos[i]["TimeLimit.truncated"]
    venv.close()
    assert dones == 17  # measured for these seeds; the same in- and out-of-process


# ---- MaskablePPO ------------------------------------------------------------------------


@pytest.mark.slow
def test_maskable_ppo_smoke_env_action_masks():
    env = make(n_agents=2)
    model = MaskablePPO("MultiInputPolicy", env, n_steps=64, batch_size=64, seed=0, verbose=0)
    model.learn(2000)
    assert model.num_timesteps == 2048  # whole rollouts of 64 steps
    obs, info = env.reset(seed=0)
    for _ in range(50):
        action, _ = model.predict(obs, action_masks=info["action_mask"], deterministic=True)
        assert info["action_mask"][int(action)], "a masked prediction is a legal direction"
        obs, _, _, truncated, info = env.step(int(action))
        if truncated:
            obs, info = env.reset()


def test_maskable_ppo_action_masker_and_vec_env():
    def masked():
        return ActionMasker(make(n_agents=3), lambda e: e.unwrapped.action_masks())

    venv = DummyVecEnv([masked, masked])
    model = MaskablePPO("MultiInputPolicy", venv, n_steps=64, batch_size=64, seed=0, verbose=0)
    model.learn(256)
    obs = venv.reset()
    masks = get_action_masks(venv)
    actions, _ = model.predict(obs, action_masks=masks, deterministic=False)
    assert actions.shape == (2,)
    assert all(masks[i, a] for i, a in enumerate(actions))
    venv.close()


# ---- learning ---------------------------------------------------------------------------

EVAL_SEEDS = range(100, 105)
HORIZON = 100.0  # seconds = decisions (1 s per edge, one agent)


def _mean_return(env: gym.Env, choose, seeds=EVAL_SEEDS) -> float:
    returns = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        obs, info = env.reset(seed=seed)
        total, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(choose(obs, info, rng))
            total += reward
            done = terminated or truncated
        returns.append(total)
    return float(np.mean(returns))


@pytest.mark.slow
@pytest.mark.parametrize("train_seed", [1, 4])
def test_maskable_ppo_learns_line_patrol(train_seed):
    """On 0 - 1 - 2 alternating the ends is optimal (return about -0.824); a uniform
    random walk gets -1.162 on the same seeds. Measured over 15 training seeds (0..14)
    with these settings: the greedy-deterministic policy reaches -0.824 .. -0.826 (an
    untrained deterministic one gets -8.7 for most seeds), the stochastic policy
    -0.83 .. -0.95; the margins asserted are well inside that."""
    graph = line_graph()
    env = make(map=graph, n_agents=1, horizon=HORIZON, reward="idleness")
    evaluation = make(map=graph, n_agents=1, horizon=HORIZON, reward="idleness")

    def uniform(obs, info, rng):
        return int(rng.choice(np.flatnonzero(info["action_mask"])))

    def greedy_idleness(obs, info, rng):
        return int(np.argmax(np.where(info["action_mask"], obs["neighbor_idleness"], -1.0)))

    random_return = _mean_return(evaluation, uniform)
    best_return = _mean_return(evaluation, greedy_idleness)
    assert best_return > random_return + 0.25  # the task does separate good from random

    model = MaskablePPO(
        "MultiInputPolicy",
        env,
        n_steps=128,
        batch_size=64,
        learning_rate=1e-3,
        seed=train_seed,
        verbose=0,
    )
    model.learn(2000)

    def learned(deterministic):
        def choose(obs, info, rng):
            action, _ = model.predict(
                obs, action_masks=info["action_mask"], deterministic=deterministic
            )
            return int(action)

        return choose

    learned_det = _mean_return(evaluation, learned(True))
    learned_sto = _mean_return(evaluation, learned(False))
    assert learned_det > random_return + 0.2, (learned_det, random_return)
    assert learned_sto > random_return + 0.1, (learned_sto, random_return)
    assert learned_det >= best_return - 0.1, (learned_det, best_return)
