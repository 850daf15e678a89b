"""MSP's parts and routes: a balanced partition into connected parts, or
patrolling_sim's precomputed route files (see
:class:`agents.strategies.routes.MultilevelSubgraph`)."""

from __future__ import annotations

import itertools
import os
from pathlib import Path

import numpy as np

from topo_gym.algorithms import (
    adjacency,
    all_pairs,
    cheapest_edges,
    farthest_points,
    is_connected,
)

from .tsp import tsp_tour


def vertex_loads(layout) -> np.ndarray:
    """Half the cost of every edge at each of its ends (sums to the total edge cost)."""
    loads = np.zeros(layout.n_vertices)
    for e in layout.graph.edges:
        loads[e.u] += e.weight_px / 2.0
        loads[e.v] += e.weight_px / 2.0
    return loads


def partition(layout, k: int, balance: str = "weight") -> list[list[int]]:
    """Cut the graph into ``k`` connected parts covering every vertex, balanced.

    Loads: ``balance="weight"`` (default) gives each vertex half the cost of its
    edges (so a part's load is about its edge cost), ``"count"`` one per vertex.
    Seeds are far apart (farthest-point by path cost, from a peripheral vertex:
    the one farthest from vertex 0). Parts grow one vertex at a time: the
    lightest part that can still grow takes its frontier vertex nearest (path
    cost) to its seed. A fix-up then moves boundary vertices from the heaviest
    part to a lighter neighbouring part while that lowers the pair's maximum
    and keeps the donor connected (each move lowers the sum of squared loads,
    so it stops). Deterministic; ties go to the lowest ids. Parts are sorted by
    their smallest vertex.
    """
    n = layout.n_vertices
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 1 <= k <= n:
        raise ValueError(f"partition: k must be an integer in 1..{n}, got {k!r}")
    if balance == "weight":
        load_v = vertex_loads(layout)
    elif balance == "count":
        load_v = np.ones(n)
    else:
        raise ValueError(f"partition: balance={balance!r}: expected 'weight' or 'count'")
    adj = adjacency(layout)
    D, _ = all_pairs(layout)
    seeds = farthest_points(layout, int(np.argmax(D[0])), k)
    part = np.full(n, -1, dtype=np.int64)
    load = np.zeros(k)
    for i, s in enumerate(seeds):
        part[s] = i
        load[i] = load_v[s]
    remaining = n - k
    while remaining:
        for i in np.argsort(load, kind="stable"):
            frontier = {u for v in np.flatnonzero(part == i) for u in adj[v] if part[u] < 0}
            if frontier:
                u = min(frontier, key=lambda x, s=seeds[i]: (D[s, x], x))
                part[u] = i
                load[i] += load_v[u]
                remaining -= 1
                break
        else:  # pragma: no cover - a connected graph always has a frontier
            raise AssertionError("partition: no part can grow")
    members = [set(np.flatnonzero(part == i).tolist()) for i in range(k)]
    for _ in range(10 * n * k):
        p = int(np.argmax(load))
        best = None
        for u in sorted(members[p]) if len(members[p]) > 1 else []:
            donor_ok = None  # is the donor still connected without u? (computed once, lazily)
            for q in sorted({int(part[x]) for x in adj[u]} - {p}):
                new_max = max(load[p] - load_v[u], load[q] + load_v[u])
                if load[q] + load_v[u] >= load[p] - 1e-9 or (
                    best is not None and new_max >= best[0]
                ):
                    continue
                if donor_ok is None:
                    donor_ok = is_connected(adj, members[p] - {u})
                if donor_ok:
                    best = (new_max, u, q)
        if best is None:
            break
        _, u, q = best
        members[p].discard(u)
        members[q].add(u)
        part[u] = q
        load[p] -= load_v[u]
        load[q] += load_v[u]
    parts = [sorted(m) for m in members]
    return sorted(parts, key=lambda m: m[0])


def part_route(layout, members, seed: int = 0) -> list[int]:
    """A closed route of one part: its TSP tour with paths inside the part.

    A one-vertex part steps out to its cheapest neighbour and back.
    """
    members = sorted(int(v) for v in members)
    if len(members) == 1:
        v = members[0]
        cheap = cheapest_edges(layout)[v]
        u = min(cheap, key=lambda x: (cheap[x], x))
        return [v, u]
    return list(tsp_tour(layout, members, seed=seed).walk)


def load_msp_route(path: str | os.PathLike, layout) -> list[int]:
    """Read and validate one of patrolling_sim's MSP route files.

    Format: whitespace-separated integers, the first the number of vertex ids
    that follow, then the route (it ends where it starts, or next to it).
    Refused with a ValueError naming the file and the problem: unreadable or
    non-integer tokens, a length header that does not match, fewer than 2
    ids, ids out of range, consecutive ids that are not neighbours, a route
    that does not return to its start. Returns the closed walk (cyclic, the
    repeated start dropped).
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"MSP route file {path}: no such file")
    try:
        text = path.read_text()
    except OSError as exc:
        raise ValueError(f"MSP route file {path}: cannot read ({exc.strerror or exc})") from None
    tokens = text.split()
    if not tokens:
        raise ValueError(f"MSP route file {path}: empty")
    try:
        numbers = [int(t) for t in tokens]
    except ValueError:
        bad = next(t for t in tokens if not t.lstrip("-").isdigit())
        raise ValueError(f"MSP route file {path}: '{bad}' is not an integer") from None
    header, ids = numbers[0], numbers[1:]
    if header != len(ids):
        raise ValueError(
            f"MSP route file {path}: length header says {header} vertices but {len(ids)} follow"
        )
    if len(ids) < 2:
        raise ValueError(f"MSP route file {path}: a route needs at least 2 vertices")
    n = layout.n_vertices
    out_of_range = [v for v in ids if not 0 <= v < n]
    if out_of_range:
        raise ValueError(
            f"MSP route file {path}: vertex {out_of_range[0]} out of range (the graph has "
            f"vertices 0..{n - 1}; {len(out_of_range)} ids out of range)"
        )
    cheap = cheapest_edges(layout)
    for i, (a, b) in enumerate(itertools.pairwise(ids)):
        if b not in cheap[a]:
            raise ValueError(
                f"MSP route file {path}: vertices {a} and {b} (positions {i + 1}, {i + 2}) "
                "are not neighbours in the graph"
            )
    route = ids[:-1] if ids[-1] == ids[0] else ids
    if len(route) < 2 or route[0] not in cheap[route[-1]]:
        raise ValueError(
            f"MSP route file {path}: the route does not return to its start vertex {ids[0]}"
        )
    return route


def msp_route_files(route_dir: str | os.PathLike, name: str, k: int) -> list[Path]:
    """``<route_dir>/<name>_<k>_<i>`` for i in 0..k-1 (ValueError if any is missing)."""
    route_dir = Path(route_dir)
    files = [route_dir / f"{name}_{k}_{i}" for i in range(k)]
    missing = [f for f in files if not f.is_file()]
    if missing:
        raise ValueError(
            f"MSP route file {missing[0]}: no such file (routes for a team of {k} are "
            f"{name}_{k}_0..{name}_{k}_{k - 1} in {route_dir})"
        )
    return files
