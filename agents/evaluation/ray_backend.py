"""Ray as the engine of an evaluation grid (``topo-eval --backend ray``): the same jobs
as Ray tasks, the same rows (:class:`agents.evaluation.grid.Backend`).

Without an address a local Ray is started for the grid (``num_cpus`` = the workers,
default all cores) and shut down after it; with one (``auto``, ``HOST:PORT`` or
``ray://HOST:10001``) the cluster is joined when the backend is entered (``with
RayBackend(address) as backend:``, so an unreachable one is an error before anything
is written; else when the grid starts) and left running. A Ray already started in this
process (``ray.init`` by the caller) is used as it is. Each map is
put in Ray's object store once and every task gets only its own map; each task is one
:func:`agents.evaluation.grid.run_job`, one CPU, so rows are identical to the process
pool's but for ``wall_s``. At most ``workers`` tasks are in flight when it is given.
Ray is imported only when a grid runs on it (its first import is slow).
"""

from __future__ import annotations

import logging
import os
import re
import socket
from collections.abc import Iterator

from topo_base.config import is_integer
from topo_gym.maps import MapSource

from .grid import Job, run_job

__all__ = ["RayBackend", "check_reachable", "connect", "import_ray"]

#: what a missing Ray is told to install
INSTALL = "pip install 'topopatrol[ray]'"
#: seconds an address's port is given to answer before it is called unreachable
PROBE_TIMEOUT_S = 5.0


def import_ray(what: str = "--backend ray"):
    """The ``ray`` module; ImportError naming the extra to install if it is missing."""
    try:
        import ray
    except ImportError as exc:
        raise ImportError(f"{what} needs Ray: {INSTALL}") from exc
    return ray


class RayBackend:
    """Runs a grid's jobs as Ray tasks on a local Ray or on the cluster at ``address``."""

    def __init__(self, address: str | None = None, workers: int | None = None):
        if address is not None and (not isinstance(address, str) or not address.strip()):
            raise ValueError(
                f"--address must be a Ray cluster address (auto, HOST:PORT), got {address!r}"
            )
        if workers is not None and not (is_integer(workers) and workers >= 1):
            raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
        self.address = address
        self.workers = workers
        self._ray = import_ray()  # before anything runs: a missing Ray is one line
        self._joined = False

    def __enter__(self) -> RayBackend:
        if self.address is not None:
            self._joined = connect(self._ray, self.address, self.workers)
        return self

    def __exit__(self, *exc) -> None:
        if self._joined:
            self._ray.shutdown()
            self._joined = False

    def run(self, jobs: list[Job], sources: dict[str, MapSource]) -> Iterator[dict]:
        """Each job's row as its task finishes (see the module docstring)."""
        if not jobs:
            return
        ray = self._ray
        started = connect(ray, self.address, self.workers)
        pending: dict = {}
        try:
            maps = {m: ray.put(sources[m]) for m in {j.map for j in jobs}}
            task = ray.remote(num_cpus=1, max_retries=0)(_run_task)
            limit = self.workers or len(jobs)
            queue = list(reversed(jobs))
            while queue or pending:
                while queue and len(pending) < limit:
                    job = queue.pop()
                    pending[task.remote(job, maps[job.map])] = job
                (ready,), _ = ray.wait(list(pending), num_returns=1)
                del pending[ready]
                yield _result(ray, ready)
        finally:
            for ref in pending:
                try:
                    ray.cancel(ref)
                except Exception:  # finished meanwhile, or its worker gone
                    pass
            if started:
                ray.shutdown()


def connect(ray, address: str | None, num_cpus: int | None) -> bool:
    """Start a local Ray (``num_cpus``, default all cores) or join the cluster at
    ``address``, quietly, unless this process already has Ray running; True if it was
    started or joined here (so the caller shuts it down after). ConnectionError with one
    line if the cluster cannot be reached."""
    if ray.is_initialized():
        return False
    quiet = {"logging_level": logging.WARNING, "include_dashboard": False}
    if address is None:
        ray.init(address="local", num_cpus=num_cpus or os.cpu_count() or 1, **quiet)
        return True
    check_reachable(address)
    try:
        ray.init(address=address, **quiet)
    except (ConnectionError, ValueError, RuntimeError) as exc:
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise ConnectionError(
            f"--address {address}: cannot join a Ray cluster there ({first}); start one "
            "with `ray start --head` and give the address it prints"
        ) from None
    return True


def check_reachable(address: str) -> None:
    """ConnectionError unless the ``HOST:PORT`` of ``address`` (``ray://`` or not) takes a
    TCP connection within :data:`PROBE_TIMEOUT_S` (Ray itself would retry for minutes);
    ``auto`` and other forms are left to Ray."""
    match = re.fullmatch(r"(?:ray://)?\[?([^\[\]/]+?)\]?:(\d+)/?", address.strip())
    if match is None:
        return
    host, port = match[1], int(match[2])
    try:
        socket.create_connection((host, port), timeout=PROBE_TIMEOUT_S).close()
    except (OSError, OverflowError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
        raise ConnectionError(
            f"--address {address}: nothing answers at {host}:{port} ({reason}); start a "
            "cluster with `ray start --head` and give the address it prints"
        ) from None


def _result(ray, ref) -> dict:
    """A task's row, or its job's own exception (not Ray's wrapper of it)."""
    try:
        return ray.get(ref)
    except ray.exceptions.RayTaskError as exc:
        cause = exc.cause
        if isinstance(cause, BaseException):
            raise cause from None
        raise


def _run_task(job: Job, source: MapSource) -> dict:
    """One job in a Ray worker; a learned policy gets one torch thread, as in the pool."""
    if job.policy.startswith("ppo:"):
        import torch

        torch.set_num_threads(1)
    return run_job(job, source)
