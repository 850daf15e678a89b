"""Extraction speed: whole pipeline (file to graph, in process) vs skimage's skeletonize.

For every anchor map, prints the median time of ``extract(map.yaml, config)``
next to the median time of ``skimage.morphology.skeletonize`` on the free mask
(pixels >= 250 of the whole image) measured in the same run, and the ratio.
Target (issue 2): on DIAG_floor1 + broughton together, ratio <= 1.0.

    python benchmarks/extraction_speed.py [--repeat 7] [--anchors DIR]

``--anchors``: patrolling_sim's anchor folder, by default ``anchors/patrolling_sim`` under
the data root (``shared`` beside the checkout).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import cv2
import numpy as np
from skimage.morphology import skeletonize

from extraction import extract
from topo_base.data import anchors_dir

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


def median_time(fn, repeat: int) -> float:
    fn()  # warm-up (numba cache load, page cache)
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--anchors", type=Path, default=anchors_dir(must_exist=False))
    args = ap.parse_args()
    rows = []
    for name in MAPS:
        folder = args.anchors / "maps" / name
        yaml_path = folder / f"{name}.yaml"
        config = ROOT / "configs/maps" / f"{name}.yaml"
        config = config if config.is_file() else None
        image_name = "ctcv.pgm" if name == "ctcv" else f"{name}.pgm"
        grey = cv2.imread(str(folder / image_name), cv2.IMREAD_GRAYSCALE)
        mask = grey >= 250
        t_pipe = median_time(lambda y=yaml_path, c=config: extract(y, c), args.repeat)
        t_skel = median_time(lambda m=mask: skeletonize(m), args.repeat)
        g = extract(yaml_path, config).graph
        rows.append((name, grey.size, t_pipe, t_skel, g.n_vertices))
    print("| map | pixels | pipeline (ms) | skeletonize (ms) | ratio | vertices |")
    print("|---|---|---|---|---|---|")
    for name, px, tp, ts, nv in rows:
        print(
            f"| {name} | {px / 1e6:.2f} M | {tp * 1000:.0f} | {ts * 1000:.0f} | {tp / ts:.2f} | {nv} |"
        )
    tp = sum(r[2] for r in rows if r[0] in TARGET)
    ts = sum(r[3] for r in rows if r[0] in TARGET)
    print(
        f"\n{' + '.join(TARGET)}: pipeline {tp * 1000:.0f} ms, skeletonize {ts * 1000:.0f} ms, "
        f"ratio {tp / ts:.2f} (target <= 1.0)"
    )


if __name__ == "__main__":
    np.random.seed(0)
    main()
