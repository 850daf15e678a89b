"""Evaluation grid: maps x team sizes x policies x seeds, one episode each.

Every run builds ``TopoPatrol-v0`` with the same seeded start positions for
every policy (``start="spread"``, seeded by the run's seed), so policies are
compared from the same places. Rows are appended to ``results.csv`` as runs
finish, with their IGI curves in ``curves.jsonl`` (an interrupted grid keeps
what finished; ``resume=True`` skips it),
runs are spread over the CPU cores with the standard library's process pool,
and at the end ``results.json`` (rows, curves, provenance), ``results.md``
(tables with 95 % confidence intervals and lower bounds) and plots are written.
"""

from __future__ import annotations

import csv
import io
import json
import math
import multiprocessing
import os
import sys
import time
from collections.abc import Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from extraction.atomic import atomic_write_bytes
from extraction.yamlio import is_integer
from topo_gym.metrics import METRIC_NAMES

CSV_COLUMNS = (
    "map",
    "n_agents",
    "policy",
    "seed",
    *METRIC_NAMES,
    "speed",
    "horizon",
    "warmup",
    "wall_s",
)
KEY_COLUMNS = ("map", "n_agents", "policy", "seed", "speed", "horizon", "warmup")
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
        return (
            self.map,
            self.n_agents,
            self.policy,
            self.seed,
            self.speed,
            self.horizon,
            self.warmup,
        )


def map_identity(m: str) -> str:
    """What tells two spellings of one map apart: a file's resolved path, and for a
    bundled map (its name or its .yaml, .graph or .json) its folder."""
    from extraction.bundled import MAPS_DIR, bundled_names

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


def _policy(spec: str):
    from . import make_policy

    if spec.startswith("ppo:"):
        return make_policy("ppo", path=spec[len("ppo:") :])
    return make_policy(spec)


def run_job(job: Job) -> dict:
    """One episode; returns its row (CSV columns) plus the IGI curve."""
    from topo_gym.env import TopoPatrolEnv

    t0 = time.perf_counter()
    policy = _policy(job.policy)
    env = TopoPatrolEnv(
        map=job.map,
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


def _validate(
    maps: list[str],
    teams: list[int],
    policies: list[str],
    speed: float,
    horizon: float,
    warmup: float,
) -> None:
    """Check every map, team size, policy and setting before any run starts (and before
    anything is written): one env per map and team size, every model loaded once and
    its observations checked against those envs."""
    from topo_gym.env import TopoPatrolEnv
    from topo_gym.maps import resolve

    from . import POLICIES

    learned = {}
    for p in policies:
        name = "ppo" if p.startswith("ppo:") else p
        if name not in POLICIES or name == "ppo":
            policy = _policy(p)  # raises with the list of names / the missing model
            learned[p] = policy
    modes = sorted({"local"} | {policy.observation for policy in learned.values()})
    for m in maps:
        try:
            graph = resolve(m).graph
        except ValueError as exc:
            raise ValueError(f"map {m}: {exc}") from None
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


@dataclass
class _Finished:
    """What a results.csv holds: its whole rows, and ``text[:keep]``, the file without a
    partial last row (``keep == len(text)`` when it has none)."""

    rows: list[dict]
    text: str
    keep: int


def _parse_row(fields: list[str]) -> dict | None:
    """A results.csv row as typed values, or None if it is not one (a field missing or
    extra, text where a number goes)."""
    if len(fields) != len(CSV_COLUMNS):
        return None
    r = dict(zip(CSV_COLUMNS, fields, strict=True))
    if not r["map"] or not r["policy"]:
        return None
    try:
        r["n_agents"] = int(r["n_agents"])
        r["seed"] = int(r["seed"])
        for k in CSV_COLUMNS:
            if k not in ("map", "policy", "n_agents", "seed"):
                r[k] = float(r[k])
    except ValueError:
        return None
    return r


def _read_done(csv_path: Path) -> _Finished:
    """The finished rows of ``csv_path``. A partial last row (the file cut inside it, or
    ending without its newline) is left out, to be run again; a damaged header, a
    damaged row before the last or a run given twice is a ValueError naming the line."""
    if not csv_path.is_file():
        return _Finished([], "", 0)
    # surrogateescape: a multi-byte character cut by a partial last row is not an error,
    # and the bytes of the rows kept are written back as they were
    with csv_path.open(encoding="utf-8", errors="surrogateescape", newline="") as f:
        text = f.read()
    consumed = 0

    def lines():
        nonlocal consumed
        for line in io.StringIO(text, newline=""):
            consumed += len(line)
            yield line

    records = []  # (fields or None for a line csv cannot read, first line, end offset)
    reader = csv.reader(lines())
    first = 1
    while True:
        try:
            fields = next(reader)
        except StopIteration:
            break
        except csv.Error:
            fields = None
        if fields != []:  # blank lines are skipped
            records.append((fields, first, consumed))
        first = reader.line_num + 1
    if not records:
        return _Finished([], text, 0)
    header, _, header_end = records[0]
    if header != list(CSV_COLUMNS):
        raise ValueError(
            f"{csv_path}: line 1 is not the header of a topo-eval results.csv "
            f"({','.join(CSV_COLUMNS)}); it is damaged or from another version of "
            "topo-eval: use another folder"
        )
    terminated = text.endswith("\n")
    rows, keep, seen = [], header_end, {}
    for i, (fields, line, end) in enumerate(records[1:], start=2):
        last = i == len(records)
        r = _parse_row(fields) if fields is not None else None
        if last and (r is None or not terminated):
            break  # a half-written last line of an interrupted run: run it again
        if r is None:
            raise ValueError(
                f"{csv_path}: line {line} is not a whole row of the {len(CSV_COLUMNS)} "
                f"columns of its header; fix or delete that line, or use another folder"
            )
        key = _key_of_row(r)
        if key in seen:
            raise ValueError(
                f"{csv_path}: line {line} repeats the run of line {seen[key]} ({r['map']}, "
                f"{r['n_agents']} agents, {r['policy']}, seed {r['seed']}); delete one of them"
            )
        seen[key] = line
        rows.append(r)
        keep = end
    if len(records) == 1 and not terminated:
        keep = 0  # a header without its newline: written again
    return _Finished(rows, text, keep)


def _repair(finished: _Finished, csv_path: Path, curves_path: Path) -> None:
    """Rewrite (atomically) a results.csv without its partial last row, and a
    curves.jsonl without a partial last line, so that new lines are not glued on."""
    if finished.keep < len(finished.text):
        data = finished.text[: finished.keep].encode("utf-8", errors="surrogateescape")
        atomic_write_bytes(csv_path, data)
    if curves_path.is_file():
        data = curves_path.read_bytes()
        if data and not data.endswith(b"\n"):
            atomic_write_bytes(curves_path, data[: data.rfind(b"\n") + 1])


def _kept_rows(rows: list[dict], jobs: list[Job], csv_path: Path) -> list[dict]:
    """The finished rows a resumed grid reuses: those of its own jobs. Rows made with
    other settings (horizon, speed, warm-up) are refused, not mixed into one table."""
    settings = {(j.speed, j.horizon, j.warmup) for j in jobs}
    for r in rows:
        if (r["speed"], r["horizon"], r["warmup"]) not in settings:
            ((speed, horizon, warmup),) = settings
            raise ValueError(
                f"{csv_path}: its runs used horizon {r['horizon']:g} s, speed {r['speed']:g} m/s, "
                f"warmup {r['warmup']:g} s, not {horizon:g} s, {speed:g} m/s, {warmup:g} s; "
                "resume with the same settings or use another folder"
            )
    keys = {j.key() for j in jobs}
    return [r for r in rows if _key_of_row(r) in keys]


def _key_of_row(r: dict) -> tuple:
    return tuple(r[k] for k in KEY_COLUMNS)


def _read_curves(path: Path, keys: set[tuple]) -> dict[tuple, list]:
    """The IGI curves of ``keys`` kept in ``curves.jsonl`` (one run a line; a line cut
    short by an interrupted run is skipped)."""
    curves: dict[tuple, list] = {}
    if not path.is_file():
        return curves
    for line in path.read_text().splitlines():
        try:
            record = json.loads(line)
            key = tuple(record["key"])
            curve = record["igi"]
        except (ValueError, KeyError, TypeError):
            continue
        if key in keys:
            curves[key] = curve
    return curves


def evaluate(
    maps: Iterable[str],
    teams: Iterable[int],
    policies: Iterable[str],
    seeds: int | Iterable[int] = 3,
    horizon: float = 1800.0,
    warmup: float = 0.0,
    speed: float = 1.0,
    out_dir: str | os.PathLike | None = None,
    resume: bool = False,
    workers: int | None = None,
    progress: bool = True,
    config: dict | None = None,
) -> list[dict]:
    """Run the grid and return one row per (map, team size, policy, seed).

    With ``out_dir``, rows are appended to ``out_dir/results.csv`` as they finish
    and the JSON, markdown and plots are written at the end; ``resume`` keeps
    the rows already there and runs only the missing ones.
    """
    maps, teams, policies = [str(m) for m in maps], [int(k) for k in teams], list(policies)
    seed_list = list(range(seeds)) if isinstance(seeds, int) else [int(s) for s in seeds]
    if not maps or not teams or not policies or not seed_list:
        raise ValueError("evaluate needs at least one map, team size, policy and seed")
    check_unique("maps", maps, "map", map_identity)
    check_unique("agents", teams, "team size")
    check_unique("policies", policies, "policy")
    check_unique("seeds", seed_list, "seed")
    if workers is not None and not (is_integer(workers) and workers >= 1):
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    _validate(maps, teams, policies, speed, horizon, warmup)
    jobs = [
        Job(m, k, p, s, float(horizon), float(warmup), float(speed))
        for m in maps
        for k in teams
        for p in policies
        for s in seed_list
    ]
    out = Path(out_dir) if out_dir is not None else None
    rows: list[dict] = []
    csv_path = None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        csv_path = out / "results.csv"
        if resume:
            finished = _read_done(csv_path)
            rows = _kept_rows(finished.rows, jobs, csv_path)
            _repair(finished, csv_path, out / "curves.jsonl")
        elif csv_path.exists():
            raise ValueError(f"{csv_path} exists; pass resume=True (--resume) or another folder")
    done = {_key_of_row(r) for r in rows}
    todo = [j for j in jobs if j.key() not in done]
    curves: dict[tuple, list] = {}
    writer_file = curves_file = None
    if csv_path is not None:
        curves_path = out / "curves.jsonl"
        if resume:
            curves = _read_curves(curves_path, done)
        new = not csv_path.exists() or csv_path.stat().st_size == 0
        writer_file = csv_path.open("a", encoding="utf-8", newline="")
        curves_file = curves_path.open("a" if resume else "w")
        writer = csv.DictWriter(writer_file, fieldnames=CSV_COLUMNS, extrasaction="ignore")
        if new:
            writer.writeheader()
            writer_file.flush()
    bar = _progress(len(todo), progress)
    try:
        for row in _run_all(todo, workers):
            key = _key_of_row(row)
            curves[key] = row.pop("curve")
            rows.append(row)
            if writer_file is not None:
                # the curve first: a row in results.csv is a finished run with its curve
                curves_file.write(
                    json.dumps({"key": list(key), "igi": curves[key]}, default=float) + "\n"
                )
                curves_file.flush()
                writer.writerow(row)
                writer_file.flush()
            bar.update(1)
    finally:
        bar.close()
        for f in (writer_file, curves_file):
            if f is not None:
                f.close()
    rows.sort(
        key=lambda r: (
            maps.index(r["map"]) if r["map"] in maps else 0,
            r["n_agents"],
            policies.index(r["policy"]) if r["policy"] in policies else 0,
            r["seed"],
        )
    )
    if out is not None:
        from .report import write_reports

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
            maps,
            teams,
            policies,
            float(speed),
            float(horizon),
            float(warmup),
            config,
        )
    return rows


def _run_all(jobs: list[Job], workers: int | None):
    workers = workers if workers is not None else (os.cpu_count() or 1)
    if workers <= 1 or len(jobs) <= 1:
        for j in jobs:
            yield run_job(j)
        return
    learned = any(j.policy.startswith("ppo:") for j in jobs)
    # The models were loaded here to check them, which starts torch's OpenMP threads;
    # forked workers would then deadlock in torch, so workers of a grid with models
    # are spawned (a fresh interpreter) and use one torch thread each.
    pool = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn") if learned else None,
        initializer=_one_torch_thread if learned else None,
    )
    with pool:
        futures = [pool.submit(run_job, j) for j in jobs]
        try:
            for f in as_completed(futures):
                yield f.result()
        except BaseException:
            for f in futures:
                f.cancel()
            raise


def _one_torch_thread() -> None:
    import torch

    torch.set_num_threads(1)


class _Bar:
    def __init__(self, total: int, enabled: bool):
        self.total, self.n, self.enabled = total, 0, enabled and total > 0
        self._tqdm = None
        if self.enabled:
            try:
                from tqdm import tqdm

                self._tqdm = tqdm(total=total, unit="run", file=sys.stderr)
            except ImportError:
                self._tqdm = None

    def update(self, k: int) -> None:
        self.n += k
        if self._tqdm is not None:
            self._tqdm.update(k)
        elif self.enabled:
            print(f"\r{self.n}/{self.total} runs", end="", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self._tqdm is not None:
            self._tqdm.close()
        elif self.enabled:
            print(file=sys.stderr)


def _progress(total: int, enabled: bool) -> _Bar:
    return _Bar(total, enabled)


def mean_ci(values: list[float]) -> tuple[float, float]:
    """Mean and half-width of the 95 % Student-t confidence interval (0 for one value)."""
    x = np.asarray(values, dtype=float)
    if len(x) == 0:
        return math.nan, math.nan
    if len(x) == 1:
        return float(x[0]), 0.0
    return float(x.mean()), float(t975(len(x) - 1) * x.std(ddof=1) / math.sqrt(len(x)))


# two-sided 95 % quantiles of Student's t by degrees of freedom (1..30), then normal
_T975 = (
    12.706,
    4.303,
    3.182,
    2.776,
    2.571,
    2.447,
    2.365,
    2.306,
    2.262,
    2.228,
    2.201,
    2.179,
    2.160,
    2.145,
    2.131,
    2.120,
    2.110,
    2.101,
    2.093,
    2.086,
    2.080,
    2.074,
    2.069,
    2.064,
    2.060,
    2.056,
    2.052,
    2.048,
    2.045,
    2.042,
)


def t975(dof: int) -> float:
    return _T975[dof - 1] if 1 <= dof <= len(_T975) else 1.960


__all__ = ["CSV_COLUMNS", "Job", "evaluate", "mean_ci", "run_job"]
