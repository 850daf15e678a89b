"""The committed models in ``models/``: each one a training run's ``best_model.zip``
with its config, learning curve and training record, and ``models/README.md``, the
table of them all (``make train-all`` retrains and publishes every one).

``python -m agents.training.models RUN NAME`` copies from the run folder ``RUN``:

- ``models/NAME.zip``: ``best_model.zip`` (the model the run's evaluations on its
  validation seeds picked), else ``model.zip``;
- ``models/NAME.yaml``: the training config file the run was started from
  (``--config``, by default ``configs/train/NAME.yaml``);
- ``models/NAME.csv``: ``evaluations.csv``, the learning curve logged during training;
- ``models/NAME.json``: what trained it (steps, wall time, steps/s, the load average
  around the run, the maps and team sizes) and the report's scores (the model against
  the run's baselines on its report seeds, per (map, team size) pair);

then rewrites ``models/README.md`` from every ``models/*.json``. Every file is
written atomically.
"""

from __future__ import annotations

import json
from pathlib import Path

from topo_base.atomic import atomic_write_many, atomic_write_text
from topo_base.cli import Parser, run_main
from topo_base.config import read_mapping

from .config import env_grid
from .scores import mean_metrics
from .train import saved_steps

ROOT = Path(__file__).resolve().parents[2]
MODELS_DIR = ROOT / "models"
CONFIGS_DIR = ROOT / "configs" / "train"

__all__ = ["MODELS_DIR", "models_table", "publish"]


def _read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ValueError(
            f"{path}: cannot read it ({exc}); is it a finished topo-train run?"
        ) from None


def _pair_scores(report: dict, model_file: str) -> list[dict]:
    """{map, n_agents, agi: {policy: mean AGI}} per pair of a run's report.json; the
    published model (``model_file``; the report scores best_model.zip only when it is not
    the final model) is the policy ``model``, the other model left out."""
    blocks = report.get("pairs") or [{"map": None, "n_agents": None, "scores": report["scores"]}]
    out = []
    for b in blocks:
        means = {}
        mine = f"ppo ({model_file})" if f"ppo ({model_file})" in b["scores"] else "ppo (model.zip)"
        for p, runs in b["scores"].items():
            if p.startswith("ppo") and p != mine:
                continue
            label = "model" if p.startswith("ppo") else p
            means[label] = round(mean_metrics(runs, "agi"), 2)
        out.append({"map": b.get("map"), "n_agents": b.get("n_agents"), "agi": means})
    return out


def publish(run_dir: Path, name: str, config: Path | None = None, models: Path = MODELS_DIR):
    """Copy run ``run_dir``'s model, config, curve and record to ``models/NAME.*`` and
    rewrite ``models/README.md``; ValueError naming what is missing."""
    run_dir = Path(run_dir)
    model = run_dir / "best_model.zip"
    if not model.is_file():
        model = run_dir / "model.zip"
    if not model.is_file():
        raise ValueError(f"{run_dir}: no best_model.zip or model.zip; train it first")
    config = Path(config) if config is not None else CONFIGS_DIR / f"{name}.yaml"
    if not config.is_file():
        raise ValueError(f"--config: {config}: no such file (the run's training config)")
    report = _read_json(run_dir / "report.json")
    resolved = _run_config(run_dir / "config.yaml")
    sessions = report.get("sessions", [])
    steps = sum(s["steps_to"] - s["steps_from"] for s in sessions)
    wall = sum(s["wall_s"] for s in sessions)
    maps, sizes = env_grid(resolved["env"])
    floors = resolved.get("floors")
    record = {
        "name": name,
        "config": _shown(config),
        "maps": (
            f"{floors['count']} generated floors ({', '.join(floors['styles'])})"
            if floors
            else [Path(str(m)).stem for m in maps]
        ),
        "team_sizes": sizes,
        "model_file": model.name,
        "model_steps": _model_steps(model),
        "trained_steps": steps,
        "wall_s": round(wall, 1),
        "steps_per_s": round(steps / wall, 1) if wall > 0 else None,
        "load_average": [s.get("load_average") for s in sessions],
        "best_model": report.get("best_model"),
        "report_seeds": report["seeds"]["report"],
        "scores": _pair_scores(report, model.name),
    }
    models.mkdir(parents=True, exist_ok=True)
    files = [
        (models / f"{name}.zip", model.read_bytes()),
        (models / f"{name}.yaml", config.read_bytes()),
        (models / f"{name}.json", (json.dumps(record, indent=2) + "\n").encode()),
    ]
    curve = run_dir / "evaluations.csv"
    if curve.is_file():
        files.append((models / f"{name}.csv", curve.read_bytes()))
    else:  # no curve: none of an older model's either
        (models / f"{name}.csv").unlink(missing_ok=True)
    atomic_write_many(files)
    atomic_write_text(models / "README.md", models_table(models))
    return models / f"{name}.zip"


def _shown(path: Path) -> str:
    """``path`` relative to the repository when it lies inside it, else as given."""
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def _model_steps(model: Path) -> int:
    try:
        return saved_steps(model)
    except ValueError as exc:
        raise ValueError(f"{model}: not a readable SB3 model ({exc})") from None


def _run_config(path: Path) -> dict:
    """A run's ``config.yaml`` (read, not checked again: topo-train wrote it)."""
    doc = read_mapping(path, "topo-train run's config")
    if not isinstance(doc.get("env"), dict):
        raise ValueError(f"{path}: not a topo-train run's config (no env block)")
    return doc


def models_table(models: Path = MODELS_DIR) -> str:
    """``models/README.md``: one row per ``models/*.json`` record."""
    lines = [
        "# Committed models",
        "",
        "Each model is a MaskablePPO policy (sb3-contrib) shared by every agent of a team, "
        "trained by `topo-train` from the config beside it and published by "
        "`python -m agents.training.models RUN NAME` (`make train-all` retrains every one: "
        "`NAME.zip` the model picked on validation seeds, `NAME.yaml` its config, "
        "`NAME.csv` its learning curve, `NAME.json` this table's row). The model's steps are "
        "those of the checkpoint the run's validation picked; wall time and steps/s are over "
        "the steps trained. Wall times are of "
        "one training process (one thread) on a 2-core machine, with the 1-minute load "
        "average at its start and end. Scores: mean AGI (s) on the run's report seeds "
        "(disjoint from training and validation seeds), horizon as in the config; "
        "the study of every model against all eleven strategies is `make study` "
        "(docs/results.md).",
        "",
        "| model | maps | team sizes | model's steps | steps trained | wall (s) | steps/s | "
        "load | AGI: model / CR / best baseline |",
        "|---|---|---|---:|---:|---:|---:|---|---|",
    ]
    for path in sorted(models.glob("*.json")):
        r = _read_json(path)
        if not all("model" in pair["agi"] for pair in r.get("scores", [{"agi": {}}])):
            raise ValueError(f"{path}: a record of an older version; publish its run again")
        maps = r["maps"] if isinstance(r["maps"], str) else ", ".join(r["maps"])
        load = (
            "; ".join(f"{a[0]:.1f}-{a[1]:.1f}" for a in r["load_average"] if a is not None)
            or "not recorded"
        )
        cells = []
        for pair in r["scores"]:
            agi = pair["agi"]
            others = {p: v for p, v in agi.items() if p != "model"}
            best = min(others, key=others.get)
            where = f"{pair['map']} x {pair['n_agents']}: " if pair["map"] else ""
            cells.append(
                f"{where}{agi['model']:.1f} / {others.get('CR', float('nan')):.1f} / "
                f"{others[best]:.1f} ({best})"
            )
        lines.append(
            f"| `{r['name']}.zip` | {maps} | {', '.join(map(str, r['team_sizes']))} | "
            f"{r['model_steps']} | {r['trained_steps']} | {r['wall_s']:.0f} | "
            f"{r['steps_per_s']} | {load} | "
            f"{'<br>'.join(cells)} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = Parser(prog="python -m agents.training.models", description=__doc__)
    p.add_argument("run", type=Path, help="the topo-train run folder")
    p.add_argument("name", help="the model's name in models/ (office, generalist, ...)")
    p.add_argument(
        "--config", type=Path, help="its training config (default: configs/train/NAME.yaml)"
    )
    p.add_argument("--models", type=Path, default=MODELS_DIR, help="the models folder")

    def body() -> str:
        args = p.parse_args(argv)
        if not args.name.isidentifier():
            raise ValueError(f"name {args.name!r}: use letters, digits and _ (a file name)")
        return f"published {publish(args.run, args.name, args.config, args.models)}"

    return run_main("agents.training.models", body)


if __name__ == "__main__":
    raise SystemExit(main())
