"""Shear stresses and friction in the mixed-lubricated conjunction (physics.md section 5).

Per element of nominal area dA the friction is

    boundary  dF_b = tau0 dA_a + m dW_a
    viscous   dF_v = tau_v (dA - dA_a)

so the local shear stresses on the nominal area are

    tau_boundary = tau0 (A_a/A) + m p_a
    tau_viscous  = tau_v (1 - A_a/A)

with tau_v the lubricant shear by ``Lubricant.shear_law`` (physics.md section 9, "Shear laws"; tau_N = eta u_s / h
the Newtonian stress, tau_L = tau_E + gamma p the limiting shear strength):

* ``"limiting"`` (default): tau_v = sign(u_s) min(|tau_N|, tau_L). Newtonian at low shear, capped at a limiting
  shear strength proportional to pressure, as measured by Bair & Winer (1979) and Hoeglund & Jacobson (1986).
  Continuous and monotone in the shear rate.
* ``"paper"``: the paper's eq. 17 exactly (Teodorescu et al. 2007): tau_v = tau_N while |tau_N| <= tau_E and
  sign(u_s) tau_L beyond. At the switch the stress jumps from tau_E to tau_E + gamma p (80 MPa at 1 GPa with
  gamma = 0.08): the law is discontinuous, and above the switch it exceeds the Newtonian stress that triggered it
  (it is not a cap). In a loaded conjunction it makes the viscous coefficient of friction about gamma.
* ``"eyring"``: tau_v = tau_E asinh(tau_N / tau_E) (Johnson & Tevaarwerk 1977), smooth and odd; with a constant
  tau_E it has no pressure dependence of its own beyond that of eta.
* ``"newtonian"``: tau_v = tau_N.

All stresses carry the sign of the sliding speed u_s (the traction that the
lubricant exerts on the slower surface points in +x when u_s > 0).

At temperature. The film's viscosity and limiting shear follow the film temperature
(:func:`contact.rheology.viscosity_at_temperature`): the temperature of its walls plus its
own shear heating. In Couette flow the dissipation |tau u_s| / h per unit volume is
uniform across the film; with both walls at the same temperature the profile is a parabola,
its mean |tau u_s| h / (12 K_f) and its mid-plane maximum |tau u_s| h / (8 K_f) above the
walls (conduction across the film only, no convection: the film is much thinner than the
contact is long). :func:`shear_at_film_temperature` solves tau = law(eta(p, T_wall + mean
rise(tau))) node by node (the rise grows and the law falls with |tau|: one root, bracketed).

References
----------
Teodorescu, M. et al. (2007) Proc. IMechE K 221, eqs (14)-(17).
Bair, S., Winer, W.O. (1979) Shear strength measurements of lubricants at high pressure. J. Lubr. Technol. 101,
    251-257.
Hoeglund, E., Jacobson, B. (1986) Experimental investigation of the shear strength of lubricants subjected to high
    pressure and temperature. J. Tribol. 108, 571-578.
Greenwood, J.A., Tripp, J.H. (1970) Proc. IMechE 185.
Johnson, K.L., Tevaarwerk, J.L. (1977) Shear behaviour of EHD oil films. Proc. R. Soc. A 356.
"""

from __future__ import annotations

import numpy as np

from .jit import jit
from .rheology import (
    ROELANDS_LN_ETA_INFINITY,
    ROELANDS_PRESSURE_COEFFICIENT,
    ROELANDS_TEMPERATURE,
    SHEAR_LAWS,
    Lubricant,
    roelands_temperature_index,
    viscosity,
)

__all__ = ["film_shear_heating_rise", "lubricant_shear_stress", "shear_at_film_temperature", "shear_stresses"]


def lubricant_shear_stress(p, h, eta, sliding_speed: float, lubricant: Lubricant, temperature_rise=None):
    """Shear stress in the lubricant film tau_v [Pa] by ``lubricant.shear_law`` (module notes: the four laws).

    Parameters
    ----------
    p : array_like
        Film pressure [Pa].
    h : array_like
        Film thickness [m], > 0.
    eta : array_like
        Local viscosity [Pa s].
    sliding_speed : float
        u_s, surface speed difference [m/s] (signed).
    lubricant : Lubricant
        Carries eyring_stress tau_E [Pa], limiting_shear_slope gamma [-] and shear_law.
    temperature_rise : array_like, optional
        Film temperature above the inlet [K]: scales tau_E and the limit by
        :meth:`~contact.rheology.Lubricant.shear_limit_factor` (``eta`` must already be at that temperature).
    """
    p = np.asarray(p, dtype=float)
    h = np.asarray(h, dtype=float)
    eta = np.asarray(eta, dtype=float)
    newtonian = eta * sliding_speed / h
    if lubricant.shear_law == "newtonian":
        return newtonian
    factor = 1.0 if temperature_rise is None else lubricant.shear_limit_factor(temperature_rise)
    tau_e = lubricant.eyring_stress * factor
    if lubricant.shear_law == "eyring":
        return tau_e * np.arcsinh(newtonian / tau_e)
    limit = tau_e + lubricant.limiting_shear_slope * factor * np.maximum(p, 0.0)
    if lubricant.shear_law == "paper":  # eq. 17: the switch is at tau_E, the stress beyond it tau_E + gamma p
        return np.where(np.abs(newtonian) <= tau_e, newtonian, np.sign(newtonian) * limit)
    return np.where(np.abs(newtonian) <= limit, newtonian, np.sign(newtonian) * limit)


def shear_stresses(p, h, eta, p_asperity, area_fraction, sliding_speed: float,
                   lubricant: Lubricant, boundary_shear_strength: float,
                   boundary_pressure_coefficient: float):
    """Viscous and boundary shear stresses on the nominal area [Pa].

    Returns
    -------
    tau_viscous, tau_boundary : ndarray
        tau_v (1 - A_a/A) and sign(u_s) (tau0 A_a/A + m p_a).
    """
    area_fraction = np.asarray(area_fraction, dtype=float)
    tau_v = lubricant_shear_stress(p, h, eta, sliding_speed, lubricant)
    tau_viscous = tau_v * (1.0 - area_fraction)
    tau_boundary = np.sign(sliding_speed) * (
        boundary_shear_strength * area_fraction
        + boundary_pressure_coefficient * np.asarray(p_asperity, dtype=float))
    return tau_viscous, tau_boundary


def film_shear_heating_rise(tau, sliding_speed: float, h, conductivity: float, *, where: str = "mean"):
    """Temperature rise of a sheared film above its walls [K] (Couette flow, walls at one temperature).

    ``where="mean"``: the mean over the thickness, |tau u_s| h / (12 K_f); ``"mid"``: the mid-plane maximum,
    |tau u_s| h / (8 K_f). ``tau`` [Pa], ``sliding_speed`` [m/s], ``h`` film [m] (negative values taken as 0),
    ``conductivity`` K_f [W/m/K].
    """
    divisor = {"mean": 12.0, "mid": 8.0}.get(where)
    if divisor is None:
        from . import validation as check

        check.choice("where", where, ("mean", "mid"))
    h = np.maximum(np.asarray(h, dtype=float), 0.0)
    return np.abs(np.asarray(tau, dtype=float) * sliding_speed) * h / (divisor * conductivity)


def shear_at_film_temperature(p, h, wall_temperature_rise, sliding_speed: float, lubricant: Lubricant, *,
                              tolerance: float = 1e-8, max_iterations: int = 100):
    """Lubricant shear stress tau_v [Pa] with the film at its own temperature, and that temperature rise [K].

    Solves g(tau) = tau - tau_law(p, h, eta(p, dT), u_s) = 0 with dT = ``wall_temperature_rise`` +
    |tau u_s| h / (12 K_f) (mean film temperature; module notes) node by node by the Illinois (modified regula
    falsi) method on the bracket [0, tau_law at dT = wall rise] of |tau|, to ``tolerance`` relative to the bracket
    (|g| or the bracket width); ContactSolverError if a node has not converged in ``max_iterations``.
    The iteration is compiled (:func:`_film_shear_kernel`): the viscosity of
    :func:`contact.rheology.viscosity_at_temperature` and the magnitude of :func:`lubricant_shear_stress`, node
    by node. Returns (tau_v signed with u_s, film temperature rise dT) as arrays.
    """
    p = np.asarray(p, dtype=float)
    h = np.maximum(np.asarray(h, dtype=float), 0.0)
    wall = np.ascontiguousarray(np.broadcast_to(np.asarray(wall_temperature_rise, dtype=float), p.shape))
    speed = abs(float(sliding_speed))
    heating = speed * h / (12.0 * lubricant.thermal_conductivity)
    t0 = lubricant.inlet_temperature
    if np.any(wall <= ROELANDS_TEMPERATURE - t0):  # every rise of the iteration is at least the wall's
        from .errors import ParameterError

        raise ParameterError("temperature_rise", float(np.min(wall)), "K", f"> {ROELANDS_TEMPERATURE - t0:g}")
    if lubricant.viscosity == "roelands":
        ln_ratio = float(np.log(lubricant.eta0) - ROELANDS_LN_ETA_INFINITY)
        z = lubricant.alpha / (ROELANDS_PRESSURE_COEFFICIENT * ln_ratio)
        pressure_part = (1.0 + ROELANDS_PRESSURE_COEFFICIENT * p) ** z
        viscosity_terms = (1, pressure_part, lubricant.eta0, ln_ratio, float(roelands_temperature_index(lubricant)))
    else:
        viscosity_terms = (0, np.asarray(viscosity(p, lubricant), dtype=float),
                           lubricant.temperature_viscosity_coefficient, 0.0, 0.0)
    mode, node_term, c1, c2, c3 = viscosity_terms
    magnitude = np.empty(p.shape)
    failed = _film_shear_kernel(  # scalars as floats: one compiled signature whatever number types the fields hold
        p.ravel(), h.ravel(), wall.ravel(), heating.ravel(), np.ascontiguousarray(node_term, dtype=float).ravel(), mode,
        float(c1), float(c2), float(c3), float(t0), ROELANDS_TEMPERATURE, speed, SHEAR_LAWS.index(lubricant.shear_law),
        float(lubricant.eyring_stress), float(lubricant.limiting_shear_slope),
        float(lubricant.limiting_shear_temperature_coefficient), float(tolerance), int(max_iterations),
        magnitude.reshape(-1))
    if failed:
        from .errors import ContactSolverError

        raise ContactSolverError(f"shear at film temperature: not converged in {max_iterations} iterations "
                                 f"({failed} nodes)", inputs=dict(sliding_speed=sliding_speed))
    rise = wall + magnitude * heating  # the film temperature of the root (as the law forms it)
    return np.sign(sliding_speed) * magnitude, rise


@jit
def _film_shear_magnitude(magnitude, p, film, wall, heat, node_term, mode, c1, c2, c3, t0, pole, speed, law,
                          tau_e, slope, beta_tau):
    """|tau_law| [Pa] of one node at the film temperature dT = wall + magnitude * heat.

    Viscosity (:func:`contact.rheology.viscosity_at_temperature`): ``mode`` 1 Roelands' pressure-temperature form,
    eta0 exp(ln_ratio (P ((T0 + dT - T_R) / (T0 - T_R))^-S0 - 1)) with ``node_term`` P = (1 + p / p_r)^Z,
    c1 = eta0, c2 = ln_ratio, c3 = S0, ``pole`` T_R; ``mode`` 0 the exponential form ``node_term`` exp(-c1 dT)
    with ``node_term`` eta(p). Shear (:func:`lubricant_shear_stress`, index ``law`` in SHEAR_LAWS: limiting, paper,
    eyring, newtonian) on the Newtonian stress eta ``speed`` / h, tau_E and gamma scaled by exp(-beta_tau dT).
    """
    rise = wall + magnitude * heat
    if mode == 1:
        eta = c1 * np.exp(c2 * (node_term * ((t0 + rise - pole) / (t0 - pole)) ** (-c3) - 1.0))
    else:
        eta = node_term * np.exp(-c1 * rise)
    newtonian = eta * speed / film
    if law == 3:
        return abs(newtonian)
    factor = np.exp(-beta_tau * rise) if beta_tau != 0.0 else 1.0
    stress = tau_e * factor
    if law == 2:
        return abs(stress * np.arcsinh(newtonian / stress))
    limit = stress + slope * factor * max(p, 0.0)
    if law == 1:
        return abs(newtonian) if abs(newtonian) <= stress else abs(limit)
    return abs(newtonian) if abs(newtonian) <= limit else abs(limit)


@jit
def _film_shear_kernel(p, film, wall, heat, node_term, mode, c1, c2, c3, t0, pole, speed, law, tau_e, slope,
                       beta_tau, tolerance, max_iterations, magnitude):
    """The Illinois iteration of :func:`shear_at_film_temperature`, node by node, into ``magnitude`` [Pa].

    g(m) = m - law(m) rises with m (the law falls with m, the film heating up), g(0) = -law(0) <= 0, so the root
    of each node lies in [law(top), top], top = law(0). Each node's arithmetic is that of the whole-array form of the
    iteration. Returns the number of nodes not converged in ``max_iterations``.
    """
    tiny = np.finfo(np.float64).tiny
    failed = 0
    for i in range(p.size):
        args = (p[i], film[i], wall[i], heat[i], node_term[i], mode, c1, c2, c3, t0, pole, speed, law, tau_e,
                slope, beta_tau)
        top = _film_shear_magnitude(0.0, *args)
        g_top = top - _film_shear_magnitude(top, *args)
        scale = tolerance * max(top, tiny)
        magnitude[i] = top
        if not abs(g_top) > scale:  # the root is the top (e.g. the limit)
            continue
        high, g_high = top, g_top
        low = high - g_high
        g_low = low - _film_shear_magnitude(low, *args)
        side = 0
        settled = False
        for _ in range(max_iterations):
            width = high - low
            denominator = g_high - g_low
            trial = low - g_low * width / denominator if denominator > 0.0 else 0.5 * (low + high)
            trial = min(max(trial, low), high)
            g_trial = trial - _film_shear_magnitude(trial, *args)
            if abs(g_trial) <= scale or width <= scale:
                magnitude[i] = trial
                settled = True
                break
            right = g_trial >= 0.0  # the root lies in [low, trial]
            if right:  # Illinois: halve the function value kept at the end that stays twice in a row
                if side == 1:
                    g_low = 0.5 * g_low
                high, g_high, side = trial, g_trial, 1
            else:
                if side == -1:
                    g_high = 0.5 * g_high
                low, g_low, side = trial, g_trial, -1
        if not settled:
            failed += 1
    return failed
