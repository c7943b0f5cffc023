"""Patir and Cheng's flow factors (contact.flow_factors) and the average Reynolds equation in the EHL solvers.

Sources: Patir & Cheng (1978) ASME J. Lubr. Technol. 100, 12-17, Table 1 (pressure flow factor) and (1979) 101,
220-230, Table 2 (shear flow factor); physics.md section 9.
"""

import dataclasses

import numpy as np
import pytest

from contact import ParameterError
from contact.asperity import Surfaces, gt_integral
from contact.ehl import TransientLineContact, solve_steady
from contact.flow_factors import (
    GAMMAS,
    lubricant_film,
    mean_gap_ratio,
    minimum_film_ratio,
    pressure_flow_factor,
    pressure_flow_factor_with_slope,
    shear_flow_factor,
    shear_flow_factor_with_slope,
)
from contact.reynolds import Operating, ReynoldsSystem, Scales
from contact.rheology import Lubricant

OIL = Lubricant(eta0=0.0125, alpha=1.4e-8)
E_RED, RADIUS, LOAD = 226e9, 0.01, 2e5


def test_isotropic_fits_at_spot_values():
    """gamma = 1: phi_x = 1 - 0.90 exp(-0.56 H), Phi_s = 1.899 H^0.98 exp(-0.92 H + 0.05 H^2) (H <= 5),
    1.126 exp(-0.25 H) beyond (Patir & Cheng 1978, 1979), at H = 0.5, 1, 3, 6 (values worked by hand to 7
    digits)."""
    H = np.array([0.5, 1.0, 3.0, 6.0])
    assert pressure_flow_factor(H) == pytest.approx([0.3197946, 0.4859118, 0.8322634, 0.9687383], rel=1e-6)
    assert shear_flow_factor(H) == pytest.approx([0.6154160, 0.7955890, 0.5532017, 0.2512446], rel=1e-6)


@pytest.mark.parametrize("gamma", GAMMAS)
def test_shear_flow_fit_pieces_meet_at_h5(gamma):
    """The two published pieces of Phi_s meet at H = 5 to 0.1 % for every tabulated gamma (a check that the
    table's five coefficients of each row were transcribed consistently)."""
    below, above = shear_flow_factor(np.array([5.0, 5.0 + 1e-9]), gamma)
    assert above == pytest.approx(below, rel=1e-3)


@pytest.mark.parametrize("gamma", GAMMAS)
def test_pressure_flow_factor_below_the_wiener_bound(gamma):
    """phi_x h^3 is an effective conductance of the local h_T^3 field: it cannot exceed the arithmetic mean
    <max(h + delta, 0)^3> = sigma^3 F_3(-H) for Gaussian heights (Wiener's bound), over the fits' range to H = 8."""
    H = np.linspace(minimum_film_ratio(gamma), 8.0, 60)
    assert np.all(pressure_flow_factor(H, gamma) <= gt_integral(3.0, -H) / H**3)


def test_trends_in_gamma_and_smooth_limit():
    """Transverse ridges (gamma < 1) block the pressure flow, longitudinal ones (gamma > 1) ease it; phi_x -> 1
    and Phi_s -> 0 as H grows (the smooth limit)."""
    H = np.array([1.0, 2.0, 4.0])
    values = np.array([pressure_flow_factor(H, g) for g in GAMMAS])
    assert np.all(np.diff(values, axis=0) > 0.0)
    assert np.all(values[:4] < 1.0) and np.all(values[4:] > 1.0)
    for g in GAMMAS:
        assert abs(pressure_flow_factor(60.0, g) - 1.0) < 2e-3 and shear_flow_factor(60.0, g) < 1e-6
    assert pressure_flow_factor(80.0, 1.0) == 1.0 - 0.9 * np.exp(-0.56 * 80.0)


def test_interpolation_in_log_gamma():
    """Between tabulated gammas: linear in ln(gamma) of the values; exactly the midpoint at the geometric mean."""
    H = np.array([1.0, 2.5, 5.5])
    middle = np.sqrt(3.0)
    assert pressure_flow_factor(H, middle) == pytest.approx(
        0.5 * (pressure_flow_factor(H, 1.0) + pressure_flow_factor(H, 3.0)), rel=1e-12)
    assert shear_flow_factor(H, middle) == pytest.approx(
        0.5 * (shear_flow_factor(H, 1.0) + shear_flow_factor(H, 3.0)), rel=1e-12)
    assert minimum_film_ratio(0.25) == 1.0 and minimum_film_ratio(0.5) == 0.75 and minimum_film_ratio(2.0) == 0.5


def test_refusals_name_the_field():
    for gamma in (0.1, 10.0, np.nan, "one", True):
        with pytest.raises(ParameterError, match="surface_pattern"):
            pressure_flow_factor(1.0, gamma)
    with pytest.raises(ParameterError, match="h_over_sigma"):
        pressure_flow_factor([1.0, 0.4], 1.0)
    with pytest.raises(ParameterError, match="h_over_sigma"):
        shear_flow_factor(0.9, 1.0 / 9.0)  # H_min = 1 for gamma = 1/9
    with pytest.raises(ParameterError, match="h_over_sigma"):
        shear_flow_factor([np.nan], 1.0)
    with pytest.raises(ParameterError, match="below_range"):
        shear_flow_factor(1.0, 1.0, below_range="clip")
    with pytest.raises(ParameterError, match="surface_pattern"):
        Surfaces(flow_factors="patir-cheng", surface_pattern=12.0)
    with pytest.raises(ParameterError, match="flow_factors"):
        Surfaces(flow_factors="patir")
    with pytest.raises(ParameterError, match="variance_ratio"):
        Surfaces(variance_ratio=1.5)


@pytest.mark.parametrize("gamma", [1.0 / 9.0, 0.5, 1.0, 9.0])
def test_extension_below_the_range_is_continuous_with_its_slope(gamma):
    """below_range='extend': value and slope continuous at H_min, positive, slopes match finite differences."""
    h_min = minimum_film_ratio(gamma)
    for function in (pressure_flow_factor_with_slope, shear_flow_factor_with_slope):
        (below, above), (slope_below, slope_above) = function(np.array([h_min - 1e-10, h_min + 1e-10]), gamma)
        assert below == pytest.approx(above, rel=1e-8) and slope_below == pytest.approx(slope_above, rel=1e-6)
        H = np.linspace(-1.0, 4.0, 41) + 1e-3
        value, slope = function(H, gamma)
        numeric = (function(H + 1e-6, gamma)[0] - function(H - 1e-6, gamma)[0]) / 2e-6
        assert np.all(value > 0.0)
        np.testing.assert_allclose(slope, numeric, rtol=1e-6, atol=1e-9)


def test_mean_gap_of_gaussian_heights():
    """h_T / sigma = F_1(-H): 1/sqrt(2 pi) at H = 0, -> H above H = 3 (h_T - h = sigma F_1(H)), slope Phi(H)."""
    H = np.array([-2.0, 0.0, 1.0, 3.0, 8.0])
    mean, factor = mean_gap_ratio(H)
    np.testing.assert_allclose(mean, gt_integral(1.0, -H), rtol=1e-13)
    assert mean[1] == pytest.approx(1.0 / np.sqrt(2.0 * np.pi), rel=1e-14)
    assert mean[3] - 3.0 == pytest.approx(gt_integral(1.0, 3.0), rel=1e-9) and mean[-1] == 8.0
    numeric = (mean_gap_ratio(H + 1e-6)[0] - mean_gap_ratio(H - 1e-6)[0]) / 2e-6
    np.testing.assert_allclose(factor, numeric, rtol=1e-7)


@pytest.mark.parametrize("gamma, variance_ratio, contact_factor",
                         [(1.0 / 9.0, 0.7, True), (1.0, -0.7, False), (9.0, 0.0, True), (0.5, 1.0, True)])
def test_average_reynolds_jacobian_matches_finite_differences(gamma, variance_ratio, contact_factor):
    """With the flow factors (which depend on h) the banded Jacobian still reproduces dR/dP, with films from
    below the fits' range (extended) to far above it, the shear flow and the squeeze term on."""
    rng = np.random.default_rng(5)
    scales = Scales(1e-4, RADIUS, E_RED)
    x = np.linspace(-4e-4, 4e-4, 41)
    surfaces = Surfaces(roughness=0.5e-6, flow_factors="patir-cheng", surface_pattern=gamma,
                        variance_ratio=variance_ratio, contact_factor=contact_factor)
    system = ReynoldsSystem(x, scales, Lubricant(0.01, 2e-8), surfaces=surfaces)
    P = 0.5 * np.sqrt(np.clip(1 - (x / 1e-4) ** 2, 0, None)) + 0.01 * rng.random(41)
    P[0] = P[-1] = 0.0
    H0 = -0.39  # h / sigma from about -0.2 at the centre to 15 at the ends
    op = Operating(0.5, 3.0, time_coefficient=2.0, history=rng.random(41),
                   kappa_s=system.shear_flow_coefficient(-2.0))
    ev = system.evaluate(P, H0, op)
    ratio = ev.film * scales.film / surfaces.roughness
    assert ratio.min() < minimum_film_ratio(gamma) < 10.0 < ratio.max()
    J = system.dense_jacobian(ev)
    numeric = np.empty_like(J)
    for j in range(41):
        d = np.zeros(41)
        d[j] = 1e-7
        numeric[:, j] = (system.evaluate(P + d, H0, op, jacobian=False).residual
                         - system.evaluate(P - d, H0, op, jacobian=False).residual) / 2e-7
    assert np.abs(J - numeric).max() < 1e-7 * np.abs(J).max()


def test_flow_factor_options_are_inert_when_off():
    """flow_factors='none' ignores surface_pattern, variance_ratio and contact_factor: bit-identical solutions."""
    base = Surfaces(roughness=0.2e-6)
    other = dataclasses.replace(base, surface_pattern=1.0 / 9.0, variance_ratio=0.8, contact_factor=False)
    a = solve_steady(LOAD, RADIUS, E_RED, 1.0, OIL, surfaces=base, sliding_speed=0.4, nodes=256)
    b = solve_steady(LOAD, RADIUS, E_RED, 1.0, OIL, surfaces=other, sliding_speed=0.4, nodes=256)
    assert np.array_equal(a.p, b.p) and np.array_equal(a.h, b.h) and a.friction_force == b.friction_force


def test_smooth_limit_at_large_film_ratio():
    """lambda ~ 600 (sigma = 0.2 nm): the average flow model gives the smooth-surface solution to round-off."""
    fine = Surfaces(roughness=0.2e-9, asperity_density=1e14, asperity_radius=2e-6)
    rough = dataclasses.replace(fine, flow_factors="patir-cheng", variance_ratio=1.0)
    a = solve_steady(LOAD, RADIUS, E_RED, 2.0, OIL, surfaces=fine, sliding_speed=1.0, nodes=256)
    b = solve_steady(LOAD, RADIUS, E_RED, 2.0, OIL, surfaces=rough, sliding_speed=1.0, nodes=256)
    assert a.h_min / fine.roughness > 300.0
    assert abs(b.h_central / a.h_central - 1.0) < 1e-10 and abs(b.h_min / a.h_min - 1.0) < 1e-10
    assert np.abs(b.p - a.p).max() < 1e-9 * a.p.max()


def test_transient_steps_hold_the_steady_average_flow_solution():
    """A transient contact with the average flow model, stepped at constant conditions, stays on its steady
    solution (the mean-gap mass term and the shear flow are consistent between the steady and the transient
    equations)."""
    surfaces = Surfaces(roughness=0.2e-6, flow_factors="patir-cheng", variance_ratio=0.5)
    contact = TransientLineContact(E_RED, OIL, surfaces=surfaces, nodes=192, load_stiffness=False)
    start = contact.initialise(RADIUS, 2.0, load_per_length=LOAD, sliding_speed=0.6)
    for _ in range(3):
        after = contact.step(2e-5, radius=RADIUS, entrainment_speed=2.0, sliding_speed=0.6, load_per_length=LOAD)
    assert after.h_central == pytest.approx(start.h_central, rel=2e-5)
    assert after.h_min == pytest.approx(start.h_min, rel=2e-5)


@pytest.mark.validation
def test_roughness_orientation_orders_the_central_film():
    """Patir & Cheng, "Effect of surface roughness orientation on the central film thickness in E.H.D. contacts"
    (Proc. 5th Leeds-Lyon Symposium on Tribology, 1978, 15-21): with the average flow model transverse roughness
    (gamma < 1) thickens the central film and longitudinal roughness (gamma > 1) thins it, the more so the smaller
    h / sigma, and the smooth film is recovered as h / sigma grows. Here at h_c / sigma ~ 1 and ~ 3 (smooth)."""
    ratios = {}
    for speed in (3.0, 12.0):
        films = {}
        for flow, gamma in (("none", 1.0), ("patir-cheng", 1.0 / 9.0), ("patir-cheng", 1.0), ("patir-cheng", 9.0)):
            surfaces = Surfaces(roughness=0.2e-6, flow_factors=flow, surface_pattern=gamma)
            films[(flow, gamma)] = solve_steady(LOAD, RADIUS, E_RED, speed, OIL, surfaces=surfaces,
                                                nodes=384).h_central
        smooth = films[("none", 1.0)]
        ratios[speed] = [films[("patir-cheng", g)] / smooth for g in (1.0 / 9.0, 1.0, 9.0)]
        assert ratios[speed][0] > ratios[speed][1] > 1.0 > ratios[speed][2]
    thin, thick = ratios[3.0], ratios[12.0]
    assert thin[0] > thick[0] and thin[2] < thick[2]  # the effect grows as the film thins
    assert abs(thick[1] - 1.0) < 0.05 and abs(thick[2] - 1.0) < 0.05


def test_lubricant_film_is_the_mean_gap_with_the_contact_factor_and_the_separation_otherwise():
    """lubricant_film: sigma F_1(-h / sigma) with the average flow model's contact factor (Greenwood-Tripp's F_1
    from contact.asperity, an independent home: sigma / sqrt(2 pi) at h = 0, > 0 for h < 0, -> h at h = 5 sigma);
    the separation itself for smooth surfaces, the smooth-surface equation and the model without the factor."""
    sigma = 0.2e-6
    h = np.array([-0.6e-6, -1e-8, 0.0, 2e-8, 1e-6])
    average = Surfaces(roughness=sigma, flow_factors="patir-cheng", surface_pattern=9.0)
    film = lubricant_film(h, average)
    np.testing.assert_allclose(film, sigma * gt_integral(1.0, -h / sigma), rtol=1e-12)
    assert film[2] == pytest.approx(sigma / np.sqrt(2.0 * np.pi), rel=1e-14)
    assert np.all(film > 0.0) and np.all(film >= h) and film[-1] == pytest.approx(h[-1], rel=1e-7)
    for surfaces in (None, Surfaces(roughness=sigma), dataclasses.replace(average, contact_factor=False)):
        assert np.array_equal(lubricant_film(h, surfaces), h)
