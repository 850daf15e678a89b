"""EVG-THIN's own thinning (``thinning: zhang-suen``), kept for comparison."""

from __future__ import annotations

import numpy as np

from extraction import extract
from extraction.kernels.tables import ZHANG_SUEN, zhang_suen_removable
from extraction.stages.region import clearance
from extraction.stages.thin import thin_zhang_suen
from extraction.state import Region


def test_tables_on_a_south_boundary_pixel():
    # neighbours N, NE, E, W, NW set (bits 0, 1, 2, 6, 7): 5 neighbours, one 0->1
    # transition (SW -> W); step 1: N*E*S = 0 and E*S*W = 0 -> removable;
    # step 2: N*E*W = 1 -> kept
    code = 0b11000111
    assert ZHANG_SUEN[0][code] and zhang_suen_removable(code, 1)
    assert not ZHANG_SUEN[1][code] and not zhang_suen_removable(code, 2)
    assert not ZHANG_SUEN[0][0] and not ZHANG_SUEN[0][1]  # isolated pixel, end point
    assert not ZHANG_SUEN[0][255] and not ZHANG_SUEN[1][255]  # interior


def test_corridor_thins_to_its_centre_row():
    free = np.zeros((11, 30), dtype=bool)
    free[2:9, 2:28] = True  # 7 rows: centre row 5
    dist = clearance(free)
    region = Region(np.pad(free, 1), 0, 0)
    before = free.copy()
    sk = thin_zhang_suen(region, dist)[1:-1, 1:-1].astype(bool)
    assert np.array_equal(free, before)
    rows = np.unique(np.nonzero(sk)[0])
    assert rows.tolist() == [5]
    cols = np.nonzero(sk[5])[0]
    assert np.all(np.diff(cols) == 1)  # one unbroken line


def test_extract_with_zhang_suen_keeps_the_invariants(anchors_dir):
    ex = extract(anchors_dir / "maps" / "example" / "example.yaml", thinning="zhang-suen")
    sk = ex.skeleton
    assert not (sk[:-1, :-1] & sk[1:, :-1] & sk[:-1, 1:] & sk[1:, 1:]).any()
    assert ex.graph.problems() == []
    assert ex.graph.n_components() == 1
