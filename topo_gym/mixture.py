"""TopoPatrolMix-v0: TopoPatrol-v0 on a map and a team size drawn at each reset."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import gymnasium as gym

from extraction.graph import TopoGraph
from topo_base.config import is_integer, unknown_key

from .env import TopoPatrolEnv
from .maps import MapSource, resolve

#: keys of ``reset(options=...)`` the mixture reads itself (the rest go to the env)
MIXTURE_OPTIONS = ("map", "n_agents")
#: the inner env's reset seed is drawn from [0, SEED_RANGE): it all but never equals one of
#: topo-eval's seeds 0..N-1 (agents/seeds.py), so no training episode starts as one of them
SEED_RANGE = 2**62

MapArgument = str | os.PathLike | TopoGraph | MapSource


class PatrolMixture(gym.Env):
    """TopoPatrol-v0 whose map and team size are drawn at each reset, so that one policy
    learns every team size on several maps.

    ``PatrolMixture(maps=[...], n_agents=[1, 2, 3, 4], **kwargs)`` keeps one
    :class:`~topo_gym.env.TopoPatrolEnv` per (map, team size) pair, made with ``kwargs``
    (any TopoPatrol-v0 argument but ``map`` and ``n_agents``) the first time the pair is
    drawn; ``step``, ``action_masks()``, ``render()``, ``metrics()`` are the current
    env's (:attr:`current`).

    ## Action Space
    TopoPatrol-v0's ``Discrete(8)``, the same for every map and team.

    ## Observation Space
    TopoPatrol-v0's local ``Dict`` observation, whose bounds are the same for every map
    and team (checked for every env made). ``observation="global"`` is refused: its
    ``idleness`` box has one entry per vertex of the map.

    ## Rewards
    The current env's (TopoPatrol-v0's ``reward``), normalised per map as there: an
    episode's return is ``-AGI / idleness_scale`` of its map.

    ## Starting State
    ``reset(seed=...)`` draws a map and a team size, uniformly and independently, from
    ``self.np_random``, then a seed in ``[0, SEED_RANGE)`` from the same generator, with
    which it resets that pair's env: the same seed gives the same pair and the same
    episode, and the resets after it the same sequence. ``reset(options={"map": i or
    name, "n_agents": k})`` picks the map (by index or name) and/or the team size (one
    of ``n_agents``) instead of the draw (the generator still advances as if drawn);
    other options (``start``) go to the env. ``info`` carries ``"map"`` (its name) and
    ``"n_agents"`` on every reset and step.

    ## Episode End
    The current env's: truncated at its ``horizon`` with ``info["metrics"]``.

    ## Arguments
    ``maps``: a non-empty list of what :func:`topo_gym.maps.resolve` takes (names,
    paths, TopoGraphs, MapSources), each resolved once, their names distinct;
    ``n_agents``: a non-empty list of distinct team sizes (or one integer), each at most
    the vertices of every map (ValueError naming the map and the size otherwise);
    ``render_mode`` and the rest: TopoPatrol-v0's, for every env. The env of each map's
    first team size is made at construction (checking the arguments on every map); the
    other pairs' envs when first drawn, once.

    ## Version History
    * v0: initial version.
    """

    metadata = TopoPatrolEnv.metadata

    def __init__(
        self,
        maps: Sequence[MapArgument] | None = None,
        n_agents: Sequence[int] | int = (1,),
        render_mode: str | None = None,
        **kwargs: Any,
    ):
        for key in ("map", "n_agents"):
            if key in kwargs:
                raise ValueError(f"TopoPatrolMix-v0: give maps=[...] and n_agents=[...], not {key}")
        if kwargs.get("observation", "local") == "global":
            raise ValueError(
                "TopoPatrolMix-v0: observation='global' has one idleness entry per vertex, "
                "so its size differs between maps; use observation='local'"
            )
        if maps is None or isinstance(maps, (str, os.PathLike, TopoGraph, MapSource)):
            raise ValueError(f"TopoPatrolMix-v0: maps must be a list of maps, got {maps!r}")
        maps = list(maps)
        if not maps:
            raise ValueError("TopoPatrolMix-v0: maps is empty; give at least one map")
        self.sources = [resolve(m) for m in maps]
        names = [s.name for s in self.sources]
        for name in names:
            if names.count(name) > 1:
                raise ValueError(
                    f"TopoPatrolMix-v0: maps: two maps are named '{name}'; give each map "
                    "once (or MapSources of distinct names)"
                )
        sizes = [n_agents] if is_integer(n_agents) else n_agents
        if isinstance(sizes, (str, bytes)) or not isinstance(sizes, Sequence) or not sizes:
            raise ValueError(
                f"TopoPatrolMix-v0: n_agents must be a team size or a non-empty list of them, "
                f"got {n_agents!r}"
            )
        for k in sizes:
            if not (is_integer(k) and k >= 1):
                raise ValueError(f"TopoPatrolMix-v0: n_agents: {k!r} is not a team size >= 1")
            if list(sizes).count(k) > 1:
                raise ValueError(f"TopoPatrolMix-v0: n_agents: team size {k} is given twice")
        self.team_sizes = tuple(int(k) for k in sizes)
        for source in self.sources:
            n = source.graph.n_vertices
            for k in self.team_sizes:
                if k > n:
                    raise ValueError(
                        f"TopoPatrolMix-v0: n_agents: a team of {k} does not fit map "
                        f"'{source.name}' ({n} vertices); give team sizes of at most {n}"
                    )
        self.render_mode = render_mode
        self._kwargs = {**kwargs, "render_mode": render_mode}
        self._envs: dict[tuple[int, int], TopoPatrolEnv] = {}
        first = self._env(0, 0)
        self.observation_space = first.observation_space
        self.action_space = first.action_space
        for i in range(1, len(self.sources)):
            self._env(i, 0)
        self.pair = (0, 0)  #: (map index, team size index) of the current env

    def _env(self, i: int, j: int) -> TopoPatrolEnv:
        """The env of map ``i`` and team size ``j``, made (and its spaces checked) once."""
        env = self._envs.get((i, j))
        if env is not None:
            return env
        env = TopoPatrolEnv(map=self.sources[i], n_agents=self.team_sizes[j], **self._kwargs)
        if self._envs and (
            env.observation_space != self.observation_space or env.action_space != self.action_space
        ):
            env.close()
            raise ValueError(
                f"TopoPatrolMix-v0: the spaces of map '{self.sources[i].name}' with "
                f"{self.team_sizes[j]} agents differ from the first pair's"
            )
        self._envs[(i, j)] = env
        return env

    @property
    def current(self) -> TopoPatrolEnv:
        """The env of the current (map, team size) pair."""
        return self._env(*self.pair)

    @property
    def map_names(self) -> list[str]:
        """The maps' names, in order."""
        return [s.name for s in self.sources]

    def _pick(self, options: dict) -> tuple[int, int]:
        """The pair: drawn from ``self.np_random``, then replaced by the options' picks."""
        i = int(self.np_random.integers(len(self.sources)))
        j = int(self.np_random.integers(len(self.team_sizes)))
        if "map" in options:
            m = options["map"]
            names = self.map_names
            if is_integer(m) and 0 <= m < len(names):
                i = int(m)
            elif isinstance(m, str) and m in names:
                i = names.index(m)
            else:
                raise ValueError(
                    f"reset(options=...): map {m!r} is not one of the mixture's maps "
                    f"(indices 0..{len(names) - 1} or names {', '.join(names)})"
                )
        if "n_agents" in options:
            k = options["n_agents"]
            if not (is_integer(k) and int(k) in self.team_sizes):
                raise ValueError(
                    f"reset(options=...): n_agents {k!r} is not one of the mixture's team "
                    f"sizes {list(self.team_sizes)}"
                )
            j = self.team_sizes.index(int(k))
        return i, j

    def _tag(self, info: dict) -> dict:
        info["map"] = self.sources[self.pair[0]].name
        info["n_agents"] = self.team_sizes[self.pair[1]]
        return info

    # ---- Gymnasium API -------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if seed is not None and not (is_integer(seed) and seed >= 0):
            raise ValueError(f"reset(seed=...) must be None or an integer >= 0, got {seed!r}")
        super().reset(seed=None if seed is None else int(seed))
        if options is not None and not isinstance(options, dict):
            raise ValueError(f"reset(options=...) must be a dict or None, got {options!r}")
        options = options or {}
        for key in options:
            if key not in (*MIXTURE_OPTIONS, "start"):
                raise unknown_key("reset(options=...)", str(key), (*MIXTURE_OPTIONS, "start"))
        pair = self._pick(options)
        inner_seed = int(self.np_random.integers(SEED_RANGE))
        self.pair = pair
        rest = {k: v for k, v in options.items() if k not in MIXTURE_OPTIONS}
        obs, info = self.current.reset(seed=inner_seed, options=rest or None)
        return obs, self._tag(info)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.current.step(action)
        return obs, reward, terminated, truncated, self._tag(info)

    def action_masks(self):
        """Legal directions for the agent deciding now (the current env's)."""
        return self.current.action_masks()

    def metrics(self) -> dict[str, float]:
        """The current env's metrics (:meth:`TopoPatrolEnv.metrics`)."""
        return self.current.metrics()

    def render(self):
        return self.current.render()

    def close(self):
        for env in self._envs.values():
            env.close()
