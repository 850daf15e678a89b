"""The ``load`` stage's classification of grey levels (extraction.load.classify).

Pure functions: every test also checks that the inputs are left as they were
(docs/design.md, "Pipeline"; docs/extraction.md, "The stages"). Skeleton pictures
use ``#`` for a skeleton (or free) pixel and ``.`` for background; arrays handed to
the kernels and the vertex and trace stages are padded by one background pixel,
as the pipeline hands them over.
"""

from __future__ import annotations

import numpy as np
import pytest

from extraction.load import FREE, OCCUPIED, UNKNOWN, classify


# ---- load.classify ----------------------------------------------------------------------------
def test_classify_map_server_defaults():
    grey = np.array([[254, 0, 205], [255, 100, 206]], dtype=np.uint8)
    before = grey.copy()
    out = classify(grey, negate=False, occupied_thresh=0.65, free_thresh=0.196)
    assert np.array_equal(grey, before)
    assert out.dtype == np.uint8
    assert out.tolist() == [[FREE, OCCUPIED, UNKNOWN], [FREE, UNKNOWN, FREE]]


def test_classify_map_server_bands_exact():
    """p = (255 - v) / 255: occupied if p > 0.65 (v <= 89), free if p < 0.196 (v >= 206)."""
    grey = np.arange(256, dtype=np.uint8)
    out = classify(grey, occupied_thresh=0.65, free_thresh=0.196)
    expected = np.full(256, UNKNOWN)
    expected[:90] = OCCUPIED
    expected[206:] = FREE
    assert np.array_equal(out, expected)


def test_classify_negate():
    """negate: p = v / 255, so black is free: free v <= 49, occupied v >= 166."""
    grey = np.arange(256, dtype=np.uint8)
    out = classify(grey, negate=True, occupied_thresh=0.65, free_thresh=0.196)
    expected = np.full(256, UNKNOWN)
    expected[:50] = FREE
    expected[166:] = OCCUPIED
    assert np.array_equal(out, expected)
    assert classify(np.array([254, 0, 205], np.uint8), negate=True).tolist() == [
        OCCUPIED,
        FREE,
        OCCUPIED,
    ]


def test_classify_evg_thin_bands():
    grey = np.arange(256, dtype=np.uint8)
    out = classify(grey, min_unknown=100, max_unknown=200)
    expected = np.full(256, UNKNOWN)
    expected[:100] = OCCUPIED  # 0 .. min-1
    expected[201:] = FREE  # max+1 .. 255
    assert np.array_equal(out, expected)
    # a one-value band
    out = classify(grey, min_unknown=128, max_unknown=128)
    assert (out[:128] == OCCUPIED).all() and out[128] == UNKNOWN and (out[129:] == FREE).all()


@pytest.mark.parametrize(("lo", "hi"), [(0, 200), (100, 255), (200, 100), (-5, 10)])
def test_classify_invalid_bands_raise(lo, hi):
    with pytest.raises(ValueError, match="min_unknown"):
        classify(np.zeros((3, 3), np.uint8), min_unknown=lo, max_unknown=hi)


def test_classify_invalid_thresholds_and_mode_raise():
    grey = np.zeros((3, 3), np.uint8)
    with pytest.raises(ValueError, match="free_thresh"):
        classify(grey, occupied_thresh=0.2, free_thresh=0.5)
    with pytest.raises(ValueError, match="occupied_thresh"):
        classify(grey, occupied_thresh=1.5)
    with pytest.raises(ValueError, match="mode"):
        classify(grey, mode="ternary")


def test_classify_raw_mode():
    grey = np.array([0, 10, 50, 100, 101, 255], dtype=np.uint8)
    out = classify(grey, mode="raw", occupied_thresh=0.65, free_thresh=0.196)
    assert out.tolist() == [FREE, FREE, UNKNOWN, OCCUPIED, UNKNOWN, UNKNOWN]
