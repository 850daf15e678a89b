"""The patrolling simulator core: event driven, exact integer clock, no Gymnasium.

Time counts pixel steps: an agent crosses an edge of ``weight_px`` in exactly
``weight_px`` ticks, and one tick lasts ``resolution / speed`` seconds. All
bookkeeping is incremental so one decision costs O(1) in the number of
vertices:

- the sum of last-visit ticks gives the idleness integral in closed form
  (exact Python integers: no drift however long the run);
- the vertices are kept in a linked list ordered by last visit (a visit moves
  a vertex to the tail), so the oldest one, hence the worst idleness, is the
  head;
- per-vertex interval counts and sums give patrolling_sim's monitor figures;
- the integral, the worst idleness and the monitor's intervals are also kept
  from ``warmup_ticks`` on, so every metric over [warmup, now] comes from O(V)
  state: the visit log (``keep_log``) is optional.
"""

from __future__ import annotations

import heapq

import numpy as np

from .layout import Layout


class PatrolSim:
    """State of a patrol on a :class:`Layout`; agents decide one at a time.

    Usage: ``reset(starts)`` (then ``started`` is True); while ``needs_decision()``,
    ``agent = current()``, read the state, ``depart(agent, slot)``; then ``advance()``
    moves the clock to the next arrival(s) (``next_event_tick()``, of agent
    ``next_arrival()``) and returns the integral of the summed idleness over the step.

    ``warmup_ticks``: ``integral2_scored``, ``worst_scored``, ``scored_count``
    and the ``interval_*`` counters cover [warmup, now] (``integral2`` and
    ``worst_idleness`` the whole episode).
    ``keep_log``: record every visit in ``log`` and ``arrival_idleness``
    (O(visits) memory); without it both stay empty and
    ``arrival_idleness_total`` still sums what the visits collected.
    """

    def __init__(
        self, layout: Layout, n_agents: int, warmup_ticks: float = 0, keep_log: bool = True
    ):
        self.layout = layout
        self.n_agents = n_agents
        self.n = layout.n_vertices
        self.warmup_ticks = warmup_ticks
        self.keep_log = keep_log
        self.started = False
        # the by-last-visit list in id order, copied at each reset: copying a list is far
        # cheaper than building its int objects again (V of them)
        self._prev0 = list(range(-1, self.n - 1))
        self._next0 = list(range(1, self.n)) + [-1]

    # ---- episode ----------------------------------------------------------
    def reset(self, starts: list[int]) -> None:
        n = self.n
        self.tick = 0
        self.last_visit = [0] * n  # shared table (communicating agents)
        self.own_last_visit = [[0] * n for _ in range(self.n_agents)]
        self.sum_last_visit = 0
        # linked list of vertices by last visit (head = oldest); -1 ends it
        self._prev = self._prev0.copy()
        self._next = self._next0.copy()
        self._head, self._tail = (0, n - 1) if n else (-1, -1)
        self.worst_idleness = 0  # WI so far, ticks
        self.integral2 = 0  # 2 x integral of summed idleness, ticks^2 (exact)
        self.worst_scored = 0  # WI over [warmup, now]
        self.integral2_scored = 0  # integral2 over [warmup, now]
        self.visit_count = [0] * n  # every visit, the start's included
        # monitor: intervals between successive visits ending at t >= warmup (a vertex's
        # first visit is not scored)
        self.scored_count = [0] * n
        self.interval_sum = [0] * n
        self.interval_sumsq = [0] * n
        self.interval_min: int | None = None
        self.interval_max = 0
        self.log: list[tuple[int, int, int]] = []  # (tick, vertex, agent), with keep_log
        self.arrival_idleness: list[int] = []  # each logged vertex's idleness before its visit
        self.arrival_idleness_total = 0  # the sum of every visit's, logged or not
        # agents: position (vertex), destination, arrival tick
        self.position = list(starts)
        self.destination = list(starts)
        self.moving = [False] * self.n_agents
        self.departed = [0] * self.n_agents
        self.arrival = [0] * self.n_agents
        self.heading = [0] * n  # agents whose destination is v (moving)
        self.present = [0] * n  # agents standing at v, waiting to decide
        self._events: list[tuple[int, int]] = [(0, a) for a in range(self.n_agents)]
        heapq.heapify(self._events)
        self._deciding: list[int] = []
        self.started = True
        self._arrive_due()

    def current(self) -> int:
        """The agent that decides now (lowest id among those standing at a vertex)."""
        return self._deciding[0]

    def depart(self, agent: int, slot: int) -> int:
        """Send ``agent`` along edge ``slot`` of its vertex; returns the destination."""
        v = self.position[agent]
        lay = self.layout
        u = lay.slot_neighbor[v][slot]
        self._deciding.remove(agent)
        self.present[v] -= 1
        self.destination[agent] = u
        self.departed[agent] = self.tick
        self.arrival[agent] = self.tick + lay.slot_weight[v][slot]
        self.heading[u] += 1
        self.moving[agent] = True
        heapq.heappush(self._events, (self.arrival[agent], agent))
        return u

    def needs_decision(self) -> bool:
        """Whether an agent stands at a vertex waiting to decide (``current()``)."""
        return bool(self._deciding)

    def next_event_tick(self) -> int:
        """The tick of the next arrival."""
        return self._events[0][0]

    def next_arrival(self) -> int | None:
        """The agent that arrives next (lowest id among those arriving at the same tick),
        None if no agent is on its way."""
        return self._events[0][1] if self._events else None

    def advance(self, until: float | None = None) -> int:
        """Move the clock to the next arrival (or to ``until`` if that comes first).

        Returns 2 x the integral over the elapsed time of the summed idleness
        (ticks^2, an exact integer when ``until`` is an integer).
        """
        t_next = self._events[0][0]
        if until is not None and t_next >= until:
            return self._move_clock(until)
        gained = self._move_clock(t_next)
        self._arrive_due()
        return gained

    # ---- internals ----------------------------------------------------------
    def _move_clock(self, t_new) -> int:
        t0 = self.tick
        if t_new == t0:
            return 0
        n = self.n
        s = self.sum_last_visit
        # sum_v (t - lv_v) integrated over [t0, t_new], times 2
        gained = n * (t_new * t_new - t0 * t0) - 2 * s * (t_new - t0)
        self.integral2 += gained
        self.tick = t_new
        worst = t_new - self.last_visit[self._head]
        if worst > self.worst_idleness:
            self.worst_idleness = worst
        w = self.warmup_ticks
        if t_new > w:
            if t0 >= w:
                self.integral2_scored += gained
            else:  # the step crosses the warm-up's end: score its part after it
                self.integral2_scored += n * (t_new * t_new - w * w) - 2 * s * (t_new - w)
            if worst > self.worst_scored:
                self.worst_scored = worst
        return gained

    def _arrive_due(self) -> None:
        events = self._events
        t = self.tick
        while events and events[0][0] == t:
            _, agent = heapq.heappop(events)
            v = self.destination[agent]
            if self.moving[agent]:
                self.heading[v] -= 1
                self.moving[agent] = False
            self.position[agent] = v
            self.present[v] += 1
            self._visit(v, agent)
            self._deciding.append(agent)
        self._deciding.sort()

    def _visit(self, v: int, agent: int) -> None:
        t = self.tick
        lv = self.last_visit[v]
        if self.visit_count[v] > 0 and t >= self.warmup_ticks:
            interval = t - lv
            self.scored_count[v] += 1
            self.interval_sum[v] += interval
            self.interval_sumsq[v] += interval * interval
            if self.interval_min is None or interval < self.interval_min:
                self.interval_min = interval
            if interval > self.interval_max:
                self.interval_max = interval
        self.visit_count[v] += 1
        self.sum_last_visit += t - lv
        self.last_visit[v] = t
        self.own_last_visit[agent][v] = t
        self.arrival_idleness_total += t - lv
        if self.keep_log:
            self.log.append((t, v, agent))
            self.arrival_idleness.append(t - lv)
        # move v to the tail of the by-last-visit list
        if self._tail != v:
            p, q = self._prev[v], self._next[v]
            if p >= 0:
                self._next[p] = q
            else:
                self._head = q
            self._prev[q] = p
            self._prev[v] = self._tail
            self._next[v] = -1
            self._next[self._tail] = v
            self._tail = v

    # ---- read-only views ------------------------------------------------------
    def idleness(self, v: int) -> int:
        """Shared idleness of ``v`` now, ticks."""
        return self.tick - self.last_visit[v]

    def idleness_all(self) -> np.ndarray:
        return self.tick - np.asarray(self.last_visit, dtype=np.int64)

    def own_idleness_all(self, agent: int) -> np.ndarray:
        return self.tick - np.asarray(self.own_last_visit[agent], dtype=np.int64)

    def instantaneous_worst(self) -> int:
        """IWI now, ticks (the oldest last visit is the list head)."""
        return self.tick - self.last_visit[self._head]

    def instantaneous_sum(self) -> int:
        """Sum of idleness over vertices now, ticks."""
        return self.n * self.tick - self.sum_last_visit
