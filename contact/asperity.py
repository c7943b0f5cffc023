"""Greenwood-Tripp asperity contact of two rough surfaces (physics.md section 5).

The statistical functions

    F_n(lambda) = 1/sqrt(2 pi) * integral_lambda^inf (s - lambda)^n exp(-s^2/2) ds

are evaluated in closed form: for any n > -1,

    F_n(lambda) = Gamma(n + 1) / sqrt(2 pi) * exp(-lambda^2 / 4) * D_{-n-1}(lambda)

with D the parabolic-cylinder function (substitute s = lambda + t in the integral
and compare with the integral representation of D_{-nu}, Abramowitz & Stegun
19.5.1 / DLMF 12.5.1).  For n = 0, 1, 2 the erfc forms are used instead.  The
5th-degree polynomial fits that are common in the literature are not used: they
lose accuracy above lambda ~ 2.

Per unit nominal area (dA = B dx), with E' = 2/((1-nu1^2)/E1 + (1-nu2^2)/E2):

    area fraction      A_a/A = pi^2 (zeta beta sigma)^2 F_2(lambda)
    asperity pressure  p_a   = (8 sqrt(2)/15) pi (zeta beta sigma)^2 sqrt(sigma/beta) E' F_5/2(lambda)

References
----------
Greenwood, J.A., Tripp, J.H. (1970) The contact of two nominally flat rough surfaces.
    Proc. IMechE 185, 625-633.
Greenwood, J.A., Williamson, J.B.P. (1966) Contact of nominally flat surfaces. Proc. R. Soc. A 295, 300-319.
DLMF 12.5.1 (parabolic-cylinder functions, integral representation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special

from . import validation as check
from .errors import ParameterError

__all__ = ["Surfaces", "asperity_area_fraction", "asperity_pressure", "asperity_pressure_coefficient",
           "asperity_pressure_derivative", "asperity_pressure_with_derivative", "gt_integral", "gt_integral_fast"]

_SQRT_2PI = np.sqrt(2.0 * np.pi)
#: Below lambda = -_SERIES_BELOW the moment series replaces the parabolic-cylinder form.
_SERIES_BELOW = 12.0


FLOW_FACTOR_MODELS = ("none", "patir-cheng")


@dataclass(frozen=True)
class Surfaces:
    """Roughness and boundary-friction properties of the two contacting surfaces.

    What the asperity parameters mean, and typical values. Greenwood-Tripp needs three numbers: the composite rms
    roughness sigma, the asperity peak density zeta and the asperity tip radius beta; the contact pressure depends
    on them only through the roughness parameter zeta beta sigma and the slope parameter sigma / beta, and the film
    ratio lambda = h / sigma. The roughness parameter of real surfaces is 0.03-0.07 (Greenwood & Williamson 1966;
    Greenwood & Tripp 1970) and is refused outside [0.001, 0.5]. Indicative ranges per finish of a steel
    cam-tappet pair (sigma from the usual Ra of the process, R_q ~ 1.25 R_a, composite of two similar surfaces;
    replace them with measured profiles where available), with the asperity pressure they imply at lambda = 0,
    p_a(0) = (8 sqrt 2 / 15) pi (zeta beta sigma)^2 sqrt(sigma / beta) E' F_5/2(0), F_5/2(0) = 0.6166, for steel on
    steel (E' = 226 GPa), computed with :func:`asperity_pressure` at the two ends of each range:

    ============== =============== ============== ============== =================
    finish         sigma [um]      zeta beta sigma sigma / beta   p_a(0) [MPa]
    ============== =============== ============== ============== =================
    superfinished  0.05-0.1        0.03-0.05      1e-4 - 1e-3    3.0 - 26
    ground         0.2-0.4         0.03-0.05      1e-3 - 1e-2    9.4 - 83
    phosphated     0.5-1.5         0.04-0.07      3e-3 - 3e-2    29 - 281
    ============== =============== ============== ============== =================

    The paper's set (sigma = 0.2 um, zeta beta sigma = 0.04, sigma / beta = 1e-3) gives p_a(0) = 16.7 MPa: a few
    per cent of the Hertz pressure of a cam nose, so the asperities carry a large share of the load only where the
    mean planes interpenetrate (lambda < 0).

    Average flow model. ``flow_factors="patir-cheng"`` solves the average Reynolds equation of physics.md section 9
    (:mod:`contact.flow_factors`): phi_x(h_f / sigma, gamma) multiplies the Poiseuille coefficient (h_f the
    regularised flow film of :meth:`contact.reynolds.ReynoldsSystem.flow_film`), the shear flow
    (u_s / 2) sigma d(rho V_r Phi_s)/dx is added when ``variance_ratio`` V_r is nonzero, and, with
    ``contact_factor=True``, the Couette and squeeze terms carry the mean gap h_T = sigma F_1(-h / sigma) of
    Gaussian heights (its slope dh_T/dh is the contact factor) instead of the flow film; that mean gap is then the
    film the solutions report (``film_min``, ``film_central``: :func:`contact.flow_factors.lubricant_film`), while
    ``h`` stays the mean-plane separation, negative where the surfaces interpenetrate. Where h_f / sigma falls
    below the fits' range (:func:`contact.flow_factors.minimum_film_ratio`: 0.5 for gamma >= 1, up to 1 for
    gamma = 1/9) the factors are extended exponentially from their value and slope there
    (``below_range="extend"``, an extrapolation). The shear stress factors of Patir & Cheng (1979) are not
    applied to the friction. ``"none"`` (default) is the smooth-surface Reynolds equation.

    Parameters
    ----------
    roughness : float
        Composite rms roughness sigma = sqrt(sigma1^2 + sigma2^2) [m] (paper: 0.2 um).
    asperity_density : float
        Asperity peak density zeta [1/m^2].
    asperity_radius : float
        Asperity tip radius of curvature beta [m].
    boundary_shear_strength : float
        tau0, shear strength of the boundary film at zero pressure [Pa] (paper: ~2 MPa).
    boundary_pressure_coefficient : float
        m, pressure coefficient of boundary shear strength [-].
    flow_factors : str
        ``"none"`` (default) or ``"patir-cheng"`` (the average flow model, notes above).
    surface_pattern : float
        Peklenik's surface-pattern parameter gamma [-] in [1/9, 9] (1: isotropic; < 1 transverse, > 1
        longitudinal roughness).
    variance_ratio : float
        V_r = (sigma_a^2 - sigma_b^2) / sigma^2 [-] in [-1, 1]: a and b the surfaces of the sliding speed
        u_s = u_a - u_b (cam minus tappet, physics.md section 3). Default 0: equally rough surfaces, no shear flow.
    contact_factor : bool
        With the average flow model: the mean gap h_T in the Couette and squeeze terms (default True).
    """

    roughness: float = 0.2e-6
    asperity_density: float = 1.0e9
    asperity_radius: float = 2.0e-4
    boundary_shear_strength: float = 2.0e6
    boundary_pressure_coefficient: float = 0.17
    flow_factors: str = "none"
    surface_pattern: float = 1.0
    variance_ratio: float = 0.0
    contact_factor: bool = True

    def __post_init__(self):
        check.in_range("Surfaces.roughness", self.roughness, "m", 0.0, 1e-4, low_inclusive=False)
        check.positive("Surfaces.asperity_density", self.asperity_density, "1/m^2")
        check.positive("Surfaces.asperity_radius", self.asperity_radius, "m")
        check.non_negative("Surfaces.boundary_shear_strength", self.boundary_shear_strength, "Pa")
        check.in_range("Surfaces.boundary_pressure_coefficient", self.boundary_pressure_coefficient,
                       "-", 0.0, 1.0)
        check.choice("Surfaces.flow_factors", self.flow_factors, FLOW_FACTOR_MODELS)
        from .flow_factors import GAMMAS, check_surface_pattern

        gamma = check.finite("Surfaces.surface_pattern", self.surface_pattern, "-")
        try:
            check_surface_pattern(gamma)
        except ParameterError:
            raise ParameterError("Surfaces.surface_pattern", gamma, "-",
                                 f"[{GAMMAS[0]:g}, {GAMMAS[-1]:g}] (1/9 to 9, the range of Patir and Cheng's "
                                 f"fits)") from None
        check.in_range("Surfaces.variance_ratio", self.variance_ratio, "-", -1.0, 1.0)
        check.boolean("Surfaces.contact_factor", self.contact_factor)
        roughness_parameter = self.roughness_parameter
        if not 1e-3 <= roughness_parameter <= 0.5:
            raise ParameterError("Surfaces.asperity_density*asperity_radius*roughness",
                                 roughness_parameter, "-", "[0.001, 0.5]",
                                 "the roughness parameter zeta beta sigma of real surfaces is 0.03-0.07")

    @property
    def roughness_parameter(self) -> float:
        """zeta beta sigma [-]."""
        return self.asperity_density * self.asperity_radius * self.roughness

    @property
    def slope_parameter(self) -> float:
        """sigma / beta [-]."""
        return self.roughness / self.asperity_radius


def gt_integral(n, lam):
    """Greenwood-Tripp statistical function F_n(lambda), vectorised in ``lam``.

    Parameters
    ----------
    n : float
        Order, n > -1 (n = 2 and 5/2 are the ones used here).
    lam : array_like
        Film ratio lambda = h / sigma [-]; any real value.

    Returns
    -------
    ndarray
        F_n(lambda) [-], positive and decreasing in lambda.
    """
    n = float(n)
    if not np.isfinite(n) or n <= -1.0:
        raise ParameterError("n", n, "-", "> -1")
    lam = np.asarray(lam, dtype=float)
    if np.isnan(lam).any():
        raise ParameterError("lam", "array containing NaN", "-", "finite film ratios")
    tail = 0.5 * special.erfc(lam / np.sqrt(2.0))  # upper normal tail Q(lambda)
    phi = np.exp(-0.5 * lam**2) / _SQRT_2PI  # normal density
    if n == 0.0:
        return tail
    if n == 1.0:
        return phi - lam * tail
    if n == 2.0:
        return (1.0 + lam**2) * tail - lam * phi
    # Parabolic-cylinder form; scipy's pbdv takes scalars of the order.  For lambda << 0, D_{-n-1}(lambda)
    # grows like exp(lambda^2/4) and overflows (lambda < ~ -50); there F_n is the n-th moment of (Z - lambda),
    # Z standard normal, whose binomial series sum_j C(n, 2j) (2j-1)!! |lambda|^(n-2j) converges fast.
    out = np.empty_like(lam)
    deep = lam < -_SERIES_BELOW
    if np.any(~deep):
        d_value, _ = special.pbdv(-n - 1.0, lam[~deep])
        out[~deep] = special.gamma(n + 1.0) / _SQRT_2PI * np.exp(-0.25 * lam[~deep] ** 2) * d_value
    if np.any(deep):
        a = -lam[deep]
        total = np.zeros_like(a)
        double_factorial = 1.0
        for j in range(0, 13):
            if j > 0:
                double_factorial *= 2 * j - 1
            total += special.binom(n, 2 * j) * double_factorial * a ** (n - 2 * j)
        out[deep] = total
    return out


class _LogHermiteTable:
    """F_n(lambda) by cubic Hermite interpolation of ln F_n with exact slopes, for the solvers' hot path.

    Nodes every 0.01 on [-12, 14]; the slopes d(ln F_n)/d lambda = -n F_{n-1} / F_n come from the closed
    forms, so the interpolation error is ~ h^4/384 |d4(ln F)/d lambda4|, below 5e-9 relative (checked in the tests
    against :func:`gt_integral`).  Outside the table :func:`gt_integral` itself is used.
    """

    LOW, HIGH, STEP = -12.0, 14.0, 0.01

    def __init__(self, n: float):
        self.n = n
        self.nodes = np.linspace(self.LOW, self.HIGH, int(round((self.HIGH - self.LOW) / self.STEP)) + 1)
        value = gt_integral(n, self.nodes)
        self.log_value = np.log(value)
        self.log_slope = -n * gt_integral(n - 1.0, self.nodes) / value * self.STEP
        # the cubic Hermite of each interval as c0 + c1 t + c2 t^2 + c3 t^3 (t in [0, 1))
        f0, f1 = self.log_value[:-1], self.log_value[1:]
        d0, d1 = self.log_slope[:-1], self.log_slope[1:]
        self._c0, self._c1 = f0.copy(), d0.copy()
        self._c2 = 3.0 * (f1 - f0) - 2.0 * d0 - d1
        self._c3 = 2.0 * (f0 - f1) + d0 + d1

    def __call__(self, lam):
        lam = np.asarray(lam, dtype=float)
        inside = (lam >= self.LOW) & (lam < self.HIGH)
        if not inside.all():
            out = np.empty_like(lam)
            out[~inside] = gt_integral(self.n, lam[~inside])
            out[inside] = self(lam[inside])
            return out
        return self._inside(lam)[0]

    def with_derivative(self, lam):
        """(F_n, dF_n/dlambda) at ``lam`` from one look-up (the derivative of the interpolant of log F_n).

        The derivative is the cubic Hermite's slope, accurate to about 1e-6 relative (for Newton
        Jacobians); outside the table both come from the exact :func:`gt_integral` (F' = -n F_{n-1}).
        """
        lam = np.asarray(lam, dtype=float)
        inside = (lam >= self.LOW) & (lam < self.HIGH)
        if not inside.all():
            value, slope = np.empty_like(lam), np.empty_like(lam)
            outside = ~inside
            value[outside] = gt_integral(self.n, lam[outside])
            slope[outside] = -self.n * gt_integral(self.n - 1.0, lam[outside])
            value[inside], slope[inside] = self.with_derivative(lam[inside])
            return value, slope
        value, log_slope = self._inside(lam)
        return value, value * log_slope

    def _inside(self, lam):
        position = (lam - self.LOW) * (1.0 / self.STEP)
        index = np.minimum(position.astype(np.intp), self.nodes.size - 2)
        t = position - index
        c1, c2, c3 = self._c1[index], self._c2[index], self._c3[index]
        log_f = self._c0[index] + t * (c1 + t * (c2 + t * c3))
        dlog_f = (c1 + t * (2.0 * c2 + t * (3.0 * c3))) * (1.0 / self.STEP)
        return np.exp(log_f), dlog_f


_TABLES: dict = {}


def gt_integral_fast(n, lam):
    """F_n(lambda) from a cached log-Hermite table (5e-9 relative; see :class:`_LogHermiteTable`).

    n must be >= 1 (the slope needs F_{n-1}); used by the asperity pressure and area in the EHL solvers,
    where :func:`gt_integral` (parabolic-cylinder functions) costs microseconds per node.
    """
    n = float(n)
    if n < 1.0:
        return gt_integral(n, lam)
    table = _TABLES.get(n)
    if table is None:
        table = _TABLES[n] = _LogHermiteTable(n)
    lam = np.asarray(lam, dtype=float)
    if np.isnan(lam).any():
        raise ParameterError("lam", "array containing NaN", "-", "finite film ratios")
    return table(lam)


def _table(n):
    table = _TABLES.get(n)
    if table is None:
        table = _TABLES[n] = _LogHermiteTable(n)
    return table


def _film_ratio(h, surfaces: Surfaces):
    return np.asarray(h, dtype=float) / surfaces.roughness


def asperity_area_fraction(h, surfaces: Surfaces):
    """Real-contact-area fraction A_a/A = pi^2 (zeta beta sigma)^2 F_2(h/sigma) [-]."""
    return np.pi**2 * surfaces.roughness_parameter**2 * gt_integral_fast(2.0, _film_ratio(h, surfaces))


def asperity_pressure_coefficient(surfaces: Surfaces, reduced_modulus: float) -> float:
    """K in p_a = K F_5/2(lambda): (8 sqrt 2 / 15) pi (zeta beta sigma)^2 sqrt(sigma/beta) E' [Pa]."""
    return (8.0 * np.sqrt(2.0) / 15.0 * np.pi * surfaces.roughness_parameter**2
            * np.sqrt(surfaces.slope_parameter) * reduced_modulus)


def asperity_pressure(h, surfaces: Surfaces, reduced_modulus: float):
    """Asperity contact pressure p_a(h) [Pa] on the nominal area; E' = ``reduced_modulus`` [Pa]."""
    coefficient = asperity_pressure_coefficient(surfaces, reduced_modulus)
    return coefficient * gt_integral_fast(2.5, _film_ratio(h, surfaces))


def asperity_pressure_with_derivative(h, surfaces: Surfaces, reduced_modulus: float):
    """(p_a(h) [Pa], d p_a / d h [Pa/m]) from one table look-up (derivative to ~1e-6 relative)."""
    coefficient = asperity_pressure_coefficient(surfaces, reduced_modulus)
    lam = _film_ratio(h, surfaces)
    if np.isnan(lam).any():
        raise ParameterError("h", "array containing NaN", "m", "finite films")
    value, slope = _table(2.5).with_derivative(lam)
    return coefficient * value, coefficient * slope / surfaces.roughness


def asperity_pressure_derivative(h, surfaces: Surfaces, reduced_modulus: float):
    """d p_a / d h [Pa/m], using dF_n/dlambda = -n F_{n-1}."""
    coefficient = asperity_pressure_coefficient(surfaces, reduced_modulus)
    return -2.5 * coefficient * gt_integral_fast(1.5, _film_ratio(h, surfaces)) / surfaces.roughness
