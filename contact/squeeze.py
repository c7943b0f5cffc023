"""Oil in an open cam-tappet gap: rigid isoviscous squeeze and rolling film loads, bore shear.

A cylinder of radius R [m] at a rigid gap h0 [m] from a plane (film h(x) = h0 + x^2 / (2 R)), an
isoviscous oil of viscosity eta [Pa s], the gap closing at V = -dh0/dt [m/s] (V < 0: opening) and
entrained at the mean surface speed u [m/s].  All loads are per unit length of the line contact
[N/m], positive pushing the bodies apart.

Pure squeeze, full film (physics.md section 8; Hamrock 1994, ch. 15): the Reynolds equation
d/dx(h^3 dp/dx) = -12 eta V gives p(x) = 6 eta V R / h(x)^2 and

    w_squeeze = 3 sqrt(2) pi eta V R^1.5 h0^-1.5.

Cavitation.  An opening gap (V < 0) would carry the mirror-image tension; a liquid film cannot
hold its pressure below the cavitation pressure.  The model clips the squeeze pressure at
``-cavitation_tension`` (ambient minus cavitation pressure, default 1 bar: cavitation at zero
absolute pressure under an atmosphere): where 6 eta |V| R / h^2 exceeds it, i.e. for
h < h_c = sqrt(6 eta |V| R / p_c), the pressure is -p_c.  With X = x / sqrt(2 R h0) and
X_c = sqrt(h_c / h0 - 1) the clipped load is, in closed form,

    w = -p_c 2 X_c sqrt(2 R h0) - 12 eta |V| R sqrt(2 R) h0^-1.5 (pi/4 - atan(X_c)/2 - X_c / (2 (1 + X_c^2)))

which joins the full-film load continuously at X_c = 0.  (A clipped-pressure model, not a
mass-conserving one: it bounds the tension, it does not track the film rupture's history.)

Rolling (Martin 1916; physics.md section 8): with the Reynolds outlet condition (p = dp/dx = 0,
no negative pressure) a rigid isoviscous line contact carries w_rolling = 4.895 eta |u| R / h0.
The two are superposed (exact for the full film, where the rigid isoviscous Reynolds equation is
linear in u and V; an approximation where the squeeze part cavitates).

Bore shear (Petroff): a tappet of diameter d [m] sliding over a length L [m] in a bore of radial
clearance c_r [m] full of oil shears it at v / c_r: a viscous force eta pi d L / c_r times its
velocity.

References
----------
Martin, H.M. (1916) Lubrication of gear teeth, Engineering 102, 119-121.
Hamrock, B.J. (1994) Fundamentals of Fluid Film Lubrication, McGraw-Hill, ch. 15 (squeeze films).
Petroff, N.P. (1883) Friction in machines and the effect of the lubricant, Inzh. Zh. 1-4.
"""

from __future__ import annotations

import math

import numpy as np

from . import validation as check

__all__ = [
    "MARTIN_COEFFICIENT",
    "SQUEEZE_COEFFICIENT",
    "handover_film_coefficient",
    "martin_rolling_load",
    "petroff_bore_damping",
    "rigid_squeeze_load",
    "separated_film_load",
]

MARTIN_COEFFICIENT = 4.895
"""Martin's rigid isoviscous rolling load coefficient, w = 4.895 eta u R / h0 [-]."""
SQUEEZE_COEFFICIENT = 3.0 * math.sqrt(2.0) * math.pi
"""Rigid cylinder-plane squeeze coefficient, w = 3 sqrt(2) pi eta V R^1.5 h0^-1.5 [-]."""
DEFAULT_CAVITATION_TENSION = 1.0e5
"""Ambient minus cavitation pressure [Pa]: an atmosphere (cavitation at zero absolute pressure)."""


def rigid_squeeze_load(film, approach_speed, radius, viscosity, cavitation_tension=math.inf):
    """Squeeze load per unit length [N/m] of a rigid cylinder at a gap from a plane (module docstring).

    Parameters
    ----------
    film : float or array  h0 > 0 [m].
    approach_speed : float or array  V = -dh0/dt [m/s] (> 0 closing).
    radius : float or array  R > 0 [m].
    viscosity : float  eta [Pa s].
    cavitation_tension : float
        Largest tension of the film p_c [Pa] (inf: full film, the mirror-image tension).

    Returns
    -------
    float or ndarray
        Exact for the rigid isoviscous film (with the clipped pressure when opening).
    """
    if isinstance(film, float) and isinstance(approach_speed, float) and isinstance(radius, float):
        return _rigid_squeeze_scalar(film, approach_speed, radius, float(viscosity), float(cavitation_tension))
    h = np.asarray(film, dtype=float)
    v = np.asarray(approach_speed, dtype=float)
    r = np.asarray(radius, dtype=float)
    full = SQUEEZE_COEFFICIENT * viscosity * v * r**1.5 * h**-1.5
    if not math.isfinite(cavitation_tension):
        return full if full.ndim else float(full)
    p_c = float(cavitation_tension)
    opening = v < 0.0
    peak = 6.0 * viscosity * np.abs(v) * r  # |p| h^2
    x_c = np.sqrt(np.maximum(np.sqrt(peak / p_c) / h - 1.0, 0.0))
    clipped = (-p_c * 2.0 * x_c * np.sqrt(2.0 * r * h)
               - 2.0 * peak * np.sqrt(2.0 * r) * h**-1.5
               * (0.25 * math.pi - 0.5 * np.arctan(x_c) - 0.5 * x_c / (1.0 + x_c * x_c)))
    out = np.where(opening, clipped, full)
    return out if out.ndim else float(out)


def _rigid_squeeze_scalar(h, v, r, viscosity, cavitation_tension):
    """:func:`rigid_squeeze_load` for Python floats (the coupled law calls it once per chain step): the same
    operations in the same order with :mod:`math`, about 20x cheaper than numpy on scalars."""
    if not math.isfinite(cavitation_tension) or not v < 0.0:
        return float(SQUEEZE_COEFFICIENT * viscosity * v * r**1.5 * h**-1.5)
    p_c = cavitation_tension
    peak = 6.0 * viscosity * abs(v) * r  # |p| h^2
    x_c = math.sqrt(max(math.sqrt(peak / p_c) / h - 1.0, 0.0))
    return (-p_c * 2.0 * x_c * math.sqrt(2.0 * r * h)
            - 2.0 * peak * math.sqrt(2.0 * r) * h**-1.5
            * (0.25 * math.pi - 0.5 * math.atan(x_c) - 0.5 * x_c / (1.0 + x_c * x_c)))


def martin_rolling_load(film, entrainment_speed, radius, viscosity):
    """Martin's rolling load per unit length 4.895 eta |u| R / h0 [N/m] (module docstring)."""
    if isinstance(film, float) and isinstance(entrainment_speed, float) and isinstance(radius, float):
        return float(MARTIN_COEFFICIENT * viscosity * abs(entrainment_speed) * radius / film)
    out = MARTIN_COEFFICIENT * viscosity * np.abs(np.asarray(entrainment_speed, dtype=float)) * \
        np.asarray(radius, dtype=float) / np.asarray(film, dtype=float)
    return out if out.ndim else float(out)


def separated_film_load(film, approach_speed, entrainment_speed, radius, viscosity,
                        cavitation_tension=DEFAULT_CAVITATION_TENSION):
    """Load per unit length [N/m] of the oil in an open gap: clipped squeeze plus Martin rolling."""
    return (rigid_squeeze_load(film, approach_speed, radius, viscosity, cavitation_tension)
            + martin_rolling_load(film, entrainment_speed, radius, viscosity))


def handover_film_coefficient(viscosity, width, damping):
    """h_s / R [-]: the film at which the squeeze damping of a width B equals a contact damping c.

    3 sqrt(2) pi eta B R^1.5 h_s^-1.5 = c gives h_s = R (3 sqrt(2) pi eta B / c)^(2/3) (proportional to R).

    Parameters
    ----------
    viscosity : float  eta [Pa s].
    width : float  B [m].
    damping : float  c > 0 [N s/m].
    """
    check.positive("viscosity", viscosity, "Pa s")
    check.positive("width", width, "m")
    check.positive("damping", damping, "N s/m")
    return (SQUEEZE_COEFFICIENT * viscosity * width / damping) ** (2.0 / 3.0)


def petroff_bore_damping(viscosity, diameter, length, radial_clearance):
    """Viscous coefficient eta pi d L / c_r [N s/m] of a tappet sliding in an oil-filled bore (Petroff)."""
    check.positive("viscosity", viscosity, "Pa s")
    check.positive("diameter", diameter, "m")
    check.positive("length", length, "m")
    check.positive("radial_clearance", radial_clearance, "m")
    return viscosity * math.pi * diameter * length / radial_clearance
