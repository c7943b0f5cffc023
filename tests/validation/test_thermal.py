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
    crossover_speed,
    flash_temperature,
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


@pytest.mark.parametrize("heating_time", [1e-4, 1e-2])
def test_stationary_source_matches_quadrature(heating_time):
    # V = 0: the stationary source switched on t earlier, T = 1/(2 pi K) int q E1((x - x')^2/(4 kappa t)) dx'
    # (Carslaw & Jaeger 10.3), against quad, band on aligned cells: 1e-9
    x, q = _band_grid()
    t = flash_temperature(x, q, 0.0, K, KAPPA, interpolation="constant", heating_time=heating_time)
    c = 4.0 * KAPPA * heating_time

    def integrand(s, xi):
        return special.exp1((xi - s) ** 2 / c)

    for i in (30, 61, 100, 170):
        xi = x[i]
        parts = [(-B, B)] if not -B < xi < B else [(-B, xi), (xi, B)]
        ref = sum(integrate.quad(integrand, lo, hi, args=(xi,), limit=400, epsrel=1e-12, epsabs=0)[0]
                  for lo, hi in parts) * Q0 / (2 * math.pi * K)
        assert t[i] == pytest.approx(ref, rel=1e-9)


def test_low_peclet_and_stationary_share_the_near_field():
    # K0(z) ~ -ln(z/2) - gamma and E1(z) ~ -gamma - ln z: at Pe -> 0 the moving solution and the stationary one
    # heated for t = 4 exp(-gamma) kappa / V^2 (speed = crossover_speed) coincide near the source: the difference,
    # O(Pe ln Pe) of the temperature, below 1 % at Pe = 1e-3
    x = np.linspace(-2 * B, 2 * B, 201)
    speed = _speed(1e-3)
    heating_time = 4.0 * math.exp(-0.5772156649015329) * KAPPA / speed**2
    assert crossover_speed(KAPPA, heating_time) == pytest.approx(speed, rel=1e-12)
    moving = flash_temperature(x, _hertz, speed, K, KAPPA)
    still = flash_temperature(x, _hertz, 0.0, K, KAPPA, heating_time=heating_time)
    assert np.max(np.abs(moving - still)) < 1e-2 * moving.max()
    assert np.max(np.abs(moving - still)) > 0.0


# ---- two bodies: Blok's postulate ------------------------------------------------------------------------------
# Source: Blok (1937), Jaeger (1942): at high Peclet number each surface sees the 1-D kernel
# T = q_i / (e_i sqrt(pi V_i)) * int q(x')/sqrt(x - x') dx' (e = K / sqrt(kappa), the effusivity), so equal surface
# temperatures give the constant partition f / q = e_1 sqrt(V_1) / (e_1 sqrt(V_1) + e_2 sqrt(V_2)).
# Tolerance: the heat into the first body within 1 % of that fraction at Pe >= 100 for both bodies (the 2-D
# corrections of the two kernels are both O(ln Pe / Pe) and largely cancel in the ratio).


@pytest.mark.parametrize("second", [(STEEL_CONDUCTIVITY, STEEL_DIFFUSIVITY), (30.0, 8.0e-6)])
def test_blok_partition_at_high_peclet(second):
    from contact.heat_partition import ThermalBody, partition_heat

    cam = ThermalBody()
    tappet = ThermalBody(*second)
    v_cam, v_tappet = _speed(400.0), _speed(100.0)
    x = np.linspace(-2 * B, 2 * B, 400)
    result = partition_heat(x, _hertz(x), v_cam, v_tappet, cam, tappet)
    weight_cam = cam.effusivity * math.sqrt(v_cam)
    expected = weight_cam / (weight_cam + tappet.effusivity * math.sqrt(v_tappet))
    assert result.cam_heat / result.friction_power == pytest.approx(expected, rel=1e-2)
    assert np.max(np.abs(result.cam_temperature - result.tappet_temperature)) < 1e-9 * result.flash_temperature
