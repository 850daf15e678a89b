"""A learned policy: an sb3-contrib MaskablePPO model acting through the env."""

from __future__ import annotations

from pathlib import Path

from .base import Policy


class ModelPolicy(Policy):
    """A MaskablePPO model in memory acting as a policy: its masked actions,
    deterministic unless told otherwise (a model being trained, or a loaded one)."""

    name = "ppo"
    communicates = True  # its observation carries the shared idleness

    def __init__(self, model, deterministic: bool = True):
        super().__init__()
        self.model = model
        self.deterministic = deterministic

    def act(self, obs: dict, info: dict) -> int:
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
        spaces = getattr(self.model.observation_space, "spaces", {})
        # the env's observation="global" adds every vertex's idleness
        self.observation = "global" if "idleness" in spaces else "local"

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
