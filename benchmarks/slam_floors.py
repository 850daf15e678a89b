"""Graph quality on generated SLAM-like maps: the real-map figures on maps nobody tuned for.

    python benchmarks/slam_floors.py [--seeds 20] [--config FILE]

For each seed, a floor plan of one of the generator's styles (office, lab, campus,
by seed) gets SLAM-like artefacts (``extraction.slam_like``: laser-ray fans, dotted
walls, unknown fringe, specks, and on every other seed a crop at the walls or free
space outside, in turn) and is extracted with the config given (none by default),
and the figures of ``benchmarks/real_maps.py`` that hold for any map are checked
(:func:`real_maps.checks`). Prints one line per seed and the misses; exits 1 if a
figure is missed.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

from real_maps import checks

from extraction import extract
from extraction.quality import Quality, graph_quality
from extraction.slam_like import DEFAULT_ARTEFACTS, slam_floor

STYLES = ("office", "lab", "campus")
RESOLUTION = 0.05


@dataclass(frozen=True)
class FloorCase:
    seed: int
    style: str
    artefacts: tuple[str, ...]

    @property
    def name(self) -> str:
        return f"{self.style}-{self.seed} ({'+'.join(self.artefacts)})"


def floor_cases(n: int, first_seed: int = 0) -> list[FloorCase]:
    """``n`` cases: styles in turn; the default artefacts, plus "crop" or "outside" on
    every other seed."""
    out = []
    for k in range(n):
        seed = first_seed + k
        extra = ((), ("crop",), (), ("outside",))[k % 4]
        out.append(FloorCase(seed, STYLES[k % len(STYLES)], (*DEFAULT_ARTEFACTS, *extra)))
    return out


def floor_quality(case: FloorCase, config=None) -> Quality:
    """The figures of one generated map."""
    image = slam_floor(case.seed, style=case.style, resolution=RESOLUTION, artefacts=case.artefacts)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the crop's region warning is expected
        ex = extract(image, config, resolution=RESOLUTION)
    return graph_quality(ex)


def floor_misses(case: FloorCase, config=None) -> list[str]:
    """The figures one case misses, as 'figure: value' lines."""
    q = floor_quality(case, config)
    return [f"{figure}: {shown}" for figure, shown, ok in checks(case.name, q) if not ok]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20, help="how many seeds (from 0)")
    parser.add_argument("--config", type=Path, help="one extraction config for every map")
    args = parser.parse_args(argv)
    if args.seeds < 1:
        print("slam_floors: --seeds must be >= 1", file=sys.stderr)
        return 2
    missed = 0
    for case in floor_cases(args.seeds):
        q = floor_quality(case, args.config)
        bad = [(f, s) for f, s, ok in checks(case.name, q) if not ok]
        missed += len(bad)
        print(
            f"{'FAIL' if bad else 'PASS'}  {case.name}: {q.vertices} vertices, "
            f"pairs {q.close_junction_share:.0%}, uncovered {q.uncovered_share:.1%}, "
            f"directions {q.direction_good_share:.0%}, clearance {q.min_clearance_m:.2f} m"
        )
        for figure, shown in bad:
            print(f"      {figure}: {shown}")
    print(f"{'FAIL' if missed else 'PASS'}: {missed} figure(s) missed on {args.seeds} seeds")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
