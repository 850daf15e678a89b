"""Evaluation grid: maps x team sizes x policies x seeds, one episode each.

Every run builds ``TopoPatrol-v0`` with the same seeded start positions for
every policy (``start="spread"``, seeded by the run's seed), so policies are
compared from the same places. Each map is resolved once per evaluation (a ROS
YAML or image is extracted once) and handed to the runs. Rows are appended to
``results.csv`` as runs finish, with their IGI curves in ``curves.jsonl`` (an
interrupted grid keeps what finished; ``resume=True`` skips it, see
:mod:`agents.evaluation.store`), runs are executed by a :class:`Backend` (by default
:class:`ProcessPool`, the standard library's process pool over the CPU cores; Ray
past one machine, :mod:`agents.evaluation.ray_backend`), and at the end
``results.json`` (rows, curves, provenance), ``results.md`` (tables with 95 %
confidence intervals and lower bounds) and plots are written
(:mod:`agents.evaluation.report`).
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import time
from collections.abc import Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np
from tqdm import tqdm

from agents.seeds import check_evaluation_seeds
from agents.strategies import POLICIES, Policy, make_policy
from extraction.bundled import MAPS_DIR, bundled_names
from topo_base.config import is_integer
from topo_gym.env import TopoPatrolEnv
from topo_gym.maps import MapSource, resolve

from .report import write_reports
from .store import (
    CSV_COLUMNS,
    KEY_COLUMNS,
    ResultsWriter,
    csv_curve,
    csv_row,
    key_of_row,
    load_finished,
)

#: the grid's settings when neither the call nor the suite gives them (topo-eval's too)
DEFAULTS = {"seeds": 3, "horizon": 1800.0, "warmup": 0.0, "speed": 1.0}
CURVE_POINTS = 60


@dataclass(frozen=True)
class Job:
    map: str
    n_agents: int
    policy: str
    seed: int
    horizon: float
    warmup: float
    speed: float

    def key(self) -> tuple:
        """The run's key: its values of :data:`agents.evaluation.store.KEY_COLUMNS`."""
        return tuple(getattr(self, k) for k in KEY_COLUMNS)


def map_identity(m: str) -> str:
    """What tells two spellings of one map apart: a file's resolved path, and for a
    bundled map (its name or its .yaml, .graph or .json) its folder."""
    path = Path(m)
    if not path.exists():
        return str(MAPS_DIR / m) if m in bundled_names() else m
    p = path.resolve()
    folder = p.parent
    if (
        folder.parent == MAPS_DIR
        and p.stem == folder.name
        and p.suffix.lower() in (".yaml", ".graph", ".json")
    ):
        return str(folder)
    return str(p)


def check_unique(where: str, values, what: str, identity=None) -> None:
    """ValueError if ``values`` gives one twice (as ``identity`` tells): a repeated
    map, team size, policy or seed would be run twice and counted as two samples."""
    seen = {}
    for v in values:
        key = identity(v) if identity is not None else v
        if key in seen:
            if seen[key] == v:
                raise ValueError(f"{where} gives {v!r} twice; give each {what} once")
            raise ValueError(
                f"{where} gives {seen[key]!r} and {v!r}, the same {what}; give it once"
            )
        seen[key] = v


def policy_of(spec: str) -> Policy:
    """A policy from a grid's spec: a strategy name, or ``ppo:PATH``."""
    if spec.startswith("ppo:"):
        return make_policy("ppo", path=spec[len("ppo:") :])
    return make_policy(spec)


def run_job(job: Job, source: MapSource) -> dict:
    """One episode on ``source`` (``job.map`` resolved); returns its row (CSV columns)
    plus the IGI curve."""
    t0 = time.perf_counter()
    policy = policy_of(job.policy)
    env = TopoPatrolEnv(
        map=source,
        n_agents=job.n_agents,
        speed=job.speed,
        horizon=job.horizon,
        warmup=job.warmup,
        start="spread",
        observation=getattr(policy, "observation", "local"),
    )
    obs, info = env.reset(seed=job.seed)
    policy.reset(env, job.seed)
    truncated = False
    while not truncated:
        obs, _, _, truncated, info = env.step(policy.act(obs, info))
    row = {
        "map": job.map,
        "n_agents": job.n_agents,
        "policy": job.policy,
        "seed": job.seed,
        **{k: info["metrics"][k] for k in CSV_COLUMNS if k in info["metrics"]},
        "speed": job.speed,
        "horizon": job.horizon,
        "warmup": job.warmup,
        "wall_s": round(time.perf_counter() - t0, 4),
    }
    row["curve"] = igi_curve(
        env.sim.log, env.layout.n_vertices, env.horizon_ticks, env.seconds_per_tick
    )
    return row


def igi_curve(log, n: int, horizon_ticks: float, spt: float, points: int = CURVE_POINTS) -> list:
    """IGI (s) at ``points`` evenly spaced times in (0, horizon]."""
    times = np.linspace(horizon_ticks / points, horizon_ticks, points)
    out = []
    last = np.zeros(n, dtype=np.int64)
    total = 0
    i = 0
    for t in times:
        while i < len(log) and log[i][0] <= t:
            tick, v, _ = log[i]
            total += tick - last[v]
            last[v] = tick
            i += 1
        out.append(float((n * t - total) / n * spt))
    return out


def validate(
    maps: list[str],
    teams: list[int],
    policies: list[str],
    speed: float,
    horizon: float,
    warmup: float,
) -> dict[str, MapSource]:
    """Check every map, team size, policy and setting before any run starts (and before
    anything is written): one env per map and team size, every model loaded once and
    its observations checked against those envs. Returns each map resolved (once: the
    graph to patrol; the grid under it is not needed)."""
    learned = {}
    for p in policies:
        name = "ppo" if p.startswith("ppo:") else p
        if name not in POLICIES or name == "ppo":
            learned[p] = policy_of(p)  # raises with the list of names / the missing model
    modes = sorted({"local"} | {policy.observation for policy in learned.values()})
    sources = {}
    for m in maps:
        try:
            source = resolve(m)
        except ValueError as exc:
            raise ValueError(f"map {m}: {exc}") from None
        sources[m] = MapSource(source.name, source.graph, None)
        graph = source.graph
        for k in teams:
            if not 1 <= k <= graph.n_vertices:
                raise ValueError(
                    f"team of {k} agents does not fit map {m} ({graph.n_vertices} vertices)"
                )
            for mode in modes:
                try:
                    env = TopoPatrolEnv(
                        map=graph,
                        n_agents=k,
                        speed=speed,
                        horizon=horizon,
                        warmup=warmup,
                        start="spread",
                        observation=mode,
                    )
                except ValueError as exc:
                    raise ValueError(f"map {m}, {k} agents: {exc}") from None
                for policy in learned.values():
                    if policy.observation == mode:
                        policy.check_env(env, f"map {m} with {k} agents")
    return sources


def evaluate(
    maps: Iterable[str],
    teams: Iterable[int],
    policies: Iterable[str],
    seeds: int | Iterable[int] = DEFAULTS["seeds"],
    horizon: float = DEFAULTS["horizon"],
    warmup: float = DEFAULTS["warmup"],
    speed: float = DEFAULTS["speed"],
    out_dir: str | os.PathLike | None = None,
    resume: bool = False,
    workers: int | None = None,
    progress: bool = True,
    config: dict | None = None,
    backend: Backend | None = None,
) -> list[dict]:
    """Run the grid and return one row per (map, team size, policy, seed).

    With ``out_dir``, rows are appended to ``out_dir/results.csv`` as they finish
    and the JSON, markdown and plots are written at the end; ``resume`` keeps
    the rows already there and runs only the missing ones. ``backend`` runs the
    jobs (default: ``ProcessPool(workers)``); every backend gives the same rows.
    """
    maps, teams, policies = [str(m) for m in maps], [int(k) for k in teams], list(policies)
    seed_list = list(range(seeds)) if isinstance(seeds, int) else [int(s) for s in seeds]
    if not maps or not teams or not policies or not seed_list:
        raise ValueError("evaluate needs at least one map, team size, policy and seed")
    check_unique("maps", maps, "map", map_identity)
    check_unique("agents", teams, "team size")
    check_unique("policies", policies, "policy")
    check_unique("seeds", seed_list, "seed")
    check_evaluation_seeds(seed_list)
    if workers is not None and not (is_integer(workers) and workers >= 1):
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    sources = validate(maps, teams, policies, speed, horizon, warmup)
    if backend is None:
        backend = ProcessPool(workers)
    jobs = [
        Job(m, k, p, s, float(horizon), float(warmup), float(speed))
        for m in maps
        for k in teams
        for p in policies
        for s in seed_list
    ]
    out = Path(out_dir) if out_dir is not None else None
    rows: list[dict] = []
    curves: dict[tuple, list] = {}
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        rows, curves = load_finished(out, jobs, resume)
    done = {key_of_row(r) for r in rows}
    todo = [j for j in jobs if j.key() not in done]
    writer = ResultsWriter(out, resume) if out is not None else None
    bar = tqdm(total=len(todo), unit="run", file=sys.stderr, disable=not (progress and todo))
    try:
        with closing(backend.run(todo, sources)) as finished:
            for measured in finished:  # rounded once: a resumed grid reads the same numbers
                curve = csv_curve(measured.pop("curve"))
                row = csv_row(measured)
                curves[key_of_row(row)] = curve
                rows.append(row)
                if writer is not None:
                    writer.write(row, curve)
                bar.update(1)
    finally:
        bar.close()
        if writer is not None:
            writer.close()
    rows.sort(
        key=lambda r: (
            maps.index(r["map"]) if r["map"] in maps else 0,
            r["n_agents"],
            policies.index(r["policy"]) if r["policy"] in policies else 0,
            r["seed"],
        )
    )
    if out is not None:
        if config is None:
            config = {
                "maps": maps,
                "agents": teams,
                "policies": policies,
                "seeds": seed_list,
                "horizon": horizon,
                "warmup": warmup,
                "speed": speed,
            }
        write_reports(
            out,
            rows,
            curves,
            sources,
            teams,
            policies,
            float(speed),
            float(horizon),
            float(warmup),
            config,
        )
    return rows


class Backend(Protocol):
    """What executes a grid's jobs: ``run(jobs, sources)`` yields each job's row (what
    :func:`run_job` returns, its curve included) as the job finishes, in any order, and
    raises a job's exception; closing the iterator before the end (an error, Ctrl-C)
    stops the jobs not yet finished. ``sources`` holds every job's map, resolved."""

    def run(self, jobs: list[Job], sources: dict[str, MapSource]) -> Iterator[dict]: ...


@dataclass(frozen=True)
class ProcessPool:
    """The jobs in this process (one worker, or one job) or in a pool of ``workers``
    processes (default: one per CPU core)."""

    workers: int | None = None

    def run(self, jobs: list[Job], sources: dict[str, MapSource]) -> Iterator[dict]:
        return _run_all(jobs, sources, self.workers)


def _run_all(jobs: list[Job], sources: dict[str, MapSource], workers: int | None):
    workers = workers if workers is not None else (os.cpu_count() or 1)
    if workers <= 1 or len(jobs) <= 1:
        for j in jobs:
            yield run_job(j, sources[j.map])
        return
    learned = any(j.policy.startswith("ppo:") for j in jobs)
    # The models were loaded here to check them, which starts torch's OpenMP threads;
    # forked workers would then deadlock in torch, so workers of a grid with models
    # are spawned (a fresh interpreter) and use one torch thread each. Every worker
    # gets the resolved maps once, when it starts.
    pool = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn") if learned else None,
        initializer=_start_worker,
        initargs=(sources, learned),
    )
    with pool:
        futures = [pool.submit(_run_in_worker, j) for j in jobs]
        try:
            for f in as_completed(futures):
                yield f.result()
        except BaseException:
            for f in futures:
                f.cancel()
            raise


#: a worker process's resolved maps (set by _start_worker)
_worker_sources: dict[str, MapSource] = {}


def _start_worker(sources: dict[str, MapSource], one_torch_thread: bool) -> None:
    _worker_sources.clear()
    _worker_sources.update(sources)
    if one_torch_thread:
        import torch

        torch.set_num_threads(1)


def _run_in_worker(job: Job) -> dict:
    return run_job(job, _worker_sources[job.map])


__all__ = ["DEFAULTS", "Backend", "Job", "ProcessPool", "evaluate", "run_job"]
