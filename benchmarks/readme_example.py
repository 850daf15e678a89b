"""The README's training example, measured: ``topo-train configs/train/office_2agents.yaml``
for its configured steps, timed end to end, then its model against CR. PASS/FAIL.

Targets: the run (start-up, training, the evaluations that keep best_model.zip, the
report) takes <= 300 s wall on two CPU cores, and the trained model's mean AGI on
office with 2 agents is at least 10 % below CR's, both scored from topo-eval's
evaluation seeds 0..N-1 (the same start positions; no training or validation episode
starts from one), over the config's horizon. What is scored is the model the run gives,
``best_model.zip`` (picked by the run's evaluations on its validation seeds, which are
not evaluation seeds); the final ``model.zip`` is reported beside it. Exits 1 if a target is missed. The machine
should be quiet: a time taken beside other work is indicative only.

    python benchmarks/readme_example.py [--seeds 10] [--limit 300] [--keep out/readme_example]
        [-o docs/readme-example.md]   # the lines printed, as the README quotes them
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from agents.evaluation.report import mean_ci  # noqa: E402
from agents.strategies import make_policy, run_episode  # noqa: E402
from agents.training.config import load_config  # noqa: E402
from topo_base.atomic import atomic_write_text  # noqa: E402
from topo_gym.env import TopoPatrolEnv  # noqa: E402

CONFIG = ROOT / "configs" / "train" / "office_2agents.yaml"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10, help="evaluation seeds 0..N-1")
    ap.add_argument("--limit", type=float, default=300.0, help="target, wall seconds")
    ap.add_argument("--keep", type=Path, help="run folder to keep (default: a temporary one)")
    ap.add_argument("-o", "--output", type=Path, help="also write the lines printed here")
    args = ap.parse_args(argv)
    cfg = load_config(CONFIG)
    env = TopoPatrolEnv(
        map=cfg["env"]["map"], n_agents=cfg["env"]["n_agents"], horizon=cfg["env"]["horizon"]
    )
    seeds = list(range(args.seeds))
    with tempfile.TemporaryDirectory() as tmp:
        run = args.keep if args.keep is not None else Path(tmp) / "run"
        topo_train = Path(sys.executable).with_name("topo-train")
        load0, t0 = os.getloadavg()[0], time.perf_counter()
        done = subprocess.run(
            [str(topo_train), str(CONFIG), "-o", str(run)], capture_output=True, text=True
        )
        wall = time.perf_counter() - t0
        if done.returncode != 0:
            print(f"FAIL topo-train exited {done.returncode}: {done.stderr.strip()[-400:]}")
            return 1
        scores = {
            name: [run_episode(env, policy, s)["agi"] for s in seeds]
            for name, policy in (
                ("model.zip", make_policy("ppo", path=str(run / "model.zip"))),
                ("best_model.zip", make_policy("ppo", path=str(run / "best_model.zip"))),
                ("CR", make_policy("CR")),
            )
        }
    cr = float(np.mean(scores["CR"]))
    lines = []
    for name, agis in scores.items():
        mean, half = mean_ci(agis)
        lines.append(f"{name}: AGI {mean:.1f} +- {half:.1f} s ({mean / cr:.2f} x CR)")
    ratio = float(np.mean(scores["best_model.zip"])) / cr
    steps = cfg["defaults"]["total_timesteps"]
    lines.append(
        f"{'PASS' if wall <= args.limit else 'FAIL'} time: {wall:.1f} s for {steps} steps "
        f"(<= {args.limit:g} s; 1-minute load average {load0:.1f} before, "
        f"{os.getloadavg()[0]:.1f} after)"
    )
    lines.append(
        f"{'PASS' if ratio <= 0.9 else 'FAIL'} AGI: best_model.zip {ratio:.2f} x CR on office, "
        f"{cfg['env']['n_agents']} agents, {len(seeds)} evaluation seeds, "
        f"horizon {cfg['env']['horizon']} s (<= 0.90)"
    )
    print("\n".join(lines))
    if args.output is not None:
        head = (
            "# The README's training example\n\n`python benchmarks/readme_example.py"
            f" --seeds {args.seeds} -o {args.output}`: `topo-train "
            "configs/train/office_2agents.yaml`, timed, then its models and CR from "
            f"evaluation seeds 0..{args.seeds - 1}.\n\n```\n"
        )
        atomic_write_text(args.output, head + "\n".join(lines) + "\n```\n")
    return 0 if wall <= args.limit and ratio <= 0.9 else 1


if __name__ == "__main__":
    sys.exit(main())
