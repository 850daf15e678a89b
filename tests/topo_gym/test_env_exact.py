"""TopoPatrol-v0 on hand-drawn graphs: every number worked out by hand.

Conventions used in the arithmetic below (see docs/design.md "TopoPatrol-v0"):

- resolution 0.1 m/px; speed 1.0 m/s -> 1 tick = 0.1 s (speed 0.5 -> 0.2 s);
- at reset every vertex has idleness 0 and each agent's start vertex gets a
  first (unscored) visit at t = 0;
- one step = the decision of the agent standing at a vertex; the clock then
  runs to the next arrival; arrivals due at the same tick are all applied
  before anyone decides and agents decide in id order; an arrival due exactly
  at the horizon is not applied (the episode is truncated first);
- "idleness" reward = -(integral of mean idleness over the step) /
  (horizon * idleness_scale); with integrals in ticks^2 this is
  -I_sum / (n * H * W), where I_sum = integral of the *summed* idleness,
  H = horizon in ticks and W = total edge weight in ticks (the seconds cancel);
- "visit" reward = (idleness of the vertices reached during the step) /
  idleness_scale = ticks / W.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from graphs import route

from extraction.graph import DIRECTIONS, Edge, MapInfo, Neighbor, TopoGraph, Vertex, build_graph
from topo_gym.env import TopoPatrolEnv
from topo_gym.layout import Layout
from topo_gym.metrics import METRIC_NAMES, compute_metrics

N, NE, E, SE, S, SW, W, NW = range(8)


# ---- hand-drawn graphs -------------------------------------------------------------
def line_graph():
    """0 --10-- 1 ----20---- 2, left to right (total weight 30 ticks = 3 s)."""
    p = [(5, 5), (15, 5), (35, 5)]
    return build_graph(
        p, [(0, 1, route(p[0], p[1])), (1, 2, route(p[1], p[2]))], MapInfo(40, 10, 0.1)
    )


def cycle_graph():
    """4-cycle 0-1-2-3-0 with weights 10, 20, 30, 40 (total 100 ticks).

    ::

        +--------------- 0 --10-- 1        (3 -> 0 goes up 20 px, then right 20 px)
        |                          |
        40                        20
        |                          |
        3 -----------30----------- 2
    """
    p = [(25, 5), (35, 5), (35, 25), (5, 25)]
    edges = [
        (0, 1, route(p[0], p[1])),
        (1, 2, route(p[1], p[2])),
        (2, 3, route(p[2], p[3])),
        (3, 0, route(p[3], (5, 5), p[0])),
    ]
    return build_graph(p, edges, MapInfo(40, 30, 0.1))


def table(graph):
    return [[(nb.id, nb.direction, nb.weight_px) for nb in v.neighbors] for v in graph.vertices]


def test_hand_graphs_are_as_drawn():
    assert table(line_graph()) == [
        [(1, "E", 10)],
        [(0, "W", 10), (2, "E", 20)],
        [(1, "W", 20)],
    ]
    assert table(cycle_graph()) == [
        [(1, "E", 10), (3, "W", 40)],
        [(0, "W", 10), (2, "S", 20)],
        [(1, "N", 20), (3, "W", 30)],
        [(2, "E", 30), (0, "N", 40)],
    ]
    env = TopoPatrolEnv(map=line_graph(), start=[0], horizon=10.0, reward="idleness")
    assert env.seconds_per_tick == pytest.approx(0.1)
    assert env.horizon_ticks == 100 and isinstance(env.horizon_ticks, int)
    assert env.idleness_scale == pytest.approx(3.0)  # (10 + 20) ticks * 0.1 s
    env = TopoPatrolEnv(map=cycle_graph(), start=[0], horizon=30.0, speed=0.5, reward="idleness")
    assert env.seconds_per_tick == pytest.approx(0.2)  # 0.1 m / 0.5 m/s
    assert env.horizon_ticks == 150  # 30 s / 0.2 s
    assert env.idleness_scale == pytest.approx(20.0)  # 100 ticks * 0.2 s


# ---- helpers -----------------------------------------------------------------------
def run(env, actions, seed=0):
    """Reset, play ``actions``; returns (reset info, [(reward, truncated, info), ...])."""
    _, info0 = env.reset(seed=seed)
    out = []
    for a in actions:
        _, reward, terminated, truncated, info = env.step(a)
        assert terminated is False
        out.append((reward, truncated, info))
    return info0, out


def check_steps(steps, expected):
    """expected rows: (agent, vertex, time s, igi s, iwi s, reward)."""
    assert len(steps) == len(expected)
    for i, ((reward, truncated, info), row) in enumerate(zip(steps, expected, strict=True)):
        agent, vertex, time, igi, iwi, rew = row
        got = (info["agent"], info["vertex"], info["time"], info["igi"], info["iwi"], reward)
        assert got == pytest.approx((agent, vertex, time, igi, iwi, rew), rel=1e-12, abs=1e-12), (
            f"step {i + 1}: got {got}, expected {row}"
        )
        assert truncated is (i == len(steps) - 1), f"step {i + 1}: truncated={truncated}"
        assert ("metrics" in info) is truncated


def check_metrics(metrics, expected):
    assert set(metrics) == set(METRIC_NAMES)
    for name in METRIC_NAMES:
        assert metrics[name] == pytest.approx(expected[name], rel=1e-12, abs=1e-12), name
    for name in ("visits", "cycles"):
        assert isinstance(metrics[name], int), name


# ---- line 0-1-2, one agent ---------------------------------------------------------------
# The agent sweeps 0 -> 1 -> 2 -> 1 -> 0 -> 1 -> 2 -> (1, cut by the horizon).
# n = 3, H = 100 ticks, W = 30 ticks; idleness reward = -I_sum / (3 * 100 * 30) = -I_sum / 9000.
# Arrivals (tick, vertex): (10,1) (30,2) (50,1) (60,0) (70,1) (90,2); (110,1) is past H.
# I_sum over [t0, t1] with last visits lv: integral of (3 t - sum lv) dt
#   = 3 (t1^2 - t0^2) / 2 - sum(lv) (t1 - t0).
LINE1_ACTIONS = [E, E, W, W, E, E, W]
LINE1_STEPS = [
    # agent, vertex, time, igi, iwi, reward
    # [0,10]   lv=(0,0,0):   3*100/2 - 0          = 150;  at t=10 idle (10,0,10)
    (0, 1, 1.0, 20 / 3 * 0.1, 1.0, -150 / 9000),
    # [10,30]  lv=(0,10,0):  3*800/2 - 10*20      = 1000; at 30 idle (30,20,0)
    (0, 2, 3.0, 50 / 3 * 0.1, 3.0, -1000 / 9000),
    # [30,50]  lv=(0,10,30): 3*1600/2 - 40*20     = 1600; at 50 idle (50,0,20)
    (0, 1, 5.0, 70 / 3 * 0.1, 5.0, -1600 / 9000),
    # [50,60]  lv=(0,50,30): 3*1100/2 - 80*10     = 850;  at 60 idle (0,10,30)
    (0, 0, 6.0, 40 / 3 * 0.1, 3.0, -850 / 9000),
    # [60,70]  lv=(60,50,30): 3*1300/2 - 140*10   = 550;  at 70 idle (10,0,40)
    (0, 1, 7.0, 50 / 3 * 0.1, 4.0, -550 / 9000),
    # [70,90]  lv=(60,70,30): 3*3200/2 - 160*20   = 1600; at 90 idle (30,20,0)
    (0, 2, 9.0, 50 / 3 * 0.1, 3.0, -1600 / 9000),
    # [90,100] lv=(60,70,90): 3*1900/2 - 220*10   = 650;  at 100 idle (40,30,10);
    # the agent is on its way to 1 (info reports agent 0 at its last vertex, 2)
    (0, 2, 10.0, 80 / 3 * 0.1, 4.0, -650 / 9000),
]
# Sum of I_sum = 150+1000+1600+850+550+1600+650 = 6400; per vertex (segments between visits,
# each contributing length^2/2): v0 [0,60)+[60,100) = 1800+800 = 2600; v1 [0,10)+[10,50)+
# [50,70)+[70,100) = 50+800+200+450 = 1500; v2 [0,30)+[30,90)+[90,100) = 450+1800+50 = 2300.
# AGI = 6400 / (3 * 100) ticks = 64/3 ticks = 6.4/3 s.  WI = 60 ticks (v0 at 60, v2 at 90).
# Scored intervals (ticks): v0 60 (at 60); v1 40 (at 50), 20 (at 70); v2 60 (at 90)
# -> per-vertex averages (s) 6, 3, 6; intervals (s) 6, 4, 2, 6.
LINE1_METRICS = {
    "agi": 6.4 / 3,
    "wi": 6.0,
    "avg_idleness": 5.0,  # (6 + 3 + 6) / 3
    "worst_avg_idleness": 6.0,
    "stddev_idleness": math.sqrt(2.0),  # deviations 1, -2, 1 -> (1 + 4 + 1) / 3
    "median_idleness": 6.0,
    "min_interval": 2.0,
    "mean_interval": 4.5,  # (6 + 4 + 2 + 6) / 4
    "stddev_interval": math.sqrt(2.75),  # deviations 1.5,-0.5,-2.5,1.5 -> 11 / 4
    "max_interval": 6.0,
    "visits": 4,
    "avg_visits": 4 / 3,
    "cycles": 1,  # scored visits per vertex: 1, 2, 1
    "never_visited": 0,
}


def test_line_one_agent_exact():
    env = TopoPatrolEnv(map=line_graph(), n_agents=1, start=[0], horizon=10.0, reward="idleness")
    info0, steps = run(env, LINE1_ACTIONS)
    assert (info0["agent"], info0["vertex"], info0["time"], info0["igi"], info0["iwi"]) == (
        0,
        0,
        0.0,
        0.0,
        0.0,
    )
    assert list(info0["action_mask"]) == [k == E for k in range(8)]
    check_steps(steps, LINE1_STEPS)
    check_metrics(steps[-1][2]["metrics"], LINE1_METRICS)
    # return = -AGI / idleness_scale = -(6.4/3) / 3 = -6400/9000 = -32/45
    assert sum(r for r, _, _ in steps) == pytest.approx(-32 / 45, rel=1e-12)
    check_metrics(env.incremental_metrics(), LINE1_METRICS)
    visits = [(0, 0), (10, 1), (30, 2), (50, 1), (60, 0), (70, 1), (90, 2)]  # (tick, vertex)
    assert env.sim.log == [(t, v, 0) for t, v in visits]


def test_line_one_agent_visit_reward():
    env = TopoPatrolEnv(map=line_graph(), start=[0], horizon=10.0, reward="visit")
    _, steps = run(env, LINE1_ACTIONS)
    # idleness (ticks) of the vertex reached, / W = 30 ticks:
    # 1 at 10: 10 - 0; 2 at 30: 30 - 0; 1 at 50: 50 - 10; 0 at 60: 60 - 0; 1 at 70: 70 - 50;
    # 2 at 90: 90 - 30; the last step reaches nothing before the horizon.
    expected = [10 / 30, 30 / 30, 40 / 30, 60 / 30, 20 / 30, 60 / 30, 0.0]
    assert [r for r, _, _ in steps] == pytest.approx(expected, rel=1e-12, abs=0)
    # the reward mode changes nothing else
    check_metrics(steps[-1][2]["metrics"], LINE1_METRICS)


# ---- line 0-1-2, two agents (at 0 and 2) ----------------------------------------------------
# Agent 0 bounces 0 <-> 1 (10 ticks a leg), agent 1 bounces 2 <-> 1 (20 ticks a leg).
# Arrivals: agent 0 at 1: 10, 30, 50, 70, 90 and at 0: 20, 40, 60, 80 (100 = H, not applied);
#           agent 1 at 1: 20, 60 (100 not applied) and at 2: 40, 80.
# At t = 0, 20, 40, 60, 80 both agents stand at a vertex: agent 0 decides first, its step
# advances no time (reward 0) and the observation passes to agent 1.
# Idleness reward = -I_sum / (3 * 100 * 30) = -I_sum / 9000.
LINE2_ACTIONS = [E, W, W, E, E, W, E, W, W, E, E, W, E, W, W]
LINE2_STEPS = [
    # agent, vertex, time, igi, iwi, reward
    (1, 2, 0.0, 0.0, 0.0, 0.0),  # 1: agent 0 E at t=0; agent 1 still to decide
    # 2: agent 1 W at t=0; [0,10] lv=(0,0,0): 3*100/2 = 150; idle at 10 (10,0,10)
    (0, 1, 1.0, 20 / 3 * 0.1, 1.0, -150 / 9000),
    # 3: agent 0 W; [10,20] lv=(0,10,0): 3*300/2 - 10*10 = 350; at 20 agent 0 reaches 0 and
    #    agent 1 reaches 1 (same tick, agent 0 decides first); idle (0,0,20)
    (0, 0, 2.0, 20 / 3 * 0.1, 2.0, -350 / 9000),
    (1, 1, 2.0, 20 / 3 * 0.1, 2.0, 0.0),  # 4: agent 0 E at t=20
    # 5: agent 1 E; [20,30] lv=(20,20,0): 3*500/2 - 40*10 = 350; idle at 30 (10,0,30)
    (0, 1, 3.0, 40 / 3 * 0.1, 3.0, -350 / 9000),
    # 6: agent 0 W; [30,40] lv=(20,30,0): 3*700/2 - 50*10 = 550; at 40 both arrive; (0,10,0)
    (0, 0, 4.0, 10 / 3 * 0.1, 1.0, -550 / 9000),
    (1, 2, 4.0, 10 / 3 * 0.1, 1.0, 0.0),  # 7: agent 0 E at t=40
    # 8: agent 1 W; [40,50] lv=(40,30,40): 3*900/2 - 110*10 = 250; idle at 50 (10,0,10)
    (0, 1, 5.0, 20 / 3 * 0.1, 1.0, -250 / 9000),
    # 9: agent 0 W; [50,60] lv=(40,50,40): 3*1100/2 - 130*10 = 350; both arrive; (0,0,20)
    (0, 0, 6.0, 20 / 3 * 0.1, 2.0, -350 / 9000),
    (1, 1, 6.0, 20 / 3 * 0.1, 2.0, 0.0),  # 10: agent 0 E at t=60
    # 11: agent 1 E; [60,70] lv=(60,60,40): 3*1300/2 - 160*10 = 350; idle at 70 (10,0,30)
    (0, 1, 7.0, 40 / 3 * 0.1, 3.0, -350 / 9000),
    # 12: agent 0 W; [70,80] lv=(60,70,40): 3*1500/2 - 170*10 = 550; both arrive; (0,10,0)
    (0, 0, 8.0, 10 / 3 * 0.1, 1.0, -550 / 9000),
    (1, 2, 8.0, 10 / 3 * 0.1, 1.0, 0.0),  # 13: agent 0 E at t=80
    # 14: agent 1 W; [80,90] lv=(80,70,80): 3*1700/2 - 230*10 = 250; idle at 90 (10,0,10)
    (0, 1, 9.0, 20 / 3 * 0.1, 1.0, -250 / 9000),
    # 15: agent 0 W; [90,100] lv=(80,90,80): 3*1900/2 - 250*10 = 350; truncated at 100
    #     (both agents due at 100 are not applied); idle (20,10,20)
    (0, 1, 10.0, 50 / 3 * 0.1, 2.0, -350 / 9000),
]
# I_sum total = 150+350+350+550+250+350+350+550+250+350 = 3500; per vertex:
# v0: five segments of 20 -> 5*200 = 1000; v1: six of 10 and two of 20 -> 300+400 = 700;
# v2: 40, 40, 20 -> 800+800+200 = 1800.  AGI = 3500/300 ticks = 35/3 ticks = 7/6 s.
# WI = 40 ticks (v2 at 40 and at 80) = 4 s.
# Scored intervals (ticks): v0 20,20,20,20; v1 10,10,20,10,10,20; v2 40,40 (12 in all, sum 240).
# Per-vertex averages (s): 2, 80/6 ticks = 4/3, 4.
LINE2_METRICS = {
    "agi": 7 / 6,
    "wi": 4.0,
    "avg_idleness": 22 / 9,  # (2 + 4/3 + 4) / 3
    "worst_avg_idleness": 4.0,
    # deviations from 22/9: -4/9, -10/9, 14/9 -> (16 + 100 + 196) / 81 / 3 = 104/81
    "stddev_idleness": math.sqrt(104) / 9,
    "median_idleness": 2.0,
    "min_interval": 1.0,
    "mean_interval": 2.0,  # 240 / 12 ticks
    # deviations from 20 ticks: four of -10, two of +20 -> (400 + 800) / 12 = 100 ticks^2
    "stddev_interval": 1.0,
    "max_interval": 4.0,
    "visits": 12,
    "avg_visits": 4.0,
    "cycles": 2,  # scored visits per vertex 4, 6, 2
    "never_visited": 0,
}


def test_line_two_agents_exact():
    env = TopoPatrolEnv(map=line_graph(), n_agents=2, start=[0, 2], horizon=10.0, reward="idleness")
    info0, steps = run(env, LINE2_ACTIONS)
    assert (info0["agent"], info0["vertex"], info0["time"]) == (0, 0, 0.0)
    check_steps(steps, LINE2_STEPS)
    check_metrics(steps[-1][2]["metrics"], LINE2_METRICS)
    # return = -(7/6) / 3 = -7/18 = -3500/9000
    assert sum(r for r, _, _ in steps) == pytest.approx(-7 / 18, rel=1e-12)
    check_metrics(env.incremental_metrics(), LINE2_METRICS)
    assert env.sim.log[:5] == [(0, 0, 0), (0, 2, 1), (10, 1, 0), (20, 0, 0), (20, 1, 1)]
    assert len(env.sim.log) == 2 + 12 + 1  # two starts, 12 scored, first visit of v1


def test_line_two_agents_visit_reward():
    env = TopoPatrolEnv(map=line_graph(), n_agents=2, start=[0, 2], horizon=10.0, reward="visit")
    _, steps = run(env, LINE2_ACTIONS)
    # ticks of idleness collected / 30: step 2: v1 at 10 (10); step 3: v0 at 20 (20) + v1 at 20
    # (10); step 5: v1 at 30 (10); step 6: v0 at 40 (20) + v2 at 40 (40); step 8: v1 at 50 (20);
    # step 9: v0 (20) + v1 (10); step 11: v1 (10); step 12: v0 (20) + v2 (40); step 14: v1 (20).
    collected = [0, 10, 30, 0, 10, 60, 0, 20, 30, 0, 10, 60, 0, 20, 0]
    assert [r for r, _, _ in steps] == pytest.approx([c / 30 for c in collected], rel=1e-12)


# ---- 4-cycle, weights 10, 20, 30, 40, speed 0.5 (1 tick = 0.2 s) ---------------------------
# One agent from 0: E (0->1, 10), S (1->2, 20), W (2->3, 30), N (3->0, 40), then back:
# W (0->3, 40), E (3->2, 30: due at 170, past H = 150 ticks = 30 s).
# n = 4, W = 100 ticks (scale 20 s): idleness reward = -I_sum / (4 * 150 * 100) = -I_sum / 60000.
# I_sum over [t0, t1] = 4 (t1^2 - t0^2) / 2 - sum(lv) (t1 - t0).
CYCLE_ACTIONS = [E, S, W, N, W, E]
CYCLE_STEPS = [
    # agent, vertex, time, igi, iwi, reward   (igi/iwi: ticks * 0.2 s)
    # [0,10]    lv=(0,0,0,0):     2*100 = 200;               idle (10,0,10,10) sum 30
    (0, 1, 2.0, 30 / 4 * 0.2, 10 * 0.2, -200 / 60000),
    # [10,30]   lv=(0,10,0,0):    2*800 - 10*20 = 1400;      idle (30,20,0,30) sum 80
    (0, 2, 6.0, 80 / 4 * 0.2, 30 * 0.2, -1400 / 60000),
    # [30,60]   lv=(0,10,30,0):   2*2700 - 40*30 = 4200;     idle (60,50,30,0) sum 140
    (0, 3, 12.0, 140 / 4 * 0.2, 60 * 0.2, -4200 / 60000),
    # [60,100]  lv=(0,10,30,60):  2*6400 - 100*40 = 8800;    idle (0,90,70,40) sum 200
    (0, 0, 20.0, 200 / 4 * 0.2, 90 * 0.2, -8800 / 60000),
    # [100,140] lv=(100,10,30,60): 2*9600 - 200*40 = 11200;  idle (40,130,110,0) sum 280
    (0, 3, 28.0, 280 / 4 * 0.2, 130 * 0.2, -11200 / 60000),
    # [140,150] lv=(100,10,30,140): 2*2900 - 280*10 = 3000;  idle (50,140,120,10) sum 320
    (0, 3, 30.0, 320 / 4 * 0.2, 140 * 0.2, -3000 / 60000),
]
# I_sum = 200+1400+4200+8800+11200+3000 = 28800; per vertex: v0 [0,100)+[100,150) = 5000+1250;
# v1 [0,10)+[10,150) = 50+9800; v2 [0,30)+[30,150) = 450+7200; v3 [0,60)+[60,140)+[140,150)
# = 1800+3200+50; total 6250+9850+7650+5050 = 28800.  AGI = 28800/(4*150) = 48 ticks = 9.6 s.
# WI = 140 ticks (v1 at the horizon) = 28 s.
# Scored intervals: v0 100 ticks (20 s, at 100), v3 80 ticks (16 s, at 140); v1, v2 none (their
# only visits are first visits) -> per-vertex averages (s) 20, 0, 0, 16.
CYCLE_METRICS = {
    "agi": 9.6,
    "wi": 28.0,
    "avg_idleness": 9.0,  # 36 / 4
    "worst_avg_idleness": 20.0,
    "stddev_idleness": math.sqrt(83.0),  # deviations 11,-9,-9,7 -> (121+81+81+49)/4
    "median_idleness": 8.0,  # (0 + 16) / 2
    "min_interval": 16.0,
    "mean_interval": 18.0,
    "stddev_interval": 2.0,
    "max_interval": 20.0,
    "visits": 2,
    "avg_visits": 0.5,
    "cycles": 0,
    "never_visited": 0,  # v1 and v2 were visited once (unscored), not never
}


def test_cycle_exact():
    env = TopoPatrolEnv(map=cycle_graph(), start=[0], horizon=30.0, speed=0.5, reward="idleness")
    _, steps = run(env, CYCLE_ACTIONS)
    check_steps(steps, CYCLE_STEPS)
    check_metrics(steps[-1][2]["metrics"], CYCLE_METRICS)
    # return = -9.6 / 20 = -0.48 = -28800 / 60000
    assert sum(r for r, _, _ in steps) == pytest.approx(-0.48, rel=1e-12)
    check_metrics(env.incremental_metrics(), CYCLE_METRICS)


def test_cycle_visit_reward():
    env = TopoPatrolEnv(map=cycle_graph(), start=[0], horizon=30.0, speed=0.5, reward="visit")
    _, steps = run(env, CYCLE_ACTIONS)
    # idleness at arrival / 100 ticks: 10, 30, 60, 100 (v0 since 0), 80 (v3 since 60), nothing
    assert [r for r, _, _ in steps] == pytest.approx([0.1, 0.3, 0.6, 1.0, 0.8, 0.0], rel=1e-12)


def test_cycle_warmup_metrics():
    # Same run, warm-up 10 s = 50 ticks: window [50, 150] (100 ticks).
    env = TopoPatrolEnv(
        map=cycle_graph(), start=[0], horizon=30.0, speed=0.5, warmup=10.0, reward="idleness"
    )
    _, steps = run(env, CYCLE_ACTIONS)
    m = steps[-1][2]["metrics"]
    # Idleness integrals over [50,150] (ticks^2), segment by segment (idle = t - lv):
    # v0: lv 0 on [50,100): (100^2 - 50^2)/2 = 3750; lv 100 on [100,150): 50^2/2 = 1250 -> 5000
    # v1: lv 10 on [50,150): (140^2 - 40^2)/2 = 9000
    # v2: lv 30 on [50,150): (120^2 - 20^2)/2 = 7000
    # v3: lv 0 on [50,60): (60^2-50^2)/2 = 550; lv 60 on [60,140): 3200; lv 140: 50 -> 3800
    # total 24800 -> AGI = 24800 / (4 * 100) = 62 ticks = 12.4 s.  WI = 140 ticks = 28 s.
    # Both scored visits (t = 100, 140) are after the warm-up: monitor figures unchanged.
    check_metrics(m, CYCLE_METRICS | {"agi": 12.4})
    # the reward ignores the warm-up: the return is still -(no-warm-up AGI) / scale
    assert sum(r for r, _, _ in steps) == pytest.approx(-0.48, rel=1e-12)


# ---- simultaneous arrivals ------------------------------------------------------------------
def test_simultaneous_arrivals_at_one_vertex_resolve_by_id():
    # Line 0-10-1-20-2; agent 0 starts at 1, agent 1 at 2.
    # t=0: agent 0 W (1->0, due 10), agent 1 W (2->1, due 20: pushed first).
    # t=10: agent 0 at 0, E (0->1, due 20).  t=20: both reach 1; the visits are applied in id
    # order (agent 0's scores 20 - 0, agent 1's finds idleness 0), then agent 0 decides.
    def episode():
        env = TopoPatrolEnv(
            map=line_graph(), n_agents=2, start=[1, 2], horizon=10.0, reward="visit"
        )
        _, info = env.reset(seed=0)
        trace = [(info["agent"], info["vertex"], info["time"])]
        for a in (W, W, E):
            obs, r, _, _, info = env.step(a)
            trace.append((info["agent"], info["vertex"], info["time"], r))
        return env, obs, trace

    env, obs, trace = episode()
    assert trace == [
        (0, 1, 0.0),
        (1, 2, 0.0, 0.0),  # agent 0 decided, no time passed
        (0, 0, 1.0, pytest.approx(10 / 30)),  # v0 idle 10 ticks at its arrival
        (0, 1, 2.0, pytest.approx(20 / 30)),  # v1: 20 ticks, then 0 for the second visitor
    ]
    assert env.sim.log == [(0, 1, 0), (0, 2, 1), (10, 0, 0), (20, 1, 0), (20, 1, 1)]
    assert env.sim.arrival_idleness == [0, 0, 10, 20, 0]
    # agent 1 stands at 1 too, waiting its turn; both neighbours (0 and 2) are empty
    assert env.sim.present[1] == 2
    assert list(obs["agents_at"]) == [0.0] * 8
    _, _, _, _, info = env.step(E)  # agent 0 leaves; agent 1 decides at the same tick
    assert (info["agent"], info["vertex"], info["time"]) == (1, 1, 2.0)
    # the same on every run
    for _ in range(3):
        env2, _, trace2 = episode()
        assert trace2 == trace and env2.sim.log == env.sim.log[:5]


def test_simultaneous_arrivals_seeded_runs_repeat():
    def episode(seed):
        env = TopoPatrolEnv(
            map=cycle_graph(), n_agents=3, start="random", horizon=60.0, reward="idleness"
        )
        rng = np.random.default_rng(seed)
        _, info = env.reset(seed=seed)
        out, truncated = [], False
        while not truncated:
            a = int(rng.choice(np.flatnonzero(info["action_mask"])))
            _, r, _, truncated, info = env.step(a)
            out.append((a, r, info["agent"], info["vertex"], info["time"]))
        return out, list(env.sim.log), info["metrics"]

    for seed in range(3):
        first = episode(seed)
        assert episode(seed) == first
        log = first[1]
        # simultaneous arrivals do happen here (all weights are multiples of 10 ticks) and are
        # logged in agent-id order within a tick
        later = [t for t, _, _ in log if t > 0]
        assert len(set(later)) < len(later)
        assert log == sorted(log, key=lambda row: (row[0], row[2]))


# ---- return == -AGI / idleness_scale ---------------------------------------------------------
def play_random(env, seed):
    rng = np.random.default_rng(seed)
    _, info = env.reset(seed=seed)
    total, truncated, steps = 0.0, False, 0
    while not truncated:
        legal = np.flatnonzero(env.unwrapped.action_masks())
        assert np.array_equal(legal, np.flatnonzero(info["action_mask"]))
        _, r, _, truncated, info = env.step(int(rng.choice(legal)))
        total += r
        steps += 1
    return total, info, steps


@pytest.mark.parametrize(
    "make",
    [
        lambda: TopoPatrolEnv(map=line_graph(), start=[0], horizon=10.0, reward="idleness"),
        lambda: TopoPatrolEnv(
            map=line_graph(), n_agents=2, start=[0, 2], horizon=12.34, reward="idleness"
        ),
        lambda: TopoPatrolEnv(
            map=cycle_graph(), n_agents=2, start=[1, 3], horizon=77.0, reward="idleness"
        ),
        lambda: TopoPatrolEnv(
            map=cycle_graph(), n_agents=4, start=[0, 1, 2, 3], speed=0.7, reward="idleness"
        ),
        lambda: TopoPatrolEnv(map="office", n_agents=3, horizon=300.0, reward="idleness"),
    ],
    ids=["line-1", "line-2-odd-horizon", "cycle-2", "cycle-4-speed0.7", "office-3"],
)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_return_is_minus_agi_over_scale(make, seed):
    env = make()
    total, info, steps = play_random(env, seed)
    assert steps > 1
    agi = info["metrics"]["agi"]
    assert agi > 0
    assert info["time"] == pytest.approx(env.horizon, rel=1e-12)
    assert total == pytest.approx(-agi / env.unwrapped.idleness_scale, rel=1e-9)
    assert env.incremental_metrics()["agi"] == pytest.approx(agi, rel=1e-9)


def test_return_through_gym_make():
    import gymnasium as gym

    import topo_gym  # noqa: F401 - registers TopoPatrol-v0

    env = gym.make("TopoPatrol-v0", map="office", n_agents=3, horizon=300.0, reward="idleness")
    total, info, _ = play_random(env, 7)
    assert total == pytest.approx(-info["metrics"]["agi"] / env.unwrapped.idleness_scale, rel=1e-9)


# ---- illegal actions --------------------------------------------------------------------------
def nearest_by_angle(legal: set[int], a: int) -> int:
    """The legal direction nearest in angle to ``a``; a tie goes to the clockwise one."""
    if a in legal:
        return a
    best = min(min((b - a) % 8, (a - b) % 8) * 45 for b in legal)
    tied = [b for b in legal if min((b - a) % 8, (a - b) % 8) * 45 == best]
    if len(tied) == 1:
        return tied[0]
    # two candidates, one each side: keep the one reached turning clockwise from a
    (cw,) = [b for b in tied if 0 < (b - a) % 8 < 4]
    return cw


def test_nearest_table_is_nearest_in_angle_ties_clockwise():
    masks = np.array([[(m >> k) & 1 for k in range(8)] for m in range(1, 256)], dtype=bool)
    got = Layout._nearest_table(masks)
    for mask, row in zip(masks, got, strict=True):
        legal = set(np.flatnonzero(mask).tolist())
        assert [int(x) for x in row] == [nearest_by_angle(legal, a) for a in range(8)], legal


def test_rederived_slots_take_the_nearest_free_slot_ties_clockwise():
    """A vertex listing a direction twice gets its slots from the bearings, with the same
    tie rule as the nearest legal slot: vertex 0 has two neighbours due south (S, 180
    degrees); the first takes S, the second SE and SW tie at 45 degrees: SW, clockwise."""
    vertices = [Vertex(0, 50.0, 50.0), Vertex(1, 50.0, 60.0), Vertex(2, 50.0, 70.0)]
    vertices[0].neighbors = [Neighbor(1, "S", 10), Neighbor(2, "S", 20)]
    vertices[1].neighbors = [Neighbor(0, "N", 10)]
    vertices[2].neighbors = [Neighbor(0, "N", 20)]
    edges = [Edge(0, 1, 10, 10.0, 0, 0), Edge(0, 2, 20, 20.0, 1, 0)]
    graph = TopoGraph(vertices, edges, MapInfo(100, 100, 0.1))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        lay = Layout(graph, "twice")
    assert [str(w.message) for w in caught] == [
        "twice: vertices [0] list a direction twice; their slots were re-derived from "
        "the neighbours' bearings"
    ]
    assert lay.rederived == [0]
    assert lay.slot_neighbor[0] == [-1, -1, -1, -1, 1, 2, -1, -1]
    assert lay.slot_weight[0] == [0, 0, 0, 0, 10, 20, 0, 0]


def test_nearest_on_an_east_west_vertex():
    # vertex 1 of the line has only W (to 0, 10 ticks) and E (to 2, 20 ticks).
    # N is 90 degrees from both: the tie goes clockwise (N -> NE -> E), so E;
    # S likewise goes clockwise (S -> SW -> W), so W; NE, SE are 45 degrees from E; SW, NW from W.
    expected = {N: 2, NE: 2, E: 2, SE: 2, S: 0, SW: 0, W: 0, NW: 0}  # vertex reached
    for action, target in expected.items():
        env = TopoPatrolEnv(map=line_graph(), start=[1], horizon=10.0, reward="idleness")
        env.reset(seed=0)
        assert env.layout.nearest_legal[1][action] == (E if target == 2 else W)
        _, _, _, _, info = env.step(action)
        assert info["vertex"] == target, DIRECTIONS[action]
        assert info["time"] == pytest.approx(2.0 if target == 2 else 1.0)


def test_nearest_on_a_north_south_vertex():
    p = [(5, 5), (5, 15), (5, 25)]  # 0 above 1 above 2
    graph = build_graph(
        p, [(0, 1, route(p[0], p[1])), (1, 2, route(p[1], p[2]))], MapInfo(10, 30, 0.1)
    )
    assert table(graph)[1] == [(0, "N", 10), (2, "S", 10)]
    # E (90 deg) is 90 deg from N and S: clockwise from E is SE, S -> S (vertex 2);
    # W: clockwise from W is NW, N -> N (vertex 0).
    for action, target in {E: 2, W: 0, NE: 0, NW: 0, SE: 2, SW: 2}.items():
        env = TopoPatrolEnv(map=graph, start=[1], horizon=10.0, reward="idleness")
        env.reset(seed=0)
        _, _, _, _, info = env.step(action)
        assert info["vertex"] == target, DIRECTIONS[action]


def test_illegal_action_raise_lists_legal_directions():
    env = TopoPatrolEnv(
        map=line_graph(), start=[1], horizon=10.0, illegal_action="raise", reward="idleness"
    )
    env.reset(seed=0)
    for action in (N, NE, SE, S, SW, NW, np.int64(0)):
        with pytest.raises(ValueError, match=r"legal: E, W \(indices \[2, 6\]\)") as err:
            env.step(action)
        assert "vertex 1" in str(err.value)
    # nothing moved: the state is as after reset, and a legal action works
    assert env.sim.tick == 0 and env.sim.log == [(0, 1, 0)]
    _, _, _, _, info = env.step(E)
    assert (info["vertex"], info["time"]) == (2, pytest.approx(2.0))
    with pytest.raises(ValueError, match=r"legal: W\b"):
        env.step(E)  # vertex 2 has only W


def test_out_of_range_action_raises_even_with_nearest():
    env = TopoPatrolEnv(map=line_graph(), start=[1], horizon=10.0, reward="idleness")
    env.reset(seed=0)
    for action in (-1, 8, 100):
        with pytest.raises(ValueError, match="legal"):
            env.step(action)


# ---- a million decisions: exact clock, no drift ------------------------------------------------
def segment_square_sum(log, n, end):
    """Exact 2 x integral of summed idleness (ticks^2) from a log: sum of segment lengths^2."""
    last = [0] * n
    total = 0
    for t, v, _ in log:
        total += (t - last[v]) ** 2
        last[v] = t
    return total + sum((end - lv) ** 2 for lv in last)


def drive(env, decisions, seed):
    """``decisions`` random legal decisions straight on the simulator (env.step is ~50 us)."""
    sim = env.unwrapped.sim
    lay = env.unwrapped.layout
    legal = [[k for k in range(8) if lay.mask[v][k]] for v in range(lay.n_vertices)]
    weights = lay.slot_weight
    picks = np.random.default_rng(seed).integers(0, 8 * 7 * 5, size=decisions).tolist()
    walked = [0] * sim.n_agents  # sum of the weights each agent chose
    current, depart, needs, advance = sim.current, sim.depart, sim.needs_decision, sim.advance
    position = sim.position
    for p in picks:
        a = current()
        v = position[a]
        opts = legal[v]
        k = opts[p % len(opts)]
        walked[a] += weights[v][k]
        depart(a, k)
        while not needs():
            advance()
    return walked


@pytest.mark.slow
@pytest.mark.parametrize(
    "n_agents, weights, starts",
    [(1, (3, 7), [1]), (2, (7, 13), [0, 2])],
    ids=["1-agent", "2-agents"],
)
def test_million_decisions_keep_time_exact(n_agents, weights, starts):
    w01, w12 = weights
    p = [(0, 2), (w01, 2), (w01 + w12, 2)]
    graph = build_graph(
        p, [(0, 1, route(p[0], p[1])), (1, 2, route(p[1], p[2]))], MapInfo(25, 5, 0.1)
    )
    env = TopoPatrolEnv(map=graph, n_agents=n_agents, start=starts, horizon=1e9, reward="idleness")
    env.reset(seed=0)
    sim = env.sim
    walked = drive(env, 10**6, seed=n_agents)
    assert sum(walked) > 10**6
    if n_agents == 1:
        # the clock is exactly the sum of the chosen weights (an int, not a float)
        assert type(sim.tick) is int and sim.tick == walked[0]
    else:
        # each agent's (next) arrival is exactly the sum of what it chose; the clock stands at
        # the arrival of the agent deciding now
        assert sim.arrival == walked
        assert type(sim.tick) is int and sim.tick == walked[sim.current()]
    # every decision made so far has been followed by its arrival, except for moving agents
    assert len(sim.log) == n_agents + 10**6 - sum(sim.moving)
    assert all(type(t) is int for t, _, _ in sim.log[-10:])
    # one more decision through the env: its time is tick * seconds_per_tick, exactly
    a = int(np.flatnonzero(env.action_masks())[0])
    _, _, _, truncated, info = env.step(a)
    assert not truncated
    assert info["time"] == sim.tick * env.seconds_per_tick
    assert info["time"] == pytest.approx(sim.tick / 10, rel=1e-15)
    # the incremental integral is exact: equal to the one summed from the log, as integers
    n = env.layout.n_vertices
    assert type(sim.integral2) is int
    assert sim.integral2 == segment_square_sum(sim.log, n, sim.tick)
    inc = env.incremental_metrics()
    ref = compute_metrics(sim.log, n, sim.tick, env.seconds_per_tick)
    assert set(inc) == set(ref) == set(METRIC_NAMES)
    for name in METRIC_NAMES:
        assert inc[name] == pytest.approx(ref[name], rel=1e-9, abs=1e-9), name
    # every visit but the first one of each of the 3 vertices is scored
    assert inc["visits"] == ref["visits"] == len(sim.log) - n
