"""Flash temperature of a moving half-space (contact.thermal) against Jaeger's integral and Blok's closed form.

Sources
-------
Jaeger, J.C. (1942) Proc. R. Soc. N.S.W. 76, 203-224; Carslaw & Jaeger (1959) Conduction of Heat in Solids,
section 10.7: T(x) = 1/(pi K) int q(x') exp(V (x - x')/(2 kappa)) K_0(|V (x - x')|/(2 kappa)) dx'.
The reference is that integral done by adaptive quadrature (scipy.integrate.quad, split at the log
singularity x' = x, relative tolerance 1e-12), independent of the closed-form cell integrals of the module.
Blok, H. (1937): uniform band, Pe -> oo, T_max = (2 q / K) sqrt(2 kappa b / (pi V)), the mean over the band 2/3 of it.

Tolerances
----------
- Uniform band on cells aligned with its edges (piecewise-constant flux represents it exactly): 1e-9 relative at
  Pe = 0.1, 2 and 80, upstream, inside and downstream of the band.
- Semi-elliptic (Hertzian) flux, piecewise-linear, 512 nodes over +-2 b: 1e-3 of the maximum temperature
  (interpolation error of the square-root edges), and the error falls by at least 2x from 256 to 1024 nodes.
- Blok: the exact maximum lies below Blok's value by between 0 and 1/Pe at Pe = 50 and 100 (measured deficit
  0.32/Pe and 0.36/Pe; the 2-D back-conduction correction decays like ~ln(Pe)/Pe), the band mean within 1/Pe of
  2/3 of Blok's maximum.
"""

import math

import numpy as np
import pytest
from scipy import integrate, special

from contact.thermal import (
    STEEL_CONDUCTIVITY,
    STEEL_DIFFUSIVITY,
    blok_band_maximum,
    flash_temperature,
    stationary_reference_length,
)

pytestmark = pytest.mark.validation

K = STEEL_CONDUCTIVITY
KAPPA = STEEL_DIFFUSIVITY
B = 1.0e-4  # half-width [m]
Q0 = 1.0e9  # [W/m^2]


def _speed(peclet):
    return 2.0 * KAPPA * peclet / B


def _jaeger(x, flux, speed, lo=-B, hi=B):
    """Jaeger's integral at x by quad, the flux given as a function on [lo, hi]."""
    a = speed / (2.0 * KAPPA)

    def integrand(s):
        r = a * (x - s)
        return flux(s) * math.exp(r - abs(r)) * special.k0e(abs(r))  # exp(r) K0(|r|), without overflow

    parts = [(lo, hi)] if not lo < x < hi else [(lo, x), (x, hi)]
    total = sum(integrate.quad(integrand, p, q, limit=400, epsabs=0.0, epsrel=1e-12)[0] for p, q in parts)
    return total / (math.pi * K)


def _band_grid(cells_per_half_width=40, n=200):
    h = B / cells_per_half_width
    x = (np.arange(n) - (n - 1) / 2.0) * h  # cell edges at multiples of h: +-B are cell edges
    return x, np.where(np.abs(x) < B, Q0, 0.0)


def _hertz(s):
    return Q0 * np.sqrt(np.clip(1.0 - (np.asarray(s) / B) ** 2, 0.0, None))


@pytest.mark.parametrize("peclet", [0.1, 2.0, 80.0])
def test_uniform_band_matches_jaeger_integral(peclet):
    x, q = _band_grid()
    speed = _speed(peclet)
    t = flash_temperature(x, q, speed, K, KAPPA, interpolation="constant")
    for i in (30, 61, 100, 138, 170):
        ref = _jaeger(x[i], lambda s: Q0, speed)
        assert t[i] == pytest.approx(ref, rel=1e-9)


@pytest.mark.parametrize("peclet", [0.1, 2.0, 80.0])
def test_hertzian_source_matches_jaeger_integral(peclet):
    speed = _speed(peclet)
    errors = {}
    for n in (256, 512, 1024):
        x = np.linspace(-2 * B, 2 * B, n)
        t = flash_temperature(x, _hertz, speed, K, KAPPA)
        idx = (n // 4, n // 2, 3 * n // 5, 3 * n // 4, 7 * n // 8)
        errors[n] = max(abs(t[i] - _jaeger(x[i], _hertz, speed)) for i in idx) / t.max()
    assert errors[512] < 1e-3
    assert errors[1024] < 0.5 * errors[256]


def test_negative_speed_carries_heat_towards_minus_x():
    x = np.linspace(-2 * B, 2 * B, 301)
    speed = _speed(5.0)
    t = flash_temperature(x, _hertz, -speed, K, KAPPA)
    for i in (40, 150, 260):
        assert abs(t[i] - _jaeger(x[i], _hertz, -speed)) < 2e-3 * t.max()
    assert x[np.argmax(t)] < 0.0  # the hot spot is downstream, on the -x side


@pytest.mark.parametrize("peclet", [50.0, 100.0])
def test_blok_high_peclet_band(peclet):
    speed = _speed(peclet)
    blok = blok_band_maximum(Q0, B, speed, K, KAPPA)
    xs = np.linspace(0.95 * B, B, 51)
    exact_max = max(_jaeger(x, lambda s: Q0, speed) for x in xs)
    assert 0.0 < 1.0 - exact_max / blok < 1.0 / peclet
    x, q = _band_grid(cells_per_half_width=200, n=800)
    t = flash_temperature(x, q, speed, K, KAPPA, interpolation="constant")
    inside = np.abs(x) < B
    assert t.max() <= blok
    assert 1.0 - t.max() / blok < 1.0 / peclet + 0.02  # nearest node is half a cell inside the trailing edge
    assert t[inside].mean() == pytest.approx(2.0 / 3.0 * blok, rel=1.0 / peclet)


def test_stationary_limit_matches_log_strip_closed_form():
    # V = 0: T = -(q/(pi K)) int_-b^b ln(|x - x'|/L) dx' (closed form below), relative to the far field at L
    x, q = _band_grid()
    length = 5e-3
    t = flash_temperature(x, q, 0.0, K, KAPPA, interpolation="constant", reference_length=length)

    def f(r):
        return r * (np.log(r / length) - 1.0) if r > 0 else 0.0

    for i in (30, 61, 100, 170):
        xi = x[i]
        if abs(xi) < B:
            integral = f(B + xi) + f(B - xi)
        else:
            integral = np.sign(xi) * (f(abs(xi) + B) - f(abs(xi) - B)) * np.sign(xi)
        assert t[i] == pytest.approx(-Q0 / (math.pi * K) * integral, rel=1e-9)


def test_low_peclet_joins_stationary_limit():
    # K_0(z) ~ -ln(z/2) - gamma: at Pe -> 0 the moving solution is the stationary one with L = 4 exp(-gamma) kappa/V;
    # the difference is O(Pe ln Pe) of the temperature: below 1 % at Pe = 1e-3
    x = np.linspace(-2 * B, 2 * B, 201)
    speed = _speed(1e-3)
    moving = flash_temperature(x, _hertz, speed, K, KAPPA)
    length = stationary_reference_length(KAPPA, speed=speed)
    still = flash_temperature(x, _hertz, 0.0, K, KAPPA, reference_length=length)
    assert np.max(np.abs(moving - still)) < 1e-2 * moving.max()
    assert np.max(np.abs(moving - still)) > 0.0
