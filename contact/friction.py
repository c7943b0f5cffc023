"""Shear stresses and friction in the mixed-lubricated conjunction (SPEC section 5).

Per element of nominal area dA the friction is

    boundary  dF_b = tau0 dA_a + m dW_a
    viscous   dF_v = tau_v (dA - dA_a)

so the local shear stresses on the nominal area are

    tau_boundary = tau0 (A_a/A) + m p_a
    tau_viscous  = tau_v (1 - A_a/A)

with tau_v the lubricant shear: Newtonian eta u_s / h up to the limiting shear
tau_E + gamma p and that limit above it (``shear_law="limiting"``), the Eyring
law tau_E asinh(eta u_s / (h tau_E)) (``"eyring"``), or purely Newtonian.
All stresses carry the sign of the sliding speed u_s (the traction that the
lubricant exerts on the slower surface points in +x when u_s > 0).

References
----------
Teodorescu, M. et al. (2007) Proc. IMechE K 221, eqs (14)-(17).
Greenwood, J.A., Tripp, J.H. (1970) Proc. IMechE 185.
Johnson, K.L., Tevaarwerk, J.L. (1977) Shear behaviour of EHD oil films. Proc. R. Soc. A 356.
"""

from __future__ import annotations

import numpy as np

from .rheology import Lubricant


def lubricant_shear_stress(p, h, eta, sliding_speed: float, lubricant: Lubricant):
    """Shear stress in the lubricant film tau_v [Pa] by ``lubricant.shear_law``.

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
    """
    p = np.asarray(p, dtype=float)
    h = np.asarray(h, dtype=float)
    eta = np.asarray(eta, dtype=float)
    newtonian = eta * sliding_speed / h
    if lubricant.shear_law == "newtonian":
        return newtonian
    tau_e = lubricant.eyring_stress
    if lubricant.shear_law == "eyring":
        return tau_e * np.arcsinh(newtonian / tau_e)
    limit = tau_e + lubricant.limiting_shear_slope * np.maximum(p, 0.0)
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
