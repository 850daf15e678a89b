"""Turn an evaluation folder into docs/baselines.md (+ its plots), with the sanity checks.

    python -m agents.evaluation.publish out/eval/patrolling_sim -o docs/baselines.md

The checks are computed from the rows, reported, not tuned: is RAND the worst
strategy (highest mean AGI) on every map and team size, and do the
coordinated strategies (SEBS, CBLS, DTAG, MSP, TSP) beat the reactive ones
(RAND, CR, HCR, HPCC) by more with large teams than with small ones; and in how
many runs some vertex was never visited (those cells are marked † in the tables).

Notes that must survive a regeneration (the evidence behind a strategy's
implementation, say) live in ``<output stem>-notes.md`` beside the output
(``docs/baselines-notes.md`` for ``docs/baselines.md``; ``--notes`` names another
file): publish appends that file's text after the tables, unchanged.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

import numpy as np

from topo_base.atomic import atomic_write_text
from topo_base.cli import Parser, run_main

from .report import agents_text

COORDINATED = ("SEBS", "CBLS", "DTAG", "MSP", "TSP")
REACTIVE = ("RAND", "CR", "HCR", "HPCC")


def sanity(rows: list[dict], bounds: list[dict] | None = None) -> list[str]:
    out = []
    if bounds:
        lb = {(b["map"], int(b["n_agents"])): float(b["wi_lower_bound"]) for b in bounds}
        # a bound applies when horizon - warmup is at least twice it
        applies = [
            r
            for r in rows
            if (r["map"], int(r["n_agents"])) in lb
            and float(r["horizon"]) - float(r["warmup"]) >= 2 * lb[(r["map"], int(r["n_agents"]))]
        ]
        # results.csv holds WI to 0.01 s: a run at the bound may read up to 0.005 s below it
        below = [r for r in applies if float(r["wi"]) < lb[(r["map"], int(r["n_agents"]))] - 0.005]
        out.append(
            f"The WI lower bound exceeds the WI of {len(below)} of the {len(applies)} runs where "
            "it applies (horizon - warmup at least twice the bound)."
        )
    if any("never_visited" in r for r in rows):
        unvisited = [r for r in rows if float(r.get("never_visited", 0) or 0) > 0]
        by_policy: dict[str, int] = {}
        for r in unvisited:
            by_policy[r["policy"]] = by_policy.get(r["policy"], 0) + 1
        detail = ", ".join(f"{p} {c}" for p, c in sorted(by_policy.items()))
        out.append(
            f"Some vertex was never visited in {len(unvisited)} of the {len(rows)} runs"
            + (f" ({detail}); their cells are marked †." if detail else ".")
        )
    maps = sorted({r["map"] for r in rows})
    teams = sorted({int(r["n_agents"]) for r in rows})
    policies = sorted({r["policy"] for r in rows})

    def mean(m, k, p, metric="agi"):
        v = [
            float(r[metric])
            for r in rows
            if r["map"] == m and int(r["n_agents"]) == k and r["policy"] == p
        ]
        return float(np.mean(v)) if v else np.nan

    if "RAND" in policies:
        worst = total = 0
        for m in maps:
            for k in teams:
                means = {p: mean(m, k, p) for p in policies}
                means = {p: v for p, v in means.items() if not np.isnan(v)}
                if means:
                    total += 1
                    worst += max(means, key=means.get) == "RAND"
        out.append(f"RAND has the highest mean AGI in {worst} of {total} (map, team size) cells.")
    co = [p for p in COORDINATED if p in policies]
    re = [p for p in REACTIVE if p in policies]
    if co and re and len(teams) >= 2:
        small, large = teams[0], teams[-1]
        wins = 0
        for m in maps:

            def gap(k, m=m):
                best_co = np.nanmin([mean(m, k, p) for p in co])
                best_re = np.nanmin([mean(m, k, p) for p in re])
                return best_re / best_co  # > 1: coordinated ahead

            g_small, g_large = gap(small), gap(large)
            wins += g_large > g_small
            out.append(
                f"{Path(m).stem}: best reactive / best coordinated AGI = {g_small:.2f} with "
                f"{small} agent(s), {g_large:.2f} with {large}."
            )
        out.append(
            f"The coordinated strategies pull further ahead with {large} agents than with "
            f"{small} on {wins} of {len(maps)} maps."
        )
    return out


def compare_section(rows: list[dict], other: list[dict]) -> list[str]:
    """Per map and team size: the best policy's mean AGI on each suite's graph."""
    out = [
        "## The same maps on TopoPatrol's own extracted graphs",
        "",
        "Best mean AGI (s) over the strategies, and which strategy, on patrolling_sim's shipped "
        "graph and on the graph `make graphs` extracts (`configs/eval/extracted.yaml`).",
        "",
    ]
    teams = sorted({int(r["n_agents"]) for r in rows})
    out += [
        "| map | " + " | ".join(f"{agents_text(k)}: shipped / ours" for k in teams) + " |",
        "|---" * (len(teams) + 1) + "|",
    ]

    def best(rs, stem, k):
        means: dict[str, list[float]] = {}
        for r in rs:
            if Path(r["map"]).stem == stem and int(r["n_agents"]) == k:
                means.setdefault(r["policy"], []).append(float(r["agi"]))
        if not means:
            return "–"
        p = min(means, key=lambda q: np.mean(means[q]))
        return f"{np.mean(means[p]):.1f} ({p})"

    for stem in sorted({Path(r["map"]).stem for r in rows}):
        cells = [f"{best(rows, stem, k)} / {best(other, stem, k)}" for k in teams]
        out.append(f"| {stem} | " + " | ".join(cells) + " |")
    return out


def _read_results(folder: Path) -> dict:
    path = folder / "results.json"
    if not path.is_file():
        raise ValueError(f"{path}: no such file; is {folder} a topo-eval output folder?")
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None


def main(argv: list[str] | None = None) -> int:
    p = Parser(prog="python -m agents.evaluation.publish", description=__doc__)
    p.add_argument("folder", type=Path, help="an evaluation output folder (results.json)")
    p.add_argument("-o", "--output", type=Path, default=Path("docs/baselines.md"))
    p.add_argument("--command", default="make baselines", help="how the folder was made")
    p.add_argument("--compare", type=Path, help="a second folder (e.g. the extracted-graph suite)")
    p.add_argument(
        "--notes",
        type=Path,
        help="text appended after the tables (default: <output stem>-notes.md beside the "
        "output, if it exists)",
    )

    def body() -> None:
        args = p.parse_args(argv)
        try:
            publish(args)
        except KeyError as exc:  # a results.json without a field publish reads
            where = [args.folder / "results.json"]
            if args.compare is not None:
                where.append(args.compare / "results.json")
            files = " or ".join(str(w) for w in where)
            raise ValueError(f"missing field {exc} in {files}; rerun topo-eval there") from None

    return run_main("agents.evaluation.publish", body)


def notes_text(args: argparse.Namespace) -> str:
    """The notes appended to the output: ``args.notes`` (which must exist), else
    ``<output stem>-notes.md`` beside the output if there is one, else nothing."""
    notes = getattr(args, "notes", None)
    if notes is not None:
        if not notes.is_file():
            raise ValueError(f"--notes {notes}: no such file")
        return notes.read_text()
    default = args.output.parent / f"{args.output.stem}-notes.md"
    return default.read_text() if default.is_file() else ""


def publish(args: argparse.Namespace) -> None:
    """Write ``args.output`` from the evaluation folder(s) in ``args``."""
    record = _read_results(args.folder)
    if not (args.folder / "results.md").is_file():
        raise ValueError(f"{args.folder / 'results.md'}: no such file; rerun topo-eval there")
    other = _read_results(args.compare)["rows"] if args.compare is not None else None
    rows, prov, cfg = record["rows"], record["provenance"], record["config"]
    figures = args.output.parent / args.output.stem
    figures.mkdir(parents=True, exist_ok=True)
    pictures = sorted(args.folder.glob("*.png"))
    for png in pictures:
        shutil.copyfile(png, figures / png.name)
    lines = [
        "# Baselines: patrolling_sim's strategies on its own graphs",
        "",
        f"Made by `{args.command}` (suite `configs/eval/patrolling_sim.yaml`): "
        f"{len(rows)} runs, horizon {cfg.get('horizon')} s, warm-up {cfg.get('warmup', 0)} s, "
        f"{len(cfg['seeds']) if isinstance(cfg.get('seeds'), list) else cfg.get('seeds')} seeds, speed {cfg.get('speed', 1.0)} m/s; commit "
        f"`{(prov.get('commit') or 'unknown')[:12]}`, Python {prov.get('python')}.",
        "",
        "## Sanity checks (reported, not tuned)",
        "",
        *[f"- {line}" for line in sanity(rows, record.get("bounds"))],
        "",
    ]
    body = (args.folder / "results.md").read_text().split("\n", 1)[1]
    lines.append(body.replace("\n## ", "\n### ").lstrip("\n"))
    if other is not None:
        lines += ["", *compare_section(rows, other)]
    notes = notes_text(args)
    if notes:
        lines += ["", notes.rstrip("\n")]
    lines += ["", "## Plots", ""]
    for png in pictures:
        lines.append(f"![{png.stem}]({figures.name}/{png.name})")
    atomic_write_text(args.output, "\n".join(lines) + "\n")
    print(f"{args.output}: {len(rows)} runs, {len(pictures)} plots")


if __name__ == "__main__":
    sys.exit(main())
