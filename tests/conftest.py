"""Shared pytest fixtures."""

from pathlib import Path

import pytest

ANCHORS_DIR = Path(__file__).resolve().parents[2] / "shared" / "anchors" / "patrolling_sim"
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


@pytest.fixture(scope="session")
def anchors_dir() -> Path:
    """patrolling_sim's anchor copy (maps/, MSP/, params/); skips when it is missing."""
    if not (ANCHORS_DIR / "maps").is_dir():
        pytest.skip(f"patrolling_sim anchors not found at {ANCHORS_DIR}")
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
