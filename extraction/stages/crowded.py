"""Stage ``crowded``: a vertex of more than 8 branches (the compass has 8 directions)
gets a twin vertex a pixel or few away, joined by a short edge."""

from __future__ import annotations

import numpy as np

from ..branches import Branch, Skeleton, breadth_first, shortcut, walk_back
from ..errors import ExtractionError
from ..graph import MAX_DEGREE
from ..params import CrowdedParams
from ..state import State


def run(state: State) -> None:
    """Replaces ``branches``; links laid on free pixels join ``skeleton``."""
    p = state.params.crowded
    try:
        state.branches, links = split_crowded(
            state.branches, state.free, p.bearing_px, p.twin_reach_px
        )
    except ExtractionError as exc:
        raise ExtractionError(f"{state.name}: {exc}") from None
    if len(links):
        state.skeleton = state.skeleton.copy()
        state.skeleton[links[:, 1], links[:, 0]] = True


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

        came, depth = breadth_first(start, neighbours)
        # where to join: fewest steps to the join plus along the rest of the route
        joins = [(depth[q] - k, k) for k, q in enumerate(near) if q in depth]
        if joins:
            _, k = min(joins)
            lead = walk_back(came, near[k])
            return shortcut(np.asarray(lead + tail[k + 1 :], dtype=np.int64))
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
    sk: Skeleton,
    free: np.ndarray | None = None,
    bearing_px: int = CrowdedParams.bearing_px,
    twin_reach_px: int = CrowdedParams.twin_reach_px,
) -> tuple[Skeleton, np.ndarray]:
    """Give a vertex with more than 8 branches a twin a pixel or few away, joined by a
    short edge (repeatedly, until no vertex has more than ``MAX_DEGREE``).

    The branches are ordered by the bearing to their route pixel ``bearing_px`` steps
    out; those past the seventh move to the twin. The twin stands on a moved branch's
    route (up to ``twin_reach_px`` out), or failing that on a ``free`` neighbour pixel
    that is no vertex; ExtractionError if there is none. Moved branches reach their old
    routes through the vertex's cluster. Returns the new Skeleton and the pixels (k, 2)
    of the links laid off the old routes (to draw into the skeleton image)."""
    links: list[np.ndarray] = []
    while sk.degrees().max(initial=0) > MAX_DEGREE:
        sk = _split_once(sk, free, bearing_px, twin_reach_px, links)
    return sk, (np.vstack(links) if links else np.zeros((0, 2), np.int64))


def _split_once(
    sk: Skeleton,
    free: np.ndarray | None,
    bearing_px: int,
    twin_reach_px: int,
    links: list[np.ndarray],
) -> Skeleton:
    """One pass of :func:`split_crowded`: a twin for every vertex over ``MAX_DEGREE``."""
    deg = sk.degrees()
    positions = list(sk.positions)
    pixels = list(sk.vertex_pixels)
    branches = list(sk.branches)
    taken = {tuple(p) for p in positions}
    for vid in np.flatnonzero(deg > MAX_DEGREE):
        c, r = positions[vid]
        mine = [i for i, b in enumerate(branches) if vid in (b.u, b.v)]

        def bearing(i: int, vid: int = vid, c: int = c, r: int = r) -> float:
            p = branches[i].route_from(vid)
            q = p[min(bearing_px, len(p) - 1)]
            return float(np.arctan2(q[0] - c, -(q[1] - r)))

        # the branches leaving on the far side (by bearing) move to the twin: the vertex
        # keeps MAX_DEGREE - 1 and the link to its twin
        mine.sort(key=bearing)
        moved = mine[MAX_DEGREE - 1 :]
        # the twin stands on a moved branch's route, as near the vertex as a pixel that
        # is no vertex allows (the link follows that route), or failing that on a free
        # neighbour pixel that is no vertex
        twin_px, link = None, None
        for k in range(1, twin_reach_px + 1):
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
            links.append(link)  # the link is a new stretch of skeleton
        taken.add(twin_px)
        t = len(positions)
        positions.append(twin_px)
        pixels.append(np.array([twin_px]))
        way = np.vstack([pixels[vid], link])
        for i in moved:
            route = _reroute_from(twin_px, branches[i].route_from(vid), way)
            branches[i] = Branch(t, branches[i].other_end(vid), route)
        branches.append(Branch(vid, t, np.asarray(link, dtype=np.int64)))
    return Skeleton(positions, branches, pixels)
