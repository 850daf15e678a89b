"""Pictures of a patrol: the map, the graph, idleness per vertex, agents with ids."""

from __future__ import annotations

import cv2
import numpy as np

from extraction.load import FREE, OCCUPIED

from .layout import Layout

EDGE = (170, 170, 170)
AGENT = (30, 60, 220)  # RGB


class Renderer:
    """Draws frames for one layout; the static background is drawn once."""

    def __init__(self, layout: Layout, classes: np.ndarray | None, long_side: int = 720):
        g = layout.graph
        h, w = g.map.height, g.map.width
        pos = layout.positions
        outside = (pos[:, 0] < 0) | (pos[:, 1] < 0) | (pos[:, 0] >= w) | (pos[:, 1] >= h)
        bare = classes is None or classes.shape != (h, w) or outside.any()
        if bare:  # a canvas around the vertices
            lo, hi = pos.min(axis=0) - 10, pos.max(axis=0) + 10
            self.offset = lo
            w, h = int(hi[0] - lo[0]) + 1, int(hi[1] - lo[1]) + 1
        else:
            self.offset = np.zeros(2)
        self.scale = long_side / max(h, w)
        size = (max(1, int(round(w * self.scale))), max(1, int(round(h * self.scale))))
        if bare:  # blank: drawn at the output size (the vertices may span a huge area)
            img = np.full((size[1], size[0]), 255, np.uint8)
        else:
            base = np.full((h, w), 255, np.uint8)
            base[classes == OCCUPIED] = 60
            base[(classes != OCCUPIED) & (classes != FREE)] = 205
            img = cv2.resize(base, size, interpolation=cv2.INTER_AREA)
        self.base = cv2.cvtColor(img, cv2.COLOR_GRAY2RGB)
        self.points = self._to_canvas(pos)
        for e in g.edges:
            if e.path is not None and len(e.path) > 1:
                pts = self._to_canvas(e.path.astype(float)).reshape(-1, 1, 2)
                cv2.polylines(self.base, [pts], False, EDGE, 2, cv2.LINE_AA)
            else:
                cv2.line(
                    self.base,
                    tuple(self.points[e.u]),
                    tuple(self.points[e.v]),
                    EDGE,
                    2,
                    cv2.LINE_AA,
                )
        self.radius = max(3, int(round(min(size) / 90)))

    def _to_canvas(self, pos: np.ndarray) -> np.ndarray:
        return ((pos - self.offset + 0.5) * self.scale).astype(np.int32)

    def frame(self, idleness: np.ndarray, agents: list[tuple[float, float, int]], text: str):
        img = self.base.copy()
        top = max(float(idleness.max()), 1e-9)
        for (x, y), idl in zip(self.points, idleness, strict=True):
            f = float(idl) / top
            colour = (int(255 * f), int(200 * (1 - f)), 40)
            cv2.circle(img, (int(x), int(y)), self.radius, colour, -1, cv2.LINE_AA)
        for col, row, agent in agents:
            c = self._to_canvas(np.array([[col, row]]))[0]
            cv2.circle(img, (int(c[0]), int(c[1])), self.radius + 3, AGENT, -1, cv2.LINE_AA)
            cv2.putText(
                img,
                str(agent),
                (int(c[0]) - 4, int(c[1]) + 4),
                cv2.FONT_HERSHEY_SIMPLEX,
                0.4,
                (255, 255, 255),
                1,
                cv2.LINE_AA,
            )
        cv2.putText(img, text, (8, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
        return img


def agent_positions(env) -> list[tuple[float, float, int]]:
    """(col, row, agent id) of every agent, interpolated along the edge it travels."""
    sim, pos = env.sim, env.layout.positions
    out = []
    for a in range(env.n_agents):
        u, v = sim.position[a], sim.destination[a]
        if sim.moving[a] and sim.arrival[a] > sim.departed[a]:
            f = (sim.tick - sim.departed[a]) / (sim.arrival[a] - sim.departed[a])
            p = pos[u] * (1 - f) + pos[v] * f
        else:
            p = pos[v]
        out.append((float(p[0]), float(p[1]), a))
    return out


def render_rgb(env, renderer: Renderer) -> np.ndarray:
    sim = env.sim
    text = f"t = {sim.tick * env.seconds_per_tick:.1f} s  IWI = {sim.instantaneous_worst() * env.seconds_per_tick:.1f} s"
    return renderer.frame(sim.idleness_all().astype(float), agent_positions(env), text)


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
