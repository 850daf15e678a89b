"""The graph as a ``networkx.MultiGraph`` (``TopoGraph.to_networkx()``)."""

from __future__ import annotations


def to_networkx(graph):
    """A ``networkx.MultiGraph`` of a TopoGraph: nodes carry ``pos`` (col, row) and ``xy``
    (metres), edges ``weight`` (px steps), ``length`` (px) and the two directions."""
    try:
        import networkx as nx
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ImportError(
            "to_networkx() needs networkx: pip install 'topopatrol[dev]' or pip install networkx"
        ) from exc
    g = nx.MultiGraph()
    xy = graph.positions_m()
    for v in graph.vertices:
        g.add_node(v.id, pos=(v.col, v.row), xy=(float(xy[v.id, 0]), float(xy[v.id, 1])))
    for e in graph.edges:
        g.add_edge(
            e.u,
            e.v,
            weight=e.weight_px,
            length=e.length_px,
            dir_u=graph.vertices[e.u].neighbors[e.slot_u].direction,
            dir_v=graph.vertices[e.v].neighbors[e.slot_v].direction,
        )
    return g
