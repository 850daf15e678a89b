"""Evaluation speed: every strategy x patrolling_sim's seven maps x teams 1, 2, 4, 8 x 3 seeds
x one simulated hour, on all cores. Target (issue 4): <= 10 minutes on this 2-core machine.

Prints the wall time and simulated seconds per wall second (the reference is
the wall clock itself: the figure is a budget, not a ratio).

    python benchmarks/agents.py [--anchors DATA_ROOT/anchors/patrolling_sim] [--workers 2]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from agents import evaluate  # noqa: E402
from topo_base.data import anchors_dir  # noqa: E402

MAPS = ("grid", "example", "cumberland", "1r5", "broughton", "DIAG_labs", "DIAG_floor1")
POLICIES = ("RAND", "CR", "HCR", "HPCC", "CGG", "MSP", "GBS", "SEBS", "CBLS", "DTAG", "TSP")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--anchors", type=Path, default=anchors_dir(must_exist=False))
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--horizon", type=float, default=3600.0)
    ap.add_argument("--policies", nargs="+", default=list(POLICIES))
    args = ap.parse_args()
    maps = [str(args.anchors / "maps" / m / f"{m}.graph") for m in MAPS]
    teams = [1, 2, 4, 8]
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        rows = evaluate(
            maps,
            teams,
            args.policies,
            seeds=3,
            horizon=args.horizon,
            out_dir=tmp,
            workers=args.workers,
            progress=True,
        )
        wall = time.perf_counter() - t
    simulated = len(rows) * args.horizon
    print(
        f"{len(rows)} runs ({len(args.policies)} policies x {len(maps)} maps x {len(teams)} teams "
        f"x 3 seeds x {args.horizon:g} s): wall {wall:.0f} s (target <= 600 s), "
        f"{simulated / wall:,.0f} simulated s per wall s"
    )
    slowest = sorted(rows, key=lambda r: -r["wall_s"])[:5]
    for r in slowest:
        print(
            f"  slowest: {r['policy']} on {Path(r['map']).stem} with {r['n_agents']}: {r['wall_s']:.1f} s"
        )


if __name__ == "__main__":
    main()
