"""Lubricant rheology: pressure-viscosity, viscosity-temperature and pressure-density laws (physics.md section 4).

Every function takes pressure in Pa and returns SI values; each law also has its
pressure derivative, which the Newton solvers of :mod:`contact.ehl` need.

Temperature. ``Lubricant`` describes the oil at its inlet temperature T0; a rise dT above it enters through
``temperature_viscosity_coefficient`` beta = -d(ln eta)/dT at p = 0, T0 [1/K]: with the Roelands pressure law,
Roelands' combined pressure-temperature form

    ln eta = ln eta0 + (ln eta0 + 9.67) [(1 + 5.1e-9 p)^Z ((T - 138 K)/(T0 - 138 K))^(-S0) - 1],
    S0 = beta (T0 - 138 K) / (ln eta0 + 9.67)

(Roelands 1966; Hamrock 1994, ch. 4), otherwise the exponential eta(p, T) = eta(p, T0) exp(-beta dT). Both give the
isothermal law bit for bit at dT = 0. The limiting (and Eyring) shear stress falls as exp(-beta_tau dT) with
``limiting_shear_temperature_coefficient`` beta_tau [1/K] (default 0: no fall; Bair & Winer 1979 and Hoeglund &
Jacobson 1986 measured limiting shear strengths that decrease with temperature).

Default beta = 0.024 1/K: the slope at 90 C of the ASTM D341 (Walther) line through kinematic viscosities typical of
an SAE 10W-30 engine oil, 65-75 mm^2/s at 40 C and 10.5-11.2 mm^2/s at 100 C (SAE J300 grade 30: 9.3-12.5 mm^2/s at
100 C), which gives beta = 0.0239-0.0248 1/K and eta(90 C) = 0.0112-0.0121 Pa s (the project's oil: 0.0125 Pa s),
S0 = 1.04-1.06. Oil conductivity 0.13 W/m/K (mineral oils 0.12-0.15 W/m/K at ambient pressure, Larsson &
Andersson 2000).

Scuffing. ``scuffing_temperature`` [K] is the oil's critical contact temperature of Blok's criterion: a contact
scuffs when its total contact temperature, the bulk temperature plus the flash temperature, reaches it (Blok 1937).
Blok and Jaeger flash temperatures at the seizure of mineral oils without EP additives on four-ball, crossed-cylinder
and disc machines agree with critical temperatures measured directly, which lie at about 150-200 C for such oils
(Matveevsky 1965). The default is the lower end, 423.15 K (150 C): an additive-free oil, conservative for an engine
oil whose antiwear additives raise it.

References
----------
Roelands, C.J.A. (1966) Correlational aspects of the viscosity-temperature-pressure
    relationship of lubricating oils. PhD thesis, TU Delft.
Dowson, D., Higginson, G.R. (1966) Elastohydrodynamic Lubrication. Pergamon.
Barus, C. (1893) Isothermals, isopiestics and isometrics relative to viscosity.
    Am. J. Sci. 45, 87-96.
Hamrock, B.J. (1994) Fundamentals of Fluid Film Lubrication. McGraw-Hill, ch. 4.
ASTM D341 Standard practice for viscosity-temperature equations and charts for liquid petroleum products.
Bair, S., Winer, W.O. (1979) Shear strength measurements of lubricants at high pressure. J. Lubr. Technol. 101, 251-257.
Hoeglund, E., Jacobson, B. (1986) Experimental investigation of the shear strength of lubricants subjected to high
    pressure and temperature. J. Tribol. 108, 571-578.
Blok, H. (1937) Theoretical study of temperature rise at surfaces of actual contact under oiliness lubricating
    conditions. Proc. General Discussion on Lubrication and Lubricants, IMechE London, vol. 2, 222-235.
Matveevsky, R.M. (1965) The critical temperature of oil with point and line contact machines. J. Basic Eng.
    87(3), 754-759.
Larsson, R., Andersson, O. (2000) Lubricant thermal conductivity and heat capacity under high pressure.
    Proc. IMechE J 214, 337-342.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import validation as check

__all__ = ["DEFAULT_OIL_CONDUCTIVITY", "DEFAULT_SCUFFING_TEMPERATURE", "DEFAULT_TEMPERATURE_VISCOSITY_COEFFICIENT",
           "DOWSON_HIGGINSON_A", "DOWSON_HIGGINSON_B", "ROELANDS_LN_ETA_INFINITY", "ROELANDS_PRESSURE_COEFFICIENT",
           "ROELANDS_TEMPERATURE", "SHEAR_LAWS", "VISCOSITY_LAWS", "Lubricant", "barus_viscosity",
           "barus_viscosity_derivative", "density", "density_derivative", "dowson_higginson_density",
           "dowson_higginson_density_derivative", "roelands_index", "roelands_temperature_index", "roelands_viscosity",
           "roelands_viscosity_derivative", "viscosity", "viscosity_at_temperature",
           "viscosity_derivative"]

#: Roelands reference pressure p_r = 1 / 5.1e-9 Pa (196 MPa) and its constant.
ROELANDS_PRESSURE_COEFFICIENT = 5.1e-9  # [1/Pa]
ROELANDS_LN_ETA_INFINITY = -9.67  # ln(6.315e-5 Pa s)
#: Roelands' temperature constant [K] (the temperature at which ln eta reaches ln eta_infinity).
ROELANDS_TEMPERATURE = 138.0
#: Default viscosity-temperature coefficient [1/K] and oil conductivity [W/m/K] (module notes).
DEFAULT_TEMPERATURE_VISCOSITY_COEFFICIENT = 0.024
DEFAULT_OIL_CONDUCTIVITY = 0.13
#: Default critical (Blok scuffing) contact temperature [K]: 150 C, module notes.
DEFAULT_SCUFFING_TEMPERATURE = 423.15
#: Dowson-Higginson density constants [1/Pa].
DOWSON_HIGGINSON_A = 0.6e-9
DOWSON_HIGGINSON_B = 1.7e-9

VISCOSITY_LAWS = ("roelands", "barus", "isoviscous")
SHEAR_LAWS = ("limiting", "paper", "eyring", "newtonian")
#: The default shear law (physics.md section 9, "Shear laws": why).
DEFAULT_SHEAR_LAW = "limiting"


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
        The lubricant's shear stress law (:func:`contact.friction.lubricant_shear_stress`, physics.md
        section 9, "Shear laws"): ``"limiting"`` (default: min(eta gamma_dot, tau_E + gamma p), the Newtonian
        stress capped by a pressure-proportional limiting shear strength, Bair & Winer 1979), ``"paper"`` (the
        paper's eq. 17:
        Newtonian while eta gamma_dot <= tau_E, tau_E + gamma p beyond; discontinuous at the switch),
        ``"eyring"`` (tau = tau_E asinh(eta gamma_dot / tau_E), Johnson & Tevaarwerk 1977) or ``"newtonian"``.
    name : str
        Free text, for reports.
    inlet_temperature : float
        T0, the temperature at which ``eta0`` holds [K] (default 363.15 K, 90 C).
    temperature_viscosity_coefficient : float
        beta = -d(ln eta)/dT at p = 0 and T0 [1/K] (module notes; default 0.024 1/K).
    limiting_shear_temperature_coefficient : float
        beta_tau: the limiting and Eyring stresses scale with exp(-beta_tau dT) [1/K] (default 0).
    thermal_conductivity : float
        Oil conductivity K_f [W/m/K] (default 0.13), for the film's own shear heating.
    scuffing_temperature : float
        Critical contact temperature of Blok's scuffing criterion [K] (module notes; default 423.15 K, 150 C),
        allowed 300-1000 K.
    """

    eta0: float
    alpha: float
    rho0: float = 870.0
    viscosity: str = "roelands"
    compressible: bool = True
    eyring_stress: float = 2.0e6
    limiting_shear_slope: float = 0.08
    shear_law: str = DEFAULT_SHEAR_LAW
    name: str = ""
    inlet_temperature: float = 363.15
    temperature_viscosity_coefficient: float = DEFAULT_TEMPERATURE_VISCOSITY_COEFFICIENT
    limiting_shear_temperature_coefficient: float = 0.0
    thermal_conductivity: float = DEFAULT_OIL_CONDUCTIVITY
    scuffing_temperature: float = DEFAULT_SCUFFING_TEMPERATURE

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
        check.in_range("Lubricant.inlet_temperature", self.inlet_temperature, "K", 200.0, 600.0)
        check.in_range("Lubricant.temperature_viscosity_coefficient", self.temperature_viscosity_coefficient,
                       "1/K", 0.0, 0.2)
        check.in_range("Lubricant.limiting_shear_temperature_coefficient",
                       self.limiting_shear_temperature_coefficient, "1/K", 0.0, 0.2)
        check.in_range("Lubricant.thermal_conductivity", self.thermal_conductivity, "W/m/K", 0.01, 10.0)
        check.in_range("Lubricant.scuffing_temperature", self.scuffing_temperature, "K", 300.0, 1000.0)

    @property
    def roelands_index(self) -> float:
        """Roelands pressure-viscosity index Z [-] matching ``alpha`` at p = 0."""
        return roelands_index(self.eta0, self.alpha)

    def viscosity_at(self, p, temperature_rise=None):
        """Viscosity [Pa s] at pressure ``p`` [Pa] and ``temperature_rise`` [K] above the inlet (None: 0)."""
        if temperature_rise is None:
            return viscosity(p, self)
        return viscosity_at_temperature(p, temperature_rise, self)

    def shear_limit_factor(self, temperature_rise):
        """exp(-beta_tau dT) [-]: the factor on the limiting and Eyring shear stresses at ``temperature_rise``."""
        return np.exp(-self.limiting_shear_temperature_coefficient * np.asarray(temperature_rise, dtype=float))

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
    """Roelands index Z = alpha / (5.1e-9 (ln eta0 + 9.67)) [-] (physics.md section 4)."""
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


def roelands_temperature_index(lubricant: Lubricant) -> float:
    """Roelands' temperature index S0 = beta (T0 - 138 K) / (ln eta0 + 9.67) [-] (module notes)."""
    return (lubricant.temperature_viscosity_coefficient * (lubricant.inlet_temperature - ROELANDS_TEMPERATURE)
            / (np.log(lubricant.eta0) - ROELANDS_LN_ETA_INFINITY))


def viscosity_at_temperature(p, temperature_rise, lubricant: Lubricant):
    """Viscosity [Pa s] at pressure ``p`` [Pa] and ``temperature_rise`` dT [K] above the inlet temperature.

    Roelands' pressure-temperature form for ``viscosity="roelands"``, eta(p) exp(-beta dT) otherwise (module
    notes); equal to :func:`viscosity` at dT = 0 exactly. dT must stay above 138 K - T0 (Roelands' pole).
    The iteration on the film temperature (:func:`contact.friction.shear_at_film_temperature`) evaluates the same
    forms node by node in compiled code (tested against this function).
    """
    p = np.asarray(p, dtype=float)
    rise = np.asarray(temperature_rise, dtype=float)
    t0 = lubricant.inlet_temperature
    if np.any(rise <= ROELANDS_TEMPERATURE - t0):
        from .errors import ParameterError

        raise ParameterError("temperature_rise", float(np.min(rise)), "K", f"> {ROELANDS_TEMPERATURE - t0:g}")
    if lubricant.viscosity != "roelands":
        return viscosity(p, lubricant) * np.exp(-lubricant.temperature_viscosity_coefficient * rise)
    ln_ratio = np.log(lubricant.eta0) - ROELANDS_LN_ETA_INFINITY
    z = lubricant.alpha / (ROELANDS_PRESSURE_COEFFICIENT * ln_ratio)
    s0 = roelands_temperature_index(lubricant)
    temperature_factor = ((t0 + rise - ROELANDS_TEMPERATURE) / (t0 - ROELANDS_TEMPERATURE)) ** (-s0)
    return lubricant.eta0 * np.exp(ln_ratio * ((1.0 + ROELANDS_PRESSURE_COEFFICIENT * p) ** z
                                               * temperature_factor - 1.0))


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
