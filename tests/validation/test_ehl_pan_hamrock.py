"""Steady EHL minimum film and pressure-spike location against Pan & Hamrock (1989).

Source: Pan, P., Hamrock, B.J. (1989) Simple formulas for performance parameters
used in elastohydrodynamically lubricated line contacts, ASME J. Tribol. 111,
246-251 (Roelands viscosity, Dowson-Higginson density, as here):

    h_min / R = 1.714 W'^-0.128 U^0.694 G^0.568
    x_spike / R = 1.111 W'^0.606 U^-0.021 G^0.077

with W' = w/(E'R), U = eta0 u/(E'R), G = alpha E'.  Tolerances (looser, the fits
themselves are quoted within a few per cent of their numerical data and the
spike location is a sharp local feature): h_min within 10 %, spike location
within 0.1 b (b = Hertz semi-width).  The cases are inside the fitted range
(moderate to heavy loads, a distinct spike).
"""

import numpy as np
import pytest

from contact.ehl import solve_steady
from contact.elasticity import hertz_half_width
from contact.rheology import Lubricant

E_RED = 2.3e11  # [Pa]
RADIUS = 0.01  # [m]

CASES = [  # (load per length [N/m], u [m/s], alpha [1/Pa], eta0 [Pa s])
    (1.0e5, 1.0, 1.5e-8, 0.01),
    (3.0e5, 2.0, 2.0e-8, 0.04),
    (2.0e5, 1.0, 2.2e-8, 0.1),
    (1.0e5, 1.0, 2.0e-8, 0.05),
]


@pytest.mark.validation
@pytest.mark.parametrize("load, speed, alpha, eta0", CASES)
def test_pan_hamrock_minimum_film_and_spike(load, speed, alpha, eta0):
    lubricant = Lubricant(eta0, alpha)  # Roelands + Dowson-Higginson
    w_dim = load / (E_RED * RADIUS)
    u_dim = eta0 * speed / (E_RED * RADIUS)
    g_dim = alpha * E_RED
    h_min_formula = 1.714 * w_dim**-0.128 * u_dim**0.694 * g_dim**0.568 * RADIUS
    spike_formula = 1.111 * w_dim**0.606 * u_dim**-0.021 * g_dim**0.077 * RADIUS
    b = hertz_half_width(load, RADIUS, E_RED)
    solution = solve_steady(load, RADIUS, E_RED, speed, lubricant, nodes=1024)
    assert solution.h_min == pytest.approx(h_min_formula, rel=0.10)
    x, p = solution.x, solution.p
    interior = slice(1, -1)
    local_max = (p[interior] > p[:-2]) & (p[interior] >= p[2:]) & (x[interior] > 0.2 * b)
    spike = x[1:-1][local_max][-1]  # the local pressure maximum nearest the outlet
    assert abs(spike - spike_formula) < 0.1 * b
    assert np.all(p >= 0.0)
