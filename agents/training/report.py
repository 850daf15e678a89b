"""The report of a training run, written into its folder when training ends: the model
card ``README.md`` (config, steps, wall time, steps/s, the scores table, versions),
``scores.md`` (the table alone), ``report.json`` (every episode's metrics, the
training sessions), ``graph.png`` (the patrolled graph on its map) and ``team.gif``
(the learned team patrolling, recorded by :func:`topo_gym.demo.record_gif`).

The model (``model.zip`` and, if kept, ``best_model.zip``) and the baselines (the
config's ``defaults.baselines``, by default CR, SEBS and TSP) each play one episode
from every report seed (:func:`agents.training.scores.report_seeds`, disjoint from the
training and validation seeds), from the same start positions. A run of several maps
and/or team sizes (TopoPatrolMix-v0) is scored on every (map, team size) pair: the
table then has one block of rows per pair (:func:`pairs_table`), ``report.json`` a
``pairs`` list; the pictures are of the first map and pair.
"""

from __future__ import annotations

import json
import platform
from pathlib import Path

import yaml

from agents.evaluation.report import mean_ci, provenance
from agents.strategies import make_policy
from extraction.render import overlay, write_png
from topo_base.atomic import atomic_write_many
from topo_gym.demo import record_gif
from topo_gym.maps import MapSource

from .config import env_grid
from .scores import (
    eval_envs,
    make_eval_env,
    report_seeds,
    score,
    training_seeds,
    validation_seeds,
)

#: the columns of the scores table: (metric, heading)
COLUMNS = (("agi", "AGI (s)"), ("wi", "WI (s)"))
#: frames of team.gif, its frames per second and its long side (px; frames drawn larger
#: are scaled down: the GIF encodes several times faster)
GIF_FRAMES, GIF_FPS, GIF_SIDE = 60, 8, 480
#: the packages whose versions the model card lists
CARD_PACKAGES = ("topopatrol", "torch", "stable-baselines3", "sb3-contrib", "gymnasium")

__all__ = [
    "COLUMNS",
    "GIF_FPS",
    "GIF_FRAMES",
    "GIF_SIDE",
    "pairs_table",
    "policy_gif",
    "scores_table",
    "write_report",
]


def policy_gif(path: Path, env, policy, seed: int, frames: int = GIF_FRAMES) -> dict:
    """Record ``policy`` (an :class:`agents.strategies.Policy`) patrolling ``env`` (made with
    ``render_mode="rgb_array"``) from ``seed`` as the GIF ``path``, at the model card's
    frame rate and size; returns the episode's metrics."""
    return record_gif(
        path, env, seed, frames, act=policy.act, on_reset=policy.reset, fps=GIF_FPS, side=GIF_SIDE
    )


def scores_table(scores: dict[str, list[dict]]) -> str:
    """A markdown table: one row per policy, mean and 95 % CI of each column's metric
    over its episodes; the lowest mean of each column in bold."""
    means = {
        c: {p: mean_ci([r[c] for r in runs]) for p, runs in scores.items()} for c, _ in COLUMNS
    }
    best = {c: min(m[0] for m in means[c].values()) for c, _ in COLUMNS}
    lines = [
        "| policy | episodes | " + " | ".join(h for _, h in COLUMNS) + " |",
        "|---|---:|" + "---:|" * len(COLUMNS),
    ]
    for p, runs in scores.items():
        cells = []
        for c, _ in COLUMNS:
            mean, half = means[c][p]
            text = f"{mean:.1f} ± {half:.1f}"
            cells.append(f"**{text}**" if mean == best[c] else text)
        lines.append(f"| {p} | {len(runs)} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _sessions(run_dir: Path, session: dict) -> list[dict]:
    """The training sessions so far: those of the previous report.json, then this one."""
    try:
        earlier = json.loads((run_dir / "report.json").read_text())["sessions"]
        if not isinstance(earlier, list):
            earlier = []
    except (OSError, ValueError, KeyError, TypeError):
        earlier = []
    return [*earlier, session]


def pairs_table(blocks: list[tuple[str, int, dict[str, list[dict]]]]) -> str:
    """A markdown table of several (map, team size) pairs: one block of rows per pair
    ``(map name, team size, {policy: runs})``, as :func:`scores_table`'s rows with the
    map and the team size first; the lowest mean of each column in bold within a block."""
    lines = [
        "| map | agents | policy | episodes | " + " | ".join(h for _, h in COLUMNS) + " |",
        "|---|---:|---|---:|" + "---:|" * len(COLUMNS),
    ]
    for name, k, scores in blocks:
        rows = scores_table(scores).splitlines()[2:]
        lines += [f"| {name} | {k} {row}" for row in rows]
    return "\n".join(lines) + "\n"


def write_report(
    run_dir: Path,
    cfg: dict,
    source: MapSource | list[MapSource],
    session: dict,
    best: dict | None,
) -> Path:
    """Score the run's models and the baselines, draw the graph and the team, and write
    the report files into ``run_dir``; returns the path of README.md. ``source`` is the
    run's map, resolved (a list: its maps, in the config's order: every (map, team size)
    pair is scored, and the pictures are of the first map and pair); ``session`` is
    this training session's ``{steps_from, steps_to, wall_s}``; ``best`` the record of
    best_model.json (or None)."""
    d = cfg["defaults"]
    sources = source if isinstance(source, list) else [source]
    seeds = report_seeds(d)
    envs = eval_envs(cfg["env"], sources)
    horizon = envs[0].horizon_ticks * envs[0].seconds_per_tick
    models = {"ppo (model.zip)": run_dir / "model.zip"}
    # best_model.zip is scored unless it is the final model (saved at the same step)
    if (run_dir / "best_model.zip").is_file() and not (
        best is not None and best["steps"] == session["steps_to"]
    ):
        models["ppo (best_model.zip)"] = run_dir / "best_model.zip"

    def policies():  # fresh ones for each pair, as for a run of one
        out = {name: make_policy("ppo", path=str(p)) for name, p in models.items()}
        return {**out, **{name: make_policy(name) for name in d["baselines"]}}

    blocks = []
    for env in envs:
        pair = {n: score(env, p, seeds) for n, p in policies().items()}
        blocks.append((env.map_name, env.n_agents, pair))
        env.close()
    first = sources[0]
    write_png(run_dir / "graph.png", overlay(first.classes, first.graph, draw_edges=True))
    _, sizes = env_grid(cfg["env"])
    gif_env = make_eval_env(cfg["env"], first, render_mode="rgb_array", n_agents=sizes[0])
    learned = make_policy("ppo", path=str(models["ppo (model.zip)"]))
    policy_gif(run_dir / "team.gif", gif_env, learned, seeds[0])
    gif_env.close()
    sessions = _sessions(run_dir, session)
    versions = provenance()
    table = scores_table(blocks[0][2]) if len(blocks) == 1 else pairs_table(blocks)
    record = {
        "seeds": {
            "training": training_seeds(d),
            "validation": validation_seeds(d),
            "report": seeds,
        },
        "scores": blocks[0][2],
        "best_model": best,
        "sessions": sessions,
        "provenance": versions,
    }
    if len(blocks) > 1:  # every pair's: {map, n_agents, scores}
        del record["scores"]
        record["pairs"] = [{"map": m, "n_agents": k, "scores": sc} for m, k, sc in blocks]
    card = _card(run_dir, cfg, sources, horizon, table, sessions, best, versions)
    atomic_write_many(
        [
            (run_dir / "README.md", card.encode()),
            (run_dir / "scores.md", table.encode()),
            (run_dir / "report.json", (json.dumps(record, indent=2) + "\n").encode()),
        ]
    )
    return run_dir / "README.md"


def _card(
    run_dir: Path,
    cfg: dict,
    sources: list[MapSource],
    horizon: float,
    table: str,
    sessions: list[dict],
    best: dict | None,
    versions: dict,
) -> str:
    d = cfg["defaults"]
    _, sizes = env_grid(cfg["env"])
    steps = sessions[-1]["steps_to"]
    trained = sum(s["steps_to"] - s["steps_from"] for s in sessions)
    wall = sum(s["wall_s"] for s in sessions)
    rate = f"{trained / wall:.0f} steps/s" if wall > 0 else "n/a (no step trained)"
    seeds = report_seeds(d)
    best_text = (
        f"`best_model.zip`: mean AGI {best['agi']:.1f} s at {best['steps']} steps "
        f"on the validation seeds {_span(validation_seeds(d))}"
        + (" (the final model: `model.zip`'s row scores it)" if best["steps"] == steps else "")
        if best
        else "none kept"
    )
    packages = versions.get("packages", {})
    version_rows = [f"| {p} | {packages.get(p, 'not installed')} |" for p in CARD_PACKAGES]
    version_rows.append(f"| python | {platform.python_version()} |")
    if versions.get("commit"):
        version_rows.append(f"| commit | {versions['commit']} |")
    config_text = yaml.safe_dump(cfg, sort_keys=False)
    return "\n".join(
        [
            f"# {cfg['description'] or run_dir.name}",
            "",
            _intro(sources, sizes),
            "",
            "## Training",
            "",
            "| | |",
            "|---|---|",
            f"| steps | {steps} (of {d['total_timesteps']}; {len(sessions)} session(s)) |",
            f"| wall time | {wall:.1f} s of training |",
            f"| speed | {rate} |",
            f"| best model | {best_text} |",
            f"| training seeds | {_span(training_seeds(d))} |",
            "",
            "## Scores",
            "",
            f"One episode of {horizon:g} s per policy from each of the report seeds "
            f"{_span(seeds)} (disjoint from the training and validation seeds), the same "
            "start positions for every policy; mean and 95 % confidence interval over "
            "the episodes, lowest in bold (lower is better).",
            "",
            table,
            "## Pictures",
            "",
            "The graph: `graph.png`; the learned team (`model.zip`, first report seed): "
            "`team.gif`"
            + (
                f" (both on `{sources[0].name}`, the team of {sizes[0]})."
                if len(sources) * len(sizes) > 1
                else "."
            ),
            "",
            "![graph](graph.png)",
            "",
            "![team](team.gif)",
            "",
            "## Config",
            "",
            "`config.yaml` (train again with `topo-train config.yaml -o OTHER_FOLDER`):",
            "",
            "```yaml",
            config_text.rstrip(),
            "```",
            "",
            "## Versions",
            "",
            "| package | version |",
            "|---|---|",
            *version_rows,
            "",
            "## Use it",
            "",
            "```sh",
            f"topo-eval --policies ppo:{run_dir}/model.zip CR --seeds 5 -o out/eval/{run_dir.name}",
            f"python -m agents.enjoy --policy ppo:{run_dir}/model.zip -o out/enjoy/{run_dir.name}",
            "```",
            "",
        ]
    )


def _intro(sources: list[MapSource], sizes: list[int]) -> str:
    """The model card's first sentence: who patrols which maps."""

    def described(s: MapSource) -> str:
        g = s.graph
        return (
            f"`{s.name}` ({g.n_vertices} vertices, {g.n_edges} edges, "
            f"{g.total_length_m():.1f} m of edges)"
        )

    if len(sources) * len(sizes) == 1:
        return (
            f"A MaskablePPO policy (sb3-contrib) shared by a team of {sizes[0]} agents on "
            f"{described(sources[0])}, trained with TopoPatrol's `topo-train`."
        )
    teams = ", ".join(map(str, sizes))
    return (
        f"A MaskablePPO policy (sb3-contrib) shared by teams of {teams} agents on "
        f"{', '.join(map(described, sources))}, trained with TopoPatrol's `topo-train` on "
        "a map and a team size drawn at each episode (TopoPatrolMix-v0); the scores "
        "have one block of rows per (map, team size)."
    )


def _span(seeds: list[int]) -> str:
    """``a..b`` for consecutive seeds (``a`` for one)."""
    return str(seeds[0]) if len(seeds) == 1 else f"{seeds[0]}..{seeds[-1]}"
