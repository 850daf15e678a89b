"""Compare an extracted graph with a reference graph (fidelity figures), and the
checks of a graph against its map the tests report (widths, spurs, empty cycles).

A development tool, not part of the package: tests import it as ``fidelity``
(tests/conftest.py puts this folder on the path), benchmarks/fidelity_sweep.py too.

Vertices are matched one-to-one, nearest pairs first, in map-frame metres,
only between vertices of the same degree and within ``max_dist_m``. A
reference edge is matched when its two ends are matched and ours has an edge
between the partners whose weight is within ``weight_tol`` of the reference's.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import cv2
import numpy as np

from extraction.graph import TopoGraph, pixel_line
from extraction.load import FREE as FREE_CLASS


@dataclass
class Fidelity:
    ours_vertices: int
    ref_vertices: int
    ours_edges: int
    ref_edges: int
    matched_vertices: int
    matched_edges: int
    # reference edges whose ends are matched and joined in ours, whatever the weight
    joined_edges: int = 0

    @property
    def vertex_count_error(self) -> float:
        return abs(self.ours_vertices - self.ref_vertices) / max(1, self.ref_vertices)

    @property
    def vertex_recall(self) -> float:
        return self.matched_vertices / max(1, self.ref_vertices)

    @property
    def edge_recall(self) -> float:
        return self.matched_edges / max(1, self.ref_edges)

    def as_dict(self) -> dict:
        d = asdict(self)
        d.update(
            vertex_count_error=self.vertex_count_error,
            vertex_recall=self.vertex_recall,
            edge_recall=self.edge_recall,
        )
        return d


def match_vertices(
    ours: TopoGraph, ref: TopoGraph, max_dist_m: float = 1.0, same_degree: bool = True
) -> dict[int, int]:
    """Greedy one-to-one matching ref id -> our id, nearest pairs first."""
    a = ref.positions_m()
    b = ours.positions_m()
    if len(a) == 0 or len(b) == 0:
        return {}
    d = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])
    if same_degree:
        d = np.where(ref.degrees()[:, None] == ours.degrees()[None, :], d, np.inf)
    i, j = np.nonzero(d <= max_dist_m)
    order = np.lexsort((j, i, d[i, j]))
    used_a: set[int] = set()
    used_b: set[int] = set()
    out: dict[int, int] = {}
    for k in order:
        ia, jb = int(i[k]), int(j[k])
        if ia in used_a or jb in used_b:
            continue
        used_a.add(ia)
        used_b.add(jb)
        out[ia] = jb
    return out


def _edge_outcomes(
    ours: TopoGraph, ref: TopoGraph, match: dict[int, int], weight_tol: float
) -> list[tuple[str, list[int]]]:
    """For every reference edge: "matched", "end unmatched", "not joined" or "weight",
    and the weights of our edges between its ends' partners (before any is taken)."""
    weights: dict[tuple[int, int], list[int]] = {}
    for e in ours.edges:
        weights.setdefault((min(e.u, e.v), max(e.u, e.v)), []).append(e.weight_px)
    out = []
    for e in ref.edges:
        if e.u not in match or e.v not in match:
            out.append(("end unmatched", []))
            continue
        a, b = match[e.u], match[e.v]
        candidates = weights.get((min(a, b), max(a, b)), [])
        seen = list(candidates)
        for k, w in enumerate(candidates):
            if abs(w - e.weight_px) <= weight_tol * e.weight_px:
                candidates.pop(k)
                out.append(("matched", seen))
                break
        else:
            out.append(("weight" if seen else "not joined", seen))
    return out


def compare(
    ours: TopoGraph, ref: TopoGraph, max_dist_m: float = 1.0, weight_tol: float = 0.15
) -> Fidelity:
    """Fidelity figures of ``ours`` against ``ref`` (see module docstring)."""
    match = match_vertices(ours, ref, max_dist_m)
    outcomes = [status for status, _ in _edge_outcomes(ours, ref, match, weight_tol)]
    return Fidelity(
        ours.n_vertices,
        ref.n_vertices,
        ours.n_edges,
        ref.n_edges,
        len(match),
        outcomes.count("matched"),
        outcomes.count("matched") + outcomes.count("weight"),
    )


def misses(
    ours: TopoGraph, ref: TopoGraph, max_dist_m: float = 1.0, weight_tol: float = 0.15
) -> list[str]:
    """One line per reference edge that :func:`compare` does not match, saying why: an
    end has no partner (with the distance to our nearest vertex of its degree), the
    partners are not joined, or our edge between them weighs too much or too little."""
    match = match_vertices(ours, ref, max_dist_m)
    a, b = ref.positions_m(), ours.positions_m()
    ref_deg, our_deg = ref.degrees(), ours.degrees()
    lines = []
    for e, (status, seen) in zip(
        ref.edges, _edge_outcomes(ours, ref, match, weight_tol), strict=True
    ):
        what = f"{e.u}-{e.v} ({e.weight_px} px)"
        if status == "end unmatched":
            why = []
            for end in (e.u, e.v):
                if end in match:
                    continue
                same = np.flatnonzero(our_deg == ref_deg[end])
                d = np.hypot(*(b[same] - a[end]).T) if len(same) else np.array([np.inf])
                why.append(f"{end} (degree {ref_deg[end]}) unmatched, ours nearest {d.min():.2f} m")
            lines.append(f"{what}: {'; '.join(why)}")
        elif status == "not joined":
            lines.append(f"{what}: ends matched, not joined in ours")
        elif status == "weight":
            lines.append(f"{what}: ours {', '.join(map(str, seen))} px")
    return lines


def local_widths(graph: TopoGraph, clearance_map: np.ndarray) -> np.ndarray:
    """Local corridor width of every edge: twice the median clearance along its route (px)."""
    out = np.zeros(graph.n_edges)
    for k, e in enumerate(graph.edges):
        if e.path is None:
            raise ValueError("local_widths needs edges with pixel paths (an extracted graph)")
        out[k] = 2.0 * float(np.median(clearance_map[e.path[:, 1], e.path[:, 0]]))
    return out


def spur_lengths_m(graph: TopoGraph) -> np.ndarray:
    """Lengths (m) of the dead-end edges that hang from a junction."""
    deg = graph.degrees()
    spurs = [e.length_px for e in graph.edges if (deg[e.u] == 1) != (deg[e.v] == 1)]
    return np.asarray(spurs, dtype=float) * graph.map.resolution


def obstacles(extraction) -> np.ndarray:
    """What a cycle of an extraction's graph may go round: the cleaned map's non-free
    cells and the open-space posts the thinning was given (``stages["posts"]``)."""
    blocked = extraction.grid.classes != FREE_CLASS
    posts = extraction.stages.get("posts")
    return blocked if posts is None else blocked | posts


def empty_cycles(
    graph: TopoGraph, blocked: np.ndarray, min_area_m2: float = 0.25
) -> list[list[int]]:
    """Cycles of ``graph`` that enclose no obstacle: its drawing's bounded faces with no
    ``blocked`` pixel inside, each given as the ids of the vertices on its border.
    Faces smaller than ``min_area_m2`` (slivers where lines meet) are ignored.

    The graph is drawn with its edges' pixel routes, or straight lines where it has
    none (a graph read from a file). Every cycle of a skeleton goes round an
    obstacle (thinning keeps the free space's holes and makes no new ones), so a
    graph with empty cycles cannot come from a skeleton of that map.
    """
    h, w = blocked.shape
    routes = []
    for e in graph.edges:
        if e.path is not None:
            routes.append(e.path)
        else:
            a, b = graph.vertices[e.u], graph.vertices[e.v]
            routes.append(pixel_line((int(a.col), int(a.row)), (int(b.col), int(b.row))))
    # a file's vertices may lie off the image (move_base_arena's): draw what is on it
    routes = [r[(r[:, 0] >= 0) & (r[:, 0] < w) & (r[:, 1] >= 0) & (r[:, 1] < h)] for r in routes]
    drawing = np.zeros((h, w), dtype=np.uint8)
    for route in routes:
        drawing[route[:, 1], route[:, 0]] = 1
    # faces: 4-connected parts of the plane off the drawing (8-connected lines cut them)
    n, faces = cv2.connectedComponents(np.pad(1 - drawing, 1, constant_values=1), connectivity=4)
    outer = faces[0, 0]
    faces = faces[1:-1, 1:-1]
    area = np.bincount(faces[drawing == 0], minlength=n)
    obstacles = np.bincount(faces[(drawing == 0) & blocked], minlength=n)
    min_area_px = min_area_m2 / graph.map.resolution**2
    empty = np.flatnonzero((area >= max(1.0, min_area_px)) & (obstacles == 0))
    out = []
    for f in empty[(empty != outer) & (empty != 0)]:
        # the edges along the face: their pixels touch it (4-adjacent)
        face = np.pad(faces == f, 1)
        near = (
            face[1:-1, 1:-1] | face[:-2, 1:-1] | face[2:, 1:-1] | face[1:-1, :-2] | face[1:-1, 2:]
        )
        ids = set()
        for e, route in zip(graph.edges, routes, strict=True):
            if near[route[:, 1], route[:, 0]].any():
                ids.update((e.u, e.v))
        out.append(sorted(ids))
    return out
