"""One command from a robot map to a training report: ``topo-train --map MAP --agents 2``
with the default config, timed end to end (start-up, extraction, training, the
evaluations that keep best_model.zip, the report). PASS/FAIL.

Target: the data root's tb3_sandbox map, 2 agents, the committed default budget
(configs/train/default.yaml) writes its report (README.md, graph.png, team.gif) in
<= 300 s wall on two CPU cores.

Each of ``--repeat`` runs is a fresh ``topo-train`` process writing a fresh run folder
(in a temporary folder); the figure is the fastest run, and every run must have
written the report. Exits 1 if the target is missed, 2 if the data root's map is
missing. The machine should be quiet: figures taken beside other work are indicative
only.

    python benchmarks/train_from_map.py [--repeat 2] [--agents 2] [--limit 300]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from topo_base.data import DataMissingError, data_path  # noqa: E402

REPORT = ("README.md", "scores.md", "graph.png", "team.gif", "model.zip", "best_model.zip")


def one_run(map_yaml: Path, agents: int, folder: Path) -> float:
    """Wall seconds of one ``topo-train --map`` run into ``folder`` (ValueError if it
    fails or leaves no report)."""
    topo_train = Path(sys.executable).with_name("topo-train")
    t0 = time.perf_counter()
    done = subprocess.run(
        [str(topo_train), "--map", str(map_yaml), "--agents", str(agents), "-o", str(folder)],
        capture_output=True,
        text=True,
    )
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise ValueError(f"topo-train failed ({done.returncode}): {done.stderr.strip()[-400:]}")
    missing = [n for n in REPORT if not (folder / n).is_file()]
    if missing:
        raise ValueError(f"{folder}: the run wrote no {', '.join(missing)}")
    return wall


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2, help="runs; the fastest counts")
    ap.add_argument("--agents", type=int, default=2)
    ap.add_argument("--limit", type=float, default=300.0, help="target, wall seconds")
    args = ap.parse_args(argv)
    try:
        map_yaml = data_path("maps", "tb3_sandbox", "tb3_sandbox.yaml")
    except DataMissingError as exc:
        print(f"train_from_map: {exc}", file=sys.stderr)
        return 2
    walls = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeat):
            try:
                wall = one_run(map_yaml, args.agents, Path(tmp) / f"run{i}")
            except ValueError as exc:
                print(f"FAIL run {i}: {exc}")
                return 1
            walls.append(wall)
            print(f"run {i}: {wall:.1f} s", flush=True)
    best = min(walls)
    verdict = "PASS" if best <= args.limit else "FAIL"
    print(
        f"{verdict} tb3_sandbox, {args.agents} agents, default budget: {best:.1f} s (<= {args.limit:g} s)"
    )
    return 0 if verdict == "PASS" else 1


if __name__ == "__main__":
    sys.exit(main())
