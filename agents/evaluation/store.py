"""An evaluation's files of finished runs: ``results.csv`` (one row per run, written as
runs finish) and ``curves.jsonl`` (each run's IGI curve, written before its row), and
what a resumed grid reuses from them.

A row in results.csv is a finished run with its curve. ``--resume`` keeps the whole
rows, drops a partial last row (cut short, unterminated, unparsable) and a cut last
curve line, rewriting the files atomically first, and refuses a damaged header or
inner row, a run given twice, and runs made with other settings, naming the line.

Numbers are written rounded to what a run measures (:func:`csv_row`): times in seconds to
0.01 s (finer than the clock's tick on every suite map, 0.05-0.15 s at 1 m/s, so no
two visit times merge), ``avg_visits`` to 0.01, counts as integers; the settings
(speed, horizon, warm-up) as given, since they name the run.
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass
from pathlib import Path

from topo_base.atomic import atomic_write_bytes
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
#: the columns in seconds, written to :data:`SECONDS_DIGITS` decimals
SECONDS_COLUMNS = tuple(
    k for k in METRIC_NAMES if k not in ("visits", "avg_visits", "cycles", "never_visited")
) + ("wall_s",)
SECONDS_DIGITS = 2
#: the count columns, written as integers
COUNT_COLUMNS = ("visits", "cycles", "never_visited")

#: the columns naming a run (a job's key, in this order)
KEY_COLUMNS = ("map", "n_agents", "policy", "seed", "speed", "horizon", "warmup")


def key_of_row(r: dict) -> tuple:
    return tuple(r[k] for k in KEY_COLUMNS)


def csv_curve(curve: list) -> list[float]:
    """An IGI curve as written to curves.jsonl: seconds to 0.01 s."""
    return [round(float(x), SECONDS_DIGITS) for x in curve]


def csv_row(row: dict) -> dict:
    """``row`` as written to results.csv: seconds to 0.01 s, ``avg_visits`` to 0.01,
    counts as integers, everything else (names, seed, settings) unchanged."""
    out = dict(row)
    for k in SECONDS_COLUMNS:
        if k in out:
            out[k] = round(float(out[k]), SECONDS_DIGITS)
    if "avg_visits" in out:
        out["avg_visits"] = round(float(out["avg_visits"]), 2)
    for k in COUNT_COLUMNS:
        if k in out:
            out[k] = int(out[k])
    return out


@dataclass
class Finished:
    """What a results.csv holds: its whole rows, and ``text[:keep]``, the file without a
    partial last row (``keep == len(text)`` when it has none)."""

    rows: list[dict]
    text: str
    keep: int


def parse_row(fields: list[str]) -> dict | None:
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


def read_done(csv_path: Path) -> Finished:
    """The finished rows of ``csv_path``. A partial last row (the file cut inside it, or
    ending without its newline) is left out, to be run again; a damaged header, a
    damaged row before the last or a run given twice is a ValueError naming the line."""
    if not csv_path.is_file():
        return Finished([], "", 0)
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
        return Finished([], text, 0)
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
        r = parse_row(fields) if fields is not None else None
        if last and (r is None or not terminated):
            break  # a half-written last line of an interrupted run: run it again
        if r is None:
            raise ValueError(
                f"{csv_path}: line {line} is not a whole row of the {len(CSV_COLUMNS)} "
                f"columns of its header; fix or delete that line, or use another folder"
            )
        key = key_of_row(r)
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
    return Finished(rows, text, keep)


def repair(finished: Finished, csv_path: Path, curves_path: Path) -> None:
    """Rewrite (atomically) a results.csv without its partial last row, and a
    curves.jsonl without a partial last line, so that new lines are not glued on."""
    if finished.keep < len(finished.text):
        data = finished.text[: finished.keep].encode("utf-8", errors="surrogateescape")
        atomic_write_bytes(csv_path, data)
    if curves_path.is_file():
        data = curves_path.read_bytes()
        if data and not data.endswith(b"\n"):
            atomic_write_bytes(curves_path, data[: data.rfind(b"\n") + 1])


def kept_rows(rows: list[dict], jobs, csv_path: Path) -> list[dict]:
    """The finished rows a resumed grid reuses: those of its own ``jobs`` (with ``speed``,
    ``horizon``, ``warmup`` and ``key()``). Rows made with other settings (horizon,
    speed, warm-up) are refused, not mixed into one table."""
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
    return [r for r in rows if key_of_row(r) in keys]


def read_curves(path: Path, keys: set[tuple]) -> dict[tuple, list]:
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


def load_finished(out: Path, jobs, resume: bool) -> tuple[list[dict], dict[tuple, list]]:
    """The rows and curves of ``jobs`` already in folder ``out`` that a grid keeps: none
    without ``resume`` (a results.csv there is then refused), else those of
    :func:`kept_rows`, after :func:`repair`."""
    csv_path = out / "results.csv"
    if not resume:
        if csv_path.exists():
            raise ValueError(f"{csv_path} exists; pass resume=True (--resume) or another folder")
        return [], {}
    finished = read_done(csv_path)
    rows = kept_rows(finished.rows, jobs, csv_path)
    curves_path = out / "curves.jsonl"
    repair(finished, csv_path, curves_path)
    return rows, read_curves(curves_path, {key_of_row(r) for r in rows})


class ResultsWriter:
    """Appends finished runs to ``out/results.csv`` (the header first if the file is new
    or empty) and their curves to ``out/curves.jsonl`` (started afresh unless
    ``resume``); every line is flushed as it is written."""

    def __init__(self, out: Path, resume: bool):
        csv_path = out / "results.csv"
        new = not csv_path.exists() or csv_path.stat().st_size == 0
        self._csv = csv_path.open("a", encoding="utf-8", newline="")
        try:
            self._curves = (out / "curves.jsonl").open("a" if resume else "w")
        except BaseException:
            self._csv.close()
            raise
        self._writer = csv.DictWriter(self._csv, fieldnames=CSV_COLUMNS, extrasaction="ignore")
        if new:
            self._writer.writeheader()
            self._csv.flush()

    def write(self, row: dict, curve: list) -> None:
        """The curve first: a row in results.csv is a finished run with its curve; the row
        is written rounded (:func:`csv_row`)."""
        record = {"key": list(key_of_row(row)), "igi": csv_curve(curve)}
        self._curves.write(json.dumps(record, default=float) + "\n")
        self._curves.flush()
        self._writer.writerow(csv_row(row))
        self._csv.flush()

    def close(self) -> None:
        for f in (self._csv, self._curves):
            f.close()

    def __enter__(self) -> ResultsWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
