"""Numbers do not move: public results equal the values recorded before the flow seam.

The reference file was written by ``tests/recorded_values.py`` from the tree before the ambient
flow became data (chainslit.flows); the seam must reproduce every value to 1e-13 of the largest
magnitude of its group (entries near zero are compared on that scale, not relatively).
"""
import numpy as np
import pytest
from recorded_values import RECORD, compute

TOL = 1e-13


@pytest.fixture(scope="module")
def values():
    return compute()


def test_recorded_values_unchanged(values):
    ref = np.load(RECORD)
    assert sorted(ref.files) == sorted(values), "the recorded set and the recomputed set differ"
    worst = {}
    for key in ref.files:
        a, b = ref[key], values[key]
        assert a.shape == b.shape, key
        scale = max(np.max(np.abs(a[np.isfinite(a)]), initial=0.0), 1e-300)
        same_nan = np.array_equal(np.isfinite(a), np.isfinite(b))
        assert same_nan, f"{key}: non-finite entries moved"
        fin = np.isfinite(a)
        worst[key] = float(np.max(np.abs(a[fin] - b[fin]), initial=0.0) / scale)
    bad = {k: v for k, v in worst.items() if v > TOL}
    assert not bad, f"values moved beyond {TOL:g} of their scale: {bad}"
