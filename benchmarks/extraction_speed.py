"""Extraction speed: the whole pipeline (file to graph, in process) vs scikit-image's
``skeletonize`` alone on the same images, interleaved, the minimum of several runs.

    python benchmarks/extraction_speed.py [--repeat 7] [--config defaults|maps|PATH]
                                          [--anchors DIR]

For every anchor map, each round times ``extract(map.yaml, config)`` and then
``skimage.morphology.skeletonize`` on the image's free mask (pixels >= 250), so
that both sides see the same machine state; each side's figure is its minimum over
``--repeat`` rounds (after one warm-up each: numba's cache, the page cache).
``--config``: ``defaults`` (no config, the default), ``maps`` (each map's
configs/maps/<name>.yaml) or one config file for every map. Target (issue 12): on
DIAG_floor1 + broughton together, ratio <= 1.0; prints PASS/FAIL and exits 1 on a
miss, 2 if the data root is missing. scikit-image's version is printed: the
reference is pinned in pyproject.toml's dev extra. Run it on a quiet machine.
``--anchors``: patrolling_sim's anchor folder (default: ``anchors/patrolling_sim``
under the data root).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import cv2
import skimage
from skimage.morphology import skeletonize

from extraction import extract
from topo_base.data import DataMissingError, anchors_dir

ROOT = Path(__file__).resolve().parents[1]
MAPS = [
    "DIAG_floor1",
    "broughton",
    "cumberland",
    "DIAG_labs",
    "example",
    "1r5",
    "ctcv",
    "grid",
    "move_base_arena",
]
TARGET = ("DIAG_floor1", "broughton")
TARGET_RATIO = 1.0


def interleaved_minimum(first, second, repeat: int) -> tuple[float, float]:
    """The minimum time (s) of ``first()`` and of ``second()``, run in turn ``repeat``
    times after one warm-up each."""
    first()
    second()
    best = [float("inf"), float("inf")]
    for _ in range(repeat):
        for k, fn in enumerate((first, second)):
            t = time.perf_counter()
            fn()
            best[k] = min(best[k], time.perf_counter() - t)
    return best[0], best[1]


def config_for(name: str, choice: str) -> Path | None:
    if choice == "defaults":
        return None
    if choice == "maps":
        path = ROOT / "configs" / "maps" / f"{name}.yaml"
        return path if path.is_file() else None
    return Path(choice)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="rounds (default 7)")
    ap.add_argument(
        "--config", default="defaults", help="defaults (default), maps, or a config file"
    )
    ap.add_argument("--anchors", type=Path, help="patrolling_sim's anchor folder")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        print("extraction_speed: --repeat must be >= 1", file=sys.stderr)
        return 2
    try:
        anchors = args.anchors or anchors_dir()
    except DataMissingError as exc:
        print(f"extraction_speed: {exc}", file=sys.stderr)
        return 2
    print(f"scikit-image {skimage.__version__}, config: {args.config}, {args.repeat} rounds")
    rows = []
    for name in MAPS:
        folder = anchors / "maps" / name
        yaml_path = folder / f"{name}.yaml"
        config = config_for(name, args.config)
        params = {"image": "ctcv.pgm", "resolution": 0.05} if name == "ctcv" else {}
        image = folder / ("ctcv.pgm" if name == "ctcv" else f"{name}.pgm")
        grey = cv2.imread(str(image), cv2.IMREAD_GRAYSCALE)
        if grey is None:
            print(f"extraction_speed: {image}: missing or unreadable", file=sys.stderr)
            return 2
        mask = grey >= 250
        t_pipe, t_skel = interleaved_minimum(
            lambda y=yaml_path, c=config, p=params: extract(y, c, **p),
            lambda m=mask: skeletonize(m),
            args.repeat,
        )
        vertices = extract(yaml_path, config, **params).graph.n_vertices
        rows.append((name, grey.size, t_pipe, t_skel, vertices))
    print("| map | pixels | pipeline (ms) | skeletonize (ms) | ratio | vertices |")
    print("|---|---|---|---|---|---|")
    for name, px, tp, ts, nv in rows:
        print(
            f"| {name} | {px / 1e6:.2f} M | {tp * 1000:.0f} | {ts * 1000:.0f} | {tp / ts:.2f} | {nv} |"
        )
    tp = sum(r[2] for r in rows if r[0] in TARGET)
    ts = sum(r[3] for r in rows if r[0] in TARGET)
    ok = tp / ts <= TARGET_RATIO
    print(
        f"\n{'PASS' if ok else 'FAIL'}  {' + '.join(TARGET)}: pipeline {tp * 1000:.0f} ms, "
        f"skeletonize {ts * 1000:.0f} ms, ratio {tp / ts:.2f} (target <= {TARGET_RATIO})"
    )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
