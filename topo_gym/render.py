"""Pictures of a patrol: the map, the edges' routes, idleness per vertex on a fixed colour
scale with its legend, vertex ids, agents on their routes, a scale bar in metres.

The env's render modes (:class:`EnvRendering`): ``"rgb_array"`` returns the frame,
``"ansi"`` a text summary, ``"human"`` shows the frame in an OpenCV window
(:mod:`topo_gym.window`) on every reset and step, waiting ``1 / metadata["render_fps"]``
seconds; without a display (or with OpenCV's headless build, the project's default) it
warns once and draws nothing.

A frame is the map (``long_side`` px on its longer side) above a footer that holds the
caption, the colour legend and the scale bar, so nothing is drawn over the map. The
colour scale runs from 0 to :func:`colour_top_ticks`, fixed for the env. The static
parts (map, routes, marker outlines, vertex ids, legend, scale bar) are drawn once per
:class:`Renderer`; a frame fills the vertex markers from precomputed pixel indices (no
per-vertex Python work) and draws the agents.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import gymnasium as gym
import numpy as np

from extraction.load import FREE, OCCUPIED

from .layout import Layout
from .window import DisplayUnavailableError, Window

EDGE = (170, 170, 170)  # RGB
AGENT = (30, 60, 220)
OUTLINE = (70, 70, 70)
TEXT = (0, 0, 0)
HALO = (255, 255, 255)
FOOTER_BG = (236, 236, 236)
#: the colour scale's top: ``COLOUR_TOP_TRAVEL_TIMES`` x the graph's total travel time
#: (the sum of every edge's), or the horizon if that is shorter; idleness above it is
#: drawn in the top colour and the legend's top label reads "N+ s"
COLOUR_TOP_TRAVEL_TIMES = 2.0
FOOTER_PX = 48
MIN_WIDTH_PX = 480
FONT = cv2.FONT_HERSHEY_SIMPLEX
LABEL_SCALE = 0.35
NICE_LENGTHS = (1.0, 2.0, 5.0)


def colour_top_ticks(layout: Layout, horizon_ticks: float) -> float:
    """The idleness (ticks) at the top of the colour scale: min(horizon,
    ``COLOUR_TOP_TRAVEL_TIMES`` x total travel time); fixed for an env, so every frame
    of every episode uses the same scale."""
    return float(max(1.0, min(horizon_ticks, COLOUR_TOP_TRAVEL_TIMES * layout.total_weight)))


def idleness_lut() -> np.ndarray:
    """(256, 3) uint8 RGB: green (idleness 0) through yellow to red (the scale's top)."""
    stops = np.array([[40, 170, 60], [240, 200, 40], [215, 30, 40]], dtype=float)
    x = np.linspace(0.0, 2.0, 256)
    lo = np.minimum(x.astype(int), 1)
    f = (x - lo)[:, None]
    return np.rint(stops[lo] * (1 - f) + stops[lo + 1] * f).astype(np.uint8)


LUT = idleness_lut()


def frame_palette() -> np.ndarray:
    """(256, 3) uint8: the colours a frame is made of (greys, the idleness scale, the
    agent's and its blends with the background), for GIFs on one fixed palette."""
    greys = np.repeat(np.linspace(0, 255, 52).round()[:, None], 3, axis=1)
    scale = LUT[::2].astype(float)
    f = np.linspace(0.0, 1.0, 9)[1:, None]
    agent = np.array(AGENT, dtype=float)
    blends = [agent * f + np.array(bg, dtype=float) * (1 - f) for bg in (HALO, EDGE, (60,) * 3)]
    colours = np.vstack([greys, scale, *blends])[:256]
    out = np.zeros((256, 3), np.uint8)
    out[: len(colours)] = np.rint(colours).astype(np.uint8)
    return out


class Renderer:
    """Draws frames of one layout; everything but the markers, agents and caption once.

    ``idleness_top``: idleness (ticks) at the top of the colour scale (see
    :func:`colour_top_ticks`); ``seconds_per_tick`` labels the legend. Agents in transit
    are drawn along their edge's pixel route (``Edge.path``); an edge without a route (a
    graph read from a ``.graph`` file) is drawn, and travelled, as the straight line
    between its vertices.
    """

    def __init__(
        self,
        layout: Layout,
        classes: np.ndarray | None,
        seconds_per_tick: float,
        idleness_top: float,
        long_side: int = 720,
    ):
        g = layout.graph
        h, w = g.map.height, g.map.width
        pos = layout.positions
        self.n_vertices = layout.n_vertices
        self._positions = pos
        outside = (pos[:, 0] < 0) | (pos[:, 1] < 0) | (pos[:, 0] >= w) | (pos[:, 1] >= h)
        bare = classes is None or classes.shape != (h, w) or outside.any()
        if bare:  # a canvas around the vertices
            lo, hi = pos.min(axis=0) - 10, pos.max(axis=0) + 10
            self.offset = lo
            w, h = int(hi[0] - lo[0]) + 1, int(hi[1] - lo[1]) + 1
        else:
            self.offset = np.zeros(2)
        self.scale = long_side / max(h, w)
        mw, mh = max(1, int(round(w * self.scale))), max(1, int(round(h * self.scale)))
        self.map_size = (mw, mh)
        if bare:  # blank: drawn at the output size (the vertices may span a huge area)
            img = np.full((mh, mw), 255, np.uint8)
        else:
            base = np.full((h, w), 255, np.uint8)
            base[classes == OCCUPIED] = 60
            base[(classes != OCCUPIED) & (classes != FREE)] = 205
            img = cv2.resize(base, (mw, mh), interpolation=cv2.INTER_AREA)
        cw = max(mw, MIN_WIDTH_PX)
        self.base = np.empty((mh + FOOTER_PX, cw, 3), np.uint8)
        self.base[:] = FOOTER_BG
        self.base[:mh, :mw] = img[:, :, None]
        self.idleness_top = float(idleness_top)
        self.seconds_per_tick = float(seconds_per_tick)
        self.metres_per_px = layout.resolution / self.scale
        self.points = np.rint(self._to_canvas(pos)).astype(np.int32)
        self.radius = max(3, int(round(min(mw, mh, long_side) / 90)))
        self._build_routes(layout)
        self._draw_edges()
        self._build_markers()
        self._place_labels()
        self._draw_legend()
        self._draw_scale_bar()

    def _to_canvas(self, pos: np.ndarray) -> np.ndarray:
        """Map pixel (col, row), floats, to canvas coordinates (floats): the centre of a map
        pixel lands at the centre of its scaled square."""
        return (np.asarray(pos, dtype=float) - self.offset + 0.5) * self.scale

    # ---- static parts ------------------------------------------------------------------
    def _build_routes(self, layout: Layout) -> None:
        """``(u, v) -> [(weight_px, points (K, 2) map px from u, cumulative steps (K,))]``."""
        pos = layout.positions
        self._routes: dict[tuple[int, int], list[tuple[int, np.ndarray, np.ndarray]]] = {}
        self._edge_paths: list[np.ndarray] = []
        for e in layout.graph.edges:
            path = None if e.path is None else np.asarray(e.path, dtype=float).reshape(-1, 2)
            if path is not None and len(path) > 1:
                steps = np.abs(np.diff(path, axis=0)).max(axis=1)
                cum = np.concatenate([[0.0], np.cumsum(steps)])
            if path is None or len(path) < 2 or cum[-1] <= 0:
                path = np.stack([pos[e.u], pos[e.v]])
                cum = np.array([0.0, 1.0])
            self._edge_paths.append(path)
            total = cum[-1]  # the route's pixel steps (its weight, for extracted graphs)
            self._routes.setdefault((e.u, e.v), []).append((e.weight_px, path, cum))
            self._routes.setdefault((e.v, e.u), []).append(
                (e.weight_px, path[::-1].copy(), total - cum[::-1])
            )

    def route(self, u: int, v: int, weight: int) -> tuple[np.ndarray, np.ndarray]:
        """(points from ``u`` in map px, cumulative pixel steps) of the edge u -> v that takes
        ``weight`` ticks; among parallel edges of the same weight, the first listed."""
        options = self._routes[(u, v)]
        for w, path, cum in options:
            if w == weight:
                return path, cum
        return options[0][1], options[0][2]

    def _draw_edges(self) -> None:
        for path in self._edge_paths:
            pts = np.rint(self._to_canvas(path)).astype(np.int32).reshape(-1, 1, 2)
            cv2.polylines(self.base, [pts], False, EDGE, 2, cv2.LINE_AA)

    def _build_markers(self) -> None:
        """Pixel indices of every vertex marker (a disc), and its outline in the base."""
        r = self.radius
        dy, dx = np.mgrid[-r : r + 1, -r : r + 1]
        disc = dx * dx + dy * dy <= r * r
        dx, dy = dx[disc], dy[disc]
        xs = (self.points[:, 0:1] + dx[None, :]).ravel()
        ys = (self.points[:, 1:2] + dy[None, :]).ravel()
        owner = np.repeat(np.arange(self.n_vertices), len(dx))
        mw, mh = self.map_size
        inside = (xs >= 0) & (ys >= 0) & (xs < mw) & (ys < mh)
        self._marker_x, self._marker_y, self._marker_owner = xs[inside], ys[inside], owner[inside]
        for x, y in self.points.tolist():
            cv2.circle(self.base, (x, y), r + 1, OUTLINE, 1, cv2.LINE_AA)

    def _place_labels(self) -> None:
        """Vertex ids beside their markers, where one fits: not over any marker, another
        label or the footer; a vertex whose label fits nowhere goes unlabelled."""
        mw, mh = self.map_size
        taken = np.zeros((mh, mw), dtype=bool)
        pad = self.radius + 2
        for x, y in self.points.tolist():
            taken[max(0, y - pad) : max(0, y + pad + 1), max(0, x - pad) : max(0, x + pad + 1)] = (
                True
            )
        self.label_boxes: dict[int, tuple[int, int, int, int]] = {}  # v: x0, y0, x1, y1
        gap = self.radius + 3
        for v, (x, y) in enumerate(self.points.tolist()):
            text = str(v)
            (tw, th), base = cv2.getTextSize(text, FONT, LABEL_SCALE, 1)
            bw, bh = tw + 2, th + base + 2  # with the halo
            for x0, y0 in (
                (x + gap, y - gap - bh + 2),  # up right
                (x + gap, y - bh // 2),  # right
                (x + gap, y + gap - 2),  # down right
                (x - gap - bw, y - gap - bh + 2),  # up left
                (x - gap - bw, y - bh // 2),  # left
                (x - gap - bw, y + gap - 2),  # down left
                (x - bw // 2, y - gap - bh),  # above
                (x - bw // 2, y + gap),  # below
            ):
                if x0 < 0 or y0 < 0 or x0 + bw > mw or y0 + bh > mh:
                    continue
                if taken[y0 : y0 + bh, x0 : x0 + bw].any():
                    continue
                taken[max(0, y0 - 1) : y0 + bh + 1, max(0, x0 - 1) : x0 + bw + 1] = True
                org = (x0 + 1, y0 + 1 + th)
                cv2.putText(self.base, text, org, FONT, LABEL_SCALE, HALO, 3, cv2.LINE_AA)
                cv2.putText(self.base, text, org, FONT, LABEL_SCALE, TEXT, 1, cv2.LINE_AA)
                self.label_boxes[v] = (x0, y0, x0 + bw, y0 + bh)
                break

    def _draw_legend(self) -> None:
        """The colour scale in the footer's second row: "idleness 0 s [bar] top s"."""
        mh = self.map_size[1]
        y = mh + 38
        x = 8
        cv2.putText(self.base, "idleness 0 s", (x, y), FONT, 0.4, TEXT, 1, cv2.LINE_AA)
        (tw, _), _ = cv2.getTextSize("idleness 0 s", FONT, 0.4, 1)
        x0, x1 = x + tw + 6, x + tw + 6 + 128
        self.legend_box = (x0, y - 10, x1, y)  # x0, y0, x1, y1 (exclusive)
        bar = LUT[np.linspace(0, 255, x1 - x0).astype(int)]
        self.base[y - 10 : y, x0:x1] = bar[None, :, :]
        cv2.rectangle(self.base, (x0 - 1, y - 11), (x1, y), OUTLINE, 1)
        top_s = self.idleness_top * self.seconds_per_tick
        self.legend_top_text = f"{top_s:.0f}+ s"
        cv2.putText(self.base, self.legend_top_text, (x1 + 6, y), FONT, 0.4, TEXT, 1, cv2.LINE_AA)

    def _draw_scale_bar(self) -> None:
        """A bar of a round length in metres at the footer's bottom right."""
        cw = self.base.shape[1]
        mh = self.map_size[1]
        most = cw / 4 * self.metres_per_px
        exp = math.floor(math.log10(most))
        length = max(k * 10.0**exp for k in NICE_LENGTHS if k * 10.0**exp <= most)
        px = int(round(length / self.metres_per_px))
        x1 = cw - 10
        x0 = x1 - px
        y = mh + 34
        cv2.line(self.base, (x0, y), (x1, y), TEXT, 2)
        for xe in (x0, x1):
            cv2.line(self.base, (xe, y - 4), (xe, y + 4), TEXT, 1)
        self.scale_bar_m = length
        self.scale_bar_px = px
        text = f"{length / 1000:g} km" if length >= 1000 else f"{length:g} m"
        (tw, _), _ = cv2.getTextSize(text, FONT, 0.4, 1)
        cv2.putText(self.base, text, ((x0 + x1 - tw) // 2, y - 7), FONT, 0.4, TEXT, 1, cv2.LINE_AA)

    # ---- frames ------------------------------------------------------------------------
    def marker_colours(self, idleness: np.ndarray) -> np.ndarray:
        """(N, 3) RGB of each vertex's idleness (ticks) on the fixed scale, clipped at the top."""
        idx = np.clip(np.asarray(idleness, dtype=float) / self.idleness_top, 0.0, 1.0) * 255
        return LUT[np.rint(idx).astype(np.intp)]

    def agent_points(
        self,
        tick: float,
        origin: Sequence[int],
        destination: Sequence[int],
        departed: Sequence[float],
        arrival: Sequence[float],
    ) -> np.ndarray:
        """(A, 2) map-pixel (col, row) of every agent at ``tick``: agent ``a`` leaves vertex
        ``origin[a]`` at ``departed[a]`` for ``destination[a]``, reached at ``arrival[a]``
        (the simulator's ``position``, ``destination``, ``departed``, ``arrival``). In
        transit it is at the point of the edge's route reached after the fraction of the
        edge's ticks elapsed; before departing at its origin, from arrival on at its
        destination."""
        pos = self._positions
        out = np.empty((len(origin), 2))
        for a, (u, v, d, r) in enumerate(zip(origin, destination, departed, arrival, strict=True)):
            if d <= tick < r and u != v:
                path, cum = self.route(u, v, r - d)
                s = (tick - d) / (r - d) * cum[-1]
                out[a] = np.interp(s, cum, path[:, 0]), np.interp(s, cum, path[:, 1])
            else:
                out[a] = pos[v] if tick >= r else pos[u]
        return out

    def draw(
        self,
        tick: float,
        last_visit: Sequence[int] | np.ndarray,
        origin: Sequence[int],
        destination: Sequence[int],
        departed: Sequence[float],
        arrival: Sequence[float],
    ) -> np.ndarray:
        """The frame (H, W, 3) uint8 RGB of the patrol at ``tick`` (at or after every last
        visit, before any arrival still due): the agents as :meth:`agent_points` says,
        vertex ``v`` idle for ``tick - last_visit[v]`` ticks."""
        idleness = tick - np.asarray(last_visit, dtype=float)
        agents = self._to_canvas(self.agent_points(tick, origin, destination, departed, arrival))
        spt = self.seconds_per_tick
        text = f"t = {tick * spt:.1f} s   IWI = {float(idleness.max()) * spt:.1f} s"
        return self.frame(idleness, np.rint(agents).astype(np.int32), text)

    def frame(self, idleness: np.ndarray, agents: np.ndarray, text: str) -> np.ndarray:
        """The picture: markers coloured by ``idleness`` (ticks), agents at canvas points
        ``agents`` (A, 2) labelled by index, ``text`` in the footer."""
        img = self.base.copy()
        img[self._marker_y, self._marker_x] = self.marker_colours(idleness)[self._marker_owner]
        ra = self.radius + 3
        for agent, (x, y) in enumerate(np.asarray(agents).tolist()):
            cv2.circle(img, (x, y), ra, AGENT, -1, cv2.LINE_AA)
            label = str(agent)
            (tw, th), _ = cv2.getTextSize(label, FONT, 0.4, 1)
            org = (x - tw // 2, y + th // 2)
            cv2.putText(img, label, org, FONT, 0.4, HALO, 1, cv2.LINE_AA)
        mh = self.map_size[1]
        cv2.putText(img, text, (8, mh + 17), FONT, 0.5, TEXT, 1, cv2.LINE_AA)
        return img


def render_rgb(env, renderer: Renderer) -> np.ndarray:
    """The env's current frame (H, W, 3) uint8 RGB."""
    sim = env.sim
    return renderer.draw(
        sim.tick, sim.last_visit, sim.position, sim.destination, sim.departed, sim.arrival
    )


def render_ansi(env) -> str:
    sim, spt = env.sim, env.seconds_per_tick
    lines = [
        f"t={sim.tick * spt:.2f}s IGI={sim.instantaneous_sum() * spt / sim.n:.2f}s "
        f"IWI={sim.instantaneous_worst() * spt:.2f}s"
    ]
    for a in range(env.n_agents):
        if sim.moving[a]:
            lines.append(
                f"agent {a}: {sim.position[a]} -> {sim.destination[a]} "
                f"(arrives {sim.arrival[a] * spt:.2f}s)"
            )
        else:
            lines.append(f"agent {a}: at {sim.position[a]}")
    return "\n".join(lines) + "\n"


class EnvRendering:
    """``env.render()`` and ``env.close()`` for each render mode (``env.rendering``):
    ansi text, ``rgb_array`` frames, ``human`` frames in a :class:`Window` (without a
    display: one warning, then nothing is drawn). ``renderer()`` is the env's one
    :class:`Renderer`, built on first use, so every frame shares one colour scale."""

    def __init__(self, env):
        self.env = env
        self._renderer: Renderer | None = None
        self._window: Window | None | bool = None  # False: unavailable, warned

    def renderer(self) -> Renderer:
        if self._renderer is None:
            env = self.env
            top = colour_top_ticks(env.layout, env.horizon_ticks)
            self._renderer = Renderer(env.layout, env._classes, env.seconds_per_tick, top)
        return self._renderer

    def render(self) -> np.ndarray | str | None:
        env = self.env
        if env.render_mode == "ansi":
            return render_ansi(env)
        if env.render_mode != "human":
            return render_rgb(env, self.renderer())
        if self._window is None:
            try:
                self._window = Window(f"TopoPatrol-v0: {env.map_name}", env.metadata["render_fps"])
            except DisplayUnavailableError as exc:
                gym.logger.warn(f"{exc}; no frames will be shown")
                self._window = False
        if self._window:
            self._window.show(render_rgb(env, self.renderer()))
        return None

    def close(self) -> None:
        if self._window:
            self._window.close()
            self._window = None
        self._renderer = None
