"""topo_gym's pictures: agents on their edges' routes (in the demo's GIF too), the fixed
idleness colour scale and its legend, the footer, vertex labels, the scale bar, and
render_mode="human" with OpenCV's window calls mocked."""

from __future__ import annotations

import math

import cv2
import gymnasium as gym
import numpy as np
import pytest
from graphs import route
from PIL import Image

import topo_gym  # noqa: F401 - registers TopoPatrol-v0
from extraction.graph import MapInfo, build_graph
from extraction.load import FREE, OCCUPIED
from topo_gym import demo, render, window
from topo_gym.env import TopoPatrolEnv
from topo_gym.maps import MapSource
from topo_gym.render import LUT, Renderer

SIZE = 60  # px, 0.1 m/px: the frame's map part is 720 px, 12 canvas px per map px
CORNER = (50, 10)


def l_corridor() -> MapSource:
    """Vertex 0 at (10, 10), vertex 1 at (50, 50), joined by an L-shaped corridor: right
    40 px to the corner (50, 10), then down 40 px (80 ticks = 8 s at 1 m/s)."""
    p = [(10, 10), (50, 50)]
    path = route(p[0], CORNER, p[1])
    g = build_graph(p, [(0, 1, path)], MapInfo(SIZE, SIZE, 0.1))
    classes = np.full((SIZE, SIZE), OCCUPIED, np.uint8)
    classes[6:15, 6:55] = FREE
    classes[6:55, 46:55] = FREE
    return MapSource("l-corridor", g, classes)


def l_env(**kwargs) -> gym.Env:
    kwargs = {"n_agents": 1, "start": [0], "horizon": 8.0, "render_mode": "rgb_array", **kwargs}
    return gym.make("TopoPatrol-v0", map=l_corridor(), **kwargs)


def agent_centre(frame: np.ndarray, tolerance: float = 40.0) -> np.ndarray:
    """Centre (x, y) of the pixels close to the agent colour: their bounding box's middle
    (the white id inside the disc does not move it)."""
    near = np.linalg.norm(frame.astype(float) - np.array(render.AGENT), axis=2) < tolerance
    ys, xs = np.nonzero(near)
    assert len(xs) > 20, "no agent marker in the frame"
    return np.array([(xs.min() + xs.max()) / 2, (ys.min() + ys.max()) / 2])


def read_gif(path) -> list[np.ndarray]:
    with Image.open(path) as im:
        out = []
        for k in range(im.n_frames):
            im.seek(k)
            out.append(np.asarray(im.convert("RGB")))
    return out


@pytest.fixture(scope="module")
def l_gif(tmp_path_factory):
    """The demo's recording of one agent walking the L (16 frames, 5 ticks apart), written
    as the demo writes its GIF and read back; with the renderer that drew it."""
    env = l_env()
    frames, metrics = demo.record(env, seed=0, frames=16)
    path = tmp_path_factory.mktemp("gif") / "l.gif"
    demo.write_gif(path, frames, fps=8)
    renderer = env.unwrapped.rendering.renderer()
    env.close()
    return frames, read_gif(path), renderer


# ---- agents on their routes ------------------------------------------------------------


def test_gif_frames_put_the_agent_on_the_l_shaped_route(l_gif):
    frames, gif, renderer = l_gif
    assert len(gif) == len(frames) == 16
    route_px = route((10, 10), CORNER, (50, 50))
    on_canvas = (route_px + 0.5) * renderer.scale  # each route pixel's centre, scaled
    chord = []
    for k, picture in enumerate(gif):
        centre = agent_centre(picture)
        # at tick 5k the agent has walked 5k pixel steps of the route
        expected = on_canvas[5 * k]
        assert np.linalg.norm(centre - expected) <= 1.5, (k, centre, expected)
        nearest = np.linalg.norm(on_canvas - centre, axis=1).min()
        assert nearest <= 1.5  # within a pixel of the route, after scaling
        straight = np.array([10, 10]) + (np.array([50, 50]) - [10, 10]) * (5 * k / 80) + 0.5
        chord.append(np.linalg.norm(centre - straight * renderer.scale))
    # mid-edge (frame 8, tick 40) the agent is at the corner, 28 px off the straight line
    assert np.linalg.norm(agent_centre(gif[8]) - (np.array(CORNER) + 0.5) * 12) <= 1.5
    assert chord[8] > 20 * 12


def reference_record(env, seed, frames, player) -> tuple[list[np.ndarray], int]:
    """The recorder written plainly: the whole last-visit table copied before every step;
    (the pictures, the steps taken)."""
    u = env.unwrapped
    sim = u.sim
    obs, info = env.reset(seed=seed)
    player.reset(env, seed)
    steps = 0
    renderer = u.rendering.renderer()
    times = np.arange(frames) * (u.horizon_ticks / frames)
    pictures, truncated = [], False
    while not truncated:
        origin, last_visit = list(sim.position), np.array(sim.last_visit)
        obs, _, _, truncated, info = env.step(player.act(obs, info))
        steps += 1
        while len(pictures) < frames and times[len(pictures)] < sim.tick:
            t = float(times[len(pictures)])
            pictures.append(
                renderer.draw(t, last_visit, origin, sim.destination, sim.departed, sim.arrival)
            )
    return pictures, steps


class SeededRandom:
    """A random legal direction per decision, reseeded by ``on_reset``; counts its calls."""

    def __init__(self):
        self.rng = np.random.default_rng(12345)
        self.resets: list[int] = []
        self.decisions = 0

    def reset(self, env, seed):
        assert env.unwrapped.sim.tick == 0  # called after env.reset
        self.resets.append(seed)
        self.rng = np.random.default_rng(seed)

    def act(self, obs, info):
        self.decisions += 1
        return int(self.rng.choice(np.flatnonzero(info["action_mask"])))


def test_record_takes_an_act_function_and_draws_what_the_state_says():
    """Three agents wandering at random on a bundled map: the recorder's frames (last
    visits mirrored at the agents' vertices) equal the plain recording's pixel for pixel,
    are exactly ``frames`` many, and the act function decides every step."""
    env = gym.make("TopoPatrol-v0", map="lab", n_agents=3, horizon=90.0, render_mode="rgb_array")
    player = SeededRandom()
    frames, metrics = demo.record(env, 7, 30, act=player.act, on_reset=player.reset)
    assert player.resets == [7] and metrics["visits"] > 0
    expected, steps = reference_record(env, 7, 30, SeededRandom())
    env.close()
    assert player.decisions == steps > 30
    assert len(frames) == len(expected) == 30
    for k, (got, want) in enumerate(zip(frames, expected, strict=True)):
        assert np.array_equal(got, want), f"frame {k} differs"
    # frames change: the agents move and the idleness grows
    assert not np.array_equal(frames[0], frames[-1])


def test_record_rejects_no_frames():
    env = l_env()
    with pytest.raises(ValueError, match="frames must be an integer >= 1, got 0"):
        demo.record(env, 0, 0)
    env.close()


def test_record_gif_scales_the_frames_down_to_a_long_side(tmp_path):
    env = l_env()
    metrics = demo.record_gif(tmp_path / "l.gif", env, 0, 4, fps=4, side=100)
    assert metrics == demo.record(env, 0, 4)[1]
    env.close()
    gif = read_gif(tmp_path / "l.gif")
    assert len(gif) == 4 and max(gif[0].shape[:2]) == 100


def test_env_render_puts_an_agent_in_transit_on_its_route():
    env = l_env(horizon=20.0)
    env.reset(seed=0)
    env.step(env.unwrapped.action_masks().argmax())  # 0 -> 1: arrives at tick 80
    sim = env.unwrapped.sim
    assert sim.tick == 80 and not sim.moving[0]
    renderer = env.unwrapped.rendering.renderer()
    # the same frame the env would draw 30 ticks after the departure
    points = renderer.agent_points(30, [0], [1], [0], [80])
    np.testing.assert_allclose(points[0], (40, 10))  # 30 px right of vertex 0
    points = renderer.agent_points(60, [0], [1], [0], [80])
    np.testing.assert_allclose(points[0], (50, 30))  # 40 right, then 20 down
    # and from the far end, the reversed route
    np.testing.assert_allclose(renderer.agent_points(60, [1], [0], [0], [80])[0], (30, 10))
    frame = env.render()
    centre = agent_centre(frame)
    np.testing.assert_allclose(centre, (np.array([50, 50]) + 0.5) * 12, atol=1.5)


def test_a_graph_without_routes_travels_the_straight_line():
    source = l_corridor()
    for e in source.graph.edges:
        e.path = None  # as read from a .graph file
    env = TopoPatrolEnv(map=source, n_agents=1, start=[0], render_mode="rgb_array")
    renderer = env.rendering.renderer()
    np.testing.assert_allclose(renderer.agent_points(40, [0], [1], [0], [80])[0], (30, 30))


def test_parallel_edges_of_different_weights_each_keep_their_route():
    p = [(10, 10), (30, 10)]
    short, detour = route(p[0], p[1]), route(p[0], (10, 30), (30, 30), p[1])
    g = build_graph(p, [(0, 1, short), (0, 1, detour)], MapInfo(SIZE, SIZE, 0.1))
    env = TopoPatrolEnv(map=g, n_agents=1, start=[0], render_mode="rgb_array")
    r = env.rendering.renderer()
    np.testing.assert_allclose(r.agent_points(10, [0], [1], [0], [20])[0], (20, 10))
    np.testing.assert_allclose(r.agent_points(30, [0], [1], [0], [60])[0], (20, 30))


# ---- colour scale, legend, footer, labels, scale bar -------------------------------------


def test_colour_scale_is_fixed_across_frames_and_has_a_legend(l_gif):
    frames, gif, renderer = l_gif
    # top of the scale: min(horizon, 2 x total travel time) = min(80, 160) ticks
    assert renderer.idleness_top == 80
    assert renderer.legend_top_text == "8+ s"
    x0, y0, x1, y1 = renderer.legend_box
    bar = LUT[np.linspace(0, 255, x1 - x0).astype(int)]
    vertex1 = tuple(renderer.points[1])
    seen = []
    for k, (frame, picture) in enumerate(zip(frames, gif, strict=True)):
        # the legend is in every frame, exactly in the drawn frames, nearly in the GIF's
        np.testing.assert_array_equal(
            frame[y0:y1, x0:x1], np.broadcast_to(bar, (y1 - y0, *bar.shape))
        )
        assert np.abs(picture[y0:y1, x0:x1].astype(int) - bar.astype(int)).max() <= 12
        # vertex 1 is unvisited until tick 80: idleness 5k ticks, coloured on the fixed scale
        colour = frame[vertex1[1], vertex1[0]]
        np.testing.assert_array_equal(colour, LUT[round(5 * k / 80 * 255)])
        seen.append(tuple(colour))
    # re-normalising per frame would paint the most idle vertex in the top colour each time
    assert len(set(seen)) > 10 and seen[4] != tuple(LUT[255])


def test_idleness_above_the_top_is_clipped_to_the_top_colour():
    r = Renderer(l_corridor_layout(), None, 0.1, idleness_top=50)
    np.testing.assert_array_equal(r.marker_colours(np.array([0, 50, 5000])), LUT[[0, 255, 255]])


def l_corridor_layout():
    from topo_gym.layout import Layout

    return Layout(l_corridor().graph, "l")


def test_caption_lives_in_a_footer_below_the_map():
    env = l_env()
    env.reset(seed=0)
    r = env.unwrapped.rendering.renderer()
    mw, mh = r.map_size
    assert (mw, mh) == (720, 720)
    frame = env.render()
    assert frame.shape == (720 + render.FOOTER_PX, 720, 3)
    idleness, agents = np.zeros(2), np.array([[100, 100]])
    a, b = r.frame(idleness, agents, "t = 0.0 s"), r.frame(idleness, agents, "")
    assert not np.array_equal(a[mh:], b[mh:])  # the caption is drawn...
    np.testing.assert_array_equal(a[:mh], b[:mh])  # ...and never over the map


def test_a_narrow_map_gets_a_footer_wide_enough():
    p = [(5, 5), (5, 95)]
    g = build_graph(p, [(0, 1, route(p[0], p[1]))], MapInfo(10, 100, 0.05))
    r = TopoPatrolEnv(map=g, render_mode="rgb_array").rendering.renderer()
    assert r.map_size[0] < render.MIN_WIDTH_PX == r.base.shape[1]


def test_scale_bar_is_a_round_length_in_metres():
    r = TopoPatrolEnv(map=l_corridor(), render_mode="rgb_array").rendering.renderer()
    # 0.1 m/px over 12 canvas px: 1/120 m per canvas px; at most a quarter of 720 px = 1.5 m
    assert r.metres_per_px == pytest.approx(0.1 / 12)
    assert r.scale_bar_m == 1.0 and r.scale_bar_px == 120
    row = r.base[r.map_size[1] + 34]
    black = np.flatnonzero(row[500:].max(axis=1) < 40) + 500  # the bar, right of the legend
    assert abs(black.max() - (720 - 10)) <= 1 and abs((black.max() - black.min()) - 120) <= 2
    office = TopoPatrolEnv(render_mode="rgb_array").rendering.renderer()
    exp = math.floor(math.log10(office.scale_bar_m))
    assert office.scale_bar_m / 10**exp in (1.0, 2.0, 5.0)
    assert office.scale_bar_px <= office.base.shape[1] / 4
    assert office.scale_bar_px == round(office.scale_bar_m / office.metres_per_px)


def boxes_overlap(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def test_vertex_labels_never_collide_nor_sit_under_markers():
    # a dense 20 x 20 grid, 2 px apart (about 25 canvas px): inner labels cannot fit
    k = 20
    p = [(6 + 2 * i, 6 + 2 * j) for j in range(k) for i in range(k)]
    edges = [(v, v + 1, route(p[v], p[v + 1])) for v in range(len(p) - 1) if (v + 1) % k]
    edges += [(v, v + k, route(p[v], p[v + k])) for v in range(len(p) - k)]
    g = build_graph(p, edges, MapInfo(SIZE, SIZE, 0.1))
    env = TopoPatrolEnv(map=g, render_mode="rgb_array")
    r = env.rendering.renderer()
    boxes = r.label_boxes
    assert 0 < len(boxes) < len(p), "labels only where they fit"
    items = list(boxes.values())
    for i, a in enumerate(items):
        for b in items[i + 1 :]:
            assert not boxes_overlap(a, b)
        for x, y in r.points.tolist():  # no marker (nor its outline) under a label
            ring = r.radius + 1
            assert not boxes_overlap(a, (x - ring, y - ring, x + ring + 1, y + ring + 1))
    # markers filled in a frame leave every label's pixels as drawn
    env.reset(seed=0)
    idle = np.full(len(p), 40)
    frame = r.frame(idle, np.empty((0, 2), np.int32), "")
    for x0, y0, x1, y1 in items:
        np.testing.assert_array_equal(frame[y0:y1, x0:x1], r.base[y0:y1, x0:x1])
    # a sparse graph labels every vertex
    assert set(
        TopoPatrolEnv(map=l_corridor(), render_mode="rgb_array").rendering.renderer().label_boxes
    ) == {
        0,
        1,
    }


# ---- render_mode="human" ----------------------------------------------------------------


class FakeWindows:
    """Records OpenCV's window calls instead of opening windows."""

    def __init__(self, monkeypatch, fail: bool = False):
        self.calls: list[tuple] = []
        self.fail = fail

        def named(title, flags):
            if self.fail:
                raise cv2.error("The function is not implemented. Rebuild the library")
            self.calls.append(("namedWindow", title))

        monkeypatch.setattr(window.cv2, "namedWindow", named)
        monkeypatch.setattr(
            window.cv2, "imshow", lambda title, img: self.calls.append(("imshow", title, img))
        )
        monkeypatch.setattr(window.cv2, "waitKey", lambda ms: self.calls.append(("waitKey", ms)))
        monkeypatch.setattr(
            window.cv2, "destroyWindow", lambda title: self.calls.append(("destroyWindow", title))
        )

    def names(self) -> list[str]:
        return [c[0] for c in self.calls]


def test_human_mode_shows_every_reset_and_step(monkeypatch):
    monkeypatch.setenv("DISPLAY", ":0")
    fake = FakeWindows(monkeypatch)
    env = gym.make("TopoPatrol-v0", map=l_corridor(), n_agents=1, start=[0], render_mode="human")
    assert "human" in env.metadata["render_modes"]
    env.reset(seed=0)
    assert fake.names() == ["namedWindow", "imshow", "waitKey"]
    assert fake.calls[2] == ("waitKey", round(1000 / env.metadata["render_fps"]))
    rgb = l_env(horizon=1800.0)
    rgb.reset(seed=0)
    np.testing.assert_array_equal(fake.calls[1][2], rgb.render()[:, :, ::-1])  # BGR
    env.step(0)
    rgb.step(0)
    assert fake.names()[3:] == ["imshow", "waitKey"]  # one window, a frame per step
    np.testing.assert_array_equal(fake.calls[3][2], rgb.render()[:, :, ::-1])
    assert env.render() is None  # human mode returns nothing (Gymnasium's convention)
    env.close()
    assert fake.names()[-1] == "destroyWindow"
    env.close()  # twice is fine
    assert fake.names().count("destroyWindow") == 1


def test_human_mode_without_a_display_warns_once(monkeypatch):
    fake = FakeWindows(monkeypatch)
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(window.sys, "platform", "linux")
    env = TopoPatrolEnv(map=l_corridor(), render_mode="human")
    with pytest.warns(UserWarning, match="DISPLAY.*rgb_array") as caught:
        env.reset(seed=0)
        env.step(0)
        env.render()
    assert len(caught) == 1
    assert fake.calls == []
    env.close()


def test_human_mode_with_a_headless_opencv_warns(monkeypatch):
    fake = FakeWindows(monkeypatch, fail=True)
    monkeypatch.setenv("DISPLAY", ":0")
    env = TopoPatrolEnv(map=l_corridor(), render_mode="human")
    with pytest.warns(UserWarning, match="opencv-python-headless") as caught:
        env.reset(seed=0)
        env.step(0)
    assert len(caught) == 1 and fake.calls == []


def test_window_errors_name_the_cause(monkeypatch):
    FakeWindows(monkeypatch, fail=True)
    monkeypatch.setenv("DISPLAY", ":0")
    with pytest.raises(window.DisplayUnavailableError, match="GUI support"):
        window.Window("w", 8)


def test_display_available():
    assert not window.display_available({}, "linux")
    assert window.display_available({"WAYLAND_DISPLAY": "wayland-0"}, "linux")
    assert window.display_available({}, "darwin")


# ---- the demo's command line ------------------------------------------------------------


def test_demo_rejects_no_frames(tmp_path, capsys):
    assert demo.main(["--frames", "0", "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--frames" in err[0]
    assert not list(tmp_path.iterdir())
