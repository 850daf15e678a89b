"""topo_gym.metrics: exact values on hand-made logs, and three independent paths agreeing.

Conventions (docs/design.md "Metrics", topo_gym/metrics.py):
idleness of a vertex = time since its last visit, 0 for every vertex at t = 0; AGI = time
average of the mean idleness over [warmup, horizon]; WI = max idleness over that window;
a visit scores ``t - last_visit``, the first visit of each vertex is not scored, and only
visits at t >= warmup score; a vertex with no scored visit contributes 0 to the averages.
Log rows are (tick, vertex, agent); times come out in seconds (ticks x seconds_per_tick).
"""

from __future__ import annotations

import math
import statistics
from collections import defaultdict

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from extraction.graph import DIRECTION_INDEX, MapInfo, build_graph
from topo_gym.env import TopoPatrolEnv
from topo_gym.metrics import METRIC_NAMES, compute_metrics


def check(got, expected):
    assert set(got) == set(METRIC_NAMES)
    for name in METRIC_NAMES:
        assert got[name] == pytest.approx(expected[name], rel=1e-12, abs=1e-12), name
    for name in ("visits", "cycles", "never_visited"):
        assert isinstance(got[name], int), name


# ---- hand-made logs -------------------------------------------------------------------------
# Log A: 3 vertices, two agents, horizon 20 ticks, 0.5 s per tick; vertex 2 is never visited.
# v0 visited at 0, 6, 16 (intervals 6, 10); v1 at 0, 8, 18 (intervals 8, 10).
LOG_A = [(0, 0, 0), (0, 1, 1), (6, 0, 0), (8, 1, 1), (16, 0, 0), (18, 1, 1)]


def test_log_a_no_warmup():
    # Idleness integrals (ticks^2), each segment between visits gives length^2 / 2:
    # v0: [0,6) 18 + [6,16) 50 + [16,20) 8 = 76; v1: [0,8) 32 + [8,18) 50 + [18,20) 2 = 84;
    # v2: [0,20) 200.  Total 360 -> AGI = 360 / (3 * 20) = 6 ticks = 3 s.
    # WI: v2 reaches 20 ticks at the horizon = 10 s.
    # Scored intervals (s): v0 3, 5; v1 4, 5 (the t = 0 visits are first visits, unscored).
    # Per-vertex averages (s): v0 4, v1 4.5, v2 0 (no scored visit).
    mean = 8.5 / 3  # = 17/6; deviations 7/6, 10/6, -17/6 -> (49 + 100 + 289) / 36 / 3
    expected = {
        "agi": 3.0,
        "wi": 10.0,
        "avg_idleness": mean,
        "worst_avg_idleness": 4.5,
        "stddev_idleness": math.sqrt(438 / 108),
        "median_idleness": 4.0,
        "min_interval": 3.0,
        "mean_interval": 4.25,  # (3 + 5 + 4 + 5) / 4
        "stddev_interval": math.sqrt(0.6875),  # deviations -1.25,.75,-.25,.75 -> 2.75 / 4
        "max_interval": 5.0,
        "visits": 4,
        "avg_visits": 4 / 3,
        "cycles": 0,  # v2 has no scored visit
        "never_visited": 1,  # v2: WI = the horizon, 0 in avg_idleness
    }
    check(compute_metrics(LOG_A, 3, 20, 0.5), expected)
    # warmup=0 is the default
    check(compute_metrics(LOG_A, 3, 20, 0.5, 0), expected)


def test_log_a_warmup_10_ticks():
    # Window [10, 20] (10 ticks).  Integrals of idleness (= t - last visit) inside it:
    # v0: lv 6 on [10,16): (10^2 - 4^2)/2 = 42; lv 16 on [16,20): 8 -> 50
    # v1: lv 8 on [10,18): (10^2 - 2^2)/2 = 48; lv 18 on [18,20): 2 -> 50
    # v2: lv 0 on [10,20): (20^2 - 10^2)/2 = 150.  Total 250 -> AGI = 250/30 ticks = 25/6 s.
    # WI = 20 ticks (v2 at 20) = 10 s.
    # Scored: only visits at t >= 10: v0 at 16 (10 ticks = 5 s), v1 at 18 (5 s); the visits at
    # 6 and 8 are before the warm-up.  Per-vertex averages (s) 5, 5, 0.
    expected = {
        "agi": 25 / 6,
        "wi": 10.0,
        "avg_idleness": 10 / 3,
        "worst_avg_idleness": 5.0,
        "stddev_idleness": math.sqrt(50) / 3,  # deviations 5/3, 5/3, -10/3 -> 150/9 / 3
        "median_idleness": 5.0,
        "min_interval": 5.0,
        "mean_interval": 5.0,
        "stddev_interval": 0.0,
        "max_interval": 5.0,
        "visits": 2,
        "avg_visits": 2 / 3,
        "cycles": 0,
        "never_visited": 1,  # the whole episode counts, not the window
    }
    check(compute_metrics(LOG_A, 3, 20, 0.5, 10), expected)


# Log B: 2 vertices, 1 s per tick, horizon 30; a long gap (20 ticks) before t = 21 only.
LOG_B = [(0, 0, 0), (0, 1, 1), (20, 0, 0), (20, 1, 1), (23, 0, 0), (25, 1, 1), (27, 0, 0)]


def test_log_b_no_warmup():
    # Integrals: v0 [0,20) 200 + [20,23) 4.5 + [23,27) 8 + [27,30) 4.5 = 217;
    #            v1 [0,20) 200 + [20,25) 12.5 + [25,30) 12.5 = 225.  AGI = 442 / 60 = 221/30.
    # WI = 20 (both vertices at t = 20).
    # Intervals: v0 20, 3, 4; v1 20, 5 -> per-vertex averages 9, 12.5.
    # All intervals 20, 3, 4, 20, 5: mean 10.4; squared deviations
    # 92.16 + 54.76 + 40.96 + 92.16 + 29.16 = 309.2 -> variance 61.84.
    check(
        compute_metrics(LOG_B, 2, 30, 1.0),
        {
            "agi": 221 / 30,
            "wi": 20.0,
            "avg_idleness": 10.75,
            "worst_avg_idleness": 12.5,
            "stddev_idleness": 1.75,
            "median_idleness": 10.75,
            "min_interval": 3.0,
            "mean_interval": 10.4,
            "stddev_interval": math.sqrt(61.84),
            "max_interval": 20.0,
            "visits": 5,
            "avg_visits": 2.5,
            "cycles": 2,
            "never_visited": 0,
        },
    )


def test_log_b_warmup_excludes_the_transient():
    # Warm-up 21: window [21, 30] (9 ticks).
    # v0: lv 20 on [21,23): (3^2 - 1^2)/2 = 4; [23,27): 8; [27,30): 4.5 -> 16.5
    # v1: lv 20 on [21,25): (5^2 - 1^2)/2 = 12; [25,30): 12.5 -> 24.5.  AGI = 41 / 18.
    # WI inside the window: v1 reaches 5 at 25 and again at 30; v0 at most 4 -> 5
    # (the 20-tick peak at t = 20 is before the window).
    # Scored: v0 at 23 (3) and 27 (4), v1 at 25 (5); the t = 20 visits are excluded (20 < 21)
    # though they still count as "previous visits" for the later ones.
    check(
        compute_metrics(LOG_B, 2, 30, 1.0, 21),
        {
            "agi": 41 / 18,
            "wi": 5.0,
            "avg_idleness": 4.25,  # (3.5 + 5) / 2
            "worst_avg_idleness": 5.0,
            "stddev_idleness": 0.75,
            "median_idleness": 4.25,
            "min_interval": 3.0,
            "mean_interval": 4.0,
            "stddev_interval": math.sqrt(2 / 3),  # deviations -1, 0, 1
            "max_interval": 5.0,
            "visits": 3,
            "avg_visits": 1.5,
            "cycles": 1,
            "never_visited": 0,  # both were visited, if only before the warm-up ended
        },
    )


ZERO_MONITOR = {
    "avg_idleness": 0.0,
    "worst_avg_idleness": 0.0,
    "stddev_idleness": 0.0,
    "median_idleness": 0.0,
    "min_interval": 0.0,
    "mean_interval": 0.0,
    "stddev_interval": 0.0,
    "max_interval": 0.0,
    "visits": 0,
    "avg_visits": 0.0,
    "cycles": 0,
}


def test_first_visit_is_not_scored():
    # v1's only visit (t = 7) is its first: no interval at all, although its idleness grew
    # from 0 to 7 before it.  Integrals: v0 [0,10) 50; v1 [0,7) 24.5 + [7,10) 4.5 = 29.
    # AGI = 79 / 20 = 3.95; WI = 10 (v0 at the horizon).
    check(
        compute_metrics([(0, 0, 0), (7, 1, 0)], 2, 10, 1.0),
        {"agi": 3.95, "wi": 10.0, "never_visited": 0} | ZERO_MONITOR,
    )


def test_empty_log_and_never_visited_vertices():
    # No visit at all: every idleness is t; AGI = (10^2 / 2) / 10 = 5; WI = 10.
    check(
        compute_metrics([], 2, 10, 1.0),
        {"agi": 5.0, "wi": 10.0, "never_visited": 2} | ZERO_MONITOR,
    )
    check(
        compute_metrics(np.zeros((0, 3), dtype=np.int64), 4, 10, 0.25),
        {"agi": 1.25, "wi": 2.5, "never_visited": 4} | ZERO_MONITOR,
    )


def test_never_visited_hides_from_avg_idleness_not_from_agi():
    # 3 vertices, horizon 100: "sweep" visits v0 and v1 every 10 ticks and never v2;
    # "tour" visits all three, each every 30 ticks.  sweep's avg_idleness (mean of
    # per-vertex intervals, v2 counting 0) is below tour's, its AGI is above: the
    # never_visited count is what tells the two apart.
    sweep = sorted([(t, 0, 0) for t in range(0, 100, 10)] + [(t, 1, 1) for t in range(5, 100, 10)])
    tour = sorted((t, v, 0) for v in range(3) for t in range(10 * v, 100, 30))
    ms, mt = compute_metrics(sweep, 3, 100, 1.0), compute_metrics(tour, 3, 100, 1.0)
    assert ms["avg_idleness"] == pytest.approx(20 / 3)  # (10 + 10 + 0) / 3
    assert mt["avg_idleness"] == pytest.approx(30.0)
    assert ms["agi"] > mt["agi"] and ms["wi"] == 100.0
    assert (ms["never_visited"], mt["never_visited"]) == (1, 0)


def test_fractional_horizon():
    # Horizon 5.5 ticks: v0 [0,5.5) 5.5^2/2 = 15.125; v1 [0,4) 8 + [4,5.5) 1.125 = 9.125.
    # AGI = 24.25 / (2 * 5.5); WI = 5.5.
    check(
        compute_metrics([(0, 0, 0), (4, 1, 0)], 2, 5.5, 1.0),
        {"agi": 24.25 / 11, "wi": 5.5, "never_visited": 0} | ZERO_MONITOR,
    )


def test_same_tick_visits_of_one_vertex():
    # Two agents reach v0 at t = 4: the second visit scores 4 - 4 = 0 (the rule applied as
    # written: each visit scores t - last_visit).  Intervals: v0 4 (at 4), 0 (at 4).
    m = compute_metrics([(0, 0, 0), (0, 1, 1), (4, 0, 0), (4, 0, 1)], 2, 5, 1.0)
    assert (m["visits"], m["min_interval"], m["max_interval"]) == (2, 0.0, 4.0)
    assert m["avg_idleness"] == pytest.approx(1.0)  # v0 averages 2, v1 has none
    # v0: [0,4) 8 + [4,5) 0.5; v1: [0,5) 12.5 -> AGI = 21 / 10; WI = 5 (v1 at the horizon)
    assert (m["agi"], m["wi"]) == (pytest.approx(2.1), 5.0)


def test_warmup_must_be_below_the_horizon():
    for warmup in (10, 11, -1):
        with pytest.raises(ValueError, match="warmup"):
            compute_metrics(LOG_A, 3, 10, 1.0, warmup)


# ---- property: incremental == log == tick-by-tick brute force ----------------------------------
@st.composite
def scenarios(draw):
    """A random connected graph (tree + extras), team, horizon, warm-up and seed."""
    n = draw(st.integers(3, 12))
    weight = st.integers(1, 30)
    degree = [0] * n
    edges = []
    for i in range(1, n):
        parent = draw(st.sampled_from([j for j in range(i) if degree[j] < 8]))
        edges.append((parent, i, draw(weight)))
        degree[parent] += 1
        degree[i] += 1
    for _ in range(draw(st.integers(0, 4))):  # extra edges (cycles, multi-edges)
        u, v = draw(st.integers(0, n - 1)), draw(st.integers(0, n - 1))
        if u != v and degree[u] < 8 and degree[v] < 8:
            edges.append((u, v, draw(weight)))
            degree[u] += 1
            degree[v] += 1
    k = draw(st.integers(1, min(4, n)))
    starts = draw(st.lists(st.integers(0, n - 1), min_size=k, max_size=k, unique=True))
    speed = draw(st.sampled_from([1.0, 0.5, 2.0]))
    horizon_ticks = draw(st.integers(1, 300))
    half = draw(st.booleans())  # horizon on a half tick
    warmup_ticks = draw(st.integers(0, horizon_ticks - 1))
    reward = draw(st.sampled_from(["idleness", "visit"]))
    seed = draw(st.integers(0, 2**32 - 1))
    return n, edges, starts, speed, horizon_ticks + 0.5 * half, warmup_ticks, reward, seed


def make_graph(n, edges):
    """Vertices on a 4-wide grid 20 px apart; each edge's route has exactly ``w`` pixel steps.

    A route leaves u towards v (straight or diagonal) for ``w`` steps; only its step count
    matters here (build_graph derives weight_px from it and the directions from its ends).
    """
    pos = [(20 + 20 * (i % 4), 20 + 20 * (i // 4)) for i in range(n)]
    routes = []
    for u, v, w in edges:
        dc = int(np.sign(pos[v][0] - pos[u][0]))
        dr = int(np.sign(pos[v][1] - pos[u][1]))
        path = np.array([(pos[u][0] + i * dc, pos[u][1] + i * dr) for i in range(w + 1)])
        routes.append((u, v, path))
    graph = build_graph(pos, routes, MapInfo(120, 100, 0.1))
    assert graph.problems() == []
    assert [e.weight_px for e in graph.edges] == [w for _, _, w in edges]
    return graph


def brute_log(graph, starts, decisions, horizon_ticks):
    """Replay ``decisions`` (agent, vertex, slot) tick by tick: the visit log it implies.

    At each tick: agents due there arrive (in id order), then those standing at a vertex decide
    in id order; an arrival due at or after the horizon never happens.
    """
    slots = [
        {DIRECTION_INDEX[nb.direction]: (nb.id, nb.weight_px) for nb in v.neighbors}
        for v in graph.vertices
    ]
    k = len(starts)
    dest, due = list(starts), [0] * k
    todo = iter(decisions)
    log = []
    t = 0
    while t < horizon_ticks:
        arrived = [a for a in range(k) if due[a] == t]
        log += [(t, dest[a], a) for a in arrived]
        for a in arrived:
            agent, vertex, slot = next(todo)
            assert (agent, vertex) == (a, dest[a]), f"tick {t}: wrong decider"
            dest[a], w = slots[dest[a]][slot]
            due[a] = t + w
        t += 1
    assert next(todo, None) is None, "the env made decisions the brute force never reached"
    return log


def brute_metrics(log, n, horizon_ticks, spt, warmup_ticks=0):
    """Every metric by stepping time one tick at a time (idleness is linear inside a tick)."""
    at = defaultdict(list)
    for t, v, _ in log:
        at[t].append(v)
    last = [0] * n
    seen = [False] * n
    intervals: list[list[int]] = [[] for _ in range(n)]
    integral = 0.0  # of the summed idleness over the window, ticks^2
    worst = 0.0
    collected = 0  # idleness found by the visits (the "visit" reward, ticks)
    t = 0
    while t < horizon_ticks:
        for v in at.pop(t, []):
            collected += t - last[v]
            if seen[v] and t >= warmup_ticks:
                intervals[v].append(t - last[v])
            seen[v] = True
            last[v] = t
        length = min(1.0, horizon_ticks - t)  # the last tick may be cut by the horizon
        if t >= warmup_ticks:
            for v in range(n):
                idle = t - last[v]  # idleness at the start of the tick; grows to idle + length
                integral += idle * length + length * length / 2  # trapezoid = exact
                worst = max(worst, idle + length)
        t += 1
    assert not at, "log rows at or after the horizon"
    per_vertex = [statistics.fmean(iv) if iv else 0.0 for iv in intervals]
    every = [x for iv in intervals for x in iv]
    out = {
        "agi": integral / (n * (horizon_ticks - warmup_ticks)),
        "wi": worst,
        "avg_idleness": statistics.fmean(per_vertex),
        "worst_avg_idleness": max(per_vertex),
        "stddev_idleness": statistics.pstdev(per_vertex),
        "median_idleness": statistics.median(per_vertex),
        "min_interval": min(every, default=0),
        "mean_interval": statistics.fmean(every) if every else 0.0,
        "stddev_interval": statistics.pstdev(every) if every else 0.0,
        "max_interval": max(every, default=0),
    }
    out = {key: value * spt for key, value in out.items()}
    out["visits"] = len(every)
    out["avg_visits"] = len(every) / n
    out["cycles"] = min(len(iv) for iv in intervals)
    out["never_visited"] = n - len({v for _, v, _ in log})
    return out, collected


def close(got, expected, what):
    for name in METRIC_NAMES:
        assert got[name] == pytest.approx(expected[name], rel=1e-9, abs=1e-9), f"{what}: {name}"
    for name in ("visits", "cycles", "never_visited"):
        assert got[name] == expected[name], f"{what}: {name}"


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenarios())
def test_incremental_log_and_brute_force_agree(scenario):
    n, edges, starts, speed, horizon_ticks, warmup_ticks, reward, seed = scenario
    graph = make_graph(n, edges)
    spt = 0.1 / speed
    kwargs = dict(
        map=graph,
        n_agents=len(starts),
        start=starts,
        speed=speed,
        horizon=horizon_ticks * spt,
        warmup=warmup_ticks * spt,
        reward=reward,
    )
    env = TopoPatrolEnv(**kwargs)
    assert env.seconds_per_tick == spt
    assert env.horizon_ticks == pytest.approx(horizon_ticks, abs=1e-9)
    assert env.warmup_ticks == warmup_ticks
    H = env.horizon_ticks
    rng = np.random.default_rng(seed)
    _, info = env.reset(seed=seed)
    sim = env.sim
    decisions, total, truncated = [], 0.0, False
    last, read = [0] * n, 0  # last visits replayed from the log, rows read so far
    while not truncated:
        agent, vertex = info["agent"], info["vertex"]
        assert (agent, vertex) == (sim.current(), sim.position[agent])
        slot = int(rng.choice(np.flatnonzero(info["action_mask"])))
        decisions.append((agent, vertex, slot))
        _, r, _, truncated, info = env.step(slot)
        total += r
        # igi / iwi now, from the log alone
        for t, v, _ in sim.log[read:]:
            last[v] = t
        read = len(sim.log)
        idle = [sim.tick - lv for lv in last]
        assert info["time"] == pytest.approx(sim.tick * spt, rel=1e-12)
        assert info["igi"] == pytest.approx(sum(idle) / n * spt, rel=1e-12, abs=1e-12)
        assert info["iwi"] == pytest.approx(max(idle) * spt, rel=1e-12, abs=1e-12)
    assert sim.tick == H

    # 1. the visit log is the one a tick-by-tick replay of the same decisions produces
    assert sim.log == brute_log(graph, starts, decisions, H)
    # 2. no warm-up: from the log == brute force
    brute0, collected = brute_metrics(sim.log, n, H, spt)
    close(compute_metrics(sim.log, n, H, spt), brute0, "compute_metrics")
    # 3. with the warm-up: the episode's metrics == from the log == incremental == brute force
    brute_w, _ = brute_metrics(sim.log, n, H, spt, warmup_ticks)
    close(info["metrics"], brute_w, "info metrics")
    close(compute_metrics(sim.log, n, H, spt, warmup_ticks), brute_w, "compute_metrics warmup")
    close(env.incremental_metrics(), brute_w, "incremental")
    # 3b. the same decisions without a visit log: the same metrics and rewards, no log kept
    bare = TopoPatrolEnv(**kwargs, keep_log=False)
    bare.reset(seed=seed)
    bare_total, bare_truncated = 0.0, False
    for agent, vertex, slot in decisions:
        assert (agent, vertex) == (bare.sim.current(), bare.sim.position[agent])
        _, r, _, bare_truncated, bare_info = bare.step(slot)
        bare_total += r
    assert bare_truncated and bare.sim.log == [] and bare.sim.arrival_idleness == []
    close(bare_info["metrics"], brute_w, "metrics without a log")
    assert bare_total == pytest.approx(total, rel=1e-12, abs=1e-15)
    # 4. the return: -AGI / scale for "idleness", collected idleness / scale for "visit"
    scale = env.idleness_scale
    if reward == "idleness":
        assert total == pytest.approx(-brute0["agi"] / scale, rel=1e-9, abs=1e-12)
    else:
        assert total == pytest.approx(collected * spt / scale, rel=1e-9, abs=1e-12)
