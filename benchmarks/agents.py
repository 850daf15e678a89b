"""Evaluation speed: every strategy x patrolling_sim's seven maps x teams 1, 2, 4, 8 x 3 seeds
x one simulated hour, on all cores. Target (issue 4): <= 10 minutes on this 2-core machine.

The reference is the wall clock itself (a budget, not a ratio), so nothing else is timed
beside it. Prints the wall time, simulated seconds per wall second and the slowest
runs, then PASS/FAIL: the grid must finish with one row per run within the budget.
With ``--repeat N`` the grid runs N times and the figure is the fastest (the machine's
other work only ever slows a run down). Exits 1 on a miss, 2 if the data root is
missing. Run it on a quiet machine.

    python benchmarks/agents.py [--anchors DATA_ROOT/anchors/patrolling_sim] [--workers 2]
                                [--repeat 1] [--horizon 3600] [--policies RAND CR ...]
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
TEAMS = (1, 2, 4, 8)
SEEDS = 3
BUDGET_S = 600.0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--anchors", type=Path, help="patrolling_sim's anchor folder")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--horizon", type=float, default=3600.0)
    ap.add_argument("--policies", nargs="+", default=list(POLICIES))
    ap.add_argument("--repeat", type=int, default=1, help="runs of the grid (the fastest counts)")
    args = ap.parse_args(argv)
    if args.repeat < 1:
        print(f"agents: --repeat must be >= 1, got {args.repeat}", file=sys.stderr)
        return 2
    anchors = args.anchors or anchors_dir(must_exist=False)
    maps = [anchors / "maps" / m / f"{m}.graph" for m in MAPS]
    missing = [m for m in maps if not m.is_file()]
    if missing:
        print(
            f"agents: {missing[0]}: not found (set TOPOPATROL_DATA to the data root, or pass "
            "--anchors; docs/data.md)",
            file=sys.stderr,
        )
        return 2
    expected = len(args.policies) * len(maps) * len(TEAMS) * SEEDS
    wall, rows = float("inf"), []
    for _ in range(args.repeat):
        with tempfile.TemporaryDirectory() as tmp:
            t = time.perf_counter()
            got = evaluate(
                [str(m) for m in maps],
                list(TEAMS),
                args.policies,
                seeds=SEEDS,
                horizon=args.horizon,
                out_dir=tmp,
                workers=args.workers,
                progress=True,
            )
            spent = time.perf_counter() - t
        if spent < wall:
            wall, rows = spent, got
    simulated = len(rows) * args.horizon
    print(
        f"{len(rows)} runs ({len(args.policies)} policies x {len(maps)} maps x {len(TEAMS)} "
        f"teams x {SEEDS} seeds x {args.horizon:g} s), best of {args.repeat}: wall {wall:.0f} s, "
        f"{simulated / wall:,.0f} simulated s per wall s"
    )
    for r in sorted(rows, key=lambda r: -r["wall_s"])[:5]:
        print(
            f"  slowest: {r['policy']} on {Path(r['map']).stem} with {r['n_agents']}: "
            f"{r['wall_s']:.1f} s"
        )
    ok_rows = len(rows) == expected
    ok_wall = wall <= BUDGET_S
    print(f"{'PASS' if ok_rows else 'FAIL'}  rows: {len(rows)} (target {expected}, one per run)")
    print(f"{'PASS' if ok_wall else 'FAIL'}  wall time: {wall:.0f} s (target <= {BUDGET_S:.0f} s)")
    return 0 if ok_rows and ok_wall else 1


if __name__ == "__main__":
    sys.exit(main())
