"""A learned policy: an sb3-contrib MaskablePPO model acting through the env.

A deterministic policy of the usual shape (a ``MultiInputPolicy`` or ``MlpPolicy``
whose features are the flattened observation and whose actor is a stack of linear
layers and activations) acts through :class:`NumpyActor`, the same arithmetic in numpy
without SB3's per-call overhead (a fraction of its cost per decision); any other model
acts through ``model.predict``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from topo_gym.observations import mode_of

from .base import Policy

#: torch activation classes NumpyActor evaluates, by class name
_ACTIVATIONS = {
    "Tanh": np.tanh,
    "ReLU": lambda x: np.maximum(x, 0.0),
    "ELU": lambda x: np.where(x > 0, x, np.expm1(np.minimum(x, 0.0))),
    "LeakyReLU": lambda x: np.where(x > 0, x, 0.01 * x),
}


class NumpyActor:
    """The deterministic masked action of an SB3 actor, in numpy: the observation's
    keys flattened in the observation space's order, the actor's layers, the logits of
    the legal actions' argmax (the first on ties, as torch's). :meth:`of` returns None
    for a policy of another shape."""

    def __init__(self, keys: list[str] | None, layers: list):
        self.keys, self.layers = keys, layers

    @classmethod
    def of(cls, policy) -> NumpyActor | None:
        import torch.nn as nn
        from stable_baselines3.common.torch_layers import CombinedExtractor, FlattenExtractor

        extractor = policy.pi_features_extractor
        if isinstance(extractor, CombinedExtractor):
            if not all(isinstance(e, nn.Flatten) for e in extractor.extractors.values()):
                return None
            keys = list(extractor.extractors)
        elif isinstance(extractor, FlattenExtractor):
            keys = None
        else:
            return None
        layers = []
        modules = [*policy.mlp_extractor.policy_net, policy.action_net]
        for m in modules:
            if isinstance(m, nn.Linear):
                weight = m.weight.detach().cpu().numpy().astype(np.float32).T.copy()
                bias = m.bias.detach().cpu().numpy().astype(np.float32).copy()
                layers.append((weight, bias))
            elif type(m).__name__ in _ACTIVATIONS and (
                not isinstance(m, nn.LeakyReLU) or m.negative_slope == 0.01
            ):
                layers.append(_ACTIVATIONS[type(m).__name__])
            else:
                return None
        return cls(keys, layers)

    def act(self, obs, mask: np.ndarray) -> int:
        if self.keys is None:
            x = np.asarray(obs, dtype=np.float32).ravel()
        else:
            x = np.concatenate([np.asarray(obs[k], dtype=np.float32).ravel() for k in self.keys])
        for layer in self.layers:
            x = x @ layer[0] + layer[1] if isinstance(layer, tuple) else layer(x)
        return int(np.argmax(np.where(mask, x, -np.inf)))


class ModelPolicy(Policy):
    """A MaskablePPO model in memory acting as a policy: its masked actions,
    deterministic unless told otherwise (a model being trained, or a loaded one)."""

    name = "ppo"
    communicates = True  # its observation carries the shared idleness

    def __init__(self, model, deterministic: bool = True):
        super().__init__()
        self.model = model
        self.deterministic = deterministic
        # the weights as they are now: a model trained further needs a new ModelPolicy
        self.actor = NumpyActor.of(model.policy) if deterministic else None

    def act(self, obs: dict, info: dict) -> int:
        if self.actor is not None:
            return self.actor.act(obs, info["action_mask"])
        action, _ = self.model.predict(
            obs, action_masks=info["action_mask"], deterministic=self.deterministic
        )
        return int(action)


class PPOPolicy(ModelPolicy):
    """``make_policy("ppo", path="model.zip")``: deterministic masked actions of a saved model."""

    def __init__(self, path: str | None = None, deterministic: bool = True):
        if not path:
            raise ValueError("ppo: give a saved MaskablePPO model, e.g. ppo:runs/NAME/model.zip")
        self.path = Path(path)
        if not self.path.is_file():
            raise ValueError(f"ppo: {self.path}: no such model file")
        try:
            from sb3_contrib import MaskablePPO
        except ImportError as exc:
            raise ImportError(
                "ppo policies need sb3-contrib: pip install 'topopatrol[train]'"
            ) from exc
        try:
            model = MaskablePPO.load(str(self.path), device="cpu")
        except Exception as exc:  # a zip that is not a model: zipfile, pickle, key errors
            raise ValueError(f"ppo: {self.path}: not a MaskablePPO model ({exc})") from None
        super().__init__(model, deterministic)
        # the env's observation mode the model was trained with, told by the fields it adds
        self.observation = mode_of(getattr(self.model.observation_space, "spaces", {}))

    def check_env(self, env, where: str) -> None:
        """ValueError unless ``env``'s observations have the keys, shapes, dtypes and
        bounds the model was trained on. The env's local observations are the same for
        every map and team size, so a model plays any; a model saved with other bounds
        (an older observation layout) is refused rather than fed values on another scale."""

        def layout(space) -> dict:
            return {
                k: (s.shape, str(s.dtype), float(s.low.min()), float(s.high.max()))
                for k, s in space.spaces.items()
            }

        ours, its = layout(env.observation_space), layout(self.model.observation_space)
        if ours != its:
            differ = sorted(k for k in ours.keys() | its.keys() if ours.get(k) != its.get(k))
            shown = "; ".join(f"{k}: {its.get(k, 'none')} vs {ours.get(k, 'none')}" for k in differ)
            raise ValueError(
                f"ppo: {self.path} was trained on other observations than {where} gives "
                f"(model vs env: {shown})"
            )
