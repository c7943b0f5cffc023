"""Accuracy of the default grids of solve_steady and TransientLineContact (grid and domain convergence).

Source: the second-order convergence of the discretisation (contact/reynolds.py; Venner & Lubrecht 2000,
Multilevel Methods in Lubrication, ch. 4 and 7).  For each operating point (Moes parameters M, L) the default
solve (N nodes on the default domain D) is compared with the grid-converged solution of the same equations:
Richardson extrapolation from three grids halving the spacing ((N+1)/2, N, 2N-1 on D; above 2049 nodes
(N+3)/4, (N+1)/2, N) with the observed order (clipped to [1.5, 3]), plus the change of a coarser film of
the family when D is lengthened 1.5x at the same spacing (the starvation left by the default inlet).

Tolerance: 1.5 % in the central and the minimum film (the promise of the docstrings) over
0.5 <= M <= 1000, 0 <= L <= 25.  Measured (h_c, h_min): (0.5, 0) -0.8, -0.7 %; (30, 10) -0.3, -0.2 %;
(0.5, 25) -0.4, -0.9 %; (150, 8) -0.7, -0.6 %; (1000, 0) -0.6, +0.5 % (4097 nodes, the cap);
(1000, 25) -0.3, -0.4 %; Roelands + Dowson-Higginson at p_H = 2 GPa -0.7, -0.6 %, at 3 GPa -1.1, -1.4 %.
"""

import numpy as np
import pytest

from contact.ehl import TransientLineContact, solve_steady
from contact.rheology import Lubricant

E_RED = 2.3e11  # [Pa]
RADIUS = 0.01  # [m]
ETA0 = 0.01  # [Pa s]
SPEED = 1.0  # [m/s]
TWO_U = 2.0 * ETA0 * SPEED / (E_RED * RADIUS)
TOLERANCE = 0.015


def _operating_point(m_value, l_value):
    load = m_value * np.sqrt(TWO_U) * E_RED * RADIUS
    alpha = l_value / (E_RED * TWO_U**0.25)
    lubricant = Lubricant(ETA0, alpha, viscosity="barus" if l_value > 0 else "isoviscous", compressible=False)
    return load, lubricant


def _films(solution):
    return np.array([solution.h_central, solution.h_min])


def _converged(load, lubricant, default):
    """Grid- and domain-converged (h_c, h_min) for the default solution's grid family."""
    x = default.x
    domain = (float(x[0]), float(x[-1]))
    n = x.size
    # three grids halving the spacing: (N+1)/2, N, 2N-1 ((N+3)/4, (N+1)/2, N above 2049 nodes)
    counts = (n, 2 * n - 1) if n <= 2049 else ((n + 3) // 4, (n + 1) // 2)
    coarse_count = (n + 1) // 2 if n <= 2049 else counts[0]
    solutions = {n: default}
    for count in {(n + 1) // 2, *counts} - {n}:
        solutions[count] = solve_steady(load, RADIUS, E_RED, SPEED, lubricant, nodes=count, domain=domain)
    ordered = sorted(solutions)[-3:]
    f4, f2, f1 = (_films(solutions[count]) for count in ordered)
    with np.errstate(divide="ignore", invalid="ignore"):
        order = np.log2(np.abs((f4 - f2) / (f2 - f1)))
    order = np.clip(np.nan_to_num(order, nan=2.0), 1.5, 3.0)
    grid_converged = f1 + (f1 - f2) / (2.0**order - 1.0)
    # domain: lengthen both ends by 1.5x at the spacing of a coarser grid of the family
    f2 = _films(solutions[coarse_count])
    dx = (domain[1] - domain[0]) / (coarse_count - 1)
    longer = (1.5 * domain[0], 1.5 * domain[1])
    long_nodes = int(round((longer[1] - longer[0]) / dx)) + 1
    extended = solve_steady(load, RADIUS, E_RED, SPEED, lubricant, nodes=long_nodes, domain=longer)
    starvation = _films(extended) / f2 - 1.0
    return grid_converged * (1.0 + starvation)


def _default_error(m_value, l_value):
    load, lubricant = _operating_point(m_value, l_value)
    default = solve_steady(load, RADIUS, E_RED, SPEED, lubricant)
    return _films(default) / _converged(load, lubricant, default) - 1.0, default


@pytest.mark.validation
@pytest.mark.parametrize("m_value, l_value", [(0.5, 0.0), (30.0, 10.0)])
def test_default_steady_grid_is_within_1_5_percent(m_value, l_value):
    error, default = _default_error(m_value, l_value)
    assert np.all(np.abs(error) <= TOLERANCE), (m_value, l_value, error)
    # the reported estimate is the model's, of the order of the measured error
    assert default.extra["grid_error_estimate"] < 3 * TOLERANCE


@pytest.mark.validation
@pytest.mark.slow
@pytest.mark.parametrize("m_value, l_value", [(0.5, 25.0), (150.0, 8.0), (1000.0, 0.0), (1000.0, 25.0)])
def test_default_steady_grid_at_the_corners(m_value, l_value):
    error, _ = _default_error(m_value, l_value)
    assert np.all(np.abs(error) <= TOLERANCE), (m_value, l_value, error)


@pytest.mark.validation
@pytest.mark.slow
@pytest.mark.parametrize("hertz_pressure", [2e9, 3e9])
def test_defaults_at_high_hertz_pressure_with_roelands(hertz_pressure):
    """Roelands + Dowson-Higginson oil: the steady and the transient defaults against the converged film."""
    oil = Lubricant(0.01, 1.5e-8)
    load = hertz_pressure**2 * 2.0 * np.pi * RADIUS / E_RED
    default = solve_steady(load, RADIUS, E_RED, SPEED, oil)
    converged = _converged(load, oil, default)
    assert np.all(np.abs(_films(default) / converged - 1.0) <= TOLERANCE)
    contact = TransientLineContact(E_RED, oil)
    contact.initialise(RADIUS, SPEED, load_per_length=load)
    step = contact.step(1e-5, radius=RADIUS, entrainment_speed=SPEED, load_per_length=load)
    assert np.all(np.abs(_films(step) / converged - 1.0) <= TOLERANCE)
