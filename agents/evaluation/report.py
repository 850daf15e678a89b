"""Results of an evaluation grid: JSON with provenance, markdown tables (means with
95 % Student-t confidence intervals, the WI lower bounds; a cell is marked † when some
vertex was never visited in one of its runs), plots (confidence whiskers clipped at 0)."""

from __future__ import annotations

import io
import json
import math
import platform
import subprocess
from importlib import metadata
from pathlib import Path

import numpy as np

from topo_base.atomic import atomic_write_bytes, atomic_write_text
from topo_gym.layout import Layout
from topo_gym.maps import MapSource

from .bounds import lower_bound

PACKAGES = (
    "topopatrol",
    "numpy",
    "opencv-python-headless",
    "gymnasium",
    "numba",
    "torch",
    "stable-baselines3",
    "sb3-contrib",
    "matplotlib",
)


def provenance() -> dict:
    """Project version and commit, Python and package versions."""
    versions = {}
    for p in PACKAGES:
        try:
            versions[p] = metadata.version(p)
        except metadata.PackageNotFoundError:
            pass
    commit = None
    try:
        root = Path(__file__).resolve().parents[2]
        commit = (
            subprocess.run(
                ["git", "-C", str(root), "rev-parse", "HEAD"],
                capture_output=True,
                text=True,
                timeout=5,
            ).stdout.strip()
            or None
        )
    except (OSError, subprocess.SubprocessError):
        pass
    return {
        "version": versions.get("topopatrol"),
        "commit": commit,
        "python": platform.python_version(),
        "platform": platform.platform(),
        "packages": versions,
    }


def bounds_for(
    sources: dict[str, MapSource], teams: list[int], speed: float
) -> dict[tuple[str, int], float]:
    """Lower bound on WI (s) per (map, team size)."""
    out = {}
    for m, source in sources.items():
        layout = Layout(source.graph, m)
        for k in teams:
            out[(m, k)] = float(lower_bound(layout, k, speed))
    return out


def write_reports(
    out: Path, rows, curves, sources, teams, policies, speed, horizon, warmup, config
) -> None:
    """results.json, results.md and the plots of a grid over ``sources`` (map -> its
    resolved MapSource, in the grid's order)."""
    maps = list(sources)
    bounds = bounds_for(sources, teams, speed)
    window = horizon - warmup
    record = {
        "provenance": provenance(),
        "config": config
        or {
            "maps": maps,
            "teams": teams,
            "policies": policies,
            "speed": speed,
            "horizon": horizon,
            "warmup": warmup,
        },
        "bounds": [
            {"map": m, "n_agents": k, "wi_lower_bound": b, "compared": window >= 2 * b}
            for (m, k), b in bounds.items()
        ],
        "rows": rows,
        "curves": [
            {"map": k[0], "n_agents": k[1], "policy": k[2], "seed": k[3], "igi": v}
            for k, v in curves.items()
        ],
    }
    atomic_write_text(out / "results.json", json.dumps(record, indent=1, default=float) + "\n")
    atomic_write_text(out / "results.md", markdown(rows, maps, teams, policies, bounds, window))
    try:
        plots(out, rows, curves, maps, teams, policies, horizon)
    except ImportError:
        pass


#: appended to a table cell where some vertex was never visited in one of its runs
NEVER_VISITED_MARK = "†"


def never_visited(runs: list[dict]) -> bool:
    """True if some vertex was never visited in one of ``runs`` (rows without the
    ``never_visited`` column, from older evaluations, count as fully visited)."""
    return any(float(r.get("never_visited", 0) or 0) > 0 for r in runs)


def agents_text(k: int) -> str:
    """A team size as a column heading: "1 agent", "2 agents"."""
    return f"{k} agent{'s' if k != 1 else ''}"


def metric_table(rows, m, teams, policies, metric: str, label: str) -> list[str]:
    """The markdown table of ``metric`` on map ``m``: a row per policy, a column per team
    size, mean and 95 % CI over the cell's runs ("–" without runs), the best mean of a
    column in bold, † where some vertex was never visited in one of the cell's runs."""
    lines = [f"| {label} | " + " | ".join(agents_text(k) for k in teams) + " |"]
    lines.append("|---" * (len(teams) + 1) + "|")
    cells, marked = {}, set()
    for p in policies:
        for k in teams:
            runs = [r for r in rows if r["map"] == m and r["policy"] == p and r["n_agents"] == k]
            cells[(p, k)] = mean_ci([r[metric] for r in runs])  # (nan, nan) without runs
            if never_visited(runs):
                marked.add((p, k))
    best = {
        k: min((cells[(p, k)][0] for p in policies if not np.isnan(cells[(p, k)][0])), default=0)
        for k in teams
    }
    for p in policies:
        out = []
        for k in teams:
            mu, ci = cells[(p, k)]
            text = "–" if np.isnan(mu) else f"{mu:.1f} ± {ci:.1f}"
            text = f"**{text}**" if not np.isnan(mu) and mu == best[k] else text
            out.append(text + (f" {NEVER_VISITED_MARK}" if (p, k) in marked else ""))
        lines.append(f"| {p} | " + " | ".join(out) + " |")
    return lines


def markdown(rows, maps, teams, policies, bounds, window) -> str:
    """Per map: policies x team sizes, mean and 95 % CI over seeds of AGI and WI; best in
    bold; † where some vertex was never visited in one of the cell's runs."""
    lines = [
        "# Evaluation results",
        "",
        "Mean over seeds ± half-width of the 95 % confidence interval (Student t), in seconds; "
        "the best mean of each column is in **bold**. The WI lower bound row gives ≥ bound "
        "where horizon - warmup is at least twice the bound, and (bound, not compared) where "
        "the runs are too short to be held to it. "
        f"{NEVER_VISITED_MARK} marks a cell where, in at least one seed, some vertex was "
        "never visited: its idleness grew from 0 to the horizon (WI = horizon) and it "
        "counts 0 in avg_idleness (docs/metrics.md).",
        "",
    ]
    for m in maps:
        lines += [f"## {Path(m).stem if ('/' in m or m.endswith('.graph')) else m}", ""]
        for metric, label in (("agi", "AGI (s)"), ("wi", "WI (s)")):
            lines += metric_table(rows, m, teams, policies, metric, label)
            if metric == "wi" and bounds:
                out = []
                for k in teams:
                    b = bounds.get((m, k))
                    out.append(
                        "–"
                        if b is None
                        else (f"≥ {b:.1f}" if window >= 2 * b else f"({b:.1f}, not compared)")
                    )
                lines.append("| lower bound | " + " | ".join(out) + " |")
            lines.append("")
    return "\n".join(lines) + "\n"


def save_png(fig, path: Path, dpi: int = 90) -> None:
    """The matplotlib figure ``fig`` as a PNG at ``path``, rendered in memory and written
    atomically (a reader never sees a partial picture)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    atomic_write_bytes(path, buf.getvalue())


def plots(out: Path, rows, curves, maps, teams, policies, horizon) -> None:
    """Per map: bar charts of AGI and WI by policy and team size; IGI over time curves."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    for m in maps:
        safe = Path(m).stem
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        width = 0.8 / max(1, len(policies))
        for ax, metric in zip(axes, ("agi", "wi"), strict=True):
            for i, p in enumerate(policies):
                stats = [
                    mean_ci(
                        [
                            r[metric]
                            for r in rows
                            if r["map"] == m and r["policy"] == p and r["n_agents"] == k
                        ]
                        or [np.nan]
                    )
                    for k in teams
                ]
                x = np.arange(len(teams)) + i * width
                ax.bar(x, [s[0] for s in stats], width, yerr=whiskers(stats), label=p)
            ax.set_xticks(
                np.arange(len(teams)) + width * (len(policies) - 1) / 2, [str(k) for k in teams]
            )
            ax.set_xlabel("agents")
            ax.set_ylabel(f"{metric.upper()} (s)")
            ax.set_title(f"{safe}: {metric.upper()}")
        axes[1].legend(fontsize=7, ncol=2)
        fig.tight_layout()
        save_png(fig, out / f"{safe}-bars.png")
        plt.close(fig)
        fig, axes = plt.subplots(1, len(teams), figsize=(4 * len(teams), 3.5), squeeze=False)
        for ax, k in zip(axes[0], teams, strict=True):
            for p in policies:
                series = [
                    v for key, v in curves.items() if key[0] == m and key[1] == k and key[2] == p
                ]
                if series:
                    t = np.linspace(horizon / len(series[0]), horizon, len(series[0]))
                    ax.plot(t, np.mean(series, axis=0), label=p)
            ax.set_title(f"{safe}, {agents_text(k)}")
            ax.set_xlabel("time (s)")
            ax.set_ylabel("IGI (s)")
        axes[0][-1].legend(fontsize=7)
        fig.tight_layout()
        save_png(fig, out / f"{safe}-idleness.png")
        plt.close(fig)


def whiskers(stats: list[tuple[float, float]]) -> np.ndarray:
    """Matplotlib ``yerr`` (2 x n: below, above) of (mean, half-width) pairs, clipped so
    that no whisker goes below 0 (idleness is never negative)."""
    mu = np.array([s[0] for s in stats], dtype=float)
    half = np.array([s[1] for s in stats], dtype=float)
    below = np.minimum(half, np.maximum(mu, 0.0))
    return np.vstack([below, half])


def mean_ci(values: list[float]) -> tuple[float, float]:
    """Mean and half-width of the 95 % Student-t confidence interval (0 for one value)."""
    x = np.asarray(values, dtype=float)
    if len(x) == 0:
        return math.nan, math.nan
    if len(x) == 1:
        return float(x[0]), 0.0
    return float(x.mean()), float(t975(len(x) - 1) * x.std(ddof=1) / math.sqrt(len(x)))


# two-sided 95 % quantiles of Student's t by degrees of freedom (1..30), then normal
_T975 = (
    12.706,
    4.303,
    3.182,
    2.776,
    2.571,
    2.447,
    2.365,
    2.306,
    2.262,
    2.228,
    2.201,
    2.179,
    2.160,
    2.145,
    2.131,
    2.120,
    2.110,
    2.101,
    2.093,
    2.086,
    2.080,
    2.074,
    2.069,
    2.064,
    2.060,
    2.056,
    2.052,
    2.048,
    2.045,
    2.042,
)


def t975(dof: int) -> float:
    return _T975[dof - 1] if 1 <= dof <= len(_T975) else 1.960
