"""A learned policy: an sb3-contrib MaskablePPO model acting through the env."""

from __future__ import annotations

from pathlib import Path

from .base import Policy


class PPOPolicy(Policy):
    """``make_policy("ppo", path="model.zip")``: deterministic masked actions of a saved model."""

    name = "ppo"
    communicates = True  # its observation carries the shared idleness

    def __init__(self, path: str | None = None, deterministic: bool = True):
        super().__init__()
        if path is None:
            raise ValueError("ppo: pass path= to a saved MaskablePPO model (.zip)")
        self.path = Path(path)
        if not self.path.is_file():
            raise ValueError(f"ppo: {self.path}: no such model file")
        try:
            from sb3_contrib import MaskablePPO
        except ImportError as exc:
            raise ImportError(
                "ppo policies need sb3-contrib: pip install 'topopatrol[train]'"
            ) from exc
        self.model = MaskablePPO.load(str(self.path), device="cpu")
        self.deterministic = deterministic

    def act(self, obs: dict, info: dict) -> int:
        action, _ = self.model.predict(
            obs, action_masks=info["action_mask"], deterministic=self.deterministic
        )
        return int(action)
