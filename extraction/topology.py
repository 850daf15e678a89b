"""Stages 5-6: vertices (dead ends, junctions) and edges traced along the skeleton.

The working representation is a list of :class:`Branch` (vertex ids at both
ends and the pixel path); pruning and subdivision edit that list, and
:func:`to_graph` turns it into a TopoGraph with compass directions.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from . import kernels
from .graph import MapInfo, TopoGraph, arc_lengths, build_graph, path_length
from .skeleton import ExtractionError
from .tables import POPCOUNT, neighbour_codes


@dataclass
class Branch:
    u: int
    v: int
    path: np.ndarray  # (k, 2) int (col, row), from u's pixel to v's pixel

    @property
    def length(self) -> float:
        return path_length(self.path)[1]

    def route_from(self, vid: int) -> np.ndarray:
        """The path leaving ``vid`` (u's side for a loop)."""
        return self.path if self.u == vid else self.path[::-1]

    def other_end(self, vid: int) -> int:
        return self.v if self.u == vid else self.u


@dataclass
class Skeleton:
    """Vertices and branches of a skeleton, in full-map pixel coordinates."""

    positions: list[tuple[int, int]]  # (col, row) per vertex
    branches: list[Branch]
    vertex_pixels: list[np.ndarray]  # per vertex, (k, 2) (col, row) of its pixel cluster

    def degrees(self) -> np.ndarray:
        deg = np.zeros(len(self.positions), dtype=np.int64)
        for b in self.branches:
            deg[b.u] += 1
            deg[b.v] += 1
        return deg


def detect_vertices(skeleton: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertex labelling of a padded 0/1 skeleton (Algorithm 1 of the paper).

    Dead ends have one skeleton neighbour, junctions three or more; 8-adjacent
    junction pixels form one vertex; a component with no such pixel (a bare
    loop) gets a vertex at its first pixel in raster order; an isolated pixel
    is a vertex of degree 0. Returns (label image int32, -1 = not a vertex,
    representative flat pixel index per vertex).
    """
    sk = skeleton > 0
    count = POPCOUNT[neighbour_codes(sk)]
    special = sk & (count != 2)
    n_lab, lab = cv2.connectedComponents((sk & (count > 2)).astype(np.uint8), connectivity=8)
    # Junction pixels cluster together; dead ends and isolated pixels are their own
    # (even when 8-adjacent to a junction or to each other).
    lab = lab.ravel().astype(np.int64) - 1
    ends = np.flatnonzero((sk & (count < 2)).ravel())
    lab[ends] = np.arange(n_lab - 1, n_lab - 1 + len(ends))
    # Number vertices in raster order of their first pixel.
    on = np.flatnonzero(lab >= 0)
    _, first = np.unique(lab[on], return_index=True)
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first)] = np.arange(len(first))
    lab[on] = rank[lab[on]]
    label = lab.reshape(sk.shape).astype(np.int32)
    n_vertices = len(first)
    # Bare loops: skeleton components without any vertex pixel.
    n_comp, comp = cv2.connectedComponents(sk.astype(np.uint8), connectivity=8)
    has_vertex = np.zeros(n_comp, dtype=bool)
    has_vertex[comp[special]] = True
    has_vertex[0] = True
    flat_comp = comp.ravel()
    if not has_vertex.all():
        order = np.flatnonzero(sk.ravel())
        first = np.full(n_comp, -1, dtype=np.int64)
        comps_in_order = flat_comp[order]
        # first pixel (raster order) of each component
        uniq, idx = np.unique(comps_in_order, return_index=True)
        first[uniq] = order[idx]
        for c in np.flatnonzero(~has_vertex):
            label.ravel()[first[c]] = n_vertices
            n_vertices += 1
    label[~sk] = -1
    # Representative: the cluster pixel nearest the cluster's centroid.
    flat = np.flatnonzero(label.ravel() >= 0)
    ids = label.ravel()[flat]
    w = skeleton.shape[1]
    rows, cols = flat // w, flat % w
    cnt = np.bincount(ids, minlength=n_vertices)
    mr = np.bincount(ids, rows, minlength=n_vertices) / cnt
    mc = np.bincount(ids, cols, minlength=n_vertices) / cnt
    d2 = (rows - mr[ids]) ** 2 + (cols - mc[ids]) ** 2
    order = np.lexsort((flat, d2, ids))
    first_of_id = np.flatnonzero(np.r_[True, ids[order][1:] != ids[order][:-1]])
    reps = flat[order][first_of_id]
    return label, reps


def _breadth_first(start, neighbours, goal=None) -> tuple[dict, dict]:
    """Where each node reached from ``start`` was reached from (``start``: None) and its
    depth, visiting ``neighbours(node)`` level by level; stops once ``goal`` is reached."""
    came = {start: None}
    depth = {start: 0}
    frontier = [start]
    while frontier and goal not in came:
        nxt = []
        for p in frontier:
            for q in neighbours(p):
                if q not in came:
                    came[q] = p
                    depth[q] = depth[p] + 1
                    nxt.append(q)
        frontier = nxt
    return came, depth


def _walk_back(came: dict, node) -> list:
    """The nodes from the search's start to ``node`` (``came`` from :func:`_breadth_first`)."""
    path = [node]
    while came[path[-1]] is not None:
        path.append(came[path[-1]])
    return path[::-1]


def _cluster_route(label: np.ndarray, w: int, start: int, goal: int) -> np.ndarray:
    """Flat indices of a shortest 8-connected route from ``start`` to ``goal`` through
    the pixels of their vertex cluster (flat ``label`` of a padded image ``w`` wide)."""
    vid = label[start]
    steps = [dr * w + dc for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]
    came, _ = _breadth_first(
        int(start), lambda p: (p + d for d in steps if label[p + d] == vid), int(goal)
    )
    return np.asarray(_walk_back(came, int(goal)), dtype=np.int64)


def trace_branches(
    skeleton: np.ndarray, label: np.ndarray, reps: np.ndarray, top: int, left: int
) -> Skeleton:
    """Follow every branch from vertex to vertex (padded arrays; output in map pixels)."""
    w = skeleton.shape[1]
    sk = (skeleton > 0).astype(np.uint8)
    vertex_flat = np.flatnonzero(label.ravel() >= 0)
    starts, ends, flat_path, offsets = kernels.walk_chains(sk, label, vertex_flat)
    lab_flat = label.ravel()

    def to_map(idx: np.ndarray) -> np.ndarray:
        return np.stack([idx % w - 1 + left, idx // w - 1 + top], axis=1).astype(np.int64)

    rep_px = to_map(reps)
    branches: list[Branch] = []
    for k in range(len(starts)):
        seg = flat_path[offsets[k] : offsets[k + 1]]
        u = int(lab_flat[seg[0]])
        v = int(lab_flat[seg[-1]])
        pts = to_map(seg)
        # Routes run from representative pixel to representative pixel; a chain that
        # leaves a junction cluster from another of its pixels is joined to the
        # representative through the cluster, so the route stays 8-connected.
        if seg[0] != reps[u]:
            pts = np.vstack([to_map(_cluster_route(lab_flat, w, reps[u], seg[0]))[:-1], pts])
        if seg[-1] != reps[v]:
            pts = np.vstack([pts, to_map(_cluster_route(lab_flat, w, seg[-1], reps[v]))[1:]])
        branches.append(Branch(u, v, pts))
    ids = lab_flat[vertex_flat]
    order = np.argsort(ids, kind="stable")
    splits = np.flatnonzero(np.diff(ids[order])) + 1
    vertex_pixels = [to_map(vertex_flat[order][s]) for s in np.split(np.arange(len(order)), splits)]
    positions = [(int(c), int(r)) for c, r in rep_px]
    return Skeleton(positions, branches, vertex_pixels)


def _pixels_in(pixels: np.ndarray, others: list[np.ndarray]) -> np.ndarray:
    """Bool mask: which of the (k, 2) (col, row) ``pixels`` appear in any of ``others``."""
    pool = np.vstack([*others, np.zeros((0, 2), np.int64)]).astype(np.int64)
    pixels = pixels.astype(np.int64)
    key = 1 << 32
    return np.isin(pixels[:, 0] * key + pixels[:, 1], pool[:, 0] * key + pool[:, 1])


def _encloses_nothing(path: np.ndarray) -> bool:
    """True if the closed pixel route ``path`` surrounds no pixel (4-connected)."""
    lo = path.min(axis=0) - 1
    h, w = (path.max(axis=0) - lo + 2)[::-1]
    drawn = np.zeros((h, w), np.uint8)
    drawn[path[:, 1] - lo[1], path[:, 0] - lo[0]] = 1
    n, _ = cv2.connectedComponents(1 - drawn, connectivity=4)
    return n - 1 == 1  # only the outside


def drop_empty_loops(sk: Skeleton) -> tuple[Skeleton, np.ndarray]:
    """Remove branches that leave a vertex and return to it round nothing.

    Cluster removal can leave a skeleton pixel whose two neighbours both belong to
    one junction cluster; traced, it is a loop from that vertex to itself that
    encloses no pixel, and would become two parallel edges 2-3 px long. Every real
    loop of a skeleton goes round an obstacle. Returns the skeleton and the pixels
    removed (those of the loops not in their vertex's cluster), (k, 2).
    """
    empty = [b.u == b.v and _encloses_nothing(b.path) for b in sk.branches]
    if not any(empty):
        return sk, np.zeros((0, 2), np.int64)
    keep = [b for b, e in zip(sk.branches, empty, strict=True) if not e]
    dropped = np.vstack([b.path for b, e in zip(sk.branches, empty, strict=True) if e])
    # a pixel stays if a kept route or a vertex cluster still uses it
    gone = ~_pixels_in(dropped, [b.path for b in keep] + list(sk.vertex_pixels))
    return Skeleton(list(sk.positions), keep, list(sk.vertex_pixels)), dropped[gone]


def _shortcut(path: np.ndarray) -> np.ndarray:
    """``path`` without detours: pixels revisited (the loop between is cut) and pixels
    whose neighbours on the path already touch (8-adjacent) are dropped; ends kept (a
    closed route, from a vertex back to it, stays closed)."""
    if len(path) > 2 and (path[0] == path[-1]).all():
        return np.vstack([_shortcut(path[:-1]), path[:1]]).astype(np.int64)
    out: list[tuple[int, int]] = [(int(path[0, 0]), int(path[0, 1]))]
    where = {out[0]: 0}
    for c, r in path[1:].tolist():
        if (c, r) in where:
            for q in out[where[(c, r)] + 1 :]:
                del where[q]
            del out[where[(c, r)] + 1 :]
            continue
        while len(out) >= 2 and max(abs(out[-2][0] - c), abs(out[-2][1] - r)) <= 1:
            del where[out.pop()]
        where[(c, r)] = len(out)
        out.append((c, r))
    return np.asarray(out, dtype=np.int64)


def _join(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """The route ``first`` then ``second`` (which starts where ``first`` ends), without
    detours: routes spliced at a junction's pixel can double back on themselves there."""
    return _shortcut(np.vstack([first, second[1:]]))


def _merge_through(sk: Skeleton, vid: int, keep: np.ndarray) -> None:
    """Replace the two branches at degree-2 vertex ``vid`` by one (in place)."""
    idx = [i for i, b in enumerate(sk.branches) if b.u == vid or b.v == vid]
    if len(idx) != 2 or idx[0] == idx[1]:
        return
    a, b = sk.branches[idx[0]], sk.branches[idx[1]]
    pa = a.path if a.v == vid else a.path[::-1]  # ... -> vid
    pb = b.route_from(vid)  # vid -> ...
    start = a.u if a.v == vid else a.v
    end = b.other_end(vid)
    if start == end and start != vid:
        # merging would create a self-loop: vid stays as the loop's midway vertex
        return
    merged = Branch(start, end, _join(pa, pb))
    for i in sorted(idx, reverse=True):
        sk.branches.pop(i)
    sk.branches.append(merged)
    keep[vid] = False


def prune_spurs(
    sk: Skeleton,
    dist: np.ndarray,
    min_length_px: float,
    clearance_factor: float,
    is_exit=None,
    max_rounds: int = 20,
) -> tuple[Skeleton, np.ndarray]:
    """Remove dead-end branches shorter than max(min_length_px, factor x clearance).

    Clearance is the distance to the nearest obstacle at the branch's junction
    end. A branch whose both ends are dead ends (a whole component) is kept.
    With ``is_exit`` (callable on a (col, row) pixel), dead ends that are not
    exits are removed whatever their length (EVG-THIN's ``pruning``). Returns
    the new skeleton and the pixels removed (k, 2).
    """
    keep = np.ones(len(sk.positions), dtype=bool)
    removed: list[np.ndarray] = []
    for _ in range(max_rounds):
        deg = sk.degrees()
        # short dead-end branches, grouped by the junction they hang from
        by_junction: dict[int, list[int]] = {}
        for i, b in enumerate(sk.branches):
            du, dv = deg[b.u], deg[b.v]
            if (du == 1) == (dv == 1):
                continue
            end, junction = (b.u, b.v) if du == 1 else (b.v, b.u)
            c, r = sk.positions[junction]
            limit = max(min_length_px, clearance_factor * float(dist[r, c]))
            short = b.length < limit
            if is_exit is not None:
                short = short or not is_exit(sk.positions[end])
            if short:
                by_junction.setdefault(junction, []).append(i)
        drop: list[int] = []
        for junction, spurs in by_junction.items():
            # all of a fork's short spurs go together (a corridor end's two corner
            # spurs), but a junction keeps at least one branch
            if len(spurs) >= deg[junction]:
                spurs = sorted(spurs, key=lambda i: sk.branches[i].length)[:-1]
            drop.extend(spurs)
        if not drop:
            break
        junctions = []
        for i in sorted(drop, reverse=True):
            b = sk.branches.pop(i)
            end = b.u if deg[b.u] == 1 else b.v
            junction = b.v if end == b.u else b.u
            keep[end] = False
            removed.append(b.path[~_pixels_in(b.path, [sk.vertex_pixels[junction]])])
            junctions.append(junction)
        deg = sk.degrees()
        for j in set(junctions):
            if deg[j] == 2:
                _merge_through(sk, j, keep)
    # A junction merged away (or pruned) leaves the pixels of its cluster that no route
    # passes through any more.
    gone = np.flatnonzero(~keep)
    if len(gone):
        cluster = np.vstack([sk.vertex_pixels[v] for v in gone])
        removed.append(cluster[~_pixels_in(cluster, [b.path for b in sk.branches])])
    return _renumber(sk, keep), (np.vstack(removed) if removed else np.zeros((0, 2), np.int64))


def merge_close_junctions(sk: Skeleton, dist: np.ndarray, factor: float) -> Skeleton:
    """Contract edges between two junctions shorter than ``factor`` x their clearance.

    A crossing of two corridors thins into two 3-way junctions a few pixels
    apart; this makes it one 4-way vertex at the middle of the short edge. Pairs
    joined by more than one edge, or whose merged degree would exceed 8, stay.
    """
    if factor <= 0:
        return sk
    positions = list(sk.positions)
    pixels = list(sk.vertex_pixels)
    branches = list(sk.branches)
    keep = np.ones(len(positions), dtype=bool)
    while True:
        deg = np.zeros(len(positions), dtype=np.int64)
        pair_count: dict[tuple[int, int], int] = {}
        for b in branches:
            deg[b.u] += 1
            deg[b.v] += 1
            key = (min(b.u, b.v), max(b.u, b.v))
            pair_count[key] = pair_count.get(key, 0) + 1
        best, best_len = -1, np.inf
        for i, b in enumerate(branches):
            if b.u == b.v or deg[b.u] < 3 or deg[b.v] < 3 or deg[b.u] + deg[b.v] - 2 > 8:
                continue
            if pair_count[(min(b.u, b.v), max(b.u, b.v))] > 1:
                continue
            (cu, ru), (cv, rv) = positions[b.u], positions[b.v]
            limit = factor * max(float(dist[ru, cu]), float(dist[rv, cv]))
            if b.length < limit and b.length < best_len:
                best, best_len = i, b.length
        if best < 0:
            break
        b = branches.pop(best)
        mid = len(b.path) // 2
        m_px = (int(b.path[mid, 0]), int(b.path[mid, 1]))
        to_u = b.path[: mid + 1][::-1]  # mid -> u
        to_v = b.path[mid:]  # mid -> v
        u, v = b.u, b.v
        for i, o in enumerate(branches):
            path = o.path
            if o.u in (u, v):
                path = _join(to_u if o.u == u else to_v, path)
            if o.v in (u, v):
                path = _join(path, (to_u if o.v == u else to_v)[::-1])
            branches[i] = Branch(u if o.u in (u, v) else o.u, u if o.v in (u, v) else o.v, path)
        positions[u] = m_px
        pixels[u] = np.vstack([pixels[u], pixels[v], b.path])
        keep[v] = False
    return _renumber(Skeleton(positions, branches, pixels), keep)


def _renumber(sk: Skeleton, keep: np.ndarray) -> Skeleton:
    new_id = np.cumsum(keep) - 1
    positions = [p for p, k in zip(sk.positions, keep, strict=True) if k]
    pixels = [p for p, k in zip(sk.vertex_pixels, keep, strict=True) if k]
    branches = [Branch(int(new_id[b.u]), int(new_id[b.v]), b.path) for b in sk.branches]
    return Skeleton(positions, branches, pixels)


def split_loops(sk: Skeleton) -> Skeleton:
    """Insert a vertex midway along every branch that returns to its own vertex."""
    out: list[Branch] = []
    positions = list(sk.positions)
    pixels = list(sk.vertex_pixels)
    for b in sk.branches:
        if b.u != b.v:
            out.append(b)
            continue
        mid = len(b.path) // 2
        m = len(positions)
        positions.append((int(b.path[mid, 0]), int(b.path[mid, 1])))
        pixels.append(b.path[mid : mid + 1])
        out.append(Branch(b.u, m, b.path[: mid + 1]))
        out.append(Branch(m, b.v, b.path[mid:]))
    return Skeleton(positions, out, pixels)


def subdivide(sk: Skeleton, max_edge_length_px: float) -> Skeleton:
    """Split branches longer than ``max_edge_length_px`` into equal parts (degree-2 vertices)."""
    out: list[Branch] = []
    positions = list(sk.positions)
    pixels = list(sk.vertex_pixels)
    for b in sk.branches:
        length = b.length
        parts = int(np.ceil(length / max_edge_length_px)) if length > max_edge_length_px else 1
        parts = min(parts, max(1, len(b.path) - 1))
        if parts == 1:
            out.append(b)
            continue
        cum = arc_lengths(b.path)
        cuts = [int(np.argmin(np.abs(cum - length * k / parts))) for k in range(1, parts)]
        prev_vertex, prev_idx = b.u, 0
        for cut in cuts:
            if cut <= prev_idx or cut >= len(b.path) - 1:
                continue
            m = len(positions)
            positions.append((int(b.path[cut, 0]), int(b.path[cut, 1])))
            pixels.append(b.path[cut : cut + 1])
            out.append(Branch(prev_vertex, m, b.path[prev_idx : cut + 1]))
            prev_vertex, prev_idx = m, cut
        out.append(Branch(prev_vertex, b.v, b.path[prev_idx:]))
    return Skeleton(positions, out, pixels)


#: how far (px) from a twin vertex a rerouted branch may join its old route
REROUTE_REACH = 8


def _reroute_from(start: tuple[int, int], route: np.ndarray, cluster: np.ndarray) -> np.ndarray:
    """``route`` (which leaves its vertex at ``route[0]``) made to leave from ``start``, a
    pixel near that vertex: the shortest 8-connected way through ``cluster`` (the vertex's
    pixels and the link to ``start``) and the route's own pixels to one of the route's
    first pixels, then on along the route. The vertex pixel itself is used only if there
    is no other way."""
    steps = [(dc, dr) for dc in (-1, 0, 1) for dr in (-1, 0, 1) if dc or dr]
    tail = [tuple(q) for q in route[1:].tolist()]
    near = tail[:REROUTE_REACH]
    sc, sr = start
    nearby = [
        tuple(q) for q in cluster.tolist() if max(abs(q[0] - sc), abs(q[1] - sr)) <= REROUTE_REACH
    ]
    for avoid_vertex in (True, False):
        allowed = set(nearby) | set(near) | {start}
        if avoid_vertex:
            allowed.discard(tuple(route[0].tolist()))

        def neighbours(p, allowed=allowed):
            return (q for dc, dr in steps if (q := (p[0] + dc, p[1] + dr)) in allowed)

        came, depth = _breadth_first(start, neighbours)
        # where to join: fewest steps to the join plus along the rest of the route
        joins = [(depth[q] - k, k) for k, q in enumerate(near) if q in depth]
        if joins:
            _, k = min(joins)
            lead = _walk_back(came, near[k])
            return _shortcut(np.asarray(lead + tail[k + 1 :], dtype=np.int64))
    raise RuntimeError(f"no way from {start} onto a route that leaves {tuple(route[0])}")


def _free_spot(
    origin: tuple[int, int], taken: set, free: np.ndarray | None
) -> tuple[tuple[int, int] | None, np.ndarray | None]:
    """The first 8-neighbour of ``origin`` that is ``free`` (any, on the map, if ``free`` is
    None) and not ``taken``, and the link ``[origin, it]``; (None, None) if there is none."""
    for dc in (-1, 0, 1):
        for dr in (-1, 0, 1):
            q = (origin[0] + dc, origin[1] + dr)
            if not (dc or dr) or q in taken:
                continue
            if free is None or (
                0 <= q[1] < free.shape[0] and 0 <= q[0] < free.shape[1] and free[q[1], q[0]]
            ):
                return q, np.array([origin, q], dtype=np.int64)
    return None, None


def split_crowded(
    sk: Skeleton, free: np.ndarray | None = None, skeleton: np.ndarray | None = None
) -> Skeleton:
    """Give a vertex with more than 8 branches a twin a pixel or few away, joined by a
    short edge (repeatedly, until no vertex has more than 8).

    The twin stands on a moved branch's route (up to 3 px out), or failing that on a
    ``free`` neighbour pixel that is no vertex (the link is drawn into ``skeleton``, if
    given); ExtractionError if there is none. Moved branches reach their old routes
    through the vertex's cluster."""
    deg = sk.degrees()
    if deg.max(initial=0) <= 8:
        return sk
    positions = list(sk.positions)
    pixels = list(sk.vertex_pixels)
    branches = list(sk.branches)
    taken = {tuple(p) for p in positions}
    for vid in np.flatnonzero(deg > 8):
        c, r = positions[vid]
        mine = [i for i, b in enumerate(branches) if vid in (b.u, b.v)]

        def bearing(i: int, vid: int = vid, c: int = c, r: int = r) -> float:
            p = branches[i].route_from(vid)
            q = p[min(5, len(p) - 1)]
            return float(np.arctan2(q[0] - c, -(q[1] - r)))

        # the branches leaving on the far side (by bearing) move to the twin
        mine.sort(key=bearing)
        moved = mine[7:]
        # the twin stands on a moved branch's route, as near the vertex as a pixel that
        # is no vertex allows (the link follows that route), or failing that on a free
        # neighbour pixel that is no vertex
        twin_px, link = None, None
        for k in (1, 2, 3):
            for i in moved:
                p = branches[i].route_from(vid)
                if len(p) > k + 1 and not any(tuple(q) in taken for q in p[1 : k + 1].tolist()):
                    twin_px, link = (int(p[k][0]), int(p[k][1])), p[: k + 1]
                    break
            if twin_px is not None:
                break
        if twin_px is None:
            twin_px, link = _free_spot(positions[vid], taken, free)
            if twin_px is None:
                raise ExtractionError(
                    f"a junction at pixel ({c}, {r}) has {deg[vid]} branches and no room for "
                    "the vertices they need; is the map a mesh of specks? raise speck_area_m2 "
                    "or min_distance"
                )
            if skeleton is not None:  # the link is a new stretch of skeleton
                skeleton[link[:, 1], link[:, 0]] = True
        taken.add(twin_px)
        t = len(positions)
        positions.append(twin_px)
        pixels.append(np.array([twin_px]))
        way = np.vstack([pixels[vid], link])
        for i in moved:
            route = _reroute_from(twin_px, branches[i].route_from(vid), way)
            branches[i] = Branch(t, branches[i].other_end(vid), route)
        branches.append(Branch(vid, t, np.asarray(link, dtype=np.int64)))
    return split_crowded(Skeleton(positions, branches, pixels), free, skeleton)


def to_graph(sk: Skeleton, map_info: MapInfo, direction_lookahead: int = 5) -> TopoGraph:
    return build_graph(
        sk.positions,
        [(b.u, b.v, b.path) for b in sk.branches],
        map_info,
        direction_lookahead=direction_lookahead,
    )
