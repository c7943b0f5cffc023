"""The integrators through seat impacts: Exudyn's default step limits versus the settings chosen here.

The chosen settings (``minimumStepSize = 1e-12``, ``discontinuous.iterationTolerance = 100``) pass
the lash take-up, the seat landing and its bounces at the rated speed without warnings;
DOPRI5 with Exudyn's default ``minimumStepSize = 1e-8`` reports "reached minStepSize" at the lash
take-up and crawls.  All integrators agree on lift and seating velocity.
"""

import math

import pytest

import vtmodel
from vtmodel import engines

WINDOW = {"engine_speed_rpm": 3600.0, "revolutions": 175.0 / 360.0, "start_angle": math.radians(-85.0)}


@pytest.fixture(scope="module")
def reference():
    return vtmodel.simulate(engines.get(), **WINDOW)


def test_default_settings_pass_the_impacts_without_step_size_warnings(reference, capfd):
    vtmodel.simulate(engines.get(), **WINDOW)
    output = capfd.readouterr()
    assert "minStepSize" not in output.out + output.err
    assert reference.tip_contact_closed.any() and reference.valve_seating_velocity < -0.05  # impacts happen


STALL_SCRIPT = """
import math
import vtmodel
from vtmodel import engines
vtmodel.simulate(engines.get(), engine_speed_rpm=3600.0, revolutions=20.0 / 360.0, start_angle=math.radians(-85.0),
                 exudyn_settings={overrides})
print("FINISHED")
"""


def _run_window(overrides, timeout):
    import subprocess
    import sys

    script = STALL_SCRIPT.replace("{overrides}", repr(overrides))
    try:
        done = subprocess.run([sys.executable, "-u", "-c", script], capture_output=True, text=True, timeout=timeout)
        return done.stdout + done.stderr, True
    except subprocess.TimeoutExpired as expired:
        output = expired.stdout or ""
        output = output.decode() if isinstance(output, bytes) else output
        return output, False


@pytest.mark.slow
def test_exudyn_default_minimum_step_size_stalls_at_the_lash_take_up():
    """20 deg of cam angle around the lash take-up (-69.8 deg): the chosen settings finish in about a
    second; with Exudyn's default minimumStepSize = 1e-8 DOPRI5 reports "reached minStepSize" at the
    take-up and then accepts no further step (measured: no progress in minutes)."""
    output, finished = _run_window({}, timeout=60)
    assert finished and "FINISHED" in output and "minStepSize" not in output
    output, finished = _run_window({"minimumStepSize": 1e-8}, timeout=8)
    assert not finished
    assert "reached minStepSize" in output


@pytest.mark.parametrize("integrator", ["rk44", "generalized_alpha"])
def test_other_integrators_complete_and_agree(reference, integrator):
    results = vtmodel.simulate(engines.get(), integrator=integrator, **WINDOW)
    assert results.valve_lift.max() == pytest.approx(reference.valve_lift.max(), rel=0.01)
    assert results.valve_seating_velocity == pytest.approx(reference.valve_seating_velocity, rel=0.02)
    assert results.time[-1] == pytest.approx(reference.time[-1], rel=1e-9)


def test_fixed_step_integrators_converge_their_newton_and_steps():
    """rk44 and generalized-alpha at their default fixed step against a fine DOPRI5 run (0.01 deg step bound, a
    sample every 0.002 deg), at each run's samples: cam force rms below 1.5e-3 and valve velocity rms below 1e-4
    of the peaks.

    Measured: rk44 2.3e-4 and 2.0e-5; generalized-alpha 3.6e-4 and 2.1e-5 with full Newton, 5.4e-3 and 6.0e-4 with
    Exudyn's modified Newton at the same tolerances (the setting before; this test fails with it).
    """
    import numpy as np

    fine = vtmodel.simulate(engines.get(), **WINDOW, step_angle=math.radians(0.01), output_angle=math.radians(0.002))
    peak_force, peak_velocity = fine.cam_contact_force.max(), np.abs(fine.valve_velocity).max()
    for integrator in ("rk44", "generalized_alpha"):
        results = vtmodel.simulate(engines.get(), integrator=integrator, **WINDOW)
        force = results.cam_contact_force - np.interp(results.time, fine.time, fine.cam_contact_force)
        velocity = results.valve_velocity - np.interp(results.time, fine.time, fine.valve_velocity)
        assert np.sqrt(np.mean(force ** 2)) < 1.5e-3 * peak_force, integrator
        assert np.sqrt(np.mean(velocity ** 2)) < 1e-4 * peak_velocity, integrator
