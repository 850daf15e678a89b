"""Peak memory of ``extract()`` per pixel of the map, for the documented memory bound.

Each case runs in a fresh process: after the imports and a warm-up extraction (numba's
compilation), the growth of the peak resident set size (``ru_maxrss``) during one
extraction is its memory, divided by the map's pixel count. Cases: DIAG_floor1 and
broughton with their configs, and a synthetic floor of corridors filling the whole
image (the chosen region's bounding box is then the whole map, the worst case).
The limit (``extraction.load.MAX_PIXELS``) times the worst figure is the bound.

    python benchmarks/memory.py [--anchors DIR] [--side 4000]

``--anchors``: patrolling_sim's anchor folder, by default ``anchors/patrolling_sim`` under
the data root (``shared`` beside the checkout).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, resource, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from extraction import extract

def corridors(side):
    image = np.zeros((side, side), np.uint8)
    pitch, width = 40, 14
    for k in range(pitch // 2, side - width, pitch):
        image[k : k + width, 2 : side - 2] = 254
        image[2 : side - 2, k : k + width] = 254
    image[:2, :] = image[-2:, :] = image[:, :2] = image[:, -2:] = 0
    return image

warm = corridors(200)
extract(warm, resolution=0.05)
kind, arg, config = sys.argv[2], sys.argv[3], sys.argv[4]
source = corridors(int(arg)) if kind == "synthetic" else arg
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
ex = extract(source, None if config == "-" else config, **({"resolution": 0.05} if kind == "synthetic" else {}))
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
pixels = ex.grid.classes.size
print(json.dumps({"pixels": pixels, "peak_growth_bytes": (after - before) * 1024}))
"""


def measure(kind: str, arg: str, config: str) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", CHILD, str(ROOT), kind, arg, config],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(done.stdout.splitlines()[-1])


def main() -> None:
    sys.path.insert(0, str(ROOT))
    from extraction.load import MAX_PIXELS
    from topo_base.data import anchors_dir

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--anchors", type=Path, default=anchors_dir(must_exist=False))
    ap.add_argument("--side", type=int, default=4000, help="synthetic map side (px)")
    args = ap.parse_args()

    cases = [
        (
            name,
            "map",
            str(args.anchors / "maps" / name / f"{name}.yaml"),
            str(ROOT / "configs" / "maps" / f"{name}.yaml"),
        )
        for name in ("DIAG_floor1", "broughton")
    ]
    cases.append((f"corridors {args.side}x{args.side}", "synthetic", str(args.side), "-"))
    print("| map | pixels | peak growth (MB) | bytes per pixel |")
    print("|---|---|---|---|")
    worst = 0.0
    for label, kind, arg, config in cases:
        m = measure(kind, arg, config)
        per_pixel = m["peak_growth_bytes"] / m["pixels"]
        worst = max(worst, per_pixel)
        print(
            f"| {label} | {m['pixels'] / 1e6:.2f} M | {m['peak_growth_bytes'] / 1e6:.0f} | "
            f"{per_pixel:.1f} |"
        )
    print(
        f"\nworst {worst:.1f} bytes per pixel; at the limit of {MAX_PIXELS / 1e6:.0f} M pixels "
        f"about {worst * MAX_PIXELS / 1e9:.1f} GB"
    )


if __name__ == "__main__":
    main()
