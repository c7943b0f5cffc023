"""Unit tests of contact.rheology: laws, derivatives, limits and input checks."""

import numpy as np
import pytest

from contact import ParameterError
from contact import rheology as rh
from contact.rheology import Lubricant

PRESSURES = np.array([0.0, 1e7, 1e8, 5e8, 1e9, 2e9])  # [Pa]


def _central_difference(function, p, step=1e3):
    return (function(p + step) - function(p - step)) / (2 * step)


@pytest.mark.parametrize("viscosity", ["roelands", "barus", "isoviscous"])
def test_viscosity_derivative_matches_finite_difference(viscosity):
    lubricant = Lubricant(0.01, 1.5e-8, viscosity=viscosity)
    p = PRESSURES + 1e3  # keep p - step >= 0
    numeric = _central_difference(lubricant.viscosity_at, p)
    analytic = lubricant.viscosity_derivative(p)
    np.testing.assert_allclose(analytic, numeric, rtol=1e-6, atol=1e-30)


@pytest.mark.parametrize("compressible", [True, False])
def test_density_derivative_matches_finite_difference(compressible):
    lubricant = Lubricant(0.01, 1.5e-8, compressible=compressible)
    p = PRESSURES + 1e3
    numeric = _central_difference(lubricant.density_at, p)
    np.testing.assert_allclose(lubricant.density_derivative(p), numeric, rtol=1e-6, atol=1e-18)


@pytest.mark.parametrize("eta0, alpha", [(0.01, 1.5e-8), (0.1, 2.2e-8), (0.004, 1.0e-8)])
def test_roelands_has_barus_slope_at_zero_pressure(eta0, alpha):
    """d ln(eta)/dp at p = 0 equals alpha for the Roelands law (Z chosen from alpha)."""
    slope = rh.roelands_viscosity_derivative(0.0, eta0, alpha) / rh.roelands_viscosity(0.0, eta0, alpha)
    assert slope == pytest.approx(alpha, rel=1e-12)
    assert rh.roelands_viscosity(0.0, eta0, alpha) == pytest.approx(eta0, rel=1e-14)
    # Roelands grows slower than Barus at high pressure (Z < 1 for these oils)
    assert rh.roelands_viscosity(1e9, eta0, alpha) < rh.barus_viscosity(1e9, eta0, alpha)


def test_roelands_index_value():
    """Z = alpha / (5.1e-9 (ln eta0 + 9.67)); for eta0 = 0.04 Pa s, alpha = 2.2e-8: Z ~ 0.68."""
    z = rh.roelands_index(0.04, 2.2e-8)
    assert z == pytest.approx(2.2e-8 / (5.1e-9 * (np.log(0.04) + 9.67)), rel=1e-14)
    assert 0.6 < z < 0.7


def test_dowson_higginson_limits():
    rho0 = 870.0
    assert rh.dowson_higginson_density(0.0, rho0) == pytest.approx(rho0)
    limit = rh.dowson_higginson_density(1e15, rho0) / rho0
    assert limit == pytest.approx(1.0 + 0.6 / 1.7, rel=1e-5)
    assert np.all(np.diff(rh.dowson_higginson_density(PRESSURES, rho0)) > 0.0)


def test_incompressible_and_isoviscous_options():
    lubricant = Lubricant(0.02, 2e-8, viscosity="isoviscous", compressible=False, rho0=900.0)
    np.testing.assert_array_equal(lubricant.viscosity_at(PRESSURES), 0.02)
    np.testing.assert_array_equal(lubricant.density_at(PRESSURES), 900.0)
    np.testing.assert_array_equal(lubricant.density_derivative(PRESSURES), 0.0)


@pytest.mark.parametrize("field, value", [("eta0", -1.0), ("alpha", 1e-6), ("viscosity", "roeland"),
                                          ("rho0", float("nan")), ("compressible", "yes"),
                                          ("shear_law", "power")])
def test_lubricant_rejects_bad_parameters(field, value):
    arguments = dict(eta0=0.01, alpha=1.5e-8)
    arguments[field] = value
    with pytest.raises(ParameterError) as info:
        Lubricant(**arguments)
    assert field in str(info.value)
