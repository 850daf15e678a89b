"""Patrolling metrics from a visit log (usable outside the env).

Names (used everywhere: env info, results tables):

- ``agi``: average graph idleness, the time average over [warmup, horizon] of
  IGI(t), the mean idleness over vertices; ``wi``: worst idleness, the max over
  the same window of IWI(t), the max idleness over vertices. Idleness of a
  vertex = time since its last visit; at t = 0 every vertex has idleness 0.
- patrolling_sim's monitor figures: a visit scores ``t - last_visit`` and the
  first visit of each vertex is not scored; only visits at t >= warmup score.
  ``avg_idleness`` (mean over vertices of each vertex's average interval; a
  vertex with no scored visit contributes 0), ``worst_avg_idleness`` (max),
  ``stddev_idleness`` (population std of those averages),
  ``median_idleness``; ``min_interval``, ``mean_interval``,
  ``stddev_interval``, ``max_interval`` over all scored intervals;
  ``visits`` (scored visits), ``avg_visits`` (per vertex) and ``cycles``
  (complete patrol cycles: the fewest scored visits of any vertex).
- ``never_visited``: vertices no agent reached in the whole episode (a start counts as
  a visit). Such a vertex's idleness grows from 0 to the horizon, so WI equals the
  horizon, while it adds 0 to ``avg_idleness`` and its relatives: a run with
  ``never_visited > 0`` can have a small ``avg_idleness`` and a huge AGI
  (see docs/metrics.md).

Times are in seconds: ticks x ``seconds_per_tick``.
"""

from __future__ import annotations

import numpy as np

METRIC_NAMES = (
    "agi",
    "wi",
    "avg_idleness",
    "worst_avg_idleness",
    "stddev_idleness",
    "median_idleness",
    "min_interval",
    "mean_interval",
    "stddev_interval",
    "max_interval",
    "visits",
    "avg_visits",
    "cycles",
    "never_visited",
)


def compute_metrics(
    log,
    n_vertices: int,
    horizon_ticks: float,
    seconds_per_tick: float,
    warmup_ticks: float = 0,
) -> dict[str, float]:
    """Every metric of the module docstring from ``log`` rows (tick, vertex, agent).

    The log must be in time order and stop at or before ``horizon_ticks``.
    """
    if not 0 <= warmup_ticks < horizon_ticks:
        raise ValueError(
            f"warmup ({warmup_ticks} ticks) must be >= 0 and below the horizon ({horizon_ticks})"
        )
    rows = np.asarray(log, dtype=np.int64).reshape(-1, 3)
    ticks, vertices = rows[:, 0], rows[:, 1]
    n = n_vertices
    # ---- idleness curves: per vertex, segments [start, end) with last visit = start
    order = np.lexsort((ticks, vertices))
    vt, vv = ticks[order].astype(np.float64), vertices[order]
    # every vertex also "starts" at t = 0 (idleness 0 there)
    starts = np.concatenate([np.zeros(n), vt])
    owners = np.concatenate([np.arange(n), vv])
    o2 = np.lexsort((starts, owners))
    starts, owners = starts[o2], owners[o2]
    ends = np.empty_like(starts)
    ends[:-1] = starts[1:]
    last_of_vertex = np.r_[owners[1:] != owners[:-1], True]
    ends[last_of_vertex] = horizon_ticks
    a = np.maximum(starts, warmup_ticks)
    b = np.minimum(ends, horizon_ticks)
    live = b > a
    integral = np.sum(((b - starts) ** 2 - (a - starts) ** 2)[live]) / 2.0
    window = horizon_ticks - warmup_ticks
    agi = integral / (n * window)
    wi = float(np.max((b - starts)[live])) if live.any() else 0.0
    # ---- monitor: intervals between successive visits of a vertex
    same = np.r_[False, vv[1:] == vv[:-1]]
    intervals = np.zeros(len(vt))
    intervals[1:] = vt[1:] - vt[:-1]
    scored = same & (vt >= warmup_ticks)
    iv, ivert = intervals[scored], vv[scored]
    count = np.bincount(ivert, minlength=n).astype(np.float64)
    total = np.bincount(ivert, weights=iv, minlength=n)
    per_vertex = np.divide(total, count, out=np.zeros(n), where=count > 0)
    out = {
        "agi": float(agi),
        "wi": wi,
        "avg_idleness": float(per_vertex.mean()),
        "worst_avg_idleness": float(per_vertex.max()),
        "stddev_idleness": float(per_vertex.std()),
        "median_idleness": float(np.median(per_vertex)),
        "min_interval": float(iv.min()) if len(iv) else 0.0,
        "mean_interval": float(iv.mean()) if len(iv) else 0.0,
        "stddev_interval": float(iv.std()) if len(iv) else 0.0,
        "max_interval": float(iv.max()) if len(iv) else 0.0,
    }
    out = {k: v * seconds_per_tick for k, v in out.items()}
    out["visits"] = int(len(iv))
    out["avg_visits"] = float(len(iv)) / n
    out["cycles"] = int(count.min())
    out["never_visited"] = int(n - len(np.unique(vertices)))
    return out


def metrics_from_sim(sim, horizon_ticks: float, seconds_per_tick: float) -> dict[str, float]:
    """The same figures over [``sim.warmup_ticks``, ``horizon_ticks``] from the simulator's
    incremental O(V) bookkeeping (no visit log needed); ``horizon_ticks`` is the clock now."""
    n = sim.n
    counts = np.asarray(sim.scored_count, dtype=np.int64)
    sums = np.asarray(sim.interval_sum, dtype=np.float64)
    per_vertex = np.divide(sums, counts, out=np.zeros(n), where=counts > 0)
    total_visits = int(counts.sum())
    int_sum = sum(sim.interval_sum)
    int_sumsq = sum(sim.interval_sumsq)
    mean_iv = int_sum / total_visits if total_visits else 0.0
    # exact integer numerator: n * sum(x^2) - (sum x)^2
    var_iv = (
        (total_visits * int_sumsq - int_sum * int_sum) / total_visits**2 if total_visits else 0.0
    )
    window = horizon_ticks - sim.warmup_ticks
    out = {
        "agi": sim.integral2_scored / (2.0 * n * window) if window > 0 else 0.0,
        "wi": float(sim.worst_scored),
        "avg_idleness": float(per_vertex.mean()),
        "worst_avg_idleness": float(per_vertex.max()),
        "stddev_idleness": float(per_vertex.std()),
        "median_idleness": float(np.median(per_vertex)),
        "min_interval": float(sim.interval_min or 0),
        "mean_interval": mean_iv,
        "stddev_interval": float(np.sqrt(max(var_iv, 0.0))),
        "max_interval": float(sim.interval_max),
    }
    out = {k: v * seconds_per_tick for k, v in out.items()}
    out["visits"] = total_visits
    out["avg_visits"] = total_visits / n
    out["cycles"] = int(counts.min())
    out["never_visited"] = int(np.count_nonzero(np.asarray(sim.visit_count) == 0))
    return out
