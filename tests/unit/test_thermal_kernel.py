"""Unit checks of contact.thermal: closed-form antiderivatives, interpolation bookkeeping, errors."""

import math

import numpy as np
import pytest
from scipy import integrate, special

from contact.errors import ParameterError
from contact.thermal import (
    crossover_speed,
    flash_temperature,
    kernel_antiderivatives,
    moving_source_kernel,
)

K, KAPPA = 46.7, 1.2e-5


def _g(t):
    return math.exp(t - abs(t)) * special.k0e(abs(t))


@pytest.mark.parametrize("s", [-40.0, -3.0, -0.3, -0.05, -0.0499, -1e-6, 1e-6, 0.0499, 0.05, 0.3, 2.0, 60.0])
def test_antiderivatives_against_quadrature(s):
    # closed form / series (|s| < 0.05) against adaptive quadrature of g = exp(t) K0(|t|), 1e-10 relative
    m0, m1 = kernel_antiderivatives(np.array([s]))
    ref0 = integrate.quad(_g, 0.0, s, limit=200, epsabs=0.0, epsrel=1e-13)[0]
    ref1 = integrate.quad(lambda t: t * _g(t), 0.0, s, limit=200, epsabs=0.0, epsrel=1e-13)[0]
    assert m0[0] == pytest.approx(ref0, rel=1e-10)
    assert m1[0] == pytest.approx(ref1, rel=1e-10)


def test_antiderivatives_vanish_at_zero():
    m0, m1 = kernel_antiderivatives(np.array([0.0]))
    assert m0[0] == 0.0 and m1[0] == 0.0


def test_linear_flux_with_nonzero_ends_is_integrated_exactly():
    # a flux linear between the nodes and non-zero at both ends: the half hats at the ends against quad
    x = np.linspace(-1e-4, 1e-4, 9)
    q = np.array([3.0, 1.0, 2.0, 5.0, 4.0, 4.0, 1.0, 0.5, 2.0]) * 1e8
    speed = 1.5
    a = speed / (2.0 * KAPPA)
    t = flash_temperature(x, q, speed, K, KAPPA)
    for i in (0, 3, 8):
        def f(s, xi=x[i]):
            return np.interp(s, x, q) * _g(a * (xi - s))
        pieces = [(x[j], x[j + 1]) for j in range(len(x) - 1)]
        ref = sum(integrate.quad(f, lo, hi, limit=200, epsabs=0.0, epsrel=1e-12)[0] for lo, hi in pieces)
        assert t[i] == pytest.approx(ref / (math.pi * K), rel=1e-9)


def test_matrix_and_convolution_agree_both_signs():
    rng = np.random.default_rng(1)
    q = rng.uniform(0.0, 1e9, 100)
    for speed in (2.0, -2.0, 0.0):
        for interpolation in ("linear", "constant"):
            kern = moving_source_kernel(100, 1e-6, speed, K, KAPPA, interpolation=interpolation, heating_time=1e-3)
            assert np.allclose(kern.matrix() @ q, kern.apply(q), rtol=1e-10, atol=0.0)


def test_temperature_is_linear_and_positive_for_positive_flux():
    x = np.linspace(-2e-4, 2e-4, 128)
    q = np.exp(-(x / 5e-5) ** 2) * 1e9
    t1 = flash_temperature(x, q, 3.0, K, KAPPA)
    t2 = flash_temperature(x, 2.0 * q, 3.0, K, KAPPA)
    assert np.all(t1 > 0.0)
    assert np.allclose(t2, 2.0 * t1, rtol=1e-12)


def test_crossover_speed_and_stationary_requirements():
    gamma = 0.5772156649015329
    assert crossover_speed(1e-5, 1e-3) == pytest.approx(2 * math.exp(-gamma / 2) * math.sqrt(1e-2))
    with pytest.raises(ParameterError, match="heating_time"):
        flash_temperature(np.linspace(0, 1e-4, 5), np.ones(5), 0.0, K, KAPPA)
    x = np.linspace(-1e-4, 1e-4, 51)
    t = flash_temperature(x, np.ones(51), 0.0, K, KAPPA, heating_time=1e-3)
    assert np.all(t > 0.0) and np.allclose(t, t[::-1], rtol=1e-12)  # positive and symmetric


@pytest.mark.parametrize("bad", [
    dict(x=np.array([0.0, 1.0, 3.0])),
    dict(x=np.array([0.0, np.nan, 2.0])),
    dict(x=np.array([1.0])),
    dict(q=np.array([1.0, 2.0])),
    dict(q=np.array([1.0, np.inf, 1.0])),
    dict(speed=float("nan")),
    dict(conductivity=0.0),
    dict(diffusivity=-1.0),
    dict(interpolation="cubic"),
    dict(heating_time=0.0),
])
def test_bad_inputs_raise_named_errors(bad):
    args = dict(x=np.array([0.0, 1.0, 2.0]), q=np.ones(3), speed=1.0, conductivity=K, diffusivity=KAPPA,
                interpolation="linear", heating_time=None)
    args.update(bad)
    with pytest.raises(ParameterError):
        flash_temperature(args["x"], args["q"], args["speed"], args["conductivity"], args["diffusivity"],
                          interpolation=args["interpolation"], heating_time=args["heating_time"])


def test_kernel_without_spectrum_convolves_directly_to_the_same_temperatures():
    rng = np.random.default_rng(2)
    q = rng.uniform(0.0, 1e9, 100)
    for speed in (3.0, -0.7, 0.0):
        for interpolation in ("linear", "constant"):
            kwargs = dict(interpolation=interpolation, heating_time=2e-4)
            with_fft = moving_source_kernel(100, 1e-6, speed, K, KAPPA, **kwargs)
            direct = moving_source_kernel(100, 1e-6, speed, K, KAPPA, spectrum=False, **kwargs)
            assert direct.spectrum is None and with_fft.spectrum is not None
            assert np.array_equal(direct.coefficients, with_fft.coefficients)
            assert np.allclose(direct.apply(q), with_fft.apply(q), rtol=1e-12, atol=0.0)
            assert np.allclose(direct.apply(q), direct.matrix() @ q, rtol=1e-12, atol=0.0)


def test_exponential_integral_against_scipy():
    # the compiled E_1 of the stationary kernel (series for z <= 1, continued fraction beyond) against
    # scipy.special.exp1 (an independent implementation), 1e-13 relative, from 1e-12 to the underflow
    from contact.thermal import exponential_integral

    z = np.concatenate([np.logspace(-12, math.log10(740.0), 600), [0.999999, 1.0, 1.000001, 2.0, 50.0]])
    mine = np.array([exponential_integral(value) for value in z])
    assert np.allclose(mine, special.exp1(z), rtol=1e-13, atol=0.0)
    assert exponential_integral(800.0) == 0.0
