"""topo-eval --backend ray: the process pool's rows (but wall times) from Ray tasks,
--resume after an interrupted Ray run, one-line errors, and no Ray import unless asked."""

from __future__ import annotations

import csv
import json
import logging
import subprocess
import sys

import pytest

from agents.evaluation import evaluate
from agents.evaluation.cli import main
from agents.evaluation.ray_backend import RayBackend

ray = pytest.importorskip("ray", reason="ray is not installed (pip install 'topopatrol[ray]')")

# 2 maps x 2 team sizes x 3 strategies x 2 seeds, one simulated minute each
GRID = {
    "maps": ["lab", "office"],
    "teams": [1, 2],
    "policies": ["CR", "SEBS", "TSP"],
    "seeds": 2,
    "horizon": 60.0,
}
ARGS = [
    *("--maps", *GRID["maps"]),
    *("--agents", *map(str, GRID["teams"])),
    *("--policies", *GRID["policies"]),
    *("--seeds", str(GRID["seeds"]), "--horizon", str(GRID["horizon"]), "--no-progress"),
]


@pytest.fixture(scope="module")
def local_ray():
    """A local Ray of two CPUs for this module's tests, shut down after them."""
    ray.init(address="local", num_cpus=2, include_dashboard=False, logging_level=logging.WARNING)
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def pool_run(tmp_path_factory):
    """The grid run by the process pool: its folder."""
    out = tmp_path_factory.mktemp("pool")
    evaluate(
        GRID["maps"],
        GRID["teams"],
        GRID["policies"],
        seeds=GRID["seeds"],
        horizon=GRID["horizon"],
        out_dir=out,
        workers=2,
        progress=False,
    )
    return out


def finished(out) -> tuple[list[dict], dict]:
    """results.csv's rows without their wall times, sorted, and the curves by run key."""
    with (out / "results.csv").open(newline="") as f:
        rows = [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]
    rows.sort(key=lambda r: (r["map"], int(r["n_agents"]), r["policy"], int(r["seed"])))
    lines = (out / "curves.jsonl").read_text().splitlines()
    curves = {tuple(rec["key"]): rec["igi"] for rec in map(json.loads, lines)}
    return rows, curves


class Injected(RuntimeError):
    """The fault a test injects."""


class StopAfter:
    """A backend failing after ``k`` rows of ``inner``: an interrupted grid."""

    def __init__(self, inner, k: int):
        self.inner, self.k = inner, k

    def run(self, jobs, sources):
        rows = self.inner.run(jobs, sources)
        try:
            for i, row in enumerate(rows):
                if i == self.k:
                    raise Injected(f"stopped after {self.k} rows")
                yield row
        finally:
            rows.close()


@pytest.mark.slow
def test_ray_rows_are_the_pools(pool_run, local_ray, tmp_path, capfd):
    out = tmp_path / "ray"
    assert main(["--backend", "ray", "--workers", "2", *ARGS, "-o", str(out)]) == 0
    assert "24 runs" in capfd.readouterr().out
    rows, curves = finished(out)
    assert len(rows) == 24
    assert (rows, curves) == finished(pool_run)


@pytest.mark.slow
def test_resume_completes_an_interrupted_ray_run(pool_run, local_ray, tmp_path):
    out = tmp_path / "ray"
    with pytest.raises(Injected):
        evaluate(
            GRID["maps"],
            GRID["teams"],
            GRID["policies"],
            seeds=GRID["seeds"],
            horizon=GRID["horizon"],
            out_dir=out,
            progress=False,
            backend=StopAfter(RayBackend(), 5),
        )
    assert len(finished(out)[0]) == 5  # the rows before the fault are kept
    assert main(["--backend", "ray", *ARGS, "-o", str(out), "--resume"]) == 0
    assert finished(out) == finished(pool_run)


@pytest.mark.slow
def test_a_job_error_is_the_jobs_own(local_ray, tmp_path):
    # a model file that is not a model fails inside the Ray task: the job's own error
    # comes back, not Ray's wrapper of it (as from the pool)
    from agents.evaluation.grid import Job, validate

    sources = validate(["lab"], [1], ["CR"], 1.0, 60.0, 0.0)
    bad = Job("lab", 1, f"ppo:{tmp_path / 'missing.zip'}", 0, 60.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="missing.zip"):
        list(RayBackend().run([bad], sources))


def test_address_needs_the_ray_backend(tmp_path, capfd):
    assert main([*ARGS, "--address", "auto", "-o", str(tmp_path / "x")]) == 2
    err = capfd.readouterr().err.strip()
    assert (
        err
        == "topo-eval: error: --address is for --backend ray; add --backend ray or drop --address"
    )
    assert not (tmp_path / "x").exists()


def test_an_unreachable_cluster_is_one_line_before_anything_is_written(tmp_path):
    # in a process of its own: a Ray started here (the fixture's) would be used instead
    out = tmp_path / "x"
    args = ["--backend", "ray", "--address", "127.0.0.1:1", *ARGS, "-o", str(out)]
    done = subprocess.run(
        [sys.executable, "-m", "agents.evaluation.cli", *args],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 2
    err = done.stderr.strip().splitlines()
    assert len(err) == 1 and "--address 127.0.0.1:1: nothing answers at 127.0.0.1:1" in err[0]
    assert "ray start --head" in err[0]
    assert not out.exists()


def test_a_missing_ray_is_one_line(tmp_path, capfd, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now raises ImportError
    assert main(["--backend", "ray", *ARGS, "-o", str(tmp_path / "x")]) == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert err == ["topo-eval: error: --backend ray needs Ray: pip install 'topopatrol[ray]'"]


def test_the_clis_do_not_import_ray():
    code = (
        "import sys, agents.evaluation, agents.evaluation.cli, agents.training.cli; "
        "sys.exit('ray' in sys.modules)"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
