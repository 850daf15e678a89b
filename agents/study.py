"""The learned-vs-heuristic study of the committed models: ``python -m agents.study``.

Per-map models (``models/<name>.zip``: office, cumberland, example, grid) play their map
with 1, 2, 4 agents, ``generalist`` (trained on generated floors only) patrolling_sim's
seven maps with 1, 2, 4, 8; the eleven strategies run once in every cell a model plays,
all as resumable :func:`agents.evaluation.grid.evaluate` grids under ``--out`` (seeds
0..N-1: the same starts for every policy). ``--doc`` (atomic; pictures in the folder of
its stem) has the tables, ratios, paired differences and checks (reported, not tuned):
item 1, a per-map model's mean AGI below RAND's, CR's, HCR's and within 1.10x of the best
strategy's in every cell (target: below all but MSP's and TSP's, within 1.05x); item 2,
the generalist's below CR's and HCR's on 6 of the 7 maps, with 2 and with 4 agents.
"""

from __future__ import annotations

import hashlib
import math
import shlex
import sys
import time
from dataclasses import dataclass
from os.path import relpath
from pathlib import Path

import numpy as np
import yaml
from matplotlib import colormaps
from matplotlib.figure import Figure

from agents.evaluation import report
from agents.evaluation.grid import evaluate
from agents.evaluation.report import agents_text, mean_ci
from agents.evaluation.store import read_done
from agents.strategies import POLICIES
from agents.training.callbacks import CURVE_COLUMNS, read_curve
from agents.training.train import saved_steps
from topo_base.atomic import atomic_write_text
from topo_base.cli import Parser, run_main
from topo_base.config import did_you_mean
from topo_base.data import expand

SUITE = ("grid", "example", "cumberland", "1r5", "broughton", "DIAG_labs", "DIAG_floor1")
PER_MAP, GENERALIST = ("office", "cumberland", "example", "grid"), "generalist"
MODELS = (*PER_MAP, GENERALIST)
STRATEGIES = tuple(p for p in POLICIES if p != "ppo")
MUST_BEAT, EXCEPT = ("RAND", "CR", "HCR"), ("MSP", "TSP")  # item 1; its target: all but EXCEPT
ITEM2_BEAT, ITEM2_TEAMS, ITEM2_NEED = ("CR", "HCR"), (2, 4), 6
LABELS = {"agi": "AGI (s)", "wi": "WI (s)"}
YES = {True: "yes", False: "no"}
PPO = "ppo:"  # + a model's name: its policy name in the rows and tables


def map_spec(name: str) -> str:
    """The map of a short name: ``office`` is bundled, the rest are patrolling_sim's."""
    return name if name == "office" else f"data:anchors/patrolling_sim/maps/{name}/{name}.graph"


def cells_of(name: str) -> tuple[tuple[str, ...], tuple[int, ...]]:
    """The maps and team sizes model ``name`` is scored on."""
    return (SUITE, (1, 2, 4, 8)) if name == GENERALIST else ((name,), (1, 2, 4))


def by_seed(rows: list[dict], m: str, k: int, p: str, metric: str = "agi") -> dict[int, float]:
    """{seed: metric} of policy ``p`` on map ``m`` with ``k`` agents. Rows, here and in the
    pure functions below: {"map" (short name), "n_agents", "policy", "seed", "agi", "wi",
    "horizon", optionally "never_visited"}."""
    return {
        int(r["seed"]): float(r[metric])
        for r in rows
        if r["map"] == m and r["n_agents"] == k and r["policy"] == p
    }


def settings_text(rows: list[dict]) -> str:
    """How many seeds (which) and what horizon stand behind ``rows``."""
    if not (seeds := sorted({int(r["seed"]) for r in rows})):
        return "no runs"
    span = f"{seeds[0]}..{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1)) else seeds
    horizons = ", ".join(f"{h:g}" for h in sorted({float(r["horizon"]) for r in rows}))
    return f"{len(seeds)} seeds ({span}), horizon {horizons} s"


def table(rows: list[dict], m: str, teams, policies, metric: str) -> list[str]:
    """``metric`` on ``m``: a row per policy, a column per team size, mean ± 95 % CI over
    the seeds, the best mean of a column in bold, † where some vertex was never visited."""
    mine = [r for r in rows if r["map"] == m and r["policy"] in policies]
    caption = f"{LABELS[metric]} on {m}: mean ± 95 % CI over {settings_text(mine)}."
    return [caption, "", *report.metric_table(mine, m, teams, policies, metric, LABELS[metric]), ""]


@dataclass(frozen=True)
class Cell:
    """A model against the strategies in one (map, team size) cell: its mean AGI, each
    strategy's, and per seed the model's AGI minus the best strategy's."""

    n_agents: int
    model: float
    means: dict[str, float]
    diffs: list[float]

    @property
    def best(self) -> str:
        return min(self.means, key=self.means.__getitem__)

    @property
    def ratio(self) -> float:
        return self.model / self.means[self.best]  # AGIs are > 0

    def against(self, names) -> tuple[float, str] | None:
        """(model / the lowest mean AGI among ``names``, that strategy); None if none ran."""
        present = [p for p in names if p in self.means]
        low = min(present, key=self.means.__getitem__) if present else None
        return None if low is None else (self.model / self.means[low], low)


def compare(rows: list[dict], policy: str, m: str, k: int, strategies) -> Cell | None:
    """``policy``'s cell on ``m`` with ``k`` agents; None without runs of it and a strategy."""
    mine = by_seed(rows, m, k, policy)
    runs = {p: v for p in strategies if (v := by_seed(rows, m, k, p))}
    if not mine or not runs:
        return None
    means = {p: float(np.mean(list(v.values()))) for p, v in runs.items()}
    best = runs[min(means, key=means.__getitem__)]
    diffs = [mine[s] - best[s] for s in sorted(mine.keys() & best.keys())]
    return Cell(k, float(np.mean(list(mine.values()))), means, diffs)


def cell_line(c: Cell) -> str:
    """A cell: the ratio to the best strategy, the paired difference over the seeds (mean
    ± 95 % CI, seeds where the model is lower), which of item 1's conditions hold."""
    d, ci = mean_ci(c.diffs)
    text = (
        f"- {agents_text(c.n_agents)}: model / best strategy ({c.best}) AGI {c.ratio:.3f}; "
        f"paired difference model - {c.best} {d:+.1f} ± {ci:.1f} s, model lower on "
        f"{sum(x < 0 for x in c.diffs)} of {len(c.diffs)} seeds"
    )
    beats = ", ".join(f"{p} {YES[c.model < c.means[p]]}" for p in MUST_BEAT if p in c.means)
    text += f"; lower than {beats}" if beats else ""
    if (others := c.against([p for p in c.means if p not in EXCEPT])) is not None:
        text += f"; lower than every strategy but {', '.join(EXCEPT)}: {YES[others[0] < 1]}"
    return text + f"; within 1.10x: {YES[c.ratio <= 1.10]}, within 1.05x: {YES[c.ratio <= 1.05]}"


def item1(cells: list[Cell]) -> list[str]:
    """Item 1 over a model's cells: each check PASS/FAIL with its worst figure."""
    if not cells:
        return ["- no cell to check"]
    others = sorted({p for c in cells for p in c.means if p not in EXCEPT})
    to_best = [(c.ratio, c.best, c.n_agents) for c in cells]

    def against(names) -> list[tuple[float, str, int]]:
        return [(*a, c.n_agents) for c in cells if (a := c.against(names)) is not None]

    checks = [  # (kind, what, [(ratio, strategy, team size) per cell], limit, ratio may equal it)
        ("must show", f"lower mean AGI than {', '.join(MUST_BEAT)}", against(MUST_BEAT), 1, 0),
        ("must show", "within 1.10x of the best strategy", to_best, 1.10, 1),
        ("target", f"lower than every strategy but {', '.join(EXCEPT)}", against(others), 1, 0),
        ("target", "within 1.05x of the best strategy", to_best, 1.05, 1),
    ]
    out = []
    for kind, what, figures, limit, inclusive in checks:
        if not figures:
            out.append(f"- {kind}: {what} in every cell: n/a (none of those strategies ran)")
            continue
        w = max(figures, key=lambda f: f[0])
        verdict = "PASS" if (w[0] <= limit if inclusive else w[0] < limit) else "FAIL"
        worst = f"{w[0]:.3f}x the mean AGI of {w[1]}, {agents_text(w[2])}"
        out.append(f"- {kind}: {what} in every cell: **{verdict}** (worst: {worst})")
    return out


def item2(rows: list[dict], policy: str, maps, strategies, need: int = ITEM2_NEED) -> list[str]:
    """Item 2 per team size: on how many maps ``policy`` has a lower mean AGI than each of
    CR and HCR, PASS when at least ``need``."""
    vs, out = [p for p in ITEM2_BEAT if p in strategies], []
    for k in ITEM2_TEAMS:
        cells = {m: compare(rows, policy, m, k, vs) for m in maps}
        if all(c is None for c in cells.values()):
            out.append(f"- {agents_text(k)}: not run")
            continue
        lost = [m for m, c in cells.items() if c is None or c.against(vs)[0] >= 1]
        n = len(cells) - len(lost)
        out.append(
            f"- {agents_text(k)}: lower mean AGI than {' and '.join(vs)} on {n} of {len(cells)} "
            f"maps (need {need}): **{'PASS' if n >= need else 'FAIL'}**"
            + (f"; not on {', '.join(lost)}" if lost else "")
        )
    return out


def per_map_section(name: str, rows: list[dict], teams, strategies, pictures: str) -> list[str]:
    """A per-map model's tables, a line per cell and the item-1 summary."""
    policies = [PPO + name, *strategies]
    lines = [f"### {name}", "", f"![{name}: AGI by policy]({pictures}/{name}-agi.png)", ""]
    for metric in LABELS:
        lines += table(rows, name, teams, policies, metric)
    cells = [c for k in teams if (c := compare(rows, PPO + name, name, k, strategies))]
    mine = [r for r in rows if r["map"] == name and r["policy"] in policies]
    lines += [f"Per cell ({settings_text(mine)}, paired over the seeds: same starts):", ""]
    lines += [cell_line(c) for c in cells] + ["", f"Summary of {name} (item 1):", ""]
    return [*lines, *item1(cells), ""]


def generalist_section(rows: list[dict], maps, teams, strategies, pictures: str) -> list[str]:
    """The generalist's tables per map, its ratio to the best strategy per cell, item 2."""
    name, policies = GENERALIST, [PPO + GENERALIST, *strategies]
    lines = [f"![{name}: AGI by policy]({pictures}/{name}-agi.png)", ""]
    for m in maps:
        lines += [f"### {name} on {m}", ""]
        for metric in LABELS:
            lines += table(rows, m, teams, policies, metric)
    mine = [r for r in rows if r["map"] in maps and r["policy"] in policies]
    lines += [
        "### Ratio to the best strategy",
        "",
        f"Generalist mean AGI / the best strategy's (which), {settings_text(mine)}.",
        "",
        "| map | " + " | ".join(agents_text(k) for k in teams) + " |",
        "|---" * (len(teams) + 1) + "|",
    ]
    for m in maps:
        cells = [compare(rows, PPO + name, m, k, strategies) for k in teams]
        text = ["–" if c is None else f"{c.ratio:.3f} ({c.best})" for c in cells]
        lines.append(f"| {m} | " + " | ".join(text) + " |")
    return [*lines, "", "Item 2 (zero-shot):", "", *item2(rows, PPO + name, maps, strategies), ""]


def bar_chart(path: Path, rows: list[dict], policy: str, maps, teams, strategies) -> None:
    """Grouped bars of mean AGI (95 % CI whiskers clipped at 0) per team size, a panel per
    map, ``policy`` highlighted (black, red edge)."""
    policies, ncols = [policy, *strategies], min(2, len(maps))
    fig = Figure(figsize=(7 * ncols, 3.4 * math.ceil(len(maps) / ncols)), layout="tight")
    axes = list(fig.subplots(math.ceil(len(maps) / ncols), ncols, squeeze=False).flat)
    width, x = 0.8 / len(policies), np.arange(len(teams))
    for ax, m in zip(axes, maps, strict=False):
        for i, p in enumerate(policies):
            stats = [mean_ci(list(by_seed(rows, m, k, p).values()) or [np.nan]) for k in teams]
            style = {"label": p, "yerr": report.whiskers(stats), "color": colormaps["tab20"](i)}
            if p == policy:
                style.update(color="black", edgecolor="red", linewidth=1.5, ecolor="red")
            ax.bar(x + i * width, [s[0] for s in stats], width, **style)
        ax.set_xticks(x + width * (len(policies) - 1) / 2, [str(k) for k in teams])
        ax.set(title=m, xlabel="agents", ylabel="mean AGI (s)")
    for ax in axes[len(maps) :]:
        ax.axis("off")
    axes[0].legend(fontsize=7, ncol=3)
    report.save_png(fig, path)


def curve_lines(name: str, csv_path: Path, figures: Path) -> list[str]:
    """A model's learning-curve paragraph, its picture (AGI on the validation seeds by
    training steps: the mean and each pair's) written, or why there is none."""
    try:
        curve = read_curve(csv_path)
    except ValueError as exc:
        return [f"- {name}: no learning curve ({exc}).", ""]
    if not curve:
        return [f"- {name}: no learning curve: `{csv_path}` is missing or empty.", ""]
    fig = Figure(figsize=(7, 4), layout="tight")
    ax, steps = fig.subplots(), [r["steps"] for r in curve]
    pairs = [c for c in curve[0] if c not in CURVE_COLUMNS]  # agi:MAP:K; named if few
    for col in pairs:
        pair = col.split(":", 1)[-1].replace(":", ", ") + " agents" if len(pairs) <= 12 else None
        ax.plot(steps, [r[col] for r in curve], ".-", linewidth=0.8, alpha=0.7, label=pair)
    ax.plot(steps, [r["agi"] for r in curve], "o-", color="black", linewidth=2, label="mean")
    ax.set(title=f"{name}: validation AGI during training", xlabel="steps", ylabel="AGI (s)")
    ax.legend(fontsize=7, ncol=2)
    report.save_png(fig, figures / f"{name}-curve.png")
    return [
        f"- {name}: AGI on the fixed validation seeds, logged during training (`{csv_path}`: "
        f"{len(curve)} evaluation(s), the last at {curve[-1]['steps']:.0f} steps with "
        f"{curve[-1]['agi']:.1f} s).",
        "",
        f"  ![{name}: learning curve]({figures.name}/{name}-curve.png)",
        "",
    ]


def model_info(models: Path, name: str, doc: Path) -> dict:
    """A model's zip, its steps, training config and version (the start of its sha256:
    its runs' folder, so that a retrained model is never scored by an older one's runs)."""
    zip_path, cfg_path = models / f"{name}.zip", models / f"{name}.yaml"
    if not zip_path.is_file():
        raise ValueError(f"{zip_path}: no such model; make train-all trains the committed models")
    try:
        steps = saved_steps(zip_path)
    except ValueError as exc:
        raise ValueError(f"{zip_path}: not a readable SB3 model ({exc})") from None
    info = {"zip": zip_path, "steps": steps, "link": relpath(cfg_path, doc.parent)}
    info["version"] = hashlib.sha256(zip_path.read_bytes()).hexdigest()[:12]
    try:
        info["config"] = yaml.safe_load(cfg_path.read_text()) if cfg_path.is_file() else None
    except yaml.YAMLError as exc:
        raise ValueError(f"{cfg_path}: not valid YAML ({exc})") from None
    return info


def config_text(info: dict, name: str) -> str:
    """A training config in one table cell: a link and its main values."""
    cfg = info["config"]
    if not isinstance(cfg, dict):
        return f"no training config at `{info['link']}`"
    env, d = cfg.get("env") or {}, cfg.get("defaults") or {}
    floors = cfg["floors"] if isinstance(cfg.get("floors"), dict) else {}  # generated floors
    maps = env.get("map", f"{floors.get('count')} generated floors")
    maps = f"{len(maps)} maps" if isinstance(maps, list) and len(maps) > 3 else maps
    return (
        f"[{name}.yaml]({info['link']}): {cfg.get('description', '')} (map {maps}, agents "
        f"{env.get('n_agents')}, horizon {env.get('horizon')} s, {d.get('total_timesteps')} "
        f"steps asked, seed {d.get('seed')})"
    )


def study(
    models: Path = Path("models"),
    out: Path = Path("out/study"),
    doc: Path = Path("docs/results.md"),
    seeds: int = 10,
    horizon: float = 3600.0,
    only: list[str] | None = None,
    strategies=STRATEGIES,
    workers: int | None = None,
    progress: bool = True,
    command: str = "python -m agents.study",
) -> str:
    """Run (or resume) the study of the models ``only`` names (default: all) and write
    ``doc`` and its pictures; returns a one-line summary. A model zip missing is a
    ValueError naming it, raised before any run starts."""
    t0 = time.perf_counter()
    for n in only or []:
        if n not in MODELS:
            hint = did_you_mean(n, MODELS)
            raise ValueError(f"--only {n}: not a model{hint} (models: {', '.join(MODELS)})")
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise ValueError(f"--seeds must be an integer >= 1, got {seeds!r}")
    if not (math.isfinite(horizon) and horizon > 0):
        raise ValueError(f"--horizon must be a number of seconds > 0, got {horizon!r}")
    names = [n for n in MODELS if not only or n in only]
    infos = {n: model_info(models, n, doc) for n in names}
    cells = [(m, k) for n in names for m in cells_of(n)[0] for k in cells_of(n)[1]]
    needed = {m: sorted({k for c, k in cells if c == m}) for m in ["office", *SUITE]}
    path = {m: expand(map_spec(m)) for m, ks in needed.items() if ks}  # maps any model plays
    short = {p: m for m, p in path.items()}
    grids = [(out / n / infos[n]["version"], [path[m] for m in cells_of(n)[0]], cells_of(n)[1], n)
             for n in names]  # fmt: skip
    grids += [(out / "strategies" / m, [path[m]], needed[m], None) for m in path]
    rows, made = [], 0
    settings = {"seeds": seeds, "horizon": horizon, "workers": workers, "progress": progress}
    keep = ("n_agents", "policy", "seed", "agi", "wi", "horizon", "never_visited")
    for folder, maps, teams, n in grids:
        held = len(read_done(folder / "results.csv").rows)
        policies = [f"ppo:{infos[n]['zip']}"] if n else list(strategies)
        print(f"agents.study: {folder}: {len(maps)} map(s) x {list(teams)} agents", file=sys.stderr)
        got = evaluate(maps, teams, policies, out_dir=folder, resume=True, **settings)
        made += len(read_done(folder / "results.csv").rows) - held
        named = {"policy": PPO + n} if n else {}
        rows += [
            {**{k: r[k] for k in keep if k in r}, "map": short[r["map"]], **named} for r in got
        ]
    wall = time.perf_counter() - t0
    figures = doc.parent / doc.stem
    figures.mkdir(parents=True, exist_ok=True)
    text = render(names, infos, rows, list(strategies), figures, command, wall, made, out)
    atomic_write_text(doc, text)
    return f"{doc}: {len(rows)} runs ({made} made now), {len(names)} model(s), wall {wall:.0f} s"


def render(names, infos, rows, strategies, figures: Path, command, wall, made, out) -> str:
    """The study's markdown (writing its pictures into ``figures``)."""
    prov = report.provenance()
    packages = ", ".join(f"{k} {v}" for k, v in prov["packages"].items() if k != "topopatrol")
    lines = [
        "# Results: the committed models against patrolling_sim's strategies",
        "",
        f"Made by `{command}`: {wall:.0f} s of wall time, {made} of the {len(rows)} runs made "
        f"then (the rest resumed from `{out}`). Every run: {settings_text(rows)}, warm-up 0 s, "
        "speed 1 m/s, topo-eval's evaluation seeds (the same start positions for every "
        "policy); the models act deterministically, with masked actions. Commit "
        f"`{(prov.get('commit') or 'unknown')[:12]}`, topopatrol {prov.get('version')}, "
        f"Python {prov.get('python')}, {prov.get('platform')}; {packages}.",
        "",
        "| model | training steps (sha256) | training config | scored on |",
        "|---|---|---|---|",
    ]
    for n, (ms, ks) in ((n, cells_of(n)) for n in names):
        steps = f"{infos[n]['steps']:,} (`{infos[n]['version']}`)"
        cell = f"{', '.join(ms)} x {', '.join(map(str, ks))} agents"
        lines.append(f"| {n} | {steps} | {config_text(infos[n], n)} | {cell} |")
    lines.append("")
    if per_map := [n for n in names if n != GENERALIST]:
        lines += ["## Per-map models", ""]
        for n in per_map:
            lines += per_map_section(n, rows, cells_of(n)[1], strategies, figures.name)
    if GENERALIST in names:
        lines += ["## Generalist (zero-shot on patrolling_sim's maps)", ""]
        lines += generalist_section(rows, SUITE, (1, 2, 4, 8), strategies, figures.name)
    lines += ["## Learning curves", ""]
    for n in names:
        bar_chart(figures / f"{n}-agi.png", rows, PPO + n, *cells_of(n), strategies)
        lines += curve_lines(n, infos[n]["zip"].with_suffix(".csv"), figures)
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    p = Parser(prog="python -m agents.study", description=__doc__)
    p.add_argument("--models", type=Path, default=Path("models"), help="folder of the model zips")
    p.add_argument("--out", type=Path, default=Path("out/study"), help="the runs' folders")
    p.add_argument("--doc", type=Path, default=Path("docs/results.md"), help="the report")
    p.add_argument("--seeds", type=int, default=10, help="run seeds 0..N-1")
    p.add_argument("--horizon", type=float, default=3600.0, help="simulated seconds per run")
    p.add_argument("--only", nargs="+", metavar="NAME", help=f"models ({', '.join(MODELS)})")

    def body() -> str:
        a = p.parse_args(argv)
        command = shlex.join(["python", "-m", "agents.study", *argv])
        return study(a.models, a.out, a.doc, a.seeds, a.horizon, a.only, command=command)

    return run_main("agents.study", body)


if __name__ == "__main__":
    sys.exit(main())
