"""contact.heat_partition: Blok's postulate node by node, the reversal and the stationary tappet, energy balance."""

import math

import numpy as np
import pytest

from contact.asperity import Surfaces
from contact.ehl import solve_steady
from contact.errors import ParameterError
from contact.heat_partition import STEEL, HeatPartitioner, ThermalBody, frictional_heat_flux, partition_heat
from contact.rheology import Lubricant
from contact.thermal import crossover_speed

B = 1e-4
X = np.linspace(-3 * B, 3 * B, 241)
Q = 1e9 * np.sqrt(np.clip(1 - (X / B) ** 2, 0.0, None))


def test_reversal_equal_and_opposite_speeds_split_evenly():
    # u = 0: the surfaces move at equal speed in opposite directions; a symmetric source and equal bodies give
    # mirrored shares and half of the heat each (to round-off), with equal temperatures
    result = partition_heat(X, Q, 2.0, -2.0)
    assert result.cam_heat == pytest.approx(0.5 * result.friction_power, rel=1e-9)
    assert np.allclose(result.cam_heat_flux, result.tappet_heat_flux[::-1], rtol=0, atol=1e-6 * Q.max())
    assert np.max(np.abs(result.cam_temperature - result.tappet_temperature)) < 1e-9 * result.flash_temperature


def test_stationary_tappet_takes_less_heat():
    # u_t = 0 on the flanks: the tappet is the stationary source heated for 1 ms; it heats up more per watt than a
    # tappet as fast as the cam (which takes half), so the cam takes the larger share
    still = partition_heat(X, Q, 3.0, 0.0, heating_time=1e-3)
    equal = partition_heat(X, Q, 3.0, 3.0, heating_time=1e-3)
    assert still.tappet_speed == 0.0
    assert equal.cam_heat == pytest.approx(0.5 * equal.friction_power, rel=1e-9)
    assert still.cam_heat > 0.6 * still.friction_power
    assert np.all(np.isfinite(still.cam_temperature)) and still.flash_temperature > 0.0
    assert np.max(np.abs(still.cam_temperature - still.tappet_temperature)) < 1e-9 * still.flash_temperature
    # continuity through zero: below the crossover speed the stationary answer, just above it the moving one
    floor = crossover_speed(STEEL.diffusivity, 1e-3)
    below = partition_heat(X, Q, 3.0, -0.99 * floor, heating_time=1e-3)
    above = partition_heat(X, Q, 3.0, 1.01 * floor, heating_time=1e-3)
    assert below.cam_heat == pytest.approx(still.cam_heat, rel=1e-12)
    assert above.flash_temperature == pytest.approx(still.flash_temperature, rel=0.05)


def test_energy_balance_of_a_mixed_ehl_contact():
    # heat into both bodies = friction power F u_s of the EHL solution (its own friction force), 1 %
    lub = Lubricant(eta0=0.0125, alpha=1.4e-8)
    sliding = 3.0
    solution = solve_steady(2.0e5, 6e-3, 2.26e11, 0.3, lub, nodes=256, sliding_speed=sliding, surfaces=Surfaces())
    assert solution.boundary_friction > 0.0 and solution.viscous_friction > 0.0
    q = frictional_heat_flux(solution.tau_viscous, solution.tau_boundary, sliding)
    result = partition_heat(solution.x, q, 0.3 + sliding / 2, 0.3 - sliding / 2)
    power = solution.friction_force * sliding
    assert result.cam_heat + result.tappet_heat == pytest.approx(power, rel=1e-2)
    assert result.cam_heat > 0.0 and result.tappet_heat > 0.0


def test_no_heat_no_temperature():
    result = partition_heat(X, np.zeros_like(X), 3.0, 1.0)
    assert result.flash_temperature == 0.0 and result.cam_heat == 0.0


@pytest.mark.parametrize("bad", [dict(q=-Q), dict(q=Q[:-1]), dict(speed=float("nan"))])
def test_bad_inputs(bad):
    with pytest.raises(ParameterError):
        partition_heat(X, bad.get("q", Q), bad.get("speed", 1.0), 1.0)


def test_thermal_body_validation():
    with pytest.raises(ParameterError):
        ThermalBody(conductivity=-1.0)
    assert ThermalBody().effusivity == pytest.approx(46.7 / math.sqrt(1.2e-5))


@pytest.mark.parametrize("speeds", [(3.1, 0.2), (2.0, -2.0), (-1.0, -4.0), (3.0, 0.0)])
def test_partition_temperatures_are_the_kernels_applied_to_the_shares(speeds):
    # the partitioner gets both temperatures from its FFT products (the tappet's as A_t q - A_t f); checked
    # against the direct convolution of each share with its own kernel (MovingSourceKernel.apply without spectrum)
    partitioner = HeatPartitioner(X, *speeds, heating_time=1e-3)
    result = partitioner(Q)
    scale = result.flash_temperature
    cam = partitioner.cam_kernel.apply(result.cam_heat_flux)
    tappet = partitioner.tappet_kernel.apply(result.tappet_heat_flux)
    assert partitioner.cam_kernel.spectrum is None  # the direct convolution path
    assert np.max(np.abs(result.cam_temperature - cam)) < 1e-10 * scale
    assert np.max(np.abs(result.tappet_temperature - tappet)) < 1e-10 * scale
    assert np.max(np.abs(cam - tappet)) < 1e-9 * scale  # Blok's postulate
    assert result.cam_heat + result.tappet_heat == pytest.approx(result.friction_power, rel=1e-12)


def test_partition_of_a_non_finite_flux_is_a_named_error():
    partitioner = HeatPartitioner(X, 3.0, 1.0)
    bad = Q.copy()
    bad[7] = np.nan
    with pytest.raises(ParameterError, match=r"heat_flux\[7\]|heat_flux"):
        partitioner.partition(bad)


def test_levinson_recursion_solves_a_nonsymmetric_toeplitz_system():
    # the compiled recursion against numpy's dense LU on a non-symmetric Toeplitz matrix, 1e-12 relative
    from contact.heat_partition import _levinson_kernel

    n = 57
    rng = np.random.default_rng(7)
    coefficients = rng.normal(size=2 * n - 1) + np.exp(-np.abs(np.arange(-(n - 1), n)) / 5.0)
    coefficients[n - 1] += 4.0
    rhs = rng.normal(size=n)
    matrix = coefficients[np.arange(n)[:, None] - np.arange(n)[None, :] + n - 1]
    x = np.empty(n)
    assert _levinson_kernel(coefficients, rhs, x, np.empty(n), np.empty(n))
    expected = np.linalg.solve(matrix, rhs)
    assert np.allclose(x, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


def test_partition_falls_back_to_a_dense_solve_when_the_recursion_breaks_down():
    # A_c = A_t with a zero diagonal: the leading 1 x 1 section of A_c + A_t is singular, so Levinson's recursion
    # stops; the dense LU then gives f = q / 2 and the temperatures A_c f, A_t (q - f)
    from contact.heat_partition import _postulate

    half = np.array([0.25, 0.0, 0.5])  # offsets -1, 0, +1: [[0, 0.25], [0.5, 0]]
    q = np.array([3.0, 5.0])
    f, cam, tappet = _postulate(half, half, 2.0 * half, q)
    matrix = np.array([[0.0, 0.25], [0.5, 0.0]])
    assert np.allclose(f, q / 2.0, rtol=1e-14)
    assert np.allclose(cam, matrix @ f, rtol=1e-14)
    assert np.allclose(tappet, matrix @ (q - f), rtol=1e-14)
