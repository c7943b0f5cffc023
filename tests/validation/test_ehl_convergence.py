"""Mesh and time-step convergence of the EHL solvers.

Source: the order of the discretisation (second-order finite volumes with
second-order upwinding, exact piecewise-constant influence coefficients;
variable-step BDF2 or backward Euler in time), see contact/reynolds.py and
Venner & Lubrecht (2000) Multilevel Methods in Lubrication, ch. 4 and 10.

Tolerances: successive grid differences of h_c and h_min shrink at an observed
order >= 1.5 (ratio >= 2.8 per halving of dx); successive time-step differences
of h_min shrink at an observed order >= 1.6 for BDF2 (ratio >= 3) and >= 0.8 for
backward Euler (ratio >= 1.75).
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
OIL = Lubricant(0.01, 1.5e-8)


@pytest.mark.validation
def test_mesh_convergence_steady():
    b = hertz_half_width(LOAD, RADIUS, E_RED)
    domain = (-4.5 * b, 1.5 * b)
    results = np.array([[s.h_central, s.h_min, s.p_max] for s in
                        (solve_steady(LOAD, RADIUS, E_RED, SPEED, OIL, nodes=n, domain=domain)
                         for n in (257, 513, 1025, 2049))])
    differences = np.abs(np.diff(results, axis=0))
    ratios = differences[:-1] / differences[1:]
    assert np.all(ratios[:, :2] >= 2.8), ratios
    # the finest grid is converged to well under 1 % in the films
    assert np.all(differences[-1, :2] / results[-1, :2] < 0.005)


@pytest.mark.validation
@pytest.mark.parametrize("scheme, minimum_ratio", [("bdf2", 3.0), ("euler", 1.75)])
def test_time_step_convergence(scheme, minimum_ratio):
    """u ramped from U to 0.3 U over two transit times b/U; h_min at the end for dt = T/10 ... T/80."""
    b = hertz_half_width(LOAD, RADIUS, E_RED)
    duration = 2.0 * b / SPEED
    films = []
    for steps in (10, 20, 40, 80):
        contact = TransientLineContact(E_RED, OIL, nodes=128, scheme=scheme, tolerance=1e-10)
        contact.initialise(RADIUS, SPEED, load_per_length=LOAD)
        dt = duration / steps
        for k in range(1, steps + 1):
            solution = contact.step(dt, radius=RADIUS, entrainment_speed=SPEED * (1 - 0.7 * k / steps),
                                    load_per_length=LOAD)
        films.append(solution.h_min)
    differences = np.abs(np.diff(films))
    assert np.all(differences[:-1] / differences[1:] >= minimum_ratio), differences
