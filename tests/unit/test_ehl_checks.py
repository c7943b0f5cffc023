"""No silent wrong answer: coarse grids are refused, every transient step is checked (issue 14 item 4)."""

import math

import numpy as np
import pytest

import contact.ehl_transient as transient_module
from contact import ContactSolverError, ParameterError
from contact.ehl import TransientLineContact, solve_steady
from contact.rheology import Lubricant

E_RED = 2.3e11  # [Pa]
RADIUS = 0.01  # [m]
LOAD = 1.0e5  # [N/m]
OIL = Lubricant(0.01, 1.5e-8)


def _minimum_from(error: ParameterError) -> int:
    assert error.field == "nodes"
    return int(error.allowed.split(">=")[1].split()[0])


def test_a_steady_grid_below_the_floor_is_refused_naming_the_minimum():
    with pytest.raises(ParameterError) as info:
        solve_steady(LOAD, RADIUS, E_RED, 1.0, OIL, nodes=16)
    minimum = _minimum_from(info.value)
    assert minimum > 16
    with pytest.raises(ParameterError):
        solve_steady(LOAD, RADIUS, E_RED, 1.0, OIL, nodes=minimum - 1)
    try:  # the named minimum passes the check (so coarse a grid may still fail to converge: it says so)
        solve_steady(LOAD, RADIUS, E_RED, 1.0, OIL, nodes=minimum)
    except ContactSolverError:
        pass


def test_a_transient_grid_below_the_floor_is_refused_at_initialise_and_at_a_step():
    with pytest.raises(ParameterError) as info:
        TransientLineContact(E_RED, OIL, nodes=16).initialise(RADIUS, 1.0, load_per_length=LOAD)
    assert _minimum_from(info.value) > 16
    # a grid fit for the start but not for the narrower contact of a smaller radius later: refused at a step
    contact = TransientLineContact(E_RED, OIL, nodes=200, domain=(-2e-3, 2e-3))
    contact.initialise(RADIUS, 1.0, load_per_length=LOAD)
    contact.step(1e-5, radius=RADIUS, entrainment_speed=1.0, load_per_length=LOAD)
    with pytest.raises(ParameterError, match="step at t"):
        contact.step(1e-5, radius=RADIUS / 100, entrainment_speed=1.0, load_per_length=LOAD)
    assert contact.time == pytest.approx(1e-5)  # the history is kept


def test_the_default_transient_grid_meets_its_modelled_accuracy():
    contact = TransientLineContact(E_RED, OIL)
    contact.initialise(RADIUS, 1.0, load_per_length=LOAD)
    step = contact.step(1e-5, radius=RADIUS, entrainment_speed=1.0, load_per_length=LOAD)
    assert step.extra["grid_error_estimate"] <= 0.015
    coarse = TransientLineContact(E_RED, OIL, nodes=128)
    coarse.initialise(RADIUS, 1.0, load_per_length=LOAD)
    rough = coarse.step(1e-5, radius=RADIUS, entrainment_speed=1.0, load_per_length=LOAD)
    assert rough.extra["grid_error_estimate"] > step.extra["grid_error_estimate"]


def test_a_rejected_step_is_retried_then_raises_and_leaves_the_history(monkeypatch):
    contact = TransientLineContact(E_RED, OIL, nodes=128)
    contact.initialise(RADIUS, 1.0, load_per_length=LOAD)
    before = contact.solution.h_central
    monkeypatch.setattr(transient_module, "PRESSURE_BOUND", 0.5)  # below the Hertz pressure: always violated
    with pytest.raises(ContactSolverError, match="substeps: step rejected: p_max"):
        contact.step(1e-5, radius=RADIUS, entrainment_speed=1.0, load_per_length=LOAD)
    assert contact.time == 0.0 and contact.solution.h_central == before
    monkeypatch.undo()
    after = contact.step(1e-5, radius=RADIUS, entrainment_speed=1.0, load_per_length=LOAD)
    assert after.substeps == 1


@pytest.mark.parametrize("nodes", [pytest.param(None, marks=pytest.mark.slow), 256])
def test_a_hundredfold_load_jump_in_one_short_step_is_solved_or_refused(nodes):
    contact = TransientLineContact(E_RED, OIL, nodes=nodes)
    contact.initialise(RADIUS, 1.0, load_per_length=LOAD)
    snapshot = contact.snapshot()
    dt, jump = 1e-7, 100.0 * LOAD
    try:
        solution = contact.step(dt, radius=RADIUS, entrainment_speed=1.0, load_per_length=jump)
    except ContactSolverError:
        assert contact.time == 0.0
        return
    p_hertz = math.sqrt(jump * E_RED / (2.0 * math.pi * RADIUS))
    assert solution.load_per_length == pytest.approx(jump, rel=1e-5)
    assert solution.h_min > 0.0 and solution.p_max <= transient_module.PRESSURE_BOUND * p_hertz
    # solved correctly: the same ramp in 4x more steps gives the same film
    contact.restore(snapshot)
    count = 4 * solution.substeps
    for k in range(1, count + 1):
        finer = contact.step(dt / count, radius=RADIUS, entrainment_speed=1.0,
                             load_per_length=LOAD + k / count * (jump - LOAD))
    assert finer.h_min == pytest.approx(solution.h_min, rel=0.05)
    assert finer.h_central == pytest.approx(solution.h_central, rel=0.05)
    assert np.isfinite(solution.extra["grid_error_estimate"])


def test_inlet_meniscus_is_checked():
    with pytest.raises(ParameterError):
        solve_steady(LOAD, RADIUS, E_RED, 1.0, OIL, inlet_meniscus=-1e-4)
    contact = TransientLineContact(E_RED, OIL, nodes=128)
    with pytest.raises(ParameterError):
        contact.inlet_meniscus = float("nan")
    assert contact.inlet_meniscus is None
