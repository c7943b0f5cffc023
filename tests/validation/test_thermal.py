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


# ---- the film at temperature -----------------------------------------------------------------------------------
# Sources: ASTM D341 (Walther) viscosity-temperature line; Roelands (1966) pressure-temperature form; Couette flow
# with uniform dissipation (conduction across the film); Lambert-W solution of tau = tau_N exp(-beta dT(tau)).


def _walther(nu40, nu100):
    t1, t2 = 313.15, 373.15
    y1, y2 = np.log10(np.log10(nu40 + 0.7)), np.log10(np.log10(nu100 + 0.7))
    slope = (y1 - y2) / (np.log10(t2) - np.log10(t1))
    const = y1 + slope * np.log10(t1)
    return lambda t: 10 ** (10 ** (const - slope * np.log10(t))) - 0.7


def test_roelands_temperature_form_follows_astm_d341():
    # SAE 10W-30 class oil, nu40 = 70 and nu100 = 10.8 mm^2/s; Roelands' form with beta (the D341 slope at 90 C)
    # follows the D341 line within 2 % over 60-120 C and 6 % at 40 and 150 C (measured 0.1-1.6 %, 5.3 %, 3.1 %)
    from contact.rheology import Lubricant

    nu = _walther(70.0, 10.8)
    t0 = 363.15
    beta = -(np.log(nu(t0 + 1e-3)) - np.log(nu(t0 - 1e-3))) / 2e-3
    assert 0.0239 < beta < 0.0248  # the documented default 0.024 1/K lies in this band
    lub = Lubricant(eta0=nu(t0) * 850e-6, alpha=1.4e-8, temperature_viscosity_coefficient=beta)
    for celsius, tol in ((60.0, 0.02), (100.0, 0.02), (120.0, 0.02), (40.0, 0.06), (150.0, 0.06)):
        t = celsius + 273.15
        ratio = lub.viscosity_at(0.0, t - t0) / lub.eta0
        assert ratio == pytest.approx(nu(t) / nu(t0), rel=tol)


def test_film_shear_heating_matches_conduction_across_the_film():
    # K_f T'' = -tau u_s / h, T(0) = T(h) = 0, finite differences on 2001 points: mean and mid-plane within 1e-5
    from contact.friction import film_shear_heating_rise

    tau, us, h, kf = 8e6, 3.0, 4e-7, 0.13
    z = np.linspace(0.0, h, 2001)
    dz = z[1] - z[0]
    n = z.size - 2
    main = np.full(n, -2.0) / dz**2
    off = np.ones(n - 1) / dz**2
    matrix = np.diag(main) + np.diag(off, 1) + np.diag(off, -1)
    inner = np.linalg.solve(matrix, np.full(n, -tau * us / (h * kf)))
    profile = np.concatenate(([0.0], inner, [0.0]))
    assert film_shear_heating_rise(tau, us, h, kf) == pytest.approx(integrate.trapezoid(profile, z) / h, rel=1e-5)
    assert film_shear_heating_rise(tau, us, h, kf, where="mid") == pytest.approx(profile.max(), rel=1e-5)


def test_shear_at_film_temperature_lambert_w():
    # exponential law (Barus oil), Newtonian: tau = tau_N exp(-beta c tau), c = u_s h / (12 K_f), so
    # tau = W(beta c tau_N) / (beta c) (Lambert W), to 1e-7 (the solver stops at 1e-8 of its bracket)
    from contact.friction import shear_at_film_temperature
    from contact.rheology import Lubricant

    lub = Lubricant(eta0=0.02, alpha=1.5e-8, viscosity="barus", shear_law="newtonian",
                    temperature_viscosity_coefficient=0.03)
    p = np.array([0.0, 3e8, 6e8, 9e8])
    h = np.array([1e-6, 5e-7, 3e-7, 2e-7])
    wall = np.array([0.0, 10.0, 30.0, 60.0])
    us = -2.5
    tau, rise = shear_at_film_temperature(p, h, wall, us, lub)
    tau_n = lub.viscosity_at(p, wall) * abs(us) / h
    c = 0.03 * abs(us) * h / (12.0 * lub.thermal_conductivity)
    expected = special.lambertw(c * tau_n).real / c
    assert np.allclose(-tau, expected, rtol=1e-7)
    assert np.allclose(rise, wall + expected * c / 0.03, rtol=1e-7)
