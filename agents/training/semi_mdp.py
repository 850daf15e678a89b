"""MaskablePPO for a semi-MDP: the discount counts simulated seconds, not decisions.

TopoPatrol-v0's decisions last as long as their edge: ``info["dt"]`` is the
simulated time a step advanced. With a per-decision ``gamma`` a short edge
discounts the future less than a long one, and a policy can push the penalties of
the idleness reward into the discounted future by taking short edges. With
``gamma_per_s`` the discount of step t is ``gamma_per_s ** dt_t``, applied in the
returns and GAE advantages (the lambda stays per decision):

    delta_t = r_t + g_t * V(s_t+1) * (1 - done_t) - V(s_t),   g_t = gamma_per_s ** dt_t
    A_t     = delta_t + g_t * lambda * (1 - done_t) * A_t+1

and in the bootstrap of an episode cut by its time limit (``r_t += g_t * V(s_T)``,
as SB3 does with ``gamma``). ``gamma_per_s=None`` is plain MaskablePPO.
Works with vector envs and their auto-resets: the last step of an episode reads
that step's ``info["dt"]``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from sb3_contrib import MaskablePPO
from sb3_contrib.common.maskable.buffers import MaskableDictRolloutBuffer, MaskableRolloutBuffer
from sb3_contrib.common.maskable.utils import get_action_masks, is_masking_supported
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.utils import obs_as_tensor
from stable_baselines3.common.vec_env import VecEnv


def step_discounts(infos: list[dict[str, Any]], gamma_per_s: float) -> np.ndarray:
    """``gamma_per_s ** info["dt"]`` per env; a ValueError if an env gives no dt."""
    try:
        dt = np.array([info["dt"] for info in infos], dtype=np.float64)
    except KeyError:
        raise ValueError(
            "gamma_per_s needs info['dt'] (the simulated seconds a step advanced) from "
            "every env step; TopoPatrol-v0 gives it, other envs must too"
        ) from None
    return (gamma_per_s**dt).astype(np.float32)


class _TimeDiscounted:
    """Mixin for SB3 rollout buffers: a discount per step, used by the GAE."""

    discounts: np.ndarray

    def reset(self) -> None:
        super().reset()  # type: ignore[misc]
        self.discounts = np.zeros((self.buffer_size, self.n_envs), dtype=np.float32)

    def add(self, *args, discount: np.ndarray, **kwargs) -> None:
        self.discounts[self.pos] = discount  # before add() moves pos on
        super().add(*args, **kwargs)  # type: ignore[misc]

    def compute_returns_and_advantage(self, last_values: th.Tensor, dones: np.ndarray) -> None:
        last_values = last_values.clone().cpu().numpy().flatten()
        last_gae = np.zeros(self.n_envs, dtype=np.float32)
        for step in reversed(range(self.buffer_size)):
            if step == self.buffer_size - 1:
                next_non_terminal = 1.0 - dones.astype(np.float32)
                next_values = last_values
            else:
                next_non_terminal = 1.0 - self.episode_starts[step + 1]
                next_values = self.values[step + 1]
            g = self.discounts[step]
            delta = self.rewards[step] + g * next_values * next_non_terminal - self.values[step]
            last_gae = delta + g * self.gae_lambda * next_non_terminal * last_gae
            self.advantages[step] = last_gae
        self.returns = self.advantages + self.values


class TimeDiscountedRolloutBuffer(_TimeDiscounted, MaskableRolloutBuffer):
    """MaskableRolloutBuffer with a discount per step."""


class TimeDiscountedDictRolloutBuffer(_TimeDiscounted, MaskableDictRolloutBuffer):
    """MaskableDictRolloutBuffer with a discount per step."""


class SemiMDPMaskablePPO(MaskablePPO):
    """MaskablePPO whose discount is ``gamma_per_s ** dt`` per step (module docstring).

    ``gamma_per_s``: the discount per simulated second, in (0, 1]; ``None`` keeps
    MaskablePPO's per-decision ``gamma``. Saved and loaded with the model.
    """

    def __init__(self, *args, gamma_per_s: float | None = None, **kwargs):
        if gamma_per_s is not None and not (
            isinstance(gamma_per_s, (int, float)) and 0 < gamma_per_s <= 1
        ):
            raise ValueError(f"gamma_per_s must be a number in (0, 1], got {gamma_per_s!r}")
        self.gamma_per_s = None if gamma_per_s is None else float(gamma_per_s)
        super().__init__(*args, **kwargs)

    def _setup_model(self) -> None:
        if self.gamma_per_s is not None and self.rollout_buffer_class is None:
            self.rollout_buffer_class = (
                TimeDiscountedDictRolloutBuffer
                if isinstance(self.observation_space, spaces.Dict)
                else TimeDiscountedRolloutBuffer
            )
        super()._setup_model()

    def collect_rollouts(
        self,
        env: VecEnv,
        callback: BaseCallback,
        rollout_buffer,
        n_rollout_steps: int,
        use_masking: bool = True,
    ) -> bool:
        if self.gamma_per_s is None:
            return super().collect_rollouts(
                env, callback, rollout_buffer, n_rollout_steps, use_masking
            )
        if not isinstance(rollout_buffer, _TimeDiscounted):
            raise TypeError("gamma_per_s needs a TimeDiscounted rollout buffer")
        if use_masking and not is_masking_supported(env):
            raise ValueError("the env gives no action masks (action_masks())")
        self.policy.set_training_mode(False)
        rollout_buffer.reset()
        callback.on_rollout_start()
        action_masks = None
        for _ in range(n_rollout_steps):
            with th.no_grad():
                obs_tensor = obs_as_tensor(self._last_obs, self.device)
                if use_masking:
                    action_masks = get_action_masks(env)
                actions, values, log_probs = self.policy(obs_tensor, action_masks=action_masks)
            actions = actions.cpu().numpy()
            new_obs, rewards, dones, infos = env.step(actions)
            self.num_timesteps += env.num_envs
            callback.update_locals(locals())
            if not callback.on_step():
                return False
            self._update_info_buffer(infos, dones)
            if isinstance(self.action_space, spaces.Discrete):
                actions = actions.reshape(-1, 1)
            discount = step_discounts(infos, self.gamma_per_s)
            for idx, done in enumerate(dones):  # a time-limit cut: bootstrap (SB3 #633)
                info = infos[idx]
                if (
                    done
                    and info.get("terminal_observation") is not None
                    and info.get("TimeLimit.truncated", False)
                ):
                    terminal_obs = self.policy.obs_to_tensor(info["terminal_observation"])[0]
                    with th.no_grad():
                        terminal_value = self.policy.predict_values(terminal_obs)[0]
                    rewards[idx] += discount[idx] * terminal_value.item()
            rollout_buffer.add(
                self._last_obs,
                actions,
                rewards,
                self._last_episode_starts,
                values,
                log_probs,
                action_masks=action_masks,
                discount=discount,
            )
            self._last_obs = new_obs
            self._last_episode_starts = dones
        with th.no_grad():
            values = self.policy.predict_values(obs_as_tensor(new_obs, self.device))
        rollout_buffer.compute_returns_and_advantage(last_values=values, dones=dones)
        callback.on_rollout_end()
        return True
