"""Lubricant rheology: pressure-viscosity and pressure-density laws (SPEC section 4).

Every function takes pressure in Pa and returns SI values; each law also has its
pressure derivative, which the Newton solvers of :mod:`contact.ehl` need.

References
----------
Roelands, C.J.A. (1966) Correlational aspects of the viscosity-temperature-pressure
    relationship of lubricating oils. PhD thesis, TU Delft.
Dowson, D., Higginson, G.R. (1966) Elastohydrodynamic Lubrication. Pergamon.
Barus, C. (1893) Isothermals, isopiestics and isometrics relative to viscosity.
    Am. J. Sci. 45, 87-96.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import validation as check

#: Roelands reference pressure p_r = 1 / 5.1e-9 Pa (196 MPa) and its constant.
ROELANDS_PRESSURE_COEFFICIENT = 5.1e-9  # [1/Pa]
ROELANDS_LN_ETA_INFINITY = -9.67  # ln(6.315e-5 Pa s)
#: Dowson-Higginson density constants [1/Pa].
DOWSON_HIGGINSON_A = 0.6e-9
DOWSON_HIGGINSON_B = 1.7e-9

VISCOSITY_LAWS = ("roelands", "barus", "isoviscous")
SHEAR_LAWS = ("limiting", "eyring", "newtonian")


@dataclass(frozen=True)
class Lubricant:
    """A lubricant at the contact inlet temperature.

    Parameters
    ----------
    eta0 : float
        Dynamic viscosity at ambient pressure [Pa s].
    alpha : float
        Pressure-viscosity coefficient [1/Pa] (Barus slope at p = 0; the
        Roelands index Z is derived from it so both laws share it).
    rho0 : float
        Density at ambient pressure [kg/m^3].
    viscosity : str
        ``"roelands"``, ``"barus"`` or ``"isoviscous"``.
    compressible : bool
        Dowson-Higginson density if True, constant density if False.
    eyring_stress : float
        Eyring / limiting shear stress tau_E [Pa] (paper: about 2 MPa).
    limiting_shear_slope : float
        gamma in tau_lim = tau_E + gamma p [-] (paper's form, about 0.08).
    shear_law : str
        ``"limiting"`` (Newtonian up to tau_E + gamma p, then that limit,
        SPEC section 5), ``"eyring"`` (tau = tau_E asinh(eta gamma_dot / tau_E))
        or ``"newtonian"``.
    name : str
        Free text, for reports.
    """

    eta0: float
    alpha: float
    rho0: float = 870.0
    viscosity: str = "roelands"
    compressible: bool = True
    eyring_stress: float = 2.0e6
    limiting_shear_slope: float = 0.08
    shear_law: str = "limiting"
    name: str = ""

    def __post_init__(self):
        check.in_range("Lubricant.eta0", self.eta0, "Pa s", 1e-5, 10.0, low_inclusive=False)
        check.in_range("Lubricant.alpha", self.alpha, "1/Pa", 0.0, 1e-7)
        check.in_range("Lubricant.rho0", self.rho0, "kg/m^3", 100.0, 3000.0)
        check.choice("Lubricant.viscosity", self.viscosity, VISCOSITY_LAWS)
        if not isinstance(self.compressible, bool):
            from .errors import ParameterError

            raise ParameterError("Lubricant.compressible", self.compressible, "", "True or False")
        check.positive("Lubricant.eyring_stress", self.eyring_stress, "Pa")
        check.in_range("Lubricant.limiting_shear_slope", self.limiting_shear_slope, "-", 0.0, 1.0)
        check.choice("Lubricant.shear_law", self.shear_law, SHEAR_LAWS)

    @property
    def roelands_index(self) -> float:
        """Roelands pressure-viscosity index Z [-] matching ``alpha`` at p = 0."""
        return roelands_index(self.eta0, self.alpha)

    def viscosity_at(self, p):
        """Viscosity [Pa s] at pressure ``p`` [Pa] by the chosen law."""
        return viscosity(p, self)

    def viscosity_derivative(self, p):
        """d(eta)/dp [Pa s/Pa] at pressure ``p`` [Pa]."""
        return viscosity_derivative(p, self)

    def density_at(self, p):
        """Density [kg/m^3] at pressure ``p`` [Pa]."""
        return density(p, self)

    def density_derivative(self, p):
        """d(rho)/dp [kg/m^3/Pa] at pressure ``p`` [Pa]."""
        return density_derivative(p, self)


def roelands_index(eta0: float, alpha: float) -> float:
    """Roelands index Z = alpha / (5.1e-9 (ln eta0 + 9.67)) [-] (SPEC section 4)."""
    return alpha / (ROELANDS_PRESSURE_COEFFICIENT * (np.log(eta0) - ROELANDS_LN_ETA_INFINITY))


def roelands_viscosity(p, eta0: float, alpha: float):
    """Roelands: eta = eta0 exp{(ln eta0 + 9.67)[(1 + 5.1e-9 p)^Z - 1]} [Pa s].

    The law is evaluated as written; it is defined for p > -1/5.1e-9 Pa, and
    the solvers only call it with p >= 0.
    """
    p = np.asarray(p, dtype=float)
    ln_ratio = np.log(eta0) - ROELANDS_LN_ETA_INFINITY
    z = alpha / (ROELANDS_PRESSURE_COEFFICIENT * ln_ratio)
    return eta0 * np.exp(ln_ratio * ((1.0 + ROELANDS_PRESSURE_COEFFICIENT * p) ** z - 1.0))


def roelands_viscosity_derivative(p, eta0: float, alpha: float):
    """d(eta)/dp of :func:`roelands_viscosity` [Pa s/Pa]."""
    p = np.asarray(p, dtype=float)
    ln_ratio = np.log(eta0) - ROELANDS_LN_ETA_INFINITY
    z = alpha / (ROELANDS_PRESSURE_COEFFICIENT * ln_ratio)
    base = 1.0 + ROELANDS_PRESSURE_COEFFICIENT * p
    eta = eta0 * np.exp(ln_ratio * (base**z - 1.0))
    return eta * ln_ratio * z * ROELANDS_PRESSURE_COEFFICIENT * base ** (z - 1.0)


def barus_viscosity(p, eta0: float, alpha: float):
    """Barus: eta = eta0 exp(alpha p) [Pa s]."""
    return eta0 * np.exp(alpha * np.asarray(p, dtype=float))


def barus_viscosity_derivative(p, eta0: float, alpha: float):
    """d(eta)/dp of :func:`barus_viscosity` [Pa s/Pa]."""
    return alpha * barus_viscosity(p, eta0, alpha)


def viscosity(p, lubricant: Lubricant):
    """Viscosity [Pa s] at pressure ``p`` [Pa] by ``lubricant.viscosity``."""
    if lubricant.viscosity == "roelands":
        return roelands_viscosity(p, lubricant.eta0, lubricant.alpha)
    if lubricant.viscosity == "barus":
        return barus_viscosity(p, lubricant.eta0, lubricant.alpha)
    return np.full(np.shape(p), lubricant.eta0, dtype=float)


def viscosity_derivative(p, lubricant: Lubricant):
    """d(eta)/dp [Pa s/Pa] by ``lubricant.viscosity``."""
    if lubricant.viscosity == "roelands":
        return roelands_viscosity_derivative(p, lubricant.eta0, lubricant.alpha)
    if lubricant.viscosity == "barus":
        return barus_viscosity_derivative(p, lubricant.eta0, lubricant.alpha)
    return np.zeros(np.shape(p), dtype=float)


def dowson_higginson_density(p, rho0: float):
    """Dowson-Higginson: rho = rho0 [1 + 0.6e-9 p / (1 + 1.7e-9 p)] [kg/m^3]."""
    p = np.asarray(p, dtype=float)
    return rho0 * (1.0 + DOWSON_HIGGINSON_A * p / (1.0 + DOWSON_HIGGINSON_B * p))


def dowson_higginson_density_derivative(p, rho0: float):
    """d(rho)/dp of :func:`dowson_higginson_density` [kg/m^3/Pa]."""
    p = np.asarray(p, dtype=float)
    return rho0 * DOWSON_HIGGINSON_A / (1.0 + DOWSON_HIGGINSON_B * p) ** 2


def density(p, lubricant: Lubricant):
    """Density [kg/m^3] at ``p`` [Pa]: Dowson-Higginson or constant."""
    if lubricant.compressible:
        return dowson_higginson_density(p, lubricant.rho0)
    return np.full(np.shape(p), lubricant.rho0, dtype=float)


def density_derivative(p, lubricant: Lubricant):
    """d(rho)/dp [kg/m^3/Pa]."""
    if lubricant.compressible:
        return dowson_higginson_density_derivative(p, lubricant.rho0)
    return np.zeros(np.shape(p), dtype=float)
