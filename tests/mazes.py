"""Corridor mazes with KNOWN topology, for ground-truth tests of the extractor.

A maze is a random planar layout of axis-aligned corridors on a coarse square
lattice (spacing ``S``, default 80 px) drawn as free rectangles of width ``w``
(default 12 px) in solid wall, with a wall border all around and a margin of
unknown (205) outside it. Every random choice comes from
``numpy.random.default_rng(seed)`` (layout) and two generators derived from the
same seed (``[seed, 1]`` bumps, ``[seed, 2]`` specks), so turning noise on or
off never changes the layout.

Geometry (pixels; ``(col, row)``; top-left origin; a pixel's centre has
integer coordinates):

- A layout node owns a ``w x w`` block of free pixels, cols ``[c0, c0 + w)``
  and rows ``[r0, r0 + w)``; the node's position is the block's centre
  ``(c0 + (w - 1) / 2, r0 + (w - 1) / 2)`` (a half-integer when ``w`` is even).
- A corridor between two nodes on a line is the bounding box of their two
  blocks; its centreline joins the two node positions.

Truth-vertex convention (what the ground-truth test relies on):

- Truth vertices are the layout nodes of degree 1 (dead ends) or >= 3
  (junctions); degree-2 nodes (straight-through and corner nodes) are
  contracted, their corridor lengths summed.
- A dead end's vertex is the centre of its end block: the free rectangle goes
  exactly half a corridor width beyond it, so the vertex is ``w / 2`` from the
  face of the end wall (and ``w / 2`` from both side walls), where the
  corridor's medial axis stops.
- A truth edge's length is the centreline length between node positions:
  ``S`` per lattice step (corners count both legs in full), ``L`` for a stub.
  The half width between a dead-end vertex and its end wall is NOT counted.

Degrees never exceed 4. ``contract_degree2``, ``graph_from_topograph`` and
``match_graphs`` compare an extracted graph with the truth.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

FREE = 254
OCCUPIED = 0
UNKNOWN = 205

Edge3 = tuple[int, int, float]


# --------------------------------------------------------------------------------------------
# Plain graphs, contraction and matching
# --------------------------------------------------------------------------------------------
@dataclass
class PlainGraph:
    """An undirected multigraph: ``vertices`` (K, 2) float (col, row), edges ``(u, v, length_px)``.

    Self-loops ``(u, u, length)`` are allowed and count twice in the degree.
    """

    vertices: np.ndarray
    edges: list[Edge3] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.vertices = np.asarray(self.vertices, dtype=float).reshape(-1, 2)
        self.edges = [(int(u), int(v), float(length)) for u, v, length in self.edges]

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def degrees(self) -> np.ndarray:
        """Degree of every vertex from the edge list (a self-loop counts 2)."""
        return edge_degrees(self.n_vertices, self.edges)


def edge_degrees(n_vertices: int, edges: list[Edge3]) -> np.ndarray:
    """Degrees of ``n_vertices`` vertices under ``edges`` (a self-loop counts 2)."""
    deg = np.zeros(n_vertices, dtype=np.int64)
    for u, v, _ in edges:
        deg[u] += 1
        deg[v] += 1
    return deg


def contract_degree2(graph: PlainGraph) -> PlainGraph:
    """Remove every degree-2 vertex, joining its two edges and summing their lengths.

    Kept vertices keep their relative order (renumbered ``0..K-1``). A cycle
    through a single kept vertex becomes a self-loop there; a component that is
    a cycle of degree-2 vertices only keeps its first vertex (the ``u`` end of
    its lowest-index edge) with one self-loop.
    """
    n = graph.n_vertices
    incidences: list[list[tuple[int, int]]] = [[] for _ in range(n)]
    for k, (u, v, _) in enumerate(graph.edges):
        incidences[u].append((k, v))
        incidences[v].append((k, u))
    keep = [len(inc) != 2 for inc in incidences]
    used = [False] * len(graph.edges)
    found: list[tuple[int, int, float]] = []

    def walk(start: int, k: int, nxt: int) -> None:
        length = graph.edges[k][2]
        used[k] = True
        prev, x = k, nxt
        while not keep[x]:
            (k1, o1), (k2, o2) = incidences[x]
            k, x = (k2, o2) if k1 == prev else (k1, o1)
            used[k] = True
            length += graph.edges[k][2]
            prev = k
        found.append((start, x, length))

    def walk_all_from(s: int) -> None:
        for k, other in incidences[s]:
            if not used[k]:
                walk(s, k, other)

    for s in range(n):
        if keep[s]:
            walk_all_from(s)
    for k, (u, _, _) in enumerate(graph.edges):
        if not used[k]:  # a cycle made of degree-2 vertices only
            keep[u] = True
            walk_all_from(u)
    new_id = np.cumsum(keep) - 1
    kept = [i for i in range(n) if keep[i]]
    edges = [(int(new_id[a]), int(new_id[b]), float(length)) for a, b, length in found]
    return PlainGraph(graph.vertices[kept] if kept else np.zeros((0, 2)), edges)


def graph_from_topograph(graph: Any) -> PlainGraph:
    """A PlainGraph from a TopoGraph.

    Duck-typed: uses ``vertices[i].col/.row`` and ``edges[k].u/.v/.length_px``.
    """
    vertices = np.array([(v.col, v.row) for v in graph.vertices], dtype=float).reshape(-1, 2)
    edges = [(int(e.u), int(e.v), float(e.length_px)) for e in graph.edges]
    return PlainGraph(vertices, edges)


@dataclass
class MatchReport:
    """Result of :func:`match_graphs`: ``pairs`` maps truth vertex -> found vertex."""

    pairs: dict[int, int]
    problems: list[str]

    @property
    def ok(self) -> bool:
        return not self.problems

    def summary(self) -> str:
        if self.ok:
            return f"graphs match ({len(self.pairs)} vertices)"
        head = f"{len(self.problems)} problem(s):"
        return "\n  ".join([head, *self.problems[:40]])


def greedy_pairs(a: np.ndarray, b: np.ndarray, max_dist: float) -> dict[int, int]:
    """One-to-one pairs ``i -> j`` of points of ``a`` and ``b``, nearest pairs first.

    Only pairs at Euclidean distance <= ``max_dist`` are taken; ties are broken
    by index (i, then j).
    """
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    if len(a) == 0 or len(b) == 0:
        return {}
    d = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])
    ii, jj = np.nonzero(d <= max_dist)
    order = np.lexsort((jj, ii, d[ii, jj]))
    pairs: dict[int, int] = {}
    taken: set[int] = set()
    for i, j in zip(ii[order].tolist(), jj[order].tolist(), strict=True):
        if i not in pairs and j not in taken:
            pairs[i] = j
            taken.add(j)
    return pairs


def match_graphs(
    truth: PlainGraph,
    found: PlainGraph,
    *,
    max_dist: float,
    length_rtol: float = 0.15,
    dead_end_slack_px: float = 0.0,
) -> MatchReport:
    """Compare ``found`` with ``truth`` (both usually contracted); list every difference.

    Checks: the same number of vertices; every truth vertex paired (greedy,
    nearest pairs first, within ``max_dist``) with a found vertex of the same
    degree; the same multiset of vertex pairs as edges under that pairing; each
    paired edge's length within ``length_rtol`` of the truth length, plus
    ``dead_end_slack_px`` per end at a truth dead end (parallel edges are
    paired shortest with shortest). The truth's dead-end vertex sits half a
    corridor width inside the end wall and its length stops there (see the
    module docstring), which is where a medial axis ends, so the default slack
    is 0.
    """
    problems: list[str] = []
    if truth.n_vertices != found.n_vertices:
        problems.append(f"{found.n_vertices} vertices found, {truth.n_vertices} expected")
    pairs = greedy_pairs(truth.vertices, found.vertices, max_dist)
    for i in range(truth.n_vertices):
        if i not in pairs:
            c, r = truth.vertices[i]
            problems.append(
                f"truth vertex {i} at ({c:.1f}, {r:.1f}) has no found vertex within {max_dist}"
            )
    matched_found = set(pairs.values())
    for j in range(found.n_vertices):
        if j not in matched_found:
            c, r = found.vertices[j]
            problems.append(f"found vertex {j} at ({c:.1f}, {r:.1f}) matches no truth vertex")
    tdeg, fdeg = truth.degrees, found.degrees
    for i, j in pairs.items():
        if tdeg[i] != fdeg[j]:
            c, r = truth.vertices[i]
            problems.append(
                f"truth vertex {i} at ({c:.1f}, {r:.1f}): degree {tdeg[i]}, found {fdeg[j]}"
            )

    def key(a: int, b: int) -> tuple[int, int]:
        return (a, b) if a <= b else (b, a)

    expected: dict[tuple[int, int], list[tuple[float, int]]] = defaultdict(list)
    for u, v, length in truth.edges:
        if u in pairs and v in pairs:
            dead = int(tdeg[u] == 1) + int(tdeg[v] == 1)
            expected[key(pairs[u], pairs[v])].append((length, dead))
    got: dict[tuple[int, int], list[float]] = defaultdict(list)
    for u, v, length in found.edges:
        if u in matched_found and v in matched_found:
            got[key(u, v)].append(length)
    back = {j: i for i, j in pairs.items()}
    for k in sorted(set(expected) | set(got)):
        want = sorted(expected.get(k, []))
        have = sorted(got.get(k, []))
        ti, tj = back[k[0]], back[k[1]]
        if len(want) != len(have):
            problems.append(
                f"truth edge(s) {ti}-{tj}: {len(want)} expected, {len(have)} found "
                f"(found {k[0]}-{k[1]})"
            )
            continue
        for (lt, dead), lf in zip(want, have, strict=True):
            if abs(lf - lt) > length_rtol * lt + dead * dead_end_slack_px:
                problems.append(
                    f"truth edge {ti}-{tj}: length {lf:.1f} found, {lt:.1f} expected "
                    f"({100 * (lf - lt) / lt:+.0f}%)"
                )
    return MatchReport(pairs, problems)


# --------------------------------------------------------------------------------------------
# Mazes
# --------------------------------------------------------------------------------------------
@dataclass
class Maze:
    """A corridor maze and its true topology (see the module docstring for the convention).

    ``truth_vertices`` (K, 2) float (col, row), ``truth_degrees`` (K,),
    ``truth_edges`` ``(u, v, length_px)`` along the centreline; ``raw`` is the
    uncontracted layout graph (every lattice node and stub end, degree-2 ones
    included).
    """

    image: np.ndarray
    resolution: float
    truth_vertices: np.ndarray
    truth_degrees: np.ndarray
    truth_edges: list[Edge3]
    corridor_width_px: int
    lattice_spacing_px: int = 80
    raw: PlainGraph | None = None

    @property
    def truth(self) -> PlainGraph:
        return PlainGraph(self.truth_vertices, self.truth_edges)


_STEPS = ((1, 0), (-1, 0), (0, 1), (0, -1))


def make_maze(
    seed: int,
    *,
    n_junctions: int = 6,
    corridor_width_px: int = 12,
    lattice_spacing_px: int = 80,
    specks: bool = True,
    bumps: bool = True,
    loops: bool = True,
    dead_ends: bool = True,
    unknown_margin_px: int = 10,
    max_size_px: int = 800,
) -> Maze:
    """A random corridor maze with known topology, deterministic per ``seed``.

    Layout: a random spanning tree (randomised Prim) of lattice nodes, grown
    until it has ``n_junctions`` nodes of degree >= 3 (or the lattice, at most
    ``max_size_px`` square, is full); with ``loops`` some extra lattice edges
    between tree nodes (at least one when any fits); with ``dead_ends`` some
    dangling stubs of length ``S/2 .. S - 2w`` into unused lattice slots. The
    tree's leaves are dead ends whatever ``dead_ends`` says.

    Noise, none of which changes the topology: ``specks`` puts 1-2 px occupied
    specks in the free space (>= 2 px from walls and each other, never on a
    node's centre) and 1-2 px free holes in the walls (>= 2 px from corridors,
    the unknown margin and each other); ``bumps`` puts wall bumps and dents of
    1-3 px along and at most ``w // 4`` deep on corridor walls, >= ``2 w`` from
    every node along the corridor and >= 2 px from each other on one wall.
    """
    w, s = int(corridor_width_px), int(lattice_spacing_px)
    if w < 4:
        raise ValueError(f"corridor_width_px must be >= 4, got {w}")
    if s < 6 * w:
        raise ValueError(f"lattice_spacing_px ({s}) must be >= 6 x corridor_width_px ({w})")
    if n_junctions < 1:
        raise ValueError(f"n_junctions must be >= 1, got {n_junctions}")
    if unknown_margin_px < 0:
        raise ValueError(f"unknown_margin_px must be >= 0, got {unknown_margin_px}")
    border = max(8, w)
    frame = border + unknown_margin_px
    n_max = (max_size_px - 2 * frame - w) // s + 1
    if n_max < 2:
        raise ValueError(f"max_size_px={max_size_px} is too small for a 2x2 lattice")

    rng = np.random.default_rng(seed)
    n_cells = 4 * n_junctions + 4
    aspect = rng.uniform(0.75, 4.0 / 3.0)
    nx = int(np.clip(round(math.sqrt(n_cells * aspect)), 2, n_max))
    ny = int(np.clip(math.ceil(n_cells / nx), 2, n_max))
    blocks, raw_edges = _layout(rng, nx, ny, n_junctions, s, w, loops, dead_ends)

    # Crop to the used blocks, add the wall border and the unknown margin.
    lo = blocks.min(axis=0)
    hi = blocks.max(axis=0) + w
    blocks = blocks - lo + frame
    width, height = (hi - lo + 2 * frame).tolist()
    image = np.full((height, width), UNKNOWN, dtype=np.uint8)
    m = unknown_margin_px
    image[m : height - m, m : width - m] = OCCUPIED
    for a, b, _ in raw_edges:
        c0, r0 = np.minimum(blocks[a], blocks[b])
        c1, r1 = np.maximum(blocks[a], blocks[b]) + w
        image[r0:r1, c0:c1] = FREE
    centres = blocks + (w - 1) / 2.0

    if bumps:
        _add_bumps(image, np.random.default_rng([seed, 1]), blocks, raw_edges, w)
    if specks:
        _add_specks(image, np.random.default_rng([seed, 2]), centres)

    raw = PlainGraph(centres, raw_edges)
    truth = contract_degree2(raw)
    return Maze(
        image=image,
        resolution=0.05,
        truth_vertices=truth.vertices,
        truth_degrees=truth.degrees,
        truth_edges=truth.edges,
        corridor_width_px=w,
        lattice_spacing_px=s,
        raw=raw,
    )


def _layout(
    rng: np.random.Generator,
    nx: int,
    ny: int,
    n_junctions: int,
    s: int,
    w: int,
    loops: bool,
    dead_ends: bool,
) -> tuple[np.ndarray, list[Edge3]]:
    """Blocks' top-left corners (n, 2) int (col, row) and edges (a, b, centreline length)."""

    def neighbours(k: int) -> list[int]:
        i, j = k % nx, k // nx
        return [
            (j + dj) * nx + (i + di) for di, dj in _STEPS if 0 <= i + di < nx and 0 <= j + dj < ny
        ]

    deg = np.zeros(nx * ny, dtype=np.int64)
    start = int(rng.integers(nx * ny))
    in_tree = {start}
    order = [start]
    edges: set[tuple[int, int]] = set()
    frontier = [(start, b) for b in neighbours(start)]
    while frontier:
        k = int(rng.integers(len(frontier)))
        frontier[k], frontier[-1] = frontier[-1], frontier[k]
        a, b = frontier.pop()
        if b in in_tree:
            continue
        edges.add((min(a, b), max(a, b)))
        deg[a] += 1
        deg[b] += 1
        in_tree.add(b)
        order.append(b)
        frontier.extend((b, c) for c in neighbours(b) if c not in in_tree)
        if int((deg >= 3).sum()) >= n_junctions:
            break
    tree_edges = sorted(edges)

    extra: list[tuple[int, int]] = []
    if loops:
        candidates = sorted(
            (a, b)
            for a in in_tree
            for b in neighbours(a)
            if a < b and b in in_tree and (a, b) not in edges
        )
        if candidates:
            want = max(1, round(len(in_tree) * rng.uniform(0.08, 0.2)))
            picks = rng.choice(len(candidates), size=min(want, len(candidates)), replace=False)
            extra = [candidates[int(p)] for p in np.sort(picks)]
            for a, b in extra:
                edges.add((a, b))
                deg[a] += 1
                deg[b] += 1

    stubs: list[tuple[int, int, int]] = []  # (node, direction index, length)
    if dead_ends:
        slots = sorted((a, b) for a in in_tree for b in neighbours(a))
        want = max(1, round(len(in_tree) * rng.uniform(0.1, 0.25)))
        used = set(edges)
        for p in rng.permutation(len(slots)):
            if len(stubs) >= want:
                break
            a, b = slots[int(p)]
            if (min(a, b), max(a, b)) in used or deg[a] >= 4:
                continue
            used.add((min(a, b), max(a, b)))
            deg[a] += 1
            di = b % nx - a % nx
            dj = b // nx - a // nx
            stubs.append((a, _STEPS.index((di, dj)), int(rng.integers(s // 2, s - 2 * w + 1))))

    nodes = sorted(in_tree)
    index = {k: n for n, k in enumerate(nodes)}
    blocks = [((k % nx) * s, (k // nx) * s) for k in nodes]
    out: list[Edge3] = [(index[a], index[b], float(s)) for a, b in tree_edges + extra]
    for a, d, length in stubs:
        ca, ra = blocks[index[a]]
        di, dj = _STEPS[d]
        blocks.append((ca + di * length, ra + dj * length))
        out.append((index[a], len(blocks) - 1, float(length)))
    return np.array(blocks, dtype=np.int64), out


def _add_bumps(
    image: np.ndarray,
    rng: np.random.Generator,
    blocks: np.ndarray,
    edges: list[Edge3],
    w: int,
) -> None:
    """Wall bumps (wall into the corridor) and dents (into the wall) on corridor walls."""
    max_depth = max(1, min(3, w // 4))
    half = (w - 1) / 2.0
    for a, b, _ in edges:
        pa, pb = blocks[a], blocks[b]
        horizontal = pa[1] == pb[1]
        ax = 0 if horizontal else 1  # axis along the corridor (0 = cols)
        lo_centre = min(pa[ax], pb[ax]) + half
        hi_centre = max(pa[ax], pb[ax]) + half
        side0 = int(pa[1 - ax])  # first free index across the corridor
        taken: list[tuple[bool, int, int]] = []  # (side, first, end) of features placed
        for _ in range(int(rng.integers(0, 3))):
            length = int(rng.integers(1, 4))
            depth = int(rng.integers(1, max_depth + 1))
            first = math.ceil(lo_centre + 2 * w)
            last = math.floor(hi_centre - 2 * w) - length + 1
            if last < first:
                continue
            along = int(rng.integers(first, last + 1))
            near_side = bool(rng.integers(2))
            bump = bool(rng.integers(2))
            # Features on one wall stay >= 2 px apart, so each is a plain rectangle.
            if any(
                side == near_side and along < end + 2 and start < along + length + 2
                for side, start, end in taken
            ):
                continue
            taken.append((near_side, along, along + length))
            if near_side:
                across = (side0, side0 + depth) if bump else (side0 - depth, side0)
            else:
                across = (side0 + w - depth, side0 + w) if bump else (side0 + w, side0 + w + depth)
            value = OCCUPIED if bump else FREE
            if horizontal:
                image[across[0] : across[1], along : along + length] = value
            else:
                image[along : along + length, across[0] : across[1]] = value


def _add_specks(image: np.ndarray, rng: np.random.Generator, centres: np.ndarray) -> None:
    """1-2 px occupied specks in free space and 1-2 px free holes in walls, 2 px apart."""
    height, width = image.shape
    protected = np.zeros_like(image, dtype=bool)
    for c, r in centres:
        protected[
            max(0, math.floor(r) - 2) : math.ceil(r) + 3,
            max(0, math.floor(c) - 2) : math.ceil(c) + 3,
        ] = True

    def sprinkle(source: int, value: int, count: int) -> None:
        pool = np.flatnonzero(image == source)
        if len(pool) == 0:
            return
        placed = 0
        for _ in range(30 * count):
            if placed >= count:
                break
            r, c = divmod(int(pool[int(rng.integers(len(pool)))]), width)
            dh, dw = (int(x) for x in rng.integers(1, 3, size=2))
            r0, c0, r1, c1 = r - 2, c - 2, r + dh + 2, c + dw + 2
            if r0 < 0 or c0 < 0 or r1 > height or c1 > width:
                continue
            if not (image[r0:r1, c0:c1] == source).all():
                continue
            if protected[r : r + dh, c : c + dw].any():
                continue
            image[r : r + dh, c : c + dw] = value
            placed += 1

    sprinkle(FREE, OCCUPIED, int((image == FREE).sum()) // 700)
    sprinkle(OCCUPIED, FREE, int((image == OCCUPIED).sum()) // 5000)


def maze_to_files(maze: Maze, directory: str | Path, name: str) -> Path:
    """Write ``name.pgm`` (P5) and ``name.yaml`` (ROS map_server) in ``directory``.

    Returns the YAML's path.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    pgm = directory / f"{name}.pgm"
    if not cv2.imwrite(str(pgm), maze.image):
        raise ValueError(f"could not write {pgm}")
    yaml_path = directory / f"{name}.yaml"
    yaml_path.write_text(
        f"image: {pgm.name}\n"
        f"resolution: {maze.resolution!r}\n"
        "origin: [0.0, 0.0, 0.0]\n"
        "negate: 0\n"
        "occupied_thresh: 0.65\n"
        "free_thresh: 0.196\n"
    )
    return yaml_path
