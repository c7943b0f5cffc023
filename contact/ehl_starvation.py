"""Starved inlet of the EHL line contact: the inlet-meniscus model and the published starvation trend.

Model (keyword ``inlet_meniscus`` of :func:`contact.ehl.solve_steady` and
:class:`contact.ehl.TransientLineContact`): the oil supply ends at an inlet
meniscus at distance x_m upstream of the contact centre.  Upstream of it the
gap holds air, the film pressure is zero, and the Reynolds equation is solved
only downstream of it with p(-x_m) = 0 (for u > 0; mirrored for u < 0).  The
gap at the meniscus is taken as full of oil (the oil layer carried in by the
surfaces fills the gap where it meets it), so the film that passes the
contact is set by how much pressure can build between the meniscus and the
Hertz zone.  This is the classical meniscus description of starvation
(Wedeven, Evans & Cameron 1971 for point contacts; Wolveridge, Baglin &
Archard 1971 for cylinders in line contact).  Fully flooded stays the default.

Limits: the meniscus position is an input, not computed from an oil-layer
thickness (no mass balance of the supply, no Elrod/JFO fractional film); in
the transient solver the meniscus keeps its distance to the centre on the
inlet side given by the sign of the entrainment speed of each step, and the
film history upstream of it is not transported.

Published trend used for validation: Hamrock & Dowson (1977) fitted their
starved point-contact solutions as

    h_c,starved / h_c,flooded = ((m - 1) / (m* - 1))^0.29   for m < m*,
    m* = 1 + 3.06 ((R/b)^2 H)^0.58,   H = h_c,flooded / R,

with m = x_m / b the meniscus distance in semi-widths b of the contact along
the rolling direction.  The line-contact meniscus model follows this curve
(tests/validation/test_ehl_starvation.py): within 7 % for
0.25 <= (m - 1)/(m* - 1) <= 1 and within 20 % at 0.1, over M = 10-150.

References
----------
Wedeven, L.D., Evans, D., Cameron, A. (1971) Optical analysis of ball bearing starvation.
    ASME J. Lubr. Technol. 93, 349-363.
Wolveridge, P.E., Baglin, K.P., Archard, J.F. (1971) The starved lubrication of cylinders in line
    contact. Proc. IMechE 185, 1159-1169.
Hamrock, B.J., Dowson, D. (1977) Isothermal elastohydrodynamic lubrication of point contacts,
    Part IV: Starvation results. ASME J. Lubr. Technol. 99, 15-23.
"""

from __future__ import annotations

import math

from .elasticity import hertz_half_width

__all__ = ["critical_meniscus_distance", "hamrock_dowson_starved_ratio"]


def critical_meniscus_distance(flooded_central_film, load_per_length, radius, reduced_modulus) -> float:
    """Hamrock-Dowson starvation boundary m* b [m]: meniscus distance below which the film is starved.

    Parameters
    ----------
    flooded_central_film : float
        Fully flooded central film h_c [m].
    load_per_length, radius, reduced_modulus : float
        w [N/m], R [m], E' [Pa] (for the Hertz semi-width b).
    """
    b = hertz_half_width(load_per_length, radius, reduced_modulus)
    return b * (1.0 + 3.06 * (flooded_central_film * radius / b**2) ** 0.58)


def hamrock_dowson_starved_ratio(meniscus_distance, critical_distance, half_width) -> float:
    """h_c,starved / h_c,flooded = ((m - 1)/(m* - 1))^0.29 (1 beyond m*, 0 inside the Hertz zone) [-].

    Parameters
    ----------
    meniscus_distance : float
        x_m [m].
    critical_distance : float
        m* b [m] (:func:`critical_meniscus_distance`).
    half_width : float
        b [m].
    """
    m = meniscus_distance / half_width
    m_star = critical_distance / half_width
    if m >= m_star:
        return 1.0
    if m <= 1.0:
        return 0.0
    return math.pow((m - 1.0) / (m_star - 1.0), 0.29)
