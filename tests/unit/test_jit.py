"""The compiled-kernel wrapper keeps numpy's arithmetic (contact.jit)."""

import numpy as np

from contact.jit import jit


@jit
def _scaled_sum(values, scale):
    total = 0.0
    for v in values:
        total += scale * v
    return total


@jit
def _ratio(a, b):
    return a / b


def test_a_compiled_loop_equals_the_numpy_expression():
    rng = np.random.default_rng(3)
    x = rng.standard_normal(257)
    # A sequential sum against numpy's pairwise sum: equal up to rounding, 1e-13 relative.
    assert abs(_scaled_sum(x, 2.5) - 2.5 * float(np.sum(x))) <= 1e-13 * np.sum(np.abs(x)) * 2.5


def test_division_by_zero_follows_numpy_not_an_exception():
    assert _ratio(1.0, 0.0) == np.inf
    assert np.isnan(_ratio(0.0, 0.0))
