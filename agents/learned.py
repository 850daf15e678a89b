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
            self.model = MaskablePPO.load(str(self.path), device="cpu")
        except Exception as exc:  # a zip that is not a model: zipfile, pickle, key errors
            raise ValueError(f"ppo: {self.path}: not a MaskablePPO model ({exc})") from None
        self.deterministic = deterministic
        spaces = getattr(self.model.observation_space, "spaces", {})
        # the env's observation="global" adds every vertex's idleness
        self.observation = "global" if "idleness" in spaces else "local"

    def check_env(self, env) -> None:
        """ValueError unless ``env``'s observations are the ones the model was trained on."""
        if env.observation_space != self.model.observation_space:
            ours = {k: s.shape for k, s in env.observation_space.spaces.items()}
            its = {k: s.shape for k, s in self.model.observation_space.spaces.items()}
            raise ValueError(
                f"ppo: {self.path} was trained on observations {its}; "
                f"{env.unwrapped.map_name} with {env.unwrapped.n_agents} agents gives {ours}"
            )

    def act(self, obs: dict, info: dict) -> int:
        action, _ = self.model.predict(
            obs, action_masks=info["action_mask"], deterministic=self.deterministic
        )
        return int(action)
