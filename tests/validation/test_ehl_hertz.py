"""Heavily loaded EHL contact tends to the dry Hertz line contact.

Source: Hertz line contact (Johnson 1985, Contact Mechanics, eq. 4.45):
b = sqrt(8 w R / (pi E')), p_H = 2 w / (pi b), p(x) = p_H sqrt(1 - x^2/b^2).
As the load parameter M grows (fixed L) the EHL pressure approaches the
semi-ellipse: its centre pressure tends to p_H and its width to b.

Tolerances at M = 1000, L = 10 (Barus, incompressible): p(0) within 0.5 % of p_H;
the width measured by the second moment, 2 sqrt(int p x^2 / int p), within 0.5 %
of b (the semi-ellipse gives exactly b); the rms distance to the semi-ellipse over
|x| < 1.5 b below 1 % of p_H, and smaller than at M = 100 (the trend).
"""

import numpy as np
import pytest

from contact.ehl import solve_steady
from contact.elasticity import hertz_half_width, hertz_max_pressure, hertz_pressure
from contact.rheology import Lubricant

E_RED = 2.3e11  # [Pa]
RADIUS = 0.02  # [m]
ETA0 = 0.01  # [Pa s]
SPEED = 0.2  # [m/s]
TWO_U = 2.0 * ETA0 * SPEED / (E_RED * RADIUS)
LUBRICANT = Lubricant(ETA0, 10.0 / (E_RED * TWO_U**0.25), viscosity="barus", compressible=False)  # L = 10


def _solve(m_value):
    load = m_value * np.sqrt(TWO_U) * E_RED * RADIUS
    b = hertz_half_width(load, RADIUS, E_RED)
    solution = solve_steady(load, RADIUS, E_RED, SPEED, LUBRICANT, nodes=1024, domain=(-2.5 * b, 1.5 * b))
    p_h = hertz_max_pressure(load, RADIUS, E_RED)
    x, p = solution.x, solution.p
    width = 2.0 * np.sqrt(np.sum(p * x**2) / np.sum(p))
    rms = np.sqrt(np.mean((p - hertz_pressure(x, load, RADIUS, E_RED)) ** 2 * (np.abs(x) < 1.5 * b)))
    return np.interp(0.0, x, p) / p_h, width / b, rms / p_h


@pytest.mark.validation
def test_heavy_load_tends_to_hertz():
    centre_100, width_100, rms_100 = _solve(100.0)
    centre, width, rms = _solve(1000.0)
    assert centre == pytest.approx(1.0, abs=0.005)
    assert width == pytest.approx(1.0, abs=0.005)
    assert rms < 0.01
    assert rms < rms_100
    assert abs(width - 1.0) < abs(width_100 - 1.0)
