"""Start vertices: spread far apart, random, explicit ids, or patrolling_sim's poses."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from topo_base.config import did_you_mean, is_integer

from .algorithms import farthest_points
from .layout import Layout


def start_vertices(
    layout: Layout,
    n_agents: int,
    start,
    rng: np.random.Generator | None,
    initial_poses: Path | None = None,
) -> list[int]:
    """The agents' start vertices for ``start`` (see TopoPatrolEnv's docstring)."""
    n = layout.n_vertices
    if isinstance(start, str):
        if start == "random":
            return [int(v) for v in _rng(rng).choice(n, size=n_agents, replace=False)]
        if start == "spread":
            return spread(layout, n_agents, int(_rng(rng).integers(n)))
        if start.startswith("poses:"):
            return from_poses(layout, n_agents, start[len("poses:") :], initial_poses)
        raise ValueError(
            f"start={start!r}: expected 'spread', 'random', a list of vertex ids or 'poses:<key>'"
        )
    try:
        items = list(start)
    except TypeError:
        items = None
    if items is None or not all(map(is_integer, items)):
        raise ValueError(
            f"start must be 'spread', 'random' or a list of integer vertex ids, got {start!r}"
        )
    ids = [int(v) for v in items]
    if len(ids) != n_agents:
        raise ValueError(f"start lists {len(ids)} vertices for n_agents={n_agents}")
    bad = [v for v in ids if not 0 <= v < n]
    if bad:
        raise ValueError(f"start: vertex {bad[0]} out of range (the graph has vertices 0..{n - 1})")
    twice = sorted({v for v in ids if ids.count(v) > 1})
    if twice:
        raise ValueError(
            f"start: vertex {twice[0]} is listed twice; agents start on distinct vertices"
        )
    return ids


def _rng(rng: np.random.Generator | None) -> np.random.Generator:
    if rng is None:
        raise ValueError("a seeded generator is needed for this start")
    return rng


def spread(layout: Layout, n_agents: int, first: int) -> list[int]:
    """Farthest-point placement by path cost from ``first`` (ties: lowest id)."""
    return farthest_points(layout, first, n_agents)


_POSE_LINE = re.compile(r"^\s*([A-Za-z0-9_\-]+)\s*:\s*\[([^\]]*)\]")


def read_initial_poses(path: Path) -> dict[str, list[tuple[float, float]]]:
    """patrolling_sim's ``params/initial_poses.txt``: key -> [(x, y) metres, ...]."""
    if not path.is_file():
        raise ValueError(f"initial_poses: {path}: no such file")
    out: dict[str, list[tuple[float, float]]] = {}
    for lineno, line in enumerate(path.read_text().splitlines(), 1):
        m = _POSE_LINE.match(line)
        if not m:
            continue
        try:
            values = [float(x) for x in m.group(2).split(",") if x.strip()]
        except ValueError:
            raise ValueError(f"{path}:{lineno}: poses of '{m.group(1)}' are not numbers") from None
        if len(values) % 2:
            raise ValueError(f"{path}:{lineno}: '{m.group(1)}' has an odd number of coordinates")
        out[m.group(1)] = list(zip(values[::2], values[1::2], strict=True))
    return out


def from_poses(layout: Layout, n_agents: int, key: str, path: Path | None) -> list[int]:
    """Nearest vertices (map-frame metres) to the poses of ``key`` in ``path``."""
    if path is None:
        raise ValueError(f"start='poses:{key}' needs initial_poses=<path to initial_poses.txt>")
    poses = read_initial_poses(Path(path))
    if key not in poses:
        hint = did_you_mean(key, poses)
        raise ValueError(f"start: no poses '{key}' in {path}{hint}")
    if len(poses[key]) != n_agents:
        raise ValueError(f"start: '{key}' has {len(poses[key])} poses for n_agents={n_agents}")
    xy = layout.graph.positions_m()
    out = []
    for x, y in poses[key]:
        out.append(int(np.argmin((xy[:, 0] - x) ** 2 + (xy[:, 1] - y) ** 2)))
    return out
