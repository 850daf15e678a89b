"""TopoGraph: the topological graph shared by extraction, the env and the agents.

Contract (docs/design.md, "Graph"):

- vertices ``0..N-1``; each has a pixel position ``(col, row)`` with the
  image's top-left origin and an ordered neighbour table of
  ``Neighbor(id, direction, weight_px)``; ``direction`` is one of
  ``N NE E SE S SW W NW`` (N = up in the image);
- ``weight_px`` counts pixel steps along the route (>= 1);
- every edge keeps its pixel path (``None`` for graphs read from a file)
  and ``length_px`` (1 per straight step, sqrt 2 per diagonal one);
- the neighbour tables are the source of truth for I/O, so a file read and
  written back keeps its numbers, oddities included.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .nx import to_networkx
from .routes import end_offsets, path_lengths

DIRECTIONS: tuple[str, ...] = ("N", "NE", "E", "SE", "S", "SW", "W", "NW")
DIRECTION_INDEX: dict[str, int] = {d: i for i, d in enumerate(DIRECTIONS)}
#: a vertex has at most one edge per compass direction
MAX_DEGREE = len(DIRECTIONS)
# Unit steps (dcol, drow) of each direction, image frame (row grows downwards).
DIRECTION_STEPS: tuple[tuple[int, int], ...] = (
    (0, -1),
    (1, -1),
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
)


def bearing_octant(dcol: float, drow: float) -> int:
    """Index in DIRECTIONS of the octant containing the image vector (dcol, drow)."""
    # Clockwise angle from image-up: N = 0, E = 90 degrees.
    angle = math.degrees(math.atan2(dcol, -drow)) % 360.0
    return int(math.floor((angle + 22.5) / 45.0)) % 8


def bearing_angle(dcol: float, drow: float) -> float:
    """Clockwise angle in degrees from image-up of the vector (dcol, drow)."""
    return math.degrees(math.atan2(dcol, -drow)) % 360.0


class Neighbor(NamedTuple):
    """One row of a vertex's neighbour table."""

    id: int
    direction: str
    weight_px: int


@dataclass
class Vertex:
    """A vertex at pixel ``(col, row)`` (top-left origin) with its neighbour table."""

    id: int
    col: float
    row: float
    neighbors: list[Neighbor] = field(default_factory=list)

    @property
    def degree(self) -> int:
        return len(self.neighbors)


@dataclass
class Edge:
    """An undirected edge; ``slot_u``/``slot_v`` index the two neighbour tables."""

    u: int
    v: int
    weight_px: int
    length_px: float
    slot_u: int
    slot_v: int
    path: np.ndarray | None = None  # (k, 2) int (col, row) from u to v


@dataclass
class MapInfo:
    """Grid map metadata (ROS map YAML): size in px, metres per px, origin in metres."""

    width: int
    height: int
    resolution: float
    origin: tuple[float, float] = (0.0, 0.0)
    image: str | None = None

    def to_metres(self, col: np.ndarray | float, row: np.ndarray | float):
        """Map-frame metres of pixel (col, row): y grows upwards from the bottom row."""
        x = self.origin[0] + np.asarray(col, dtype=float) * self.resolution
        y = self.origin[1] + (self.height - 1 - np.asarray(row, dtype=float)) * self.resolution
        return x, y

    def to_pixels(self, x: np.ndarray | float, y: np.ndarray | float):
        """Inverse of :meth:`to_metres` (floats; round for an index)."""
        col = (np.asarray(x, dtype=float) - self.origin[0]) / self.resolution
        row = self.height - 1 - (np.asarray(y, dtype=float) - self.origin[1]) / self.resolution
        return col, row


def pixel_line(a: tuple[int, int], b: tuple[int, int]) -> np.ndarray:
    """8-connected pixels from ``a`` to ``b`` (both included), max(|dc|, |dr|) steps."""
    n = max(abs(b[0] - a[0]), abs(b[1] - a[1]))
    if n == 0:
        return np.array([a], dtype=np.int64)
    t = np.arange(n + 1) / n
    cols = np.rint(a[0] + t * (b[0] - a[0])).astype(np.int64)
    rows = np.rint(a[1] + t * (b[1] - a[1])).astype(np.int64)
    return np.stack([cols, rows], axis=1)


def arc_lengths(path: np.ndarray) -> np.ndarray:
    """Metric length (px) from the first pixel of an 8-connected path to each of its pixels."""
    out = np.zeros(len(path))
    if len(path) > 1:
        steps = np.abs(np.diff(path, axis=0))
        np.cumsum(np.where(steps.min(axis=1) > 0, np.sqrt(2.0), 1.0), out=out[1:])
    return out


def path_length(path: np.ndarray) -> tuple[int, float]:
    """(pixel steps, metric length in px) of an 8-connected pixel path."""
    steps, lengths = path_lengths([path])
    return steps[0], lengths[0]


class TopoGraph:
    """Vertices with neighbour tables, the edges pairing them, and map metadata."""

    def __init__(self, vertices: list[Vertex], edges: list[Edge], map_info: MapInfo):
        self.vertices = vertices
        self.edges = edges
        self.map = map_info

    # ---- sizes and views -------------------------------------------------
    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def n_edges(self) -> int:
        return len(self.edges)

    def degrees(self) -> np.ndarray:
        return np.array([v.degree for v in self.vertices], dtype=np.int64)

    def positions_px(self) -> np.ndarray:
        """(N, 2) float array of (col, row)."""
        return np.array([(v.col, v.row) for v in self.vertices], dtype=float).reshape(-1, 2)

    def positions_m(self) -> np.ndarray:
        """(N, 2) float array of map-frame (x, y) in metres."""
        pos = self.positions_px()
        x, y = self.map.to_metres(pos[:, 0], pos[:, 1])
        return np.stack([x, y], axis=1).reshape(-1, 2)

    def total_weight_px(self) -> int:
        return int(sum(e.weight_px for e in self.edges))

    def total_length_m(self) -> float:
        return float(sum(e.length_px for e in self.edges)) * self.map.resolution

    def n_components(self) -> int:
        parent = list(range(self.n_vertices))

        def find(a: int) -> int:
            while parent[a] != a:
                parent[a] = parent[parent[a]]
                a = parent[a]
            return a

        for e in self.edges:
            ra, rb = find(e.u), find(e.v)
            if ra != rb:
                parent[ra] = rb
        return len({find(i) for i in range(self.n_vertices)})

    def to_networkx(self):
        """A ``networkx.MultiGraph`` with ``pos``/``xy`` node and ``weight``/``length`` edge data."""
        return to_networkx(self)

    # ---- checks -----------------------------------------------------------
    def problems(self) -> list[str]:
        """Violations of the extractor's invariants (empty for a clean graph).

        Files read from disk may legitimately break some of these (patrolling_sim's
        move_base_arena lists a direction twice); the extractor never does.
        """
        out: list[str] = []
        n = self.n_vertices
        for v in self.vertices:
            dirs = [nb.direction for nb in v.neighbors]
            if len(set(dirs)) != len(dirs):
                out.append(f"vertex {v.id}: a direction is listed twice {dirs}")
            if v.degree > MAX_DEGREE:
                out.append(f"vertex {v.id}: degree {v.degree} > {MAX_DEGREE}")
            for nb in v.neighbors:
                if not 0 <= nb.id < n:
                    out.append(f"vertex {v.id}: neighbour {nb.id} out of range")
                elif nb.id == v.id:
                    out.append(f"vertex {v.id}: self-loop")
                if nb.weight_px < 1:
                    out.append(f"vertex {v.id}: weight {nb.weight_px} < 1")
        for e in self.edges:
            a = self.vertices[e.u].neighbors[e.slot_u]
            b = self.vertices[e.v].neighbors[e.slot_v]
            if a.id != e.v or b.id != e.u:
                out.append(f"edge {e.u}-{e.v}: neighbour tables do not point at each other")
            if a.weight_px != b.weight_px:
                out.append(f"edge {e.u}-{e.v}: weight {a.weight_px} != {b.weight_px}")
        slots = sum(v.degree for v in self.vertices)
        if slots != 2 * len(self.edges):
            out.append(f"{slots} neighbour slots for {len(self.edges)} edges")
        return out


def build_graph(
    positions: list[tuple[int, int]],
    edge_list: list[tuple[int, int, np.ndarray]],
    map_info: MapInfo,
    direction_lookahead: int = 5,
    direction_px: float | None = None,
    octants: str = "first",
) -> TopoGraph:
    """Assemble a TopoGraph from vertex pixels and edge paths (u, v, path u->v).

    Directions come from the bearing to the path pixel ``direction_px`` along the
    path (its metric length; the far end if shorter), or, if that is None, the pixel
    ``direction_lookahead`` steps out. Where two edges of a vertex fall in one
    octant: ``octants="first"`` hands them out first come, first served (a direction
    taken yields the nearest free octant, ties clockwise); ``"least-error"`` so that
    the largest, then the total, angle error is least (:func:`assign_octants`).
    Vertices must have at most 8 edges.
    """
    vertices = [Vertex(i, float(c), float(r)) for i, (c, r) in enumerate(positions)]
    # (bearing, edge index, end) per vertex, in edge order: directions are handed
    # out first come, first served, so the result depends only on the input order
    pending: list[list[tuple[float, int, int]]] = [[] for _ in positions]
    edges: list[Edge] = []
    ends = np.array([(u, v) for u, v, _ in edge_list], dtype=np.int64).reshape(-1, 2)
    paths = [path for _, _, path in edge_list]
    steps, lengths = path_lengths(paths)
    offsets = end_offsets(positions, ends, paths, direction_lookahead, direction_px)
    for k, ((u, v), path, (off_u, off_v)) in enumerate(
        zip(ends.tolist(), paths, offsets.tolist(), strict=True)
    ):
        edges.append(Edge(u, v, max(1, steps[k]), lengths[k], -1, -1, path))
        pending[u].append((bearing_angle(*off_u), k, 0))
        pending[v].append((bearing_angle(*off_v), k, 1))
    for vid, items in enumerate(pending):
        if len(items) > MAX_DEGREE:
            raise ValueError(
                f"vertex {vid} has {len(items)} edges; at most {MAX_DEGREE} fit the compass"
            )
        if octants == "least-error":
            chosen = assign_octants([angle for angle, _, _ in items])
        else:
            chosen, taken = [], set()
            for angle, _, _ in items:
                chosen.append(nearest_free_octant(angle, taken))
                taken.add(chosen[-1])
        for (_, k, end), octant in zip(items, chosen, strict=True):
            e = edges[k]
            other = e.v if end == 0 else e.u
            vertices[vid].neighbors.append(Neighbor(other, DIRECTIONS[octant], e.weight_px))
            if end == 0:
                e.slot_u = len(vertices[vid].neighbors) - 1
            else:
                e.slot_v = len(vertices[vid].neighbors) - 1
    return TopoGraph(vertices, edges, map_info)


def octant_gap(octant: int, angle: float) -> float:
    """Degrees between octant ``octant``'s centre (0 = N, clockwise) and ``angle``."""
    return abs((octant * 45.0 - angle + 180.0) % 360.0 - 180.0)


def assign_octants(angles: list[float]) -> list[int]:
    """One distinct octant per bearing (degrees clockwise from N; at most 8): each its
    nearest if those differ, else the assignment whose largest error is least, ties
    broken by the least sum of squared errors, then by order. Exact: a search over the
    sets of octants used (2^8 states)."""
    nearest = [nearest_free_octant(a, ()) for a in angles]
    if len(set(nearest)) == len(nearest):
        return nearest
    # best[mask]: (largest error, sum of squares, octants) for the first popcount(mask)
    # bearings using exactly the octants in mask
    best: dict[int, tuple[float, float, tuple[int, ...]]] = {0: (0.0, 0.0, ())}
    for angle in angles:
        nxt: dict[int, tuple[float, float, tuple[int, ...]]] = {}
        for mask, (worst, total, chosen) in best.items():
            for o in range(8):
                if mask >> o & 1:
                    continue
                gap = octant_gap(o, angle)
                item = (max(worst, gap), total + gap * gap, (*chosen, o))
                key = mask | 1 << o
                if key not in nxt or item < nxt[key]:
                    nxt[key] = item
        best = nxt
    return list(min(best.values())[2])


def nearest_free_octant(angle: float, taken) -> int | None:
    """The octant (0 = N, clockwise) nearest in angle to ``angle`` (degrees clockwise from
    N) that is not in ``taken``, None if all eight are. A tie goes clockwise: to the
    octant reached by turning clockwise from ``angle``."""
    candidates = range(8)
    if 0.0 <= angle < 360.0:
        # the nearest octant is one of the two either side of the angle (one is within
        # 22.5 degrees of it): when both are free, the rest need no look
        low = int(angle // 45.0) % 8
        pair = (low, low + 1) if low < 7 else (0, 7)
        if pair[0] not in taken and pair[1] not in taken:
            candidates = pair
    best, best_gap = None, math.inf
    for o in candidates:
        if o in taken:
            continue
        gap = octant_gap(o, angle)
        # ties: prefer the clockwise one (larger angle modulo wrap)
        clockwise = ((o * 45.0 - angle) % 360.0) < 180.0
        key = gap - (1e-9 if clockwise else 0.0)
        if key < best_gap:
            best, best_gap = o, key
    return best


def pair_slots(vertices: list[Vertex]) -> list[Edge]:
    """Pair neighbour-table slots into edges (for graphs read from files).

    Slot i of u (pointing at v) pairs with an unpaired slot of v pointing at u:
    among several (parallel edges), the first with the same cost and the opposite
    direction, else the same cost, else the opposite direction, else the first.
    Raises ValueError for a slot with no partner (a dangling neighbour) or one
    pointing at its own vertex (a self-loop).
    """
    used: list[set[int]] = [set() for _ in vertices]
    edges: list[Edge] = []
    for u in vertices:
        for i, nb in enumerate(u.neighbors):
            if nb.id == u.id:
                raise ValueError(
                    f"vertex {u.id}: neighbour {nb.id} ({nb.direction}) is the vertex itself "
                    "(a self-loop; give the loop a vertex of its own)"
                )
            if i in used[u.id]:
                continue
            v = vertices[nb.id]
            opposite = DIRECTIONS[(DIRECTIONS.index(nb.direction) + 4) % 8]
            candidates = [
                j for j, back in enumerate(v.neighbors) if back.id == u.id and j not in used[v.id]
            ]
            if not candidates:
                raise ValueError(
                    f"vertex {u.id}: neighbour {nb.id} ({nb.direction}) does not list "
                    f"{u.id} back (dangling neighbour)"
                )

            def preference(j: int, v: Vertex = v, nb: Neighbor = nb, opposite: str = opposite):
                back = v.neighbors[j]
                return (back.weight_px != nb.weight_px, back.direction != opposite)

            partner = min(candidates, key=preference)
            used[u.id].add(i)
            used[v.id].add(partner)
            # Files carry no route: its length is taken as the listed cost.
            edges.append(Edge(u.id, v.id, nb.weight_px, float(nb.weight_px), i, partner, None))
    return edges
