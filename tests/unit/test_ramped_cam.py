"""RampedCam: constant-velocity ramps added to a main event (vtmodel.cam.RampedCam docstring)."""

import math

import numpy as np
import pytest

from contact.errors import ParameterError
from vtmodel.cam import RampedCam, symmetric_polynomial_cam

R = math.radians


def _cam():
    return RampedCam(symmetric_polynomial_cam(5.0e-3, R(60.0), (1.0, 0.5)), 1.0e-3, R(14.0), R(4.0), R(20.0))


def test_ramp_velocity_is_constant_on_the_ramp_and_heights_add():
    cam = _cam()
    flat = np.linspace(R(-74.0 + 4.0 + 0.01), R(-60.0), 50)  # after the build-up, before the main event
    np.testing.assert_allclose(cam.derivatives(flat)[1], 1.0e-3, rtol=1e-12)
    np.testing.assert_allclose(cam.derivatives(flat)[2], 0.0, atol=1e-15)
    expected_height = 1.0e-3 * R(14.0 - 2.0 + 10.0)  # v_r (ramp - rise/2 + decay/2)
    assert cam.ramp_height == pytest.approx(expected_height, rel=1e-12)
    assert cam.lift(np.array([0.0]))[0] == pytest.approx(5.0e-3 + expected_height, rel=1e-12)
    assert cam.event_angles() == pytest.approx((R(-74.0), R(74.0)))


def test_lift_velocity_acceleration_are_continuous_and_consistent():
    cam = _cam()
    theta = np.linspace(cam.theta_open - 0.01, cam.theta_close + 0.01, 200001)
    s, ds, d2s = cam.derivatives(theta)
    step = theta[1] - theta[0]
    # finite differences of s and s' reproduce s' and s'' everywhere (no jumps at the joints): 1e-6 of the peaks
    np.testing.assert_allclose(np.gradient(s, step)[2:-2], ds[2:-2], atol=1e-6 * np.abs(ds).max())
    # s'' to 1e-4 of its peak: the polynomial main event is C2 at its ends (its third derivative steps there,
    # costing the central difference ~|step| dtheta / 4 ~ 1e-6 m/rad^2); a step of s'' would show as half of it
    np.testing.assert_allclose(np.gradient(ds, step)[2:-2], d2s[2:-2], atol=1e-4 * np.abs(d2s).max())
    assert s.min() >= -1e-15
    np.testing.assert_allclose(s, s[::-1], atol=1e-12)  # symmetric


def test_bad_ramp_parameters_are_named():
    main = symmetric_polynomial_cam(5.0e-3, R(60.0))
    with pytest.raises(ParameterError, match="rise_length"):
        RampedCam(main, 1e-3, R(10.0), R(12.0), R(20.0))
    with pytest.raises(ParameterError, match="ramp_velocity"):
        RampedCam(main, -1e-3, R(10.0), R(2.0), R(20.0))
    with pytest.raises(ParameterError, match="decay_length"):
        RampedCam(main, 1e-3, R(10.0), R(2.0), R(70.0))
