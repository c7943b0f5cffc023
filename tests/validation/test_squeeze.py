"""Oil in the open cam-tappet gap against the rigid cylinder-plane Reynolds solutions (physics.md section 8).

Sources: pure squeeze of a rigid cylinder approaching a plane, w = 3 sqrt(2) pi eta V R^1.5 h0^-1.5
(Hamrock 1994, ch. 15; physics.md section 8); Martin's rigid isoviscous rolling load with the Reynolds outlet
condition, w = 4.895 eta u R / h0 (Martin 1916; physics.md section 8).  The references here integrate the
Reynolds equation numerically (quadrature and a shooting solution), independently of the closed forms
in contact.squeeze.  Tolerances are stated per test.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from contact.squeeze import (
    handover_film_coefficient,
    martin_rolling_load,
    rigid_squeeze_load,
    separated_film_load,
)

ETA, R = 0.0125, 0.012


def reynolds_squeeze_load(h0, speed, radius, eta, tension=math.inf):
    """Integrate d/dx(h^3 dp/dx) = -12 eta V numerically on a stretched grid (cumulative trapezoid from far
    out, where p ~ 0), clip the pressure at -tension and integrate it over x (both sides)."""
    scale = math.sqrt(2.0 * radius * h0)
    x = scale * np.sinh(np.linspace(0.0, 12.0, 400001)) / np.sinh(1.0)  # 0 ... ~1e5 scale
    h = h0 + x * x / (2.0 * radius)
    slope = 12.0 * eta * speed * x / h**3  # -dp/dx
    tail = 12.0 * eta * speed * radius**2 / x[-1] ** 4 * 2.0  # int_x^inf of the asymptote 12 eta V (2R)^3 / t^5
    pressure = np.concatenate([np.cumsum((0.5 * (slope[1:] + slope[:-1]) * np.diff(x))[::-1])[::-1], [0.0]]) + tail
    pressure = np.maximum(pressure, -tension)
    return 2.0 * float(np.sum(0.5 * (pressure[1:] + pressure[:-1]) * np.diff(x)))


@pytest.mark.validation
@pytest.mark.parametrize("h0, speed", [(20e-6, 0.05), (3e-6, 0.4), (100e-6, 2.0)])
def test_full_film_squeeze_load_matches_a_numerical_reynolds_solution(h0, speed):
    """Tolerance 1e-5 relative (trapezoid on 4e5 stretched cells); the closed form is the physics.md section 8 one."""
    expected = reynolds_squeeze_load(h0, speed, R, ETA)
    assert rigid_squeeze_load(h0, speed, R, ETA) == pytest.approx(expected, rel=1e-5)
    assert rigid_squeeze_load(h0, speed, R, ETA) == pytest.approx(
        3.0 * math.sqrt(2.0) * math.pi * ETA * speed * R**1.5 * h0**-1.5, rel=1e-12)
    # the figure: about 1 N over 8 mm at 20 um closing at 0.05 m/s
    if h0 == 20e-6:
        assert 0.5 < 8e-3 * rigid_squeeze_load(h0, speed, R, ETA) < 2.0


@pytest.mark.validation
@pytest.mark.parametrize("h0, speed", [(20e-6, -0.05), (3e-6, -0.4), (50e-6, -0.01)])
def test_cavitating_squeeze_load_matches_the_clipped_numerical_solution(h0, speed):
    """Opening: the pressure clipped at -1 bar, integrated numerically; 1e-5 relative."""
    expected = reynolds_squeeze_load(h0, speed, R, ETA, tension=1e5)
    assert rigid_squeeze_load(h0, speed, R, ETA, 1e5) == pytest.approx(expected, rel=1e-5)
    full = rigid_squeeze_load(h0, speed, R, ETA)
    assert full <= rigid_squeeze_load(h0, speed, R, ETA, 1e5) < 0.0  # tension, bounded by the clipping


def test_cavitating_load_joins_the_full_film_continuously():
    """Where the peak tension just reaches p_c the two forms agree (1e-9 relative)."""
    h0 = 10e-6
    speed = -1e5 * h0**2 / (6.0 * ETA * R) * (1.0 - 1e-12)
    assert rigid_squeeze_load(h0, speed, R, ETA, 1e5) == pytest.approx(rigid_squeeze_load(h0, speed, R, ETA),
                                                                       rel=1e-9)


@pytest.mark.validation
def test_martin_rolling_load_matches_a_shooting_solution_with_the_reynolds_outlet_condition():
    """Reynolds dp/dx = 12 eta u (h - h*) / h^3 (u the mean, entrainment speed) from p = 0 far upstream; h*
    such that p = dp/dx = 0 at the outlet; the load is int p dx.  Martin's coefficient 4.895 within 2e-3 relative."""
    u, h0 = 1.0, 10e-6
    scale = math.sqrt(2.0 * R * h0)

    def run(x_outlet):
        h_star = h0 + x_outlet**2 / (2.0 * R)

        def rhs(x, y):
            h = h0 + x * x / (2.0 * R)
            return [12.0 * ETA * u * (h - h_star) / h**3, y[0]]

        return solve_ivp(rhs, [-200 * scale, x_outlet], [0.0, 0.0], rtol=1e-11, atol=1e-14, method="DOP853")

    x_outlet = brentq(lambda x: run(x).y[0, -1], 0.05 * scale, 2.0 * scale, xtol=1e-14)
    load = run(x_outlet).y[1, -1]
    assert martin_rolling_load(h0, u, R, ETA) == pytest.approx(load, rel=2e-3)
    assert martin_rolling_load(h0, -u, R, ETA) == martin_rolling_load(h0, u, R, ETA)  # either direction


def test_handover_film_makes_the_squeeze_damping_equal_the_contact_damping():
    """d(w B)/dV at h_s = c (1e-12): the definition of the handover film."""
    width, damping = 8e-3, 300.0
    h_s = handover_film_coefficient(ETA, width, damping) * R
    assert width * rigid_squeeze_load(h_s, 1.0, R, ETA) == pytest.approx(damping, rel=1e-12)
    assert 1e-6 < h_s < 10e-6
    assert separated_film_load(h_s, 0.0, 0.0, R, ETA) == 0.0
