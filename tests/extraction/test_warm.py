"""The warm-up compiles every kernel with the signatures real extractions use."""

import warnings

from extraction import extract
from extraction.bundled import bundled_map
from extraction.slam_like import DEFAULT_ARTEFACTS, slam_floor
from extraction.warm import KERNELS, compiled_kernels, warm


def test_warm_covers_the_signatures_of_a_real_extraction():
    seconds, compiled = warm()
    assert seconds > 0
    assert set(compiled) <= {k.py_func.__name__ for k in KERNELS}
    before = {k.py_func.__name__: list(k.signatures) for k in KERNELS}
    assert all(before.values()), "every kernel ran during the warm-up"
    extract(bundled_map("office"), "plan")
    extract(bundled_map("lab"))
    # a SLAM-like floor at the defaults reaches every kernel (frontiers, speck cuts,
    # open-space posts, relocation): none may need a signature the warm-up missed
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        floor = slam_floor(2, style="campus", resolution=0.05, artefacts=DEFAULT_ARTEFACTS)
        extract(floor, resolution=0.05)
    after = {k.py_func.__name__: list(k.signatures) for k in KERNELS}
    assert after == before, "an extraction compiled a signature the warm-up missed"
    assert compiled_kernels() == compiled
