"""Steady EHL central film against Moes' line-contact formula.

Source: Moes, H. (1992) Optimum similarity analysis with applications to
elastohydrodynamic lubrication, Wear 159, 57-66; the formula as given by
Venner & Lubrecht (2000) Multilevel Methods in Lubrication, ch. 8:

    H_c = [(H_RI^(7/3) + H_EI^(7/3))^(3s/7) + (H_RP^(-7/2) + H_EP^(-7/2))^(-2s/7)]^(1/s)
    H_RI = 3 M^-1, H_EI = 2.621 M^-1/5, H_RP = 1.287 L^2/3, H_EP = 1.311 M^-1/8 L^3/4,
    s = (7 + 8 exp(-2 H_EI/H_RI)) / 5,

M = W (2U)^-1/2, L = G (2U)^1/4, H = (h/R)(2U)^-1/2, W = w/(E'R), U = eta0 u/(E'R),
G = alpha E' (Barus viscosity, incompressible lubricant, as in Moes' fit).

Tolerances: 5 % over 5 <= M <= 100, 0 <= L <= 10; 6 % over the rest of the
requested range (M = 200 or L = 15).  Measured (1024 nodes for M <= 50, 2048
above): worst -4.3 % (M = 100, L = 0) inside the 5 % range, +5.2 % (M = 5,
L = 15) and -5.2 % (M = 200, L = 0) outside it.  Justification: the films are
grid-converged to about 1 % (second-order mesh convergence, test_ehl_convergence.py;
grid extrapolation moves M = 200, L = 0 to -4.5 %), the rigid isoviscous limit
agrees with Martin to 0.3 % (test_ehl_rigid.py), so the remaining differences
at the corners of the range are the accuracy of the fit itself (Moes quotes a
few per cent).
"""

import numpy as np
import pytest

from contact.ehl import moes_dimensionless_film, solve_steady
from contact.rheology import Lubricant

E_RED = 2.3e11  # [Pa]
RADIUS = 0.01  # [m]
ETA0 = 0.01  # [Pa s]
SPEED = 1.0  # [m/s]
TWO_U = 2.0 * ETA0 * SPEED / (E_RED * RADIUS)


def _relative_error(m_value, l_value):
    load = m_value * np.sqrt(TWO_U) * E_RED * RADIUS
    alpha = l_value / (E_RED * TWO_U**0.25)
    lubricant = Lubricant(ETA0, alpha, viscosity="barus" if l_value > 0 else "isoviscous",
                          compressible=False)
    nodes = 2048 if m_value > 50 else 1024
    solution = solve_steady(load, RADIUS, E_RED, SPEED, lubricant, nodes=nodes)
    assert solution.load_per_length == pytest.approx(load, rel=1e-7)
    film = solution.h_central / (RADIUS * np.sqrt(TWO_U))
    return film / moes_dimensionless_film(m_value, l_value) - 1.0


@pytest.mark.validation
@pytest.mark.slow
def test_moes_central_film_over_m_and_l():
    core, rest = [], []
    for m_value in (5.0, 20.0, 50.0, 100.0, 200.0):
        for l_value in (0.0, 5.0, 10.0, 15.0):
            error = _relative_error(m_value, l_value)
            (core if m_value <= 100 and l_value <= 10 else rest).append((m_value, l_value, error))
    worst_core = max(core, key=lambda item: abs(item[2]))
    worst_rest = max(rest, key=lambda item: abs(item[2]))
    assert abs(worst_core[2]) < 0.05, worst_core
    assert abs(worst_rest[2]) < 0.06, worst_rest


@pytest.mark.validation
def test_moes_formula_limits():
    """The implemented formula reduces to its asymptotes (guards the coefficients)."""
    assert moes_dimensionless_film(1e-3, 0.0) == pytest.approx(3.0 / 1e-3, rel=1e-3)  # rigid isoviscous
    assert moes_dimensionless_film(1e4, 0.0) == pytest.approx(2.621 * 1e4**-0.2, rel=1e-2)  # Herrebrugh
    m_value, l_value = 1e4, 20.0
    assert moes_dimensionless_film(m_value, l_value) == pytest.approx(
        1.311 * m_value**-0.125 * l_value**0.75, rel=0.02)  # elastic piezoviscous
