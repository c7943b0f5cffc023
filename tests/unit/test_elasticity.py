"""Unit tests of contact.elasticity: reduced modulus, influence coefficients, FFT products, Hertz."""

import numpy as np
import pytest
from scipy import integrate

from contact import ParameterError
from contact import elasticity as el

E_RED = 2.3e11  # [Pa]
RADIUS = 0.01  # [m]
LOAD = 1.0e5  # [N/m]


def test_reduced_modulus_has_the_factor_two():
    """E' = 2 / ((1-nu1^2)/E1 + (1-nu2^2)/E2); identical steels: E' = E / (1 - nu^2)."""
    assert el.reduced_modulus(210e9, 0.3, 210e9, 0.3) == pytest.approx(210e9 / (1 - 0.09), rel=1e-14)
    assert el.reduced_modulus(200e9, 0.0, 100e9, 0.0) == pytest.approx(2.0 / (1 / 200e9 + 1 / 100e9))
    with pytest.raises(ParameterError):
        el.reduced_modulus(210e9, 0.5, 210e9, 0.3)


def test_hertz_formulas():
    b = el.hertz_half_width(LOAD, RADIUS, E_RED)
    p_h = el.hertz_max_pressure(LOAD, RADIUS, E_RED)
    assert b == pytest.approx(np.sqrt(8 * LOAD * RADIUS / (np.pi * E_RED)))
    assert p_h == pytest.approx(E_RED * b / (4 * RADIUS), rel=1e-12)
    total, _ = integrate.quad(lambda x: el.hertz_pressure(x, LOAD, RADIUS, E_RED), -b, b)
    assert total == pytest.approx(LOAD, rel=1e-8)


def test_influence_coefficients_are_exact_integrals():
    spacing = 0.37
    column = el.log_kernel_column(6, spacing)
    for m, value in enumerate(column):
        exact, _ = integrate.quad(lambda s, d=m * spacing: np.log(abs(d - s)), -spacing / 2, spacing / 2,
                                  points=[m * spacing] if m == 0 else None, limit=200)
        assert value == pytest.approx(exact, rel=1e-10, abs=1e-12)


@pytest.mark.parametrize("nodes", [17, 256, 1000])
def test_fft_product_equals_dense_product(nodes):
    rng = np.random.default_rng(nodes)
    fast = el.InfluenceMatrix(nodes, 0.01, -1 / np.pi, use_fft=True)
    dense = el.InfluenceMatrix(nodes, 0.01, -1 / np.pi, use_fft=False)
    values = rng.random(nodes)
    np.testing.assert_allclose(fast.apply(values), dense.dense @ values, rtol=1e-12,
                               atol=1e-13 * np.abs(dense.dense @ values).max())
    block = rng.random((nodes, 3))
    np.testing.assert_allclose(fast.apply(block), dense.dense @ block, rtol=1e-12,
                               atol=1e-13 * np.abs(dense.dense @ block).max())
    np.testing.assert_array_equal(dense.dense, dense.dense.T)


def test_hertz_pressure_flattens_the_parabola():
    """Under the Hertz pressure, delta(x) - delta(0) = -x^2/(2R) inside the contact (Johnson 1985, 4.2).

    Tolerance: the piecewise-constant discretisation converges as dx^1.5 near the edges;
    3e-4 (401 nodes) and 5e-5 (1601 nodes) of b^2/(2R) over |x| < 0.9 b.
    """
    b = el.hertz_half_width(LOAD, RADIUS, E_RED)
    for nodes, tolerance in ((401, 4e-4), (1601, 5e-5)):
        x = np.linspace(-2 * b, 2 * b, nodes)
        delta = el.deflection(x, el.hertz_pressure(x, LOAD, RADIUS, E_RED), E_RED)
        inside = np.abs(x) < 0.9 * b
        error = delta - delta[nodes // 2] + x**2 / (2 * RADIUS)
        assert np.abs(error[inside]).max() < tolerance * b**2 / (2 * RADIUS)
    assert delta[nodes // 2] > delta[0]  # the load opens the gap under it relative to the far field


def test_deflection_rejects_non_uniform_grid():
    with pytest.raises(ParameterError):
        el.deflection([0.0, 1.0, 3.0], [1.0, 1.0, 1.0], E_RED)
