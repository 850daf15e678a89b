"""The pipeline as a list of named stages, and the parameters as one dataclass per stage.

A stage can be swapped, dropped or added without patching a module
(``extract(src, stages=...)``, :class:`Pipeline`), each is timed on its own, and
every stage's constants are parameters, set by their flat documented names or as
``section.field`` (docs/extraction.md, "The stages" and "Parameters").
"""

from __future__ import annotations

import re

import cv2
import numpy as np
import pytest
from test_relocate import junctions, t_junction_map

from extraction import STAGES, Params, Pipeline, Stage, cli, extract, make_params
from extraction.params import FLAT, RegionParams, RelocateParams
from extraction.state import State

STAGE_NAMES = [
    "load",
    "clean",
    "region",
    "thin",
    "clusters",
    "vertices",
    "trace",
    "empty_loops",
    "narrow",
    "spurs",
    "merge",
    "relocate",
    "merge_moved",
    "dead_ends",
    "loops",
    "crowded",
    "subdivide",
    "graph",
    "robot_close",
]


def signature(graph) -> list:
    return [(v.col, v.row, v.neighbors) for v in graph.vertices]


def t_map(**params):
    return extract(t_junction_map(), "plan", resolution=0.05, spur_min_m=0.2, **params)


def test_the_default_stages_and_one_timing_each():
    assert [s.name for s in STAGES] == STAGE_NAMES == Pipeline().names()
    ex = t_map()
    assert list(ex.timings) == [*STAGE_NAMES, "total"]
    assert list(ex.stages) == ["classes", "cleaned", "region", "thinned", "skeleton"]
    assert ex.stages["skeleton"] is ex.skeleton


def test_a_stage_swapped_without_patching():
    calls = []

    def keep_junctions(state: State) -> None:
        calls.append(len(state.branches.positions))

    swapped = Pipeline().replace("relocate", keep_junctions)
    ex = t_map(stages=swapped)
    assert calls == [4]
    assert junctions(ex.graph) == junctions(t_map(relocate_junctions=False).graph)
    assert junctions(ex.graph) != junctions(t_map().graph) == [(52, 14, 3)]
    # the default pipeline is untouched, and a list of stages does as well
    assert Pipeline().stages == list(STAGES)
    same = t_map(stages=[s for s in STAGES if s.name != "relocate"])
    assert signature(same.graph) == signature(ex.graph)
    assert list(same.timings) == [n for n in STAGE_NAMES if n != "relocate"] + ["total"]


def test_a_stage_added_and_one_dropped():
    seen = []
    extra = Stage("count", lambda state: seen.append(state.graph.n_vertices))
    pipeline = Pipeline().insert_after("graph", extra).without("robot_close")
    assert pipeline.names()[-2:] == ["graph", "count"]
    ex = t_map(stages=pipeline)
    assert seen == [ex.graph.n_vertices] and "count" in ex.timings
    assert "robot_close" not in ex.timings


def test_stage_names_are_checked():
    with pytest.raises(ValueError, match=r"no stage 'relocat'; did you mean 'relocate'\?"):
        Pipeline().replace("relocat", lambda state: None)
    with pytest.raises(ValueError, match="spurs repeated"):
        Pipeline([*STAGES, next(s for s in STAGES if s.name == "spurs")])
    with pytest.raises(ValueError, match="left no graph"):
        t_map(stages=Pipeline().without("graph"))


def test_flat_dotted_and_nested_names_set_the_same_parameter():
    flat = make_params(min_distance=2, relocate_junctions=False)
    assert flat.region.min_distance == 2 and flat.relocate.enabled is False
    assert make_params(**{"region.min_distance": 2, "relocate.enabled": False}) == flat
    assert make_params(region={"min_distance": 2}, relocate={"enabled": False}) == flat
    assert make_params(region=RegionParams(min_distance=2), relocate_junctions=False) == flat
    assert make_params({"region": {"min_distance": 2}, "relocate_junctions": False}) == flat
    # Params made again from themselves, or from their settings, are the same
    assert make_params(flat) == flat == make_params(flat.settings())
    assert flat.get("min_distance") == flat.get("region.min_distance") == 2


def test_every_flat_name_maps_onto_a_parameter():
    dotted = Params.dotted_names()
    assert set(FLAT.values()) <= set(dotted)
    assert Params.names() == [*FLAT, "description"]
    defaults = Params()
    assert defaults.relocate == RelocateParams(True, 1.0, 3.0, 1.5, 2.0, [0.3, 0.8])
    assert (defaults.spurs.max_rounds, defaults.clusters.max_rounds) == (20, 50)
    assert (defaults.crowded.bearing_px, defaults.dead_ends.back_px) == (5, 8)


def test_a_config_file_may_nest_a_section(tmp_path):
    cfg = tmp_path / "p.yaml"
    cfg.write_text("min_distance: 2\nrelocate:\n  near: 0.5\n  fallback: null\n")
    p = make_params(cfg)
    assert (p.region.min_distance, p.relocate.near, p.relocate.fallback) == (2, 0.5, None)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            {"relocate.neer": 1},
            "extract(): unknown parameter 'relocate.neer'; did you mean 'relocate.near'?",
        ),
        (
            {"relocate": {"neer": 1}},
            "extract(): unknown parameter 'relocate.neer'; did you mean 'relocate.near'?",
        ),
        (
            {"relocate": 3},
            "extract(): 'relocate' must be a mapping of its stage's parameters, got 3",
        ),
        ({"relocate.near": -1}, "extract(): 'relocate.near' must be >= 0, got -1"),
        ({"relocate": {"fallback": [1]}}, "extract(): 'relocate.fallback' must be [near, far]"),
        (
            {"spurs.max_rounds": 1.5},
            "extract(): 'spurs.max_rounds' must be an integer from 0 to 1000000, got 1.5",
        ),
        (
            {"crowded": {"bearing_px": 0}},
            "extract(): 'crowded.bearing_px' must be an integer from 1 to 1000000, got 0",
        ),
        (  # numba's machine integers, and loops that would spin for ever
            {"clusters": {"max_rounds": 2**70}},
            "extract(): 'clusters.max_rounds' must be an integer from 1 to 1000000, "
            "got 1180591620717411303424",
        ),
        (
            {"crowded.twin_reach_px": 10**7},
            "extract(): 'crowded.twin_reach_px' must be an integer from 1 to 1000000, got 10000000",
        ),
        (
            {"thin.method": "fast"},
            "extract(): 'thin.method' must be ordered or zhang-suen, got 'fast'",
        ),
        ({"thinning": "fast"}, "extract(): 'thinning' must be ordered or zhang-suen, got 'fast'"),
        (
            {"relocate_junctions": True, "relocate.enabled": False},
            "extract(): 'relocate.enabled' and 'relocate_junctions' set the same parameter",
        ),
    ],
)
def test_nested_names_are_checked_and_named_as_given(kwargs, message):
    with pytest.raises(ValueError) as info:
        make_params(**kwargs)
    assert str(info.value).startswith(message)


def test_a_dotted_name_through_the_cli(tmp_path, capfd):
    image = tmp_path / "t.pgm"
    cv2.imwrite(str(image), t_junction_map())
    out = tmp_path / "t.graph"
    args = [str(image), "-o", str(out), "--set", "spur_min_m=0.2", "--set", "relocate.max_shift=0"]
    assert cli.main(args) == 0
    stuck = cli.main([*args[:-1], "relocate.max_shift=-1"])
    assert stuck == 2
    err = capfd.readouterr().err
    assert "--set: 'relocate.max_shift' must be >= 0, got -1" in err


def test_the_stage_constants_are_parameters():
    # no move allowed: the junction stays where the medial axis bends (as with relocation off)
    assert junctions(t_map(relocate={"max_shift": 0.0}).graph) == junctions(
        t_map(relocate_junctions=False).graph
    )
    # no pruning round: every spur stays
    assert t_map(**{"spurs.max_rounds": 0}).graph.n_vertices > t_map().graph.n_vertices
    # a clearance gradient of 0 anchors almost nothing: the same graph here, other pixels
    a, b = t_map(), t_map(thin={"anchor_gradient": 0.0})
    assert not np.array_equal(a.stages["thinned"], b.stages["thinned"])


def test_the_plan_preset_undoes_the_robot_map_rules(tmp_path):
    from extraction.params import make_params, preset_names

    assert preset_names() == ["plan"]
    robot, plan = make_params(), make_params("plan")
    assert robot.region.robot_radius_m == 0.2 and plan.region.robot_radius_m is None
    assert robot.thin.open_space_m > 0 and plan.thin.open_space_m == 0
    assert plan.spurs.keep_frontiers and not robot.spurs.keep_frontiers
    # a config's base is read first; its own values win
    (tmp_path / "mine.yaml").write_text("base: plan\nspur_min_m: 2.0\n")
    mine = make_params(tmp_path / "mine.yaml")
    assert mine.spurs.min_m == 2.0 and mine.thin.open_space_m == 0
    # a base may be another config file, relative to the one naming it
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "more.yaml").write_text("base: ../mine.yaml\nopen_space_m: 3.0\n")
    more = make_params(tmp_path / "sub" / "more.yaml")
    assert (more.spurs.min_m, more.thin.open_space_m, more.region.robot_radius_m) == (
        2.0,
        3.0,
        None,
    )
    assert make_params({"base": "plan"}).region.robot_radius_m is None


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("base: 3\n", "'base' must be a preset (plan) or a config file"),
        ("base: nowhere.yaml\n", "nowhere.yaml"),
        ("base: self.yaml\n", "leads back to a config already read (a cycle)"),
    ],
)
def test_a_bad_base_names_the_file(tmp_path, text, message):
    from extraction.params import make_params

    (tmp_path / "self.yaml").write_text(text)
    with pytest.raises(ValueError, match=re.escape(message)) as caught:
        make_params(tmp_path / "self.yaml")
    assert str(tmp_path / "self.yaml") in str(caught.value)


def test_a_chain_of_bases_stops_at_four_and_the_preset_name_wins(tmp_path, monkeypatch):
    from extraction.params import make_params

    for k in range(1, 5):  # c1 -> c2 -> c3 -> c4: four configs, read
        (tmp_path / f"c{k}.yaml").write_text(f"base: c{k + 1}.yaml\n" if k < 4 else "")
    assert make_params(tmp_path / "c1.yaml").region.robot_radius_m == 0.2
    (tmp_path / "c4.yaml").write_text("base: c5.yaml\n")
    (tmp_path / "c5.yaml").write_text("")
    with pytest.raises(ValueError, match="chains more than 4 configs"):
        make_params(tmp_path / "c1.yaml")
    # a file named like a preset does not hide it; ./plan names the file
    monkeypatch.chdir(tmp_path)
    (tmp_path / "plan").write_text("spur_min_m: 3.0\n")
    assert make_params("plan").region.robot_radius_m is None
    assert make_params("./plan").spurs.min_m == 3.0
