"""The integrators through seat impacts: Exudyn's default step limits versus the settings chosen here.

The chosen settings (``minimumStepSize = 1e-12``, ``discontinuous.iterationTolerance = 100``) pass
the lash take-up impact, the seat landing and its bounces at the rated speed without warnings;
DOPRI5 with Exudyn's default ``minimumStepSize = 1e-8`` reports "reached minStepSize" there and
continues with an error above its tolerance.  All integrators agree on lift and seating velocity.
"""

import math

import pytest

import vtmodel
from vtmodel import engines

WINDOW = {"engine_speed_rpm": 3600.0, "revolutions": 140.0 / 360.0, "start_angle": math.radians(-66.0)}


@pytest.fixture(scope="module")
def reference():
    return vtmodel.simulate(engines.get(), **WINDOW)


def test_default_settings_pass_the_impacts_without_step_size_warnings(reference, capfd):
    vtmodel.simulate(engines.get(), **WINDOW)
    output = capfd.readouterr()
    assert "minStepSize" not in output.out + output.err
    assert reference.events_of("tip_bounce") and reference.valve_seating_velocity < -0.3  # impacts happen


def test_exudyn_default_minimum_step_size_is_reached_at_the_impacts(capfd):
    vtmodel.simulate(engines.get(), exudyn_settings={"minimumStepSize": 1e-8}, **WINDOW)
    output = capfd.readouterr()
    assert "reached minStepSize" in output.out + output.err


@pytest.mark.parametrize("integrator", ["rk44", "generalized_alpha"])
def test_other_integrators_complete_and_agree(reference, integrator):
    results = vtmodel.simulate(engines.get(), integrator=integrator, **WINDOW)
    assert results.valve_lift.max() == pytest.approx(reference.valve_lift.max(), rel=0.01)
    assert results.valve_seating_velocity == pytest.approx(reference.valve_seating_velocity, rel=0.02)
    assert results.time[-1] == pytest.approx(reference.time[-1], rel=1e-9)
