"""TopoPatrol-v0: a team of agents patrolling the vertices of a topological graph."""

from __future__ import annotations

import inspect
import math
import os
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from extraction.graph import DIRECTIONS, TopoGraph
from topo_base.config import did_you_mean, finite_number, is_integer, unknown_key

from .layout import ACTION_RULE, N_SLOTS, Layout, action_index
from .maps import MapSource, resolve
from .metrics import compute_metrics, metrics_from_sim
from .observations import EXTRAS
from .render import EnvRendering
from .sim import PatrolSim
from .starts import start_vertices

OBSERVATIONS = tuple(EXTRAS)
#: the most ticks (pixel steps) an episode may last: the clock, the visit log and the
#: metrics stay exact and bounded (10**10 ticks is 16 years at 0.05 m and 1 m/s)
MAX_EPISODE_TICKS = 10**10
REWARDS = ("visit", "idleness")
ILLEGAL = ("nearest", "raise")
RESET_OPTIONS = ("start",)
IDLENESS_BOUND = 100.0  #: observed idleness is clipped here (x idleness_scale)


class TopoPatrolEnv(gym.Env):
    """Patrol the vertices of a topological graph with a team of agents.

    Agents share one policy and decide one at a time: each ``step(action)`` is
    the choice of the agent standing at a vertex (``info["agent"]``); the
    simulation then runs to the next arrival of any agent and the observation
    is for the agent that must decide next (a semi-MDP). An edge of
    ``weight_px`` pixel steps takes ``weight_px * resolution / speed`` seconds;
    a step's ``info["dt"]`` is the simulated seconds it advanced (to the next
    arrival, or to the horizon), what a discount per second counts.

    ## Action Space
    ``Discrete(8)``: the compass direction of the edge to take, in the order
    N NE E SE S SW W NW. ``action_masks()`` and ``info["action_mask"]`` mark
    the legal ones. With ``illegal_action="nearest"`` an illegal direction is
    replaced by the legal one nearest in angle (ties clockwise); with
    ``"raise"`` it raises ValueError listing the legal directions. An action
    outside 0..7, or not an integer (numpy integers are), always raises ValueError.

    ## Observation Space
    ``Dict`` of float32 boxes, for the deciding agent's vertex:
    ``position`` (2,) pixel (col, row) / map size; ``degree`` (1,) degree / 8;
    and per direction slot (8,): ``edge`` (1 if an edge leaves there),
    ``travel_time``, ``neighbor_idleness`` (shared idleness of the vertex
    reached), ``neighbor_degree`` (/ 8), ``agents_at`` (other agents standing
    there) and ``agents_heading`` (agents on their way there), as fractions of
    the team. Times and idleness are divided by ``idleness_scale`` = the sum of
    all edges' travel times (``travel_time`` <= 1); idleness is clipped at
    ``IDLENESS_BOUND`` = 100. The bounds are the same for every map and team.
    ``observation="global"`` adds ``idleness`` (N,), every vertex's idleness,
    whose size depends on the map; ``"teammates"`` adds ``teammate_time`` (8,),
    how soon a teammate could reach each neighbour (:mod:`topo_gym.teammates`);
    ``"regions"`` adds, per slot, the mean and highest idleness, the share of the
    vertices and the fraction of the team bound for the region a shortest path leaves
    by that slot (``region_*``, each (8,): :mod:`topo_gym.regions`); ``"voronoi"`` adds
    to those the same of the region's vertices no teammate reaches sooner (ties: lowest
    index; ``voronoi_*``: :mod:`topo_gym.voronoi`); ``"local"`` is the fastest.

    ## Rewards
    ``"visit"`` (default): the idleness of the vertices reached during the step
    (before the visit resets it), divided by ``idleness_scale`` (Santana et al.
    2004). ``"idleness"``: minus the integral of the mean vertex idleness over
    the time the step advanced, divided by ``horizon * idleness_scale``; an
    episode's return is then ``-AGI / idleness_scale`` with AGI over the whole
    episode (with a ``warmup``, ``info["metrics"]`` leaves the warm-up out and
    the reward does not). The default is what PPO learns from: in
    ``docs/learning.md`` (``benchmarks/learning.py``) policies trained on
    ``"visit"`` beat CR while those trained on ``"idleness"``, the team's
    shared penalty, stay worse than random patrolling at the same budget.

    ## Starting State
    Every vertex has idleness 0 and the agents stand on their start vertices
    (a visit at t = 0): ``start="spread"`` (seeded, far apart), ``"random"``
    (distinct, seeded), a list of vertex ids, or ``"poses:<key>"`` with
    ``initial_poses=<patrolling_sim initial_poses.txt>`` (nearest vertices).

    ## Episode End
    Episodes are truncated when simulated time reaches ``horizon`` seconds;
    they never terminate. The last step's ``info["metrics"]`` holds every
    figure of :mod:`topo_gym.metrics` (over [warmup, horizon]), as does a
    ``max_episode_steps`` cut (over [warmup, now]; see :mod:`topo_gym.wrappers`).

    ## Arguments
    ``map`` (bundled name, path to a ROS YAML, image, ``.graph`` or ``.json``, a
    TopoGraph, or a :class:`~topo_gym.maps.MapSource` resolved once for many envs;
    default the bundled ``office``), ``n_agents`` (1), ``speed`` (1.0 m/s),
    ``start``, ``initial_poses``, ``horizon`` (1800 s), ``warmup`` (0 s),
    ``observation`` (a key of :data:`topo_gym.observations.EXTRAS`), ``reward`` ("visit"/"idleness"),
    ``illegal_action`` ("nearest"/"raise"), ``render_mode`` ("rgb_array"/"ansi"/"human",
    :mod:`topo_gym.render`), ``keep_log`` (True: record every visit in ``env.sim.log``,
    which evaluation's curves and CBLS read; False: keep only the O(V) state the metrics
    need, the same figures up to float rounding, for training). An episode lasts from one to
    ``MAX_EPISODE_TICKS`` pixel steps of ``resolution / speed`` seconds.

    ## Version History
    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "ansi", "human"], "render_fps": 8}

    def __init__(
        self,
        map: str | os.PathLike | TopoGraph | MapSource | None = None,  # noqa: A002 - documented name
        n_agents: int = 1,
        speed: float = 1.0,
        start: str | list[int] = "spread",
        horizon: float = 1800.0,
        warmup: float = 0.0,
        observation: str = "local",
        reward: str = "visit",
        illegal_action: str = "nearest",
        initial_poses: str | os.PathLike | None = None,
        render_mode: str | None = None,
        keep_log: bool = True,
        **unknown: Any,
    ):
        if unknown:
            raise_unknown(unknown)
        for name, value, choices in (
            ("observation", observation, OBSERVATIONS),
            ("reward", reward, REWARDS),
            ("illegal_action", illegal_action, ILLEGAL),
        ):
            if value not in choices:
                raise ValueError(f"{name}={value!r}: expected one of {', '.join(choices)}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode={render_mode!r}: expected one of {self.metadata['render_modes']}"
            )
        if not is_integer(n_agents):
            raise ValueError(f"n_agents must be an integer, got {n_agents!r}")
        if not (finite_number(speed) and speed > 0):
            raise ValueError(f"speed must be a number > 0 (m/s), got {speed!r}")
        if not (finite_number(horizon) and horizon > 0):
            raise ValueError(f"horizon must be a number > 0 (seconds), got {horizon!r}")
        if not (finite_number(warmup) and 0 <= warmup < horizon):
            raise ValueError(f"warmup must be >= 0 and below horizon ({horizon} s), got {warmup!r}")
        if not isinstance(keep_log, (bool, np.bool_)):
            raise ValueError(f"keep_log must be True or False, got {keep_log!r}")
        source = resolve(map)
        self.map_name = source.name
        self.layout = Layout(source.graph, source.name)
        self._classes = source.classes
        n = self.layout.n_vertices
        if not 1 <= int(n_agents) <= n:
            raise ValueError(
                f"n_agents must be between 1 and the {n} vertices of {source.name}, got {n_agents}"
            )
        self.n_agents = int(n_agents)
        self.speed = float(speed)
        self.horizon = float(horizon)
        self.warmup = float(warmup)
        self.observation_mode = observation
        self.reward_mode = reward
        self.illegal_action = illegal_action
        self.render_mode = render_mode
        self.start = start
        if initial_poses is not None and not isinstance(initial_poses, (str, os.PathLike)):
            raise ValueError(
                f"initial_poses must be the path of a patrolling_sim initial_poses.txt, "
                f"got {initial_poses!r}"
            )
        self.initial_poses = Path(initial_poses) if initial_poses is not None else None
        # clock: one tick = one pixel step
        self.seconds_per_tick = self.layout.resolution / self.speed
        self._check_episode_length()
        self.horizon_ticks = self._to_ticks(self.horizon)
        self.warmup_ticks = self._to_ticks(self.warmup)
        if self.warmup_ticks >= self.horizon_ticks:  # both rounded to the same tick
            raise ValueError(
                f"warmup must end at least one step ({self.seconds_per_tick:g} s) before "
                f"horizon ({self.horizon:g} s), got {warmup!r}"
            )
        self.idleness_scale = self.layout.total_weight * self.seconds_per_tick  # seconds
        self._tick_to_obs = self.seconds_per_tick / self.idleness_scale  # = 1 / total weight
        self._reward_norm = 1.0 / (2.0 * n * self.horizon_ticks * self.layout.total_weight)
        self._build_spaces()
        self._build_static()
        self.keep_log = bool(keep_log)
        self.sim = PatrolSim(self.layout, self.n_agents, self.warmup_ticks, self.keep_log)
        self.rendering = EnvRendering(self)  # render(), close(); .renderer() draws frames
        if not (isinstance(start, str) and start in ("spread", "random")):
            # explicit ids and poses need no randomness: check them now, not at reset
            start_vertices(self.layout, self.n_agents, start, None, self.initial_poses)

    def _check_episode_length(self) -> None:
        """One tick to MAX_EPISODE_TICKS per episode, or a ValueError naming the three factors."""
        spt = self.seconds_per_tick
        ticks = self.horizon / spt if spt > 0 else math.inf
        if 1 - 1e-9 <= ticks <= MAX_EPISODE_TICKS and math.isfinite(spt) and spt > 0:
            return
        factors = (
            f"horizon={self.horizon:g} s, speed={self.speed:g} m/s and the map's resolution "
            f"{self.layout.resolution:g} m/px make {ticks:.3g} pixel steps of {spt:.3g} s"
        )
        if ticks < 1:
            raise ValueError(
                f"{factors}: an episode must last at least one step (an edge takes at least "
                f"one); raise horizon or lower speed"
            )
        raise ValueError(
            f"{factors}: at most {MAX_EPISODE_TICKS:.0e} per episode; lower horizon or raise "
            f"speed (or check the map's resolution)"
        )

    def _to_ticks(self, seconds: float):
        """Seconds as ticks: an exact int when it is one (up to float noise), else a float."""
        ticks = seconds / self.seconds_per_tick
        return round(ticks) if abs(ticks - round(ticks)) < 1e-9 else ticks

    # ---- spaces -----------------------------------------------------------------
    def _build_spaces(self) -> None:
        unit = spaces.Box(0.0, 1.0, (N_SLOTS,), np.float32)
        idle = spaces.Box(0.0, IDLENESS_BOUND, (N_SLOTS,), np.float32)
        fields = {
            "position": spaces.Box(0.0, 1.0, (2,), np.float32),
            "degree": spaces.Box(0.0, 1.0, (1,), np.float32),
            "edge": unit,
            "travel_time": unit,
            "neighbor_idleness": idle,
            "neighbor_degree": unit,
            "agents_at": unit,
            "agents_heading": unit,
        }
        extra = EXTRAS[self.observation_mode]  # the mode's fields (topo_gym.observations)
        self._extra = None if extra is None else extra(self.layout, IDLENESS_BOUND)
        fields.update({} if self._extra is None else self._extra.spaces)
        self.observation_space = spaces.Dict(fields)
        self.action_space = spaces.Discrete(N_SLOTS)

    # layout of the flat per-step buffer the local observation is a set of views of
    _FIELDS = (
        ("position", 2),
        ("degree", 1),
        ("edge", N_SLOTS),
        ("travel_time", N_SLOTS),
        ("neighbor_degree", N_SLOTS),
        ("neighbor_idleness", N_SLOTS),
        ("agents_at", N_SLOTS),
        ("agents_heading", N_SLOTS),
    )
    _N_STATIC = 2 + 1 + 3 * N_SLOTS

    def _build_static(self) -> None:
        lay = self.layout
        nb = lay.neighbor_array
        safe = np.where(nb >= 0, nb, 0)
        self._present_mask = [list(map(bool, row)) for row in lay.mask]
        size = sum(n for _, n in self._FIELDS)
        static = np.zeros((lay.n_vertices, size), dtype=np.float32)
        static[:, 0:2] = lay.positions_norm
        static[:, 2] = lay.degrees / 8.0
        o = 3
        static[:, o : o + N_SLOTS] = lay.mask
        travel = np.minimum(lay.weight_array * self._tick_to_obs, 1.0)  # > 1: odd files only
        static[:, o + N_SLOTS : o + 2 * N_SLOTS] = travel
        static[:, o + 2 * N_SLOTS : o + 3 * N_SLOTS] = np.where(
            lay.mask, lay.degrees[safe] / 8.0, 0.0
        )
        self._static_rows = static
        self._slices = []
        start = 0
        for name, n in self._FIELDS:
            self._slices.append((name, slice(start, start + n)))
            start += n
        # slot index lists of the dynamic part, per vertex: (slot, neighbour) of real edges
        self._dynamic = [
            [(k, u) for k, (u, p) in enumerate(zip(nbs, pres, strict=True)) if p]
            for nbs, pres in zip(safe.tolist(), self._present_mask, strict=True)
        ]

    # ---- Gymnasium API -------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if seed is not None and not (is_integer(seed) and seed >= 0):
            raise ValueError(f"reset(seed=...) must be None or an integer >= 0, got {seed!r}")
        super().reset(seed=None if seed is None else int(seed))  # numpy ints too
        start = self.start
        if options is not None:
            if not isinstance(options, dict):
                raise ValueError(f"reset(options=...) must be a dict or None, got {options!r}")
            for key in options:
                if key not in RESET_OPTIONS:
                    raise unknown_key("reset(options=...)", str(key), RESET_OPTIONS)
            start = options.get("start", start)
        starts = start_vertices(
            self.layout, self.n_agents, start, self.np_random, self.initial_poses
        )
        self.sim.reset(starts)
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info()

    def step(self, action):
        sim = self.sim
        self._require_started()
        if not sim.needs_decision():
            raise RuntimeError("TopoPatrol-v0: the episode is over; call reset()")
        agent = sim.current()
        v = sim.position[agent]
        a = action_index(action)
        if a is None:
            raise ValueError(f"action must be {ACTION_RULE}, got {action!r}")
        if not (0 <= a < N_SLOTS) or not self._present_mask[v][a]:
            if self.illegal_action == "raise" or not (0 <= a < N_SLOTS):
                legal = [DIRECTIONS[k] for k in range(N_SLOTS) if self._present_mask[v][k]]
                raise ValueError(
                    f"action {action!r} is not a legal direction at vertex {v}; "
                    f"legal: {', '.join(legal)} (indices "
                    f"{[k for k in range(N_SLOTS) if self._present_mask[v][k]]})"
                )
            a = int(self.layout.nearest_legal[v][a])
        sim.depart(agent, a)
        gained = 0
        truncated = False
        collected = sim.arrival_idleness_total
        departed = sim.tick
        while not sim.needs_decision():
            if sim.next_event_tick() >= self.horizon_ticks:
                gained += sim.advance(self.horizon_ticks)
                truncated = True
                break
            gained += sim.advance()
        if self.reward_mode == "idleness":
            reward = -gained * self._reward_norm
        else:
            reward = (sim.arrival_idleness_total - collected) * self._tick_to_obs
        focus = self._focus_agent()
        info = self._info(focus)
        info["dt"] = (sim.tick - departed) * self.seconds_per_tick
        if truncated:
            info["metrics"] = self.metrics()
        if self.render_mode == "human":
            self.render()
        return self._observation(focus), float(reward), False, truncated, info

    def action_masks(self) -> np.ndarray:
        """Legal directions for the agent deciding now (sb3-contrib's convention)."""
        self._require_started()
        return self.layout.mask[self.sim.position[self._focus_agent()]].copy()

    def _require_started(self) -> None:
        if not self.sim.started:
            raise RuntimeError("TopoPatrol-v0: the episode is not started; call reset()")

    def _focus_agent(self) -> int:
        """The agent deciding now; once the episode is over, the next one to arrive."""
        sim = self.sim
        if sim.needs_decision():
            return sim.current()
        nxt = sim.next_arrival()
        return 0 if nxt is None else nxt

    def metrics(self) -> dict[str, float]:
        """Every metric over [warmup, now] (the horizon at an episode's end); the window
        must not be empty, so ask once simulated time has passed the warm-up."""
        self._require_started()
        if self.sim.tick <= self.warmup_ticks:
            now = self.sim.tick * self.seconds_per_tick
            raise RuntimeError(
                f"TopoPatrol-v0: no metrics yet at t = {now:g} s: they cover [warmup, now] "
                f"and the warm-up runs to {self.warmup:g} s"
            )
        if not self.keep_log:
            return self.incremental_metrics()
        return compute_metrics(
            self.sim.log,
            self.layout.n_vertices,
            self.sim.tick,
            self.seconds_per_tick,
            self.warmup_ticks,
        )

    def incremental_metrics(self) -> dict[str, float]:
        """The same figures from the simulator's O(V) bookkeeping (what ``metrics()``
        returns with ``keep_log=False``); with a log, a check of it."""
        self._require_started()
        return metrics_from_sim(self.sim, self.sim.tick, self.seconds_per_tick)

    # ---- observation and info ------------------------------------------------------
    def _observation(self, agent: int | None = None) -> dict[str, np.ndarray]:
        sim = self.sim
        if agent is None:
            agent = self._focus_agent()
        v = sim.position[agent]
        buf = self._static_rows[v].copy()  # one fresh buffer per call; the obs are its views
        t = sim.tick
        lv, present, heading = sim.last_visit, sim.present, sim.heading
        k, bound, team = self._tick_to_obs, IDLENESS_BOUND, 1.0 / self.n_agents
        base = self._N_STATIC
        for slot, u in self._dynamic[v]:
            buf[base + slot] = min((t - lv[u]) * k, bound)
            buf[base + N_SLOTS + slot] = present[u] * team
            buf[base + 2 * N_SLOTS + slot] = heading[u] * team
        obs = {name: buf[sl] for name, sl in self._slices}
        if self._extra is not None:
            obs.update(self._extra.read(sim, agent, v, k))
        return obs

    def _info(self, agent: int | None = None) -> dict[str, Any]:
        sim = self.sim
        if agent is None:
            agent = self._focus_agent()
        v = sim.position[agent]
        n = self.layout.n_vertices
        spt = self.seconds_per_tick
        return {
            "agent": agent,
            "vertex": v,
            "time": sim.tick * spt,
            "action_mask": self.layout.mask[v].copy(),
            "igi": sim.instantaneous_sum() * spt / n,
            "iwi": sim.instantaneous_worst() * spt,
        }

    # ---- rendering ----------------------------------------------------------------
    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode; pass render_mode='rgb_array'")
            return None
        self._require_started()
        return self.rendering.render()

    def close(self):
        self.rendering.close()


def raise_unknown(kwargs: dict) -> None:
    """Unknown keyword arguments: a ValueError with a did-you-mean."""
    params = inspect.signature(TopoPatrolEnv.__init__).parameters
    known = [p for p in params if p not in ("self", "unknown")]
    key = next(iter(kwargs))
    hint = did_you_mean(key, known)
    raise ValueError(
        f"TopoPatrol-v0: unknown argument '{key}'{hint} (arguments: {', '.join(known)})"
    )
