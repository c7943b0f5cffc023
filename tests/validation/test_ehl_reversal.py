"""Entrainment reversal at constant load: the film survives and recovers its mirror image.

Source: physics.md section 4 (u passes through zero twice per cam event) and the
mirror symmetry of the Reynolds equation: the steady film at -U is the steady
film at +U reflected in x = 0.

Set-up: steady start at +U, u ramped linearly to -U over four transit times
b/U, then held at -U for 15 transit times.  Checks: no NaN anywhere, h_min > 0
at every step, load balance |W - w|/w < 1e-6 at every step, and at the end
h_c, h_min and p_max equal the steady values at +U within 0.5 % and the
position of h_min is mirrored within one node spacing.
"""

import numpy as np
import pytest

from contact.ehl import TransientLineContact, solve_steady
from contact.elasticity import hertz_half_width
from contact.rheology import Lubricant

E_RED = 2.3e11  # [Pa]
RADIUS = 0.01  # [m]
LOAD = 1.0e5  # [N/m]
SPEED = 1.0  # [m/s]


@pytest.mark.validation
@pytest.mark.parametrize("scheme", ["bdf2", "euler"])
def test_reversal_recovers_mirror_steady_film(scheme):
    lubricant = Lubricant(0.01, 1.5e-8)  # Roelands, Dowson-Higginson
    b = hertz_half_width(LOAD, RADIUS, E_RED)
    dt = b / SPEED / 20.0
    contact = TransientLineContact(E_RED, lubricant, nodes=256, scheme=scheme)
    contact.initialise(RADIUS, SPEED, load_per_length=LOAD)
    ramp, hold = 80, 300
    speeds = np.concatenate([SPEED * (1.0 - 2.0 * np.arange(1, ramp + 1) / ramp), np.full(hold, -SPEED)])
    for u in speeds:
        solution = contact.step(dt, radius=RADIUS, entrainment_speed=u, load_per_length=LOAD)
        assert np.all(np.isfinite(solution.p)) and np.all(np.isfinite(solution.h))
        assert solution.h_min > 0.0
        assert solution.load_per_length == pytest.approx(LOAD, rel=1e-6)
    steady = solve_steady(LOAD, RADIUS, E_RED, SPEED, lubricant, nodes=256, domain=(contact.x[0], contact.x[-1]))
    assert solution.h_central == pytest.approx(steady.h_central, rel=5e-3)
    assert solution.h_min == pytest.approx(steady.h_min, rel=5e-3)
    assert solution.p_max == pytest.approx(steady.p_max, rel=5e-3)
    assert abs(solution.h_min_position + steady.h_min_position) <= contact.x[1] - contact.x[0]


@pytest.mark.validation
def test_film_survives_at_zero_speed():
    """Film memory: stopped at u = 0 under load, the film thins by squeeze but does not vanish."""
    lubricant = Lubricant(0.01, 1.5e-8)
    b = hertz_half_width(LOAD, RADIUS, E_RED)
    dt = b / SPEED / 20.0
    contact = TransientLineContact(E_RED, lubricant, nodes=256)
    start = contact.initialise(RADIUS, SPEED, load_per_length=LOAD)
    for k in range(1, 21):
        contact.step(dt, radius=RADIUS, entrainment_speed=SPEED * (1 - k / 20), load_per_length=LOAD)
    films = []
    for _ in range(40):
        solution = contact.step(dt, radius=RADIUS, entrainment_speed=0.0, load_per_length=LOAD)
        films.append(solution.h_central)
        assert solution.load_per_length == pytest.approx(LOAD, rel=1e-6)
        assert solution.squeeze_velocity_central <= 0.0
    assert np.all(np.diff(films) <= 0.0)  # monotone squeeze
    assert 0.0 < films[-1] < start.h_central
