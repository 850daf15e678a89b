"""The rules for robot maps (the defaults), each on a small hand-built map (0.05 m/px,
robot radius 0.2 m = 4 px): the region of a map cropped at its walls,
specks, dotted walls, frontiers, racks with free cells inside, narrow gaps, octants."""

from __future__ import annotations

import numpy as np
import pytest

from extraction import ExtractionError, extract
from extraction.graph.model import assign_octants
from extraction.quality import graph_quality

FREE, OCC, UNK = 254, 0, 205


def canvas(h: int, w: int, fill: int = UNK) -> np.ndarray:
    return np.full((h, w), fill, dtype=np.uint8)


def ring_building(h=120, w=200, wall=3, margin=6) -> np.ndarray:
    """A free rectangle inside a wall, unknown outside."""
    img = canvas(h, w)
    img[margin : h - margin, margin : w - margin] = OCC
    img[margin + wall : h - margin - wall, margin + wall : w - margin - wall] = FREE
    return img


def vertices_in(graph, rows: slice, cols: slice) -> int:
    pos = graph.positions_px()
    c, r = pos[:, 0], pos[:, 1]
    return int(np.sum((r >= rows.start) & (r < rows.stop) & (c >= cols.start) & (c < cols.stop)))


def test_a_map_cropped_at_its_walls_gives_the_building():
    # the building of a ring corridor round a block, cropped at its outer wall, with
    # gaps in the wall where the free space touches the image border
    img = np.full((100, 160), OCC, np.uint8)
    img[2:-2, 2:-2] = FREE
    img[30:70, 40:120] = OCC  # the block
    img[0:2, 70:73] = FREE  # gaps in the cropped wall
    img[-2:, 20:22] = FREE
    img[45:47, 0:2] = FREE
    ex = extract(img)
    q = graph_quality(ex)
    assert q.vertices >= 2 and q.components == 1 and q.isolated == 0
    assert q.border_vertices == 0 and q.uncovered_share == 0.0
    # the ring round the block: a cycle
    assert ex.graph.n_edges >= ex.graph.n_vertices


def test_free_space_round_a_plan_is_not_the_building():
    img = np.full((140, 220), FREE, np.uint8)  # a plan drawn white outside
    img[20:120, 20:200] = OCC
    img[24:116, 24:196] = FREE
    img[60:80, 60:160] = OCC
    ex = extract(img)
    pos = ex.graph.positions_px()
    assert len(pos) >= 2 and ex.graph.n_edges >= ex.graph.n_vertices  # the ring
    assert pos[:, 0].min() > 24 and pos[:, 1].min() > 24  # all inside the building


def test_a_tiny_region_next_to_a_big_one_fails_with_advice():
    img = np.full((200, 200), FREE, np.uint8)  # free round a tiny walled box
    img[90:110, 90:110] = OCC
    img[93:107, 93:107] = FREE
    with pytest.raises(ExtractionError, match="robot_loc"):
        extract(img)


def test_a_speck_in_a_corridor_makes_no_loop_and_keeps_clearance():
    img = ring_building(60, 200)
    img[30, 100] = OCC  # one occupied cell in the corridor (a chair leg)
    ex = extract(img)
    assert ex.graph.n_edges == ex.graph.n_vertices - 1  # a tree: no loop round it
    assert graph_quality(ex).min_clearance_m >= 0.2 - 1e-9


def test_a_pillar_keeps_its_loop():
    img = ring_building(100, 100)
    img[44:56, 44:56] = OCC  # 0.6 m pillar in a 4 m room
    ex = extract(img)
    assert ex.graph.n_edges >= ex.graph.n_vertices  # a cycle round it


def test_a_dotted_wall_is_a_wall():
    # two corridors, one above the other, parted by a wall with 2-px gaps, joined by a
    # door at the east end
    img = ring_building(80, 200)
    img[38:41, 9:191] = OCC
    img[38:41, 20:150:8] = FREE  # dots: gaps of 2 px every 8
    img[38:41, 21:150:8] = FREE
    img[38:41, 170:185] = FREE  # the door (0.75 m)
    ex = extract(img)
    for e in ex.graph.edges:
        crossing = (e.path[:, 1] >= 38) & (e.path[:, 1] <= 40) & (e.path[:, 0] < 160)
        assert not crossing.any()


def test_a_frontier_spur_is_cut_back_unless_kept():
    # a corridor whose west end runs out into unknown space (the map's edge)
    img = canvas(100, 220)
    img[20:40, 60:200] = FREE
    img[17:20, 100:203] = OCC
    img[40:43, 100:203] = OCC
    img[17:43, 200:203] = OCC
    img[40:97, 137:163] = OCC  # a room off the corridor: a junction
    img[40:94, 140:160] = FREE
    img[20:40, 44:60] = FREE  # unknown all round this part
    ex = extract(img)
    assert vertices_in(ex.graph, slice(0, 100), slice(0, 60)) == 0
    assert graph_quality(ex).isolated == 0
    kept = extract(img, keep_frontiers=True)
    assert vertices_in(kept.graph, slice(0, 100), slice(0, 60)) >= 1


def test_no_vertex_inside_a_rack_with_free_cells():
    # a hall with a rack: a dotted outline round free cells
    img = ring_building(140, 200)
    img[50:90, 70:130] = OCC
    img[52:88, 72:128] = FREE
    img[50, 72:128:4] = FREE  # dotted top edge (1-px gaps)
    ex = extract(img)
    assert vertices_in(ex.graph, slice(50, 90), slice(70, 130)) == 0
    for e in ex.graph.edges:
        inside = (e.path[:, 1] > 51) & (e.path[:, 1] < 89) & (e.path[:, 0] > 71)
        assert not (inside & (e.path[:, 0] < 129)).any()


def test_a_narrow_gap_beside_a_wide_passage_is_dropped():
    # two rooms joined by a wide door and by a gap the robot barely fits (0.45 m)
    img = ring_building(80, 200)
    img[9:71, 98:102] = OCC
    img[20:40, 98:102] = FREE  # 1 m door
    img[55:64, 98:102] = FREE  # 0.45 m gap
    ex = extract(img)
    through = [
        e
        for e in ex.graph.edges
        if ((e.path[:, 1] >= 55) & (e.path[:, 1] < 64) & (e.path[:, 0] == 100)).any()
    ]
    assert not through
    assert ex.graph.n_components() == 1
    wide = extract(img, narrow={"clearance_factor": 0})
    assert any(
        ((e.path[:, 1] >= 55) & (e.path[:, 1] < 64) & (e.path[:, 0] == 100)).any()
        for e in wide.graph.edges
    )


@pytest.mark.parametrize(
    ("angles", "octants"),
    [
        ([0.0, 90.0, 180.0], [0, 2, 4]),  # distinct: each its nearest
        ([0.0, 10.0, 90.0], [0, 1, 2]),  # a clash: the least largest error
        ([350.0, 5.0, 180.0], [7, 0, 4]),
        ([45.0 * i + 20.0 for i in range(8)], [0, 1, 2, 3, 4, 5, 6, 7]),
    ],
)
def test_octants_are_assigned_with_the_least_largest_error(angles, octants):
    assert assign_octants(angles) == octants


def test_directions_follow_the_route_half_a_metre_out():
    img = ring_building(120, 120)
    img[30:90, 30:90] = OCC
    q = graph_quality(extract(img))
    assert q.direction_worst_deg <= 22.5 and q.direction_good_share == 1.0


def shared_route_pixels(graph) -> int:
    """Route pixels that two edges both pass through (their end vertices aside)."""
    seen: dict[tuple[int, int], int] = {}
    ends = {(int(v.col), int(v.row)) for v in graph.vertices}
    for e in graph.edges:
        for px in {tuple(p) for p in e.path.tolist()} - ends:
            seen[px] = seen.get(px, 0) + 1
    return sum(1 for n in seen.values() if n > 1)


def jogged_crossing() -> np.ndarray:
    """A 1.5 m corridor (rows 45-74) crossed by one whose two halves are 0.3 m apart:
    the upper half's centre is col 97, the lower half's col 103."""
    img = ring_building(120, 200)
    img[9:111, 9:191] = OCC
    img[45:75, 9:191] = FREE
    img[9:45, 82:112] = FREE
    img[75:111, 88:118] = FREE
    return img


def test_a_crossing_that_thins_into_two_junctions_becomes_one():
    apart = extract(jogged_crossing(), junction_merge_m=0)
    assert sorted(v.degree for v in apart.graph.vertices if v.degree >= 3) == [3, 3]
    ex = extract(jogged_crossing())
    junctions = [v for v in ex.graph.vertices if v.degree >= 3]
    assert len(junctions) == 1
    assert sorted(nb.direction for nb in junctions[0].neighbors) == ["E", "N", "S", "W"]
    assert 90 <= junctions[0].col <= 110 and 52 <= junctions[0].row <= 68
    assert shared_route_pixels(ex.graph) == 0
    q = graph_quality(ex)
    assert q.close_junction_share == 0 and q.direction_worst_deg <= 22.5


def test_a_hall_is_served_by_posts_in_open_space():
    img = ring_building(320, 320)  # a 15 m square hall
    ex = extract(img)
    assert graph_quality(ex).uncovered_share <= 0.05
    bare = extract(img, open_space_m=0)
    assert graph_quality(bare).uncovered_share > 0.05
    assert ex.graph.n_vertices > bare.graph.n_vertices


def test_a_dead_end_that_serves_little_goes_and_a_room_stays():
    img = ring_building(140, 400)
    img[49:131, 9:391] = OCC  # a 2 m corridor (rows 9-48) along the top
    img[49:77, 150:166] = FREE  # a niche 0.8 m wide, 1.4 m deep
    img[49:52, 250:266] = FREE  # a 0.8 m door into a 3 m x 3 m room
    img[52:112, 228:288] = FREE
    ex = extract(img)
    assert vertices_in(ex.graph, slice(52, 131), slice(140, 176)) == 0  # no niche spur
    assert vertices_in(ex.graph, slice(52, 112), slice(228, 288)) == 1  # the room's
    kept = extract(img, spurs={"serve_m2": 0})
    assert vertices_in(kept.graph, slice(52, 131), slice(140, 176)) == 1


def test_open_space_posts_on_a_drawn_clearance_map():
    from extraction.stages.thin import open_space_posts

    dist = np.zeros((20, 30), np.float32)
    mask = np.ones_like(dist, dtype=bool)
    dist[5, 5] = 9.0  # lattice cell (0, 0): its centre (5, 5) is clear enough
    dist[3, 17] = 8.0  # cell (0, 1): centre (5, 15) is not; its clearest pixel is
    dist[14, 11] = 7.0  # cell (1, 1): its clearest pixel, over 10 px from the others
    dist[12, 9] = 6.5  # cell (1, 0): 2.8 px from (11, 14), under half a spacing: goes
    posts = open_space_posts(dist, mask, spacing=10, min_clearance=5.0)
    assert posts.tolist() == [[5, 5], [17, 3], [11, 14]]
    assert open_space_posts(dist, mask, spacing=10, min_clearance=9.0).tolist() == []
    assert open_space_posts(dist, ~mask, spacing=10, min_clearance=1.0).tolist() == []


def _posts_by_whole_lattice(dist, mask, step, min_clearance):
    """Each lattice cell's candidate post from the whole padded lattice (the oracle)."""
    h, w = dist.shape
    ph, pw = -(-h // step) * step, -(-w // step) * step
    d = np.zeros((ph, pw), np.float32)
    d[:h, :w] = np.where(mask, dist, 0)
    cells = d.reshape(ph // step, step, pw // step, step).transpose(0, 2, 1, 3)
    cells = cells.reshape(ph // step, pw // step, step * step)
    centre = (step // 2) * step + step // 2
    pick = np.where(cells[:, :, centre] > min_clearance, centre, cells.argmax(axis=2))
    value = np.take_along_axis(cells, pick[:, :, None], axis=2)[:, :, 0]
    cy, cx = np.nonzero(value > min_clearance)
    k = pick[cy, cx]
    return {
        (int(x * step + q % step), int(y * step + q // step))
        for y, x, q in zip(cy, cx, k, strict=True)
    }


def test_open_space_posts_look_only_at_clear_cells():
    """Posts come from the lattice cells holding a clear enough pixel only, on maps whose
    sides are no multiple of the spacing: the whole lattice's candidates (all of them
    where no two clear cells are neighbours)."""
    from extraction.stages.thin import open_space_posts

    rng = np.random.default_rng(8)
    for _ in range(20):
        h, w = (int(v) for v in rng.integers(15, 90, 2))
        step = int(rng.integers(3, 12))
        mask = rng.random((h, w)) < 0.8
        dist = (rng.random((h, w)) * 10).astype(np.float32)
        posts = {tuple(p) for p in open_space_posts(dist, mask, step, 8.5).tolist()}
        expected = _posts_by_whole_lattice(dist, mask, step, 8.5)
        assert posts <= expected and (posts or not expected)
        # clear pixels only in every other cell's rows and columns: no post is dropped
        sparse = np.where(
            ((np.arange(h) // step) % 2 == 0)[:, None] & ((np.arange(w) // step) % 2 == 0), dist, 0
        )
        posts = {tuple(p) for p in open_space_posts(sparse, mask, step, 8.5).tolist()}
        assert posts == _posts_by_whole_lattice(sparse, mask, step, 8.5)
