"""The warm-up compiles every kernel with the signatures real extractions use."""

from extraction import extract
from extraction.bundled import bundled_map
from extraction.warm import KERNELS, compiled_kernels, warm


def test_warm_covers_the_signatures_of_a_real_extraction():
    seconds, compiled = warm()
    assert seconds > 0
    assert set(compiled) <= {k.py_func.__name__ for k in KERNELS}
    before = {k.py_func.__name__: list(k.signatures) for k in KERNELS}
    assert all(before.values()), "every kernel ran during the warm-up"
    extract(bundled_map("office"), "plan")
    extract(bundled_map("lab"))
    after = {k.py_func.__name__: list(k.signatures) for k in KERNELS}
    assert after == before, "an extraction compiled a signature the warm-up missed"
    assert compiled_kernels() == compiled
