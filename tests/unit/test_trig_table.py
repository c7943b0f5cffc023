"""contact.stress.harmonic.TrigTable: harmonic sums over a map from one half of it, against the direct cos/sin sums."""

import numpy as np
import pytest

from contact.stress.harmonic import TrigTable


def _direct(xi, step, first, rhs_cos, rhs_sin):
    k = first + np.arange(rhs_cos.shape[0])
    theta = np.outer(xi, k * step)
    return np.cos(theta) @ rhs_cos + np.sin(theta) @ rhs_sin


@pytest.mark.parametrize("xi", [np.linspace(-3e-4, 5e-4, 41), np.linspace(-3e-4, 5e-4, 40),
                                np.linspace(-4e-4, 4e-4, 7) + 1e-6, np.array([-1e-4, 0.0, 3e-4])])
def test_sums_equal_the_direct_trigonometric_sums(xi):
    rng = np.random.default_rng(3)
    step, first, m = np.pi / 2.5e-3, 17, 300
    rhs_cos, rhs_sin = rng.normal(size=(m, 5)), rng.normal(size=(m, 5))
    table = TrigTable(xi, step, first, m + 20)   # a table longer than the factors: the first m harmonics
    want = _direct(xi, step, first, rhs_cos, rhs_sin)
    got = table.sums(rhs_cos, rhs_sin)
    # phases up to ~2e3 rad: the direct cos/sin carry ~1e-13 relative error of their own
    assert np.max(np.abs(got - want)) <= 1e-10 * np.max(np.abs(want))
    assert table.mirrored == (xi.size != 3)   # the three-point grid is not symmetric
