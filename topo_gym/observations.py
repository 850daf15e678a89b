"""The optional observation fields: what ``observation=`` adds to the local ones.

Each mode but ``"local"`` is a class with ``fields`` (the names it adds, which tell a
saved model's mode from its observation space), built once per env from its layout and
the idleness clip, with ``spaces`` (its fields' boxes, added to the local ``Dict``) and
``read(sim, agent, v, k)``: the fields for the deciding ``agent`` at vertex ``v`` of the
simulator ``sim``, ``k`` converting ticks to observation units (1 / ``idleness_scale``).

- ``"global"``: :class:`GlobalIdleness`, every vertex's idleness (its size is the map's);
- ``"teammates"``: :class:`~topo_gym.teammates.TeammateTimes`;
- ``"regions"``: :class:`~topo_gym.regions.Regions`;
- ``"voronoi"``: :class:`~topo_gym.voronoi.Voronoi`, the regions' fields and more.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from .layout import Layout
from .regions import Regions
from .teammates import TeammateTimes
from .voronoi import Voronoi

__all__ = ["EXTRAS", "GlobalIdleness", "mode_of"]


class GlobalIdleness:
    """``idleness`` (V,): every vertex's shared idleness, clipped at ``bound``."""

    fields = ("idleness",)

    def __init__(self, layout: Layout, bound: float):
        self.bound = bound
        self.spaces = {"idleness": spaces.Box(0.0, bound, (layout.n_vertices,), np.float32)}

    def read(self, sim, agent: int, v: int, k: float) -> dict[str, np.ndarray]:
        return {"idleness": np.minimum(sim.idleness_all() * k, self.bound).astype(np.float32)}


#: observation mode -> the class of its extra fields (None: the local fields only)
EXTRAS = {
    "local": None,
    "global": GlobalIdleness,
    "teammates": TeammateTimes,
    "regions": Regions,
    "voronoi": Voronoi,
}


def mode_of(names) -> str:
    """The observation mode with the most fields among ``names`` (an observation space's
    keys: a mode may add to another's fields), ``"local"`` when no mode's are."""
    names = set(names)
    held = [(len(c.fields), m) for m, c in EXTRAS.items() if c and names.issuperset(c.fields)]
    return max(held)[1] if held else "local"
