"""Rigid isoviscous line contact against closed forms.

Sources
-------
Martin, H.M. (1916) Lubrication of gear teeth, Engineering 102, 119-121; with the
Reynolds (Swift-Stieber) outlet condition the load of a rigid cylinder rolling
on a plane is w = 4.895 eta0 u R / h0 (u the mean entrainment speed, h0 the
minimum gap); see Hamrock (1994) Fundamentals of Fluid Film Lubrication, ch. 17.
Squeeze of a rigid cylinder approaching a plane at V = -dh0/dt (full film,
pressure positive everywhere): w = 3 sqrt(2) pi eta V R^1.5 h0^-1.5 (Hamrock 1994, ch. 20).

Tolerance 2 % (the brief), on the load or, for the squeeze at constant load,
on the gap obtained by integrating dh0/dt in time.
"""

import numpy as np
import pytest

from contact.ehl import TransientLineContact, martin_load, rigid_squeeze_load, solve_steady
from contact.rheology import Lubricant

E_RED = 2.3e11  # [Pa] (unused by the rigid solution, kept for the API)
RADIUS = 0.01  # [m]
OIL = Lubricant(0.01, 0.0, viscosity="isoviscous", compressible=False)


@pytest.mark.validation
@pytest.mark.parametrize("load, speed", [(1.0e4, 1.0), (3.0e3, -2.0), (5.0e4, 0.2)])
def test_martin_rigid_isoviscous_load(load, speed):
    solution = solve_steady(load, RADIUS, E_RED, speed, OIL, rigid=True, nodes=1024)
    assert solution.h_min == pytest.approx(solution.h0, rel=1e-12)  # no deflection
    assert martin_load(solution.h0, RADIUS, speed, OIL.eta0) == pytest.approx(load, rel=0.02)
    # the cavitation boundary of Martin's solution: x = 0.475 sqrt(2 R h0) downstream
    x_cav = 0.4751 * np.sqrt(2 * RADIUS * solution.h0) * np.sign(speed)
    pressurised = solution.x[solution.p > 0.0]
    outlet = pressurised.max() if speed > 0 else pressurised.min()
    assert outlet == pytest.approx(x_cav, abs=3 * (solution.x[1] - solution.x[0]))


@pytest.mark.validation
def test_rigid_squeeze_load_at_prescribed_approach():
    """u = 0, h0(t) = h_start - V t: the load at every step equals the squeeze formula."""
    h_start, speed_v, dt = 1.0e-6, 1.0e-3, 2.0e-5  # [m], [m/s], [s]
    contact = TransientLineContact(E_RED, OIL, rigid=True, nodes=1024)
    contact.initialise(RADIUS, 0.0, h0=h_start)
    errors = []
    for k in range(1, 26):  # down to h0 = 0.5 um
        h0 = h_start - speed_v * k * dt
        solution = contact.step(dt, radius=RADIUS, entrainment_speed=0.0, h0=h0)
        errors.append(solution.load_per_length / rigid_squeeze_load(h0, speed_v, RADIUS, OIL.eta0) - 1.0)
    assert np.all(solution.p >= 0.0)
    assert max(abs(e) for e in errors[1:]) < 0.02  # the first step is backward Euler from rest


@pytest.mark.validation
@pytest.mark.slow
def test_rigid_squeeze_at_constant_load_integrated_in_time():
    """Constant load: h0^-1/2(t) = h_start^-1/2 + w t / (6 sqrt(2) pi eta R^1.5)."""
    h_start, load = 1.0e-6, 2.0e3  # [m], [N/m]
    coefficient = 3.0 * np.sqrt(2.0) * np.pi * OIL.eta0 * RADIUS**1.5
    duration = h_start**-0.5 * 2 * coefficient / load  # h0 falls to h_start/4
    contact = TransientLineContact(E_RED, OIL, rigid=True, nodes=1024)
    contact.initialise(RADIUS, 0.0, h0=h_start)
    steps = 200
    # geometric steps: the approach slows down as the film thins
    times = duration * (np.geomspace(1.0, 101.0, steps + 1) - 1.0) / 100.0
    for dt in np.diff(times):
        solution = contact.step(dt, radius=RADIUS, entrainment_speed=0.0, load_per_length=load)
        assert solution.load_per_length == pytest.approx(load, rel=1e-6)
    exact = (h_start**-0.5 + load * duration / (2.0 * coefficient)) ** -2
    assert solution.h0 == pytest.approx(exact, rel=0.02)
