"""Generated floors as training maps: the ``floors`` block of a training config.

A generalist model is trained on floor plans drawn by the project's generator
(:func:`extraction.floorplan.draw_floor`), never on a map it is scored on::

    floors:
      count: 240                      # floors trained on
      validation: 8                   # further floors, never trained on: best_model.zip, report
      styles: [office, campus, lab]   # drawn in turn
      first_seed: 100                 # floor i has seed first_seed + i
      scale: [1.0, 1.5]               # each side's size / the style's nominal size
      cache: ../../out/floors         # relative to the YAML: each floor extracted once

Floor ``i`` (training floors first, then the validation ones) is style
``styles[i % len(styles)]`` with seed ``first_seed + i``, its width and height drawn
from that seed; the seeds of the bundled maps
(:data:`extraction.floorplan.BUNDLED_SEEDS`) are skipped, so no bundled map is ever a
training floor. Each floor is extracted with the ``plan`` preset once and kept in
``cache`` as ``<style>-<seed>.json`` beside a ``stamp.json`` of the settings and
versions it was made with; a cache made otherwise is made again.
"""

from __future__ import annotations

import json
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from extraction import extract, load_graph, save_graph
from extraction.floorplan import BUNDLED_SEEDS, NOMINAL_SIZE_M, STYLES, draw_floor
from topo_base.atomic import atomic_write_text
from topo_base.cli import package_version
from topo_base.config import finite_number, is_integer, unknown_key
from topo_gym.maps import MapSource

#: the keys of a ``floors`` block and their defaults (``count`` has none)
FLOOR_DEFAULTS = {
    "validation": 8,
    "styles": list(STYLES),
    "first_seed": 100,
    "scale": [1.0, 1.5],
    "cache": "out/floors",
}
FLOOR_KEYS = ("count", *FLOOR_DEFAULTS)
#: the extraction preset floors are extracted with (they are clean drawn plans)
PRESET = "plan"
MAX_FLOORS = 10_000

__all__ = ["FLOOR_KEYS", "check_floors", "floor_plan", "floor_sources"]


def check_floors(block, where: str, folder: Path) -> dict:
    """The checked ``floors`` block with its defaults, ``cache`` made absolute from
    ``folder``; ValueError naming the key otherwise."""
    where = f"{where}: floors"
    if not isinstance(block, dict):
        raise ValueError(f"{where}: expected a mapping with 'count', got {block!r}")
    for key in block:
        if key not in FLOOR_KEYS:
            raise unknown_key(where, key, FLOOR_KEYS)
    out = {**FLOOR_DEFAULTS, **block}
    for key, low in (("count", 1), ("validation", 1), ("first_seed", 0)):
        value, high = out.get(key), MAX_FLOORS * (1 + (key == "first_seed"))
        if not (is_integer(value) and low <= value <= high):
            raise ValueError(f"{where}: {key} must be an integer {low}..{high}, got {value!r}")
    styles = out["styles"]
    if not (isinstance(styles, list) and styles and all(s in STYLES for s in styles)):
        raise ValueError(
            f"{where}: styles must be a non-empty list of {', '.join(STYLES)}, got {styles!r}"
        )
    scale = out["scale"]
    if not (
        isinstance(scale, list)
        and len(scale) == 2
        and all(finite_number(s) for s in scale)
        and 1.0 <= scale[0] <= scale[1] <= 2.0
    ):
        raise ValueError(
            f"{where}: scale must be [low, high] within [1.0, 2.0] (the generator's layouts need the nominal size), got {scale!r}"
        )
    if not isinstance(out["cache"], str) or not out["cache"]:
        raise ValueError(f"{where}: cache must be a folder's path, got {out['cache']!r}")
    cache = Path(out["cache"]).expanduser()
    out["cache"] = str(cache if cache.is_absolute() else (folder / cache).resolve())
    return out


def floor_plan(floors: dict) -> list[tuple[str, int]]:
    """(style, seed) of every floor of a checked block: the training floors, then the
    validation ones; the bundled maps' seeds are skipped."""
    bundled = set(BUNDLED_SEEDS.values())
    styles, out, seed = floors["styles"], [], floors["first_seed"]
    while len(out) < floors["count"] + floors["validation"]:
        if seed not in bundled:
            out.append((styles[len(out) % len(styles)], seed))
        seed += 1
    return out


def _draw(style: str, seed: int, scale: list[float]) -> np.ndarray:
    """Floor ``seed`` of ``style``, each side scaled by a factor drawn from the seed."""
    rng = np.random.default_rng(seed)
    sx, sy = rng.uniform(scale[0], scale[1], size=2)
    width, height = NOMINAL_SIZE_M[style]
    return draw_floor(seed, style=style, width_m=width * sx, height_m=height * sy)


def _name(style: str, seed: int) -> str:
    """A floor's map name, and its cache file's stem."""
    return f"{style}-{seed}"


def _path(cache: Path, style: str, seed: int) -> Path:
    return cache / f"{_name(style, seed)}.json"


def _extract_one(job: tuple[str, int, list[float], str]) -> None:
    """Draw and extract one floor into the cache (a worker process's task)."""
    style, seed, scale, cache = job
    save_graph(extract(_draw(style, seed, scale), PRESET).graph, _path(Path(cache), style, seed))


def _stamp(floors: dict) -> dict:
    keys = ("first_seed", "scale")
    return {"topopatrol": package_version(), "preset": PRESET, **{k: floors[k] for k in keys}}


def floor_sources(floors: dict, say=print) -> tuple[list[MapSource], list[MapSource]]:
    """The (training, validation) floors of a checked block as resolved maps, extracted
    into its cache the first time (``say`` tells how many were extracted)."""
    cache = Path(floors["cache"])
    cache.mkdir(parents=True, exist_ok=True)
    stamp_path, stamp = cache / "stamp.json", _stamp(floors)
    try:
        fresh = json.loads(stamp_path.read_text()) == stamp
    except (OSError, ValueError):
        fresh = False
    if not fresh:
        for old in cache.glob("*-*.json"):  # floors only: <style>-<seed>.json
            style, _, seed = old.stem.rpartition("-")
            if style in STYLES and seed.isdigit():
                old.unlink()
        atomic_write_text(stamp_path, json.dumps(stamp, indent=2) + "\n")
    plan = floor_plan(floors)
    missing = [
        (st, sd, floors["scale"], str(cache))
        for st, sd in plan
        if not _path(cache, st, sd).is_file()
    ]
    if missing:
        t0 = time.perf_counter()
        with ProcessPoolExecutor(min(len(missing), os.cpu_count() or 1)) as pool:
            list(pool.map(_extract_one, missing, chunksize=4))
        say(
            f"floors: extracted {len(missing)} generated floors into {cache} in "
            f"{time.perf_counter() - t0:.0f} s"
        )
    sources = [MapSource(_name(st, sd), load_graph(_path(cache, st, sd)), None) for st, sd in plan]
    n = floors["count"]
    return sources[:n], sources[n:]
