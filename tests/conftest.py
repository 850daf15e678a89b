"""Shared pytest fixtures."""

import sys
from pathlib import Path

import pytest

# The test folders tests/agents, tests/topo_gym, tests/extraction (no __init__.py)
# would be found as namespace packages of those names, hiding the project's packages,
# when pytest runs without the repository root on sys.path (the ``pytest`` script
# rather than ``python -m pytest``): the root goes first. This folder (the shared helpers
# graphs.py and mazes.py) is on sys.path too, as the folder of this conftest.
_ROOT = str(Path(__file__).resolve().parents[1])
if sys.path[:1] != [_ROOT]:
    sys.path.insert(0, _ROOT)
# The development tools outside the packages (benchmarks/fidelity.py, figures.py) are
# imported by name; appended, so that benchmarks/agents.py does not hide the package.
_BENCHMARKS = str(Path(_ROOT) / "benchmarks")
if _BENCHMARKS not in sys.path:
    sys.path.append(_BENCHMARKS)

from topo_base.data import ENV_VAR, anchors_dir  # noqa: E402 - needs the root on sys.path

# patrolling_sim's data, under the data root (TOPOPATROL_DATA; docs/data.md)
ANCHORS_DIR = anchors_dir(must_exist=False)
# The nine maps of patrolling_sim's anchor copy (names needed at collection time).
ANCHOR_MAP_NAMES = (
    "1r5",
    "DIAG_floor1",
    "DIAG_labs",
    "broughton",
    "ctcv",
    "cumberland",
    "example",
    "grid",
    "move_base_arena",
)


def anchor_graph(name: str) -> Path:
    """The graph patrolling_sim ships for anchor map ``name``."""
    return ANCHORS_DIR / "maps" / name / f"{name}.graph"


# For tests that build their cases from anchor paths at collection time.
needs_anchors = pytest.mark.skipif(
    not (ANCHORS_DIR / "maps").is_dir(), reason="patrolling_sim anchors missing"
)


@pytest.fixture(scope="session")
def anchors_dir() -> Path:
    """patrolling_sim's anchor copy (maps/, MSP/, params/); skips when it is missing."""
    if not (ANCHORS_DIR / "maps").is_dir():
        pytest.skip(f"patrolling_sim anchors not found at {ANCHORS_DIR} (set {ENV_VAR})")
    return ANCHORS_DIR


@pytest.fixture(scope="session")
def anchor_maps(anchors_dir: Path) -> list[str]:
    """Sorted names of the anchor maps that ship a ``<name>/<name>.graph``."""
    maps = anchors_dir / "maps"
    return sorted(p.parent.name for p in maps.glob("*/*.graph") if p.stem == p.parent.name)


# Lines that tests want shown after the run (e.g. the fidelity table).
REPORT: list[str] = []


def pytest_terminal_summary(terminalreporter):
    if REPORT:
        terminalreporter.section("TopoPatrol report")
        for line in REPORT:
            terminalreporter.write_line(line)


def png_header_only(width: int, height: int) -> bytes:
    """A PNG whose IHDR claims width x height (8-bit grey) with only one row of data."""
    import struct
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = zlib.crc32(kind + data) & 0xFFFFFFFF
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    idat = zlib.compress(b"\x00" * (width + 1))  # one row of zeros
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")
