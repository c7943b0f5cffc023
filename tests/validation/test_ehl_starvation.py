"""Starved inlet (inlet-meniscus model) against the Hamrock-Dowson starvation trend.

Source: Hamrock, B.J., Dowson, D. (1977) Isothermal EHL of point contacts, Part IV: Starvation results,
ASME J. Lubr. Technol. 99, 15-23: h_c,starved / h_c,flooded = ((m - 1)/(m* - 1))^0.29,
m* = 1 + 3.06 ((R/b)^2 h_c/R)^0.58, m = x_m / b (contact.ehl_starvation).  Their fit is for point contacts;
the line-contact meniscus model (Wolveridge, Baglin & Archard 1971) follows the same curve.

Tolerances: 7 % for 0.25 <= (m - 1)/(m* - 1) <= 1, 20 % at 0.1 (severe starvation, where the fit is
steepest); a meniscus 3 x (m* - 1) b beyond the Hertz zone is flooded to 1 %; the film falls monotonically
as the meniscus approaches.  Measured: M = 10, L = 5: -11 %, +3 %, +4 %, 0 %, -5 % at 0.1, 0.25, 0.5, 0.75,
1; M = 150, L = 8: -11 %, +5 %, +5 %, +1 %, -5 %; M = 30, L = 10: -18 %, -1 %, +3 %, -1 %, -5 %.
"""

import numpy as np
import pytest

from contact.ehl import TransientLineContact, solve_steady
from contact.ehl_starvation import critical_meniscus_distance, hamrock_dowson_starved_ratio
from contact.elasticity import hertz_half_width
from contact.rheology import Lubricant

E_RED = 2.3e11  # [Pa]
RADIUS = 0.01  # [m]
ETA0 = 0.01  # [Pa s]
SPEED = 1.0  # [m/s]
TWO_U = 2.0 * ETA0 * SPEED / (E_RED * RADIUS)


def _operating_point(m_value, l_value):
    load = m_value * np.sqrt(TWO_U) * E_RED * RADIUS
    alpha = l_value / (E_RED * TWO_U**0.25)
    return load, Lubricant(ETA0, alpha, viscosity="barus", compressible=False)


def _starvation_curve(m_value, l_value, fractions):
    load, oil = _operating_point(m_value, l_value)
    b = hertz_half_width(load, RADIUS, E_RED)
    flooded = solve_steady(load, RADIUS, E_RED, SPEED, oil)
    critical = critical_meniscus_distance(flooded.h_central, load, RADIUS, E_RED)
    rows = []
    for fraction in fractions:
        meniscus = b + fraction * (critical - b)
        starved = solve_steady(load, RADIUS, E_RED, SPEED, oil, inlet_meniscus=meniscus)
        rows.append((fraction, starved.h_central / flooded.h_central,
                     hamrock_dowson_starved_ratio(meniscus, critical, b)))
    return np.array(rows)


def _check(rows):
    ratio = rows[:, 1]
    assert np.all(np.diff(ratio) > 0.0)  # monotone: the nearer the meniscus, the thinner the film
    for fraction, film, published in rows:
        if fraction < 0.2:
            assert film == pytest.approx(published, rel=0.20), (fraction, film, published)
        elif fraction <= 1.0:
            assert film == pytest.approx(published, rel=0.07), (fraction, film, published)
        else:
            assert film == pytest.approx(1.0, abs=0.01), (fraction, film)


@pytest.mark.validation
def test_starved_film_follows_hamrock_dowson():
    _check(_starvation_curve(10.0, 5.0, (0.1, 0.25, 0.5, 0.75, 1.0, 3.0)))


@pytest.mark.validation
@pytest.mark.slow
@pytest.mark.parametrize("m_value, l_value", [(30.0, 10.0), (150.0, 8.0)])
def test_starved_film_follows_hamrock_dowson_at_higher_load(m_value, l_value):
    _check(_starvation_curve(m_value, l_value, (0.1, 0.25, 0.5, 0.75, 1.0, 3.0)))


@pytest.mark.validation
def test_transient_starved_contact_settles_on_the_steady_starved_film():
    """A flooded transient contact whose inlet is cut to a meniscus settles on the steady starved solution."""
    load, oil = _operating_point(10.0, 5.0)
    b = hertz_half_width(load, RADIUS, E_RED)
    flooded = solve_steady(load, RADIUS, E_RED, SPEED, oil)
    meniscus = b + 0.25 * (critical_meniscus_distance(flooded.h_central, load, RADIUS, E_RED) - b)
    contact = TransientLineContact(E_RED, oil, nodes=257)
    contact.initialise(RADIUS, SPEED, load_per_length=load)
    assert contact.solution.h_central == pytest.approx(flooded.h_central, rel=0.05)
    # the steady starved solution on the same grid (the meniscus between nodes, as in the transient solver)
    domain = (float(contact.x[0]), float(contact.x[-1]))
    steady = solve_steady(load, RADIUS, E_RED, SPEED, oil, nodes=257, domain=domain, inlet_meniscus=meniscus)
    contact.inlet_meniscus = meniscus
    transit = 2.0 * b / SPEED
    for _ in range(30):
        solution = contact.step(transit / 5, radius=RADIUS, entrainment_speed=SPEED, load_per_length=load)
    assert solution.h_central == pytest.approx(steady.h_central, rel=0.01)
    assert solution.h_central < 0.85 * flooded.h_central
    started = TransientLineContact(E_RED, oil, nodes=257, inlet_meniscus=meniscus)
    assert started.initialise(RADIUS, SPEED, load_per_length=load).h_central == pytest.approx(
        steady.h_central, rel=1e-4)
    # the meniscus domain (grid starting at the meniscus) and the masked grid agree
    default = solve_steady(load, RADIUS, E_RED, SPEED, oil, inlet_meniscus=meniscus)
    assert default.h_central == pytest.approx(steady.h_central, rel=0.05)
