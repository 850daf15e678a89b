"""The demo (``make demo``): extract a map, pit a learned team against the classic
strategies on it, and write a report with the graph, a GIF of the team and the scores.

    python -m agents.demo [-o out/demo] [--map office] [--model models/generalist.zip]
                          [--agents 2] [--seeds 5] [--horizon 1800] [--strategies CR TSP ...]

Steps: the map is extracted as ``topo-extract`` does (``OUT/<map>.graph``, ``.json``, the
overlay ``.png``); every strategy of :data:`agents.strategies.POLICIES` (or those of
``--strategies``) and the model (``ppo:MODEL``) play one episode from each evaluation
seed 0..N-1 on the extracted graph, the same start positions for all
(:func:`agents.evaluation.grid.evaluate`, written to ``OUT/eval/``: results.csv,
results.md, results.json, plots); the model's episode from seed 0 is recorded as
``OUT/team.gif``; ``OUT/report.md`` holds what was run, both pictures and the table
(AGI and WI, mean and 95 % CI per policy, sorted by AGI, the model's ratios to the best
strategy and to CR). Every output is written atomically; ``OUT/eval`` is replaced as a
whole once the new evaluation is complete.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from agents.evaluation.grid import evaluate, policy_of
from agents.evaluation.report import NEVER_VISITED_MARK, mean_ci, never_visited
from agents.seeds import EVALUATION_SEEDS
from agents.strategies import POLICIES
from agents.training.report import GIF_FRAMES, policy_gif
from extraction import load_graph
from extraction.bundled import resolve_map
from extraction.cli import run as extract_cli
from extraction.load import load_map
from topo_base.atomic import atomic_write_text
from topo_base.cli import Parser, run_main
from topo_base.config import is_integer, is_number
from topo_gym.env import TopoPatrolEnv
from topo_gym.maps import MapSource

__all__ = ["DEFAULT_MODEL", "STRATEGIES", "DemoResult", "main", "run_demo"]

#: the model ``make train-all`` trains, which the demo plays by default
DEFAULT_MODEL = Path("models/generalist.zip")
#: the classic strategies the demo compares the model with (all of them)
STRATEGIES = tuple(name for name in POLICIES if name != "ppo")
#: the model's label in the report's table
MODEL_LABEL = "learned"


@dataclass(frozen=True)
class DemoResult:
    """What a demo run found: the report's path, the model's and the strategies' AGI
    and WI (mean, 95 % CI half-width) by policy label, and the wall time."""

    report: Path
    stats: dict[str, dict[str, tuple[float, float]]]
    best: str
    wall_s: float


def check_arguments(
    model: Path, agents: int, seeds: int, horizon: float, strategies: list[str], frames: int
) -> None:
    """ValueError naming the first bad argument (before anything is run or written)."""
    if not (is_integer(agents) and agents >= 1):
        raise ValueError(f"--agents must be an integer >= 1, got {agents!r}")
    if not (is_integer(seeds) and 1 <= seeds <= EVALUATION_SEEDS):
        raise ValueError(f"--seeds must be an integer 1..{EVALUATION_SEEDS}, got {seeds!r}")
    if not (is_number(horizon) and math.isfinite(horizon) and horizon > 0):
        raise ValueError(f"--horizon must be a number > 0 (simulated seconds), got {horizon!r}")
    if not (is_integer(frames) and frames >= 1):
        raise ValueError(f"--frames must be an integer >= 1, got {frames!r}")
    if not strategies:
        raise ValueError("--strategies: give at least one strategy")
    for name in strategies:
        if name not in STRATEGIES:
            raise ValueError(
                f"--strategies: unknown strategy {name!r} (strategies: {', '.join(STRATEGIES)})"
            )
    if len(set(strategies)) != len(strategies):
        raise ValueError("--strategies: give each strategy once")
    if not model.is_file():
        raise ValueError(
            f"--model {model}: no such model file (`make train-all` makes {DEFAULT_MODEL}; "
            "topo-train makes one of your own)"
        )


def run_demo(
    out: Path,
    map_arg: str = "office",
    model: Path = DEFAULT_MODEL,
    agents: int = 2,
    seeds: int = 5,
    horizon: float = 1800.0,
    strategies: list[str] | None = None,
    frames: int = GIF_FRAMES,
    workers: int | None = None,
    say=print,
) -> DemoResult:
    """Extract ``map_arg``, evaluate ``strategies`` (default: all) and the model on it
    with ``agents`` agents from seeds 0..``seeds``-1, record the model's team and write
    ``out/report.md``; ``say`` gets a line per step. Raises ValueError on bad input."""
    t0 = time.perf_counter()
    strategies = list(STRATEGIES if strategies is None else strategies)
    model = Path(model)
    check_arguments(model, agents, seeds, horizon, strategies, frames)
    if out.exists() and not out.is_dir():
        raise ValueError(f"-o {out}: is a file; give a folder")
    player = policy_of(f"ppo:{model}")  # a file that is no model fails here, before any output
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    stem = Path(map_arg).stem
    graph_json = out / f"{stem}.json"
    extraction = extract_cli(
        [map_arg, "-o", str(out / f"{stem}.graph"), "--json", str(graph_json)]
        + ["--png", str(out / f"{stem}.png")]
    )
    say(f"extracted {extraction}")
    t_extract = time.perf_counter() - t_start
    spec = f"ppo:{model}"
    policies = [spec, *strategies]  # the model's episodes (the slowest) start first
    say(f"evaluating {len(policies)} policies x {seeds} seeds, {horizon:g} s each ...")
    rows = _evaluate_into(
        out / "eval", graph_json, agents, policies, seeds, horizon, workers, sys.stderr.isatty()
    )
    t_eval = time.perf_counter() - t_start - t_extract
    graph = load_graph(graph_json)
    env = TopoPatrolEnv(
        map=MapSource(stem, graph, _classes(map_arg, graph)),
        n_agents=agents,
        horizon=horizon,
        start="spread",
        observation=player.observation,
        render_mode="rgb_array",
    )
    gif = policy_gif(out / "team.gif", env, player, 0, frames)
    env.close()
    say(f"recorded the learned team (seed 0) -> {out / 'team.gif'}")
    labels = {spec: MODEL_LABEL, **{s: s for s in strategies}}
    by_policy = {labels[p]: [r for r in rows if r["policy"] == p] for p in policies}
    stats = {
        label: {m: mean_ci([r[m] for r in runs]) for m in ("agi", "wi")}
        for label, runs in by_policy.items()
    }
    best = min(strategies, key=lambda s: stats[s]["agi"][0])
    wall = time.perf_counter() - t0
    context = {
        "map": map_arg,
        "stem": stem,
        "model": model,
        "agents": agents,
        "seeds": seeds,
        "horizon": horizon,
        "extraction": extraction,
        "gif": gif,
        "times": (wall, t_start - t0, t_extract, t_eval),
    }
    text = report_text(context, stats, by_policy, best)
    atomic_write_text(out / "report.md", text)
    return DemoResult(out / "report.md", stats, best, wall)


def _classes(map_arg: str, graph) -> object | None:
    """The map's grid classes to draw under the graph, if they match its size."""
    try:
        classes = load_map(resolve_map(map_arg)).classes
    except (ValueError, OSError):
        return None
    return classes if classes.shape == (graph.map.height, graph.map.width) else None


def _evaluate_into(
    folder: Path,
    graph: Path,
    agents: int,
    policies: list[str],
    seeds: int,
    horizon: float,
    workers: int | None,
    progress: bool,
) -> list[dict]:
    """:func:`evaluate` into a fresh hidden folder beside ``folder``, which replaces
    ``folder`` once the grid is complete (a failed or interrupted run leaves the old one)."""
    _remove_dead_temporaries(folder)
    tmp = folder.with_name(f".{folder.name}.{os.getpid()}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        rows = evaluate(
            [str(graph)],
            [agents],
            policies,
            seeds=seeds,
            horizon=horizon,
            out_dir=tmp,
            workers=workers,
            progress=progress,
        )
        old = folder.with_name(f".{folder.name}.{os.getpid()}.old")
        if folder.exists():
            os.replace(folder, old)
        os.replace(tmp, folder)
        shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return rows


def _remove_dead_temporaries(folder: Path) -> None:
    """Remove the hidden folders of ``folder`` left by demo runs no longer running."""
    pattern = re.compile(rf"\.{re.escape(folder.name)}\.([0-9]+)\.(tmp|old)")
    for entry in folder.parent.glob(f".{folder.name}.*"):
        found = pattern.fullmatch(entry.name)
        if found is None:
            continue
        try:
            os.kill(int(found[1]), 0)
        except ProcessLookupError:
            shutil.rmtree(entry, ignore_errors=True)
        except OSError:
            pass  # another user's live process


def scores_table(stats: dict, by_policy: dict[str, list[dict]]) -> str:
    """The markdown table: a row per policy sorted by mean AGI, the model's row marked."""
    lines = ["| rank | policy | AGI (s) | WI (s) |", "|---:|---|---:|---:|"]
    order = sorted(stats, key=lambda p: stats[p]["agi"][0])
    for rank, label in enumerate(order, 1):
        mark = NEVER_VISITED_MARK if never_visited(by_policy[label]) else ""
        cells = [
            f"{stats[label][m][0]:.1f} ± {stats[label][m][1]:.1f}{mark}" for m in ("agi", "wi")
        ]
        name = f"**{label} (the model) ◀**" if label == MODEL_LABEL else label
        if label == MODEL_LABEL:
            cells = [f"**{c}**" for c in cells]
        lines.append(f"| {rank} | {name} | {cells[0]} | {cells[1]} |")
    return "\n".join(lines) + "\n"


def ratios_text(stats: dict, best: str) -> str:
    """The model's mean AGI and WI over the best strategy's and CR's."""

    def ratio(other: str) -> str:
        agi = stats[MODEL_LABEL]["agi"][0] / stats[other]["agi"][0]
        wi = stats[MODEL_LABEL]["wi"][0] / stats[other]["wi"][0]
        return f"AGI {agi:.2f} x, WI {wi:.2f} x {other}'s"

    parts = [f"the best strategy by AGI, {best}: {ratio(best)}"]
    if "CR" in stats and best != "CR":
        parts.append(f"CR (the reactive baseline): {ratio('CR')}")
    elif "CR" not in stats:
        parts.append("CR was not among the strategies run")
    return "The model against " + "; ".join(parts) + " (below 1: the model is better)."


def report_text(c: dict, stats: dict, by_policy: dict[str, list[dict]], best: str) -> str:
    """report.md: what was run, the graph, the team's GIF, the table, what to do next."""
    wall, t_load, t_extract, t_eval = c["times"]
    strategies = [p for p in stats if p != MODEL_LABEL]
    runs = len(stats) * c["seeds"]
    span = "0" if c["seeds"] == 1 else f"0..{c['seeds'] - 1}"
    return "\n".join(
        [
            f"# TopoPatrol demo: a learned team of {c['agents']} on `{c['map']}`",
            "",
            "## What was run",
            "",
            f"`python -m agents.demo --map {c['map']} --model {c['model']} --agents "
            f"{c['agents']} --seeds {c['seeds']} --horizon {c['horizon']:g}"
            + (
                f" --strategies {' '.join(strategies)}`"
                if len(strategies) < len(STRATEGIES)
                else "`"
            ),
            "",
            f"1. The map was extracted into a patrol graph (`{c['stem']}.graph`, "
            f"`{c['stem']}.json`, the picture `{c['stem']}.png`):",
            "",
            f"   `{c['extraction'].split(';')[0]}`",
            "",
            f"2. The learned model `{c['model']}` (MaskablePPO, one policy shared by the team) "
            f"and {len(strategies)} classic strategies ({', '.join(strategies)}) each "
            f"patrolled the graph with {c['agents']} agents for {c['horizon']:g} simulated "
            f"seconds from every evaluation seed {span} (the same start positions for every "
            f"policy): {runs} episodes, in `eval/` (`results.md`, `results.csv`, "
            "`results.json`, plots).",
            "3. The model's episode from seed 0 was recorded: `team.gif`.",
            "",
            f"Wall time {wall:.0f} s (loading the model {t_load:.0f} s, extraction "
            f"{t_extract:.0f} s, evaluation {t_eval:.0f} s, the GIF and this report the rest).",
            "",
            "## The graph",
            "",
            f"![the map, its skeleton (red) and graph vertices (blue)]({c['stem']}.png)",
            "",
            "## The learned team",
            "",
            f"Seed 0, vertex colour = idleness: AGI {c['gif']['agi']:.1f} s, "
            f"WI {c['gif']['wi']:.1f} s.",
            "",
            "![the learned team patrolling](team.gif)",
            "",
            "## Scores",
            "",
            "Average graph idleness (AGI) and worst idleness (WI), mean ± 95 % confidence "
            f"interval over the {c['seeds']} episodes, lower is better, sorted by AGI"
            f" ({NEVER_VISITED_MARK}: some vertex was never visited in one of the episodes).",
            "",
            scores_table(stats, by_policy),
            ratios_text(stats, best),
            "",
            "## Next",
            "",
            "Train a model of your own in a minute or two, then show it here:",
            "",
            "```sh",
            f"topo-train --map {c['map']} --agents {c['agents']} --steps 51200 -o runs/{c['stem']}",
            f"python -m agents.demo --map {c['map']} --model runs/{c['stem']}/model.zip "
            f"-o out/demo-{c['stem']}",
            "```",
            "",
            "The study behind the project's claims is `make study`; its results are in "
            "docs/results.md.",
            "",
        ]
    )


def main(argv: list[str] | None = None) -> int:
    p = Parser(
        prog="python -m agents.demo",
        description="Extract a map, evaluate the classic strategies and a learned model on "
        "it, record the learned team and write OUT/report.md.",
    )
    p.add_argument("-o", "--output", type=Path, default=Path("out/demo"), help="output folder")
    p.add_argument("--map", default="office", help="bundled map name, ROS map YAML or image")
    p.add_argument("--model", type=Path, default=DEFAULT_MODEL, help="a saved MaskablePPO model")
    p.add_argument("--agents", type=int, default=2, help="team size")
    p.add_argument("--seeds", type=int, default=5, help="evaluation seeds 0..N-1")
    p.add_argument("--horizon", type=float, default=1800.0, help="simulated seconds")
    p.add_argument("--strategies", nargs="+", help="the strategies to compare with (default: all)")
    p.add_argument("--frames", type=int, default=GIF_FRAMES, help="frames of the GIF")
    p.add_argument("--workers", type=int, help="evaluation processes (default: one per core)")

    def body() -> str:
        args = p.parse_args(argv)
        res = run_demo(
            args.output,
            args.map,
            args.model,
            args.agents,
            args.seeds,
            args.horizon,
            args.strategies,
            args.frames,
            args.workers,
            say=lambda line: print(line, flush=True),
        )
        agi = res.stats[MODEL_LABEL]["agi"]
        ratio = agi[0] / res.stats[res.best]["agi"][0]
        return (
            f"{args.map}, {args.agents} agents, {args.seeds} seeds: the model's AGI "
            f"{agi[0]:.1f} ± {agi[1]:.1f} s, {ratio:.2f} x the best strategy's "
            f"({res.best}); {res.wall_s:.0f} s -> {res.report}"
        )

    return run_main("agents.demo", body, errors=(ValueError, OSError, ImportError))


if __name__ == "__main__":
    sys.exit(main())
