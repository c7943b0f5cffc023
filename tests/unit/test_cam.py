"""Unit tests of vtmodel.cam: lift laws, their contracts and their input checks.

Closed-form comparisons with the literature live in tests/validation/test_cam_kinematics.py.
"""

import math
import re

import numpy as np
import pytest

from contact.errors import ParameterError
from vtmodel.cam import (
    DwellRiseReturnCam,
    LiftTableCam,
    PolynomialCam,
    check_no_undercut,
    fit_polynomial_cam,
    flat_follower_kinematics,
    symmetric_polynomial_cam,
    wrap_angle,
)

LIFT = 6.0e-3  # [m]
BETA = 1.1  # [rad] half event angle


def hand_cam(theta, beta=BETA):
    """s = L (1 - (theta/beta)^2)^3 expanded by hand, with its derivatives by hand:

    s   = L (1 - 3 t^2/b^2 + 3 t^4/b^4 - t^6/b^6)
    s'  = L (-6 t/b^2 + 12 t^3/b^4 - 6 t^5/b^6)
    s'' = L (-6/b^2 + 36 t^2/b^4 - 30 t^4/b^6)
    """
    t, b = theta, beta
    return (LIFT * (1 - 3 * t**2 / b**2 + 3 * t**4 / b**4 - t**6 / b**6),
            LIFT * (-6 * t / b**2 + 12 * t**3 / b**4 - 6 * t**5 / b**6),
            LIFT * (-6 / b**2 + 36 * t**2 / b**4 - 30 * t**4 / b**6))


HAND_COEFFICIENTS = [LIFT, 0.0, -3 * LIFT / BETA**2, 0.0, 3 * LIFT / BETA**4, 0.0, -LIFT / BETA**6]


@pytest.fixture
def poly_cam():
    return PolynomialCam(HAND_COEFFICIENTS, -BETA, BETA)


# --- PolynomialCam ---------------------------------------------------------------------------------------


def test_polynomial_cam_matches_hand_derivatives(poly_cam):
    """s, s', s'' against the hand expansion; tolerance 1e-12 of each peak (round-off)."""
    theta = np.linspace(-BETA, BETA, 401)
    got = poly_cam.derivatives(theta)
    assert isinstance(got, tuple) and len(got) == 3
    for value, expected in zip(got, hand_cam(theta), strict=True):
        assert isinstance(value, np.ndarray) and value.shape == theta.shape
        np.testing.assert_allclose(value, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    assert poly_cam.lift(np.array([0.0]))[0] == pytest.approx(LIFT, rel=1e-14)
    assert poly_cam.max_lift == pytest.approx(LIFT, rel=1e-12)
    assert poly_cam.event_angles() == (-BETA, BETA)


def test_asymmetric_polynomial_with_discontinuity_allowed():
    """s = 2e-3 + 1e-3 t - 3e-3 t^2 + 0.5e-3 t^3 on [-0.5, 0.6]: s' = 1e-3 - 6e-3 t + 1.5e-3 t^2, s'' = -6e-3 + 3e-3 t.

    Inside the event the polynomial, outside exactly zero (the jump is what allow_discontinuity accepts).
    """
    coefficients = [2e-3, 1e-3, -3e-3, 0.5e-3]
    cam = PolynomialCam(coefficients, -0.5, 0.6, allow_discontinuity=True)
    t = np.linspace(-0.5, 0.6, 111)[:-1]  # theta_close itself: see test_closed_event_end_belongs_to_the_event
    s, ds, d2s = cam.derivatives(t)
    np.testing.assert_allclose(s, 2e-3 + 1e-3 * t - 3e-3 * t**2 + 0.5e-3 * t**3, rtol=1e-13, atol=1e-18)
    np.testing.assert_allclose(ds, 1e-3 - 6e-3 * t + 1.5e-3 * t**2, rtol=1e-13, atol=1e-18)
    np.testing.assert_allclose(d2s, -6e-3 + 3e-3 * t, rtol=1e-13, atol=1e-18)
    outside = np.array([-0.5001, 0.6001, 2.0, -3.0])
    for value in cam.derivatives(outside):
        np.testing.assert_array_equal(value, 0.0)


def test_closed_event_end_belongs_to_the_event():
    """The event is [theta_open, theta_close] (closed): at theta_close a cam with allow_discontinuity=True
    returns the polynomial's value, s = 2e-3 + 0.6e-3 - 1.08e-3 + 0.108e-3 = 1.628e-3 m at t = 0.6."""
    cam = PolynomialCam([2e-3, 1e-3, -3e-3, 0.5e-3], -0.5, 0.6, allow_discontinuity=True)
    s, ds, d2s = cam.derivatives(np.array([-0.5, 0.6]))
    np.testing.assert_allclose(s, [0.6875e-3, 1.628e-3], rtol=1e-12)
    np.testing.assert_allclose(d2s, [-7.5e-3, -4.2e-3], rtol=1e-12)


def test_polynomial_cam_zero_outside_event(poly_cam):
    theta = np.concatenate([np.linspace(-math.pi, -BETA - 1e-9, 50), np.linspace(BETA + 1e-9, math.pi, 50)])
    for value in poly_cam.derivatives(theta):
        np.testing.assert_array_equal(value, 0.0)


@pytest.mark.parametrize("turns", [1, -1, 2, -3])
def test_polynomial_cam_is_periodic(poly_cam, turns):
    """derivatives(theta + 2 pi n) = derivatives(theta); tolerance 1e-12 of the peaks (wrap round-off)."""
    theta = np.linspace(-math.pi, math.pi, 721, endpoint=False)
    for shifted, base in zip(poly_cam.derivatives(theta + 2 * math.pi * turns), poly_cam.derivatives(theta),
                             strict=True):
        np.testing.assert_allclose(shifted, base, rtol=0, atol=1e-12 * max(np.abs(base).max(), 1e-3))


def test_derivatives_keep_shape_of_scalar_and_2d_input(poly_cam):
    s, ds, d2s = poly_cam.derivatives(0.3)
    expected = hand_cam(0.3)
    assert np.shape(s) == () and float(s) == pytest.approx(expected[0], rel=1e-12)
    assert float(ds) == pytest.approx(expected[1], rel=1e-12) and float(d2s) == pytest.approx(expected[2], rel=1e-12)
    grid = np.linspace(-2, 2, 12).reshape(3, 4)
    for value, flat in zip(poly_cam.derivatives(grid), poly_cam.derivatives(grid.ravel()), strict=True):
        assert value.shape == (3, 4)
        np.testing.assert_array_equal(value.ravel(), flat)


@pytest.mark.parametrize("order, coefficients", [
    (0, [1e-3]),  # s = const: lift jumps at the ends
    (1, [1e-3, 0.0, -1e-3]),  # s = A (1 - t^2): s = 0 at +-1 but s' = -+2A
    (2, [1e-3, 0.0, -2e-3, 0.0, 1e-3]),  # s = A (1 - t^2)^2: s = s' = 0 at +-1 but s'' = 8A
])
def test_polynomial_cam_continuity_check(order, coefficients):
    with pytest.raises(ParameterError) as info:
        PolynomialCam(coefficients, -1.0, 1.0)
    message = str(info.value)
    assert f"d^{order}s/dtheta^{order}" in message
    assert "theta_open" in message and "allow_discontinuity" in message
    assert ["[m]", "[m/rad]", "[m/rad^2]"][order] in message
    cam = PolynomialCam(coefficients, -1.0, 1.0, allow_discontinuity=True)
    assert cam.lift(np.array([0.0]))[0] == pytest.approx(1e-3)


def test_polynomial_cam_rejects_negative_lift():
    with pytest.raises(ParameterError, match="lift"):
        PolynomialCam([-c for c in HAND_COEFFICIENTS], -BETA, BETA)


@pytest.mark.parametrize("theta_open, theta_close, field", [
    (0.1, 1.0, "theta_open"), (0.0, 1.0, "theta_open"), (-4.0, 1.0, "theta_open"),
    (-1.0, -0.1, "theta_close"), (-1.0, 3.2, "theta_close"), (float("nan"), 1.0, "theta_open"),
])
def test_event_angles_are_validated(theta_open, theta_close, field):
    with pytest.raises(ParameterError) as info:
        PolynomialCam([1e-3], theta_open, theta_close, allow_discontinuity=True)
    assert info.value.field == field and "[rad]" in str(info.value)


def test_polynomial_cam_rejects_non_finite_coefficients():
    with pytest.raises(ParameterError) as info:
        PolynomialCam([1e-3, float("nan")], -1.0, 1.0, allow_discontinuity=True)
    assert "coefficients[1]" in str(info.value)


def test_symmetric_polynomial_cam_is_the_documented_formula():
    """s = L (1 - x^2)^3 (1 + a1 x^2 + a2 x^4), x = theta / beta; tolerance 1e-12 of L."""
    a1, a2 = 1.35, 1.4
    cam = symmetric_polynomial_cam(LIFT, BETA, (a1, a2))
    theta = np.linspace(-BETA, BETA, 201)
    x = theta / BETA
    np.testing.assert_allclose(cam.lift(theta), LIFT * (1 - x**2) ** 3 * (1 + a1 * x**2 + a2 * x**4),
                               rtol=0, atol=1e-12 * LIFT)
    plain = symmetric_polynomial_cam(LIFT, BETA)
    for value, expected in zip(plain.derivatives(theta), hand_cam(theta), strict=True):
        np.testing.assert_allclose(value, expected, rtol=0, atol=1e-12 * np.abs(expected).max())


@pytest.mark.parametrize("kwargs, field", [
    (dict(lift=0.0, half_event_angle=1.0), "lift"),
    (dict(lift=-1e-3, half_event_angle=1.0), "lift"),
    (dict(lift=1e-3, half_event_angle=math.pi), "half_event_angle"),
    (dict(lift=1e-3, half_event_angle=0.0), "half_event_angle"),
    (dict(lift=float("inf"), half_event_angle=1.0), "lift"),
])
def test_symmetric_polynomial_cam_input_checks(kwargs, field):
    with pytest.raises(ParameterError) as info:
        symmetric_polynomial_cam(**kwargs)
    assert info.value.field == field


# --- DwellRiseReturnCam with constant-velocity ramps -----------------------------------------------------

THETA_OPEN, THETA_CLOSE = -1.2, 1.0
RAMP_HEIGHT, RAMP_LENGTH = 0.2e-3, 0.15  # [m], [rad]


@pytest.fixture(params=["3-4-5", "4-5-6-7"])
def ramp_cam(request):
    return DwellRiseReturnCam(8.0e-3, THETA_OPEN, THETA_CLOSE, request.param,
                              ramp_height=RAMP_HEIGHT, ramp_length=RAMP_LENGTH)


def test_ramps_have_constant_velocity(ramp_cam):
    """On each ramp s' = +-h/l, s'' = 0 and s is linear from zero (tolerance 1e-15 m/rad, round-off)."""
    speed = RAMP_HEIGHT / RAMP_LENGTH
    opening = np.linspace(THETA_OPEN, THETA_OPEN + RAMP_LENGTH, 40, endpoint=False)
    s, ds, d2s = ramp_cam.derivatives(opening)
    np.testing.assert_allclose(ds, speed, rtol=1e-14)
    np.testing.assert_array_equal(d2s, 0.0)
    np.testing.assert_allclose(s, speed * (opening - THETA_OPEN), rtol=0, atol=1e-15)
    closing = np.linspace(THETA_CLOSE, THETA_CLOSE - RAMP_LENGTH, 40, endpoint=False)
    s, ds, d2s = ramp_cam.derivatives(closing)
    np.testing.assert_allclose(ds, -speed, rtol=1e-14)
    np.testing.assert_array_equal(d2s, 0.0)
    np.testing.assert_allclose(s, speed * (THETA_CLOSE - closing), rtol=0, atol=1e-15)


@pytest.mark.parametrize("junction", [THETA_OPEN + RAMP_LENGTH, THETA_CLOSE - RAMP_LENGTH])
def test_ramp_joins_main_event_with_continuous_s_ds_d2s(ramp_cam, junction):
    """Across the ramp/main-event junction, with h = 1e-5 rad:

    s continuous (jump < 1e-12 m); one-sided differences of s on both sides both equal the ramp speed
    (to 1e-9 m/rad: s'' = 0 on both sides, so the error is O(h^2 s''')); the second difference
    (s(j+h) - 2 s(j) + s(j-h))/h^2, which would show half of any jump in s'', is < 1e-4 m/rad^2 while
    max |s''| ~ 0.05 m/rad^2; and s'' from each side -> 0.
    """
    h = 1e-5
    speed = math.copysign(RAMP_HEIGHT / RAMP_LENGTH, -junction)
    points = np.array([junction - h, junction, junction + h])
    s, ds, d2s = ramp_cam.derivatives(points)
    assert abs(s[1] - RAMP_HEIGHT) < 1e-12
    assert abs(s[2] - s[0]) < 2 * h * abs(speed) + 1e-12
    assert (s[1] - s[0]) / h == pytest.approx(speed, abs=1e-9)
    assert (s[2] - s[1]) / h == pytest.approx(speed, abs=1e-9)
    assert np.abs(ds - speed).max() < 1e-6
    assert abs((s[2] - 2 * s[1] + s[0]) / h**2) < 1e-4
    assert np.abs(d2s).max() < 1e-5
    assert np.abs(ramp_cam.derivatives(np.linspace(-1.2, 1.0, 2001))[2]).max() > 1e-2  # the bound above is tight


def test_ramp_cam_peak_equals_lift_and_starts_from_base_circle(ramp_cam):
    assert ramp_cam.max_lift == pytest.approx(8.0e-3, rel=1e-12)
    s, ds, _ = ramp_cam.derivatives(np.array([0.0]))
    assert s[0] == pytest.approx(8.0e-3, rel=1e-14) and abs(ds[0]) < 1e-12
    s, ds, _ = ramp_cam.derivatives(np.array([THETA_OPEN - 1e-9, THETA_OPEN, THETA_CLOSE, THETA_CLOSE + 1e-9]))
    np.testing.assert_allclose(s, 0.0, rtol=0, atol=1e-15)
    assert ds[0] == 0.0 and ds[3] == 0.0  # base circle; the documented velocity step is inside the lash
    lift = ramp_cam.lift(np.linspace(THETA_OPEN, THETA_CLOSE, 4001))
    assert lift.min() >= -1e-15
    rise = lift[: np.argmax(lift) + 1]
    assert np.all(np.diff(rise) >= -1e-15)  # monotone rise, no overshoot


@pytest.mark.parametrize("kwargs, field", [
    (dict(ramp_height=0.2e-3), "ramp_height/ramp_length"),
    (dict(ramp_length=0.1), "ramp_height/ramp_length"),
    (dict(ramp_height=4.0e-3, ramp_length=0.1), "ramp_height"),
    (dict(ramp_height=0.2e-3, ramp_length=0.5), "ramp_length"),
    (dict(ramp_height=-0.1e-3, ramp_length=0.1), "ramp_height"),
    (dict(law="3-4-6"), "law"),
    (dict(lift=0.0), "lift"),
    (dict(theta_open=0.2), "theta_open"),
])
def test_dwell_rise_return_input_checks(kwargs, field):
    arguments = dict(lift=8.0e-3, theta_open=THETA_OPEN, theta_close=THETA_CLOSE) | kwargs
    with pytest.raises(ParameterError) as info:
        DwellRiseReturnCam(**arguments)
    assert info.value.field == field


def test_unknown_law_suggests_best_matches():
    with pytest.raises(ParameterError, match="best matches: 3-4-5"):
        DwellRiseReturnCam(8.0e-3, -1.0, 1.0, "3-4-6")


# --- LiftTableCam contract -------------------------------------------------------------------------------


def _table(points=720):
    angle = np.linspace(-math.pi, math.pi, points, endpoint=False)
    return angle, symmetric_polynomial_cam(LIFT, BETA, (1.35, 1.4)).lift(angle)


def test_lift_table_derivatives_are_consistent_and_periodic():
    """s' and s'' of the series against central differences of its own s (h = 1e-4 rad; tolerance 1e-6
    of the peaks), and periodicity in 2 pi (1e-12 of the peaks)."""
    angle, lift = _table()
    cam = LiftTableCam(angle, lift, harmonics=40)
    theta = np.linspace(-math.pi, math.pi, 501)
    s, ds, d2s = cam.derivatives(theta)
    h = 1e-4
    s_plus, s_minus = cam.lift(theta + h), cam.lift(theta - h)
    np.testing.assert_allclose((s_plus - s_minus) / (2 * h), ds, rtol=0, atol=1e-6 * np.abs(ds).max())
    np.testing.assert_allclose((s_plus - 2 * s + s_minus) / h**2, d2s, rtol=0, atol=1e-6 * np.abs(d2s).max())
    for shifted, base in zip(cam.derivatives(theta + 2 * math.pi), (s, ds, d2s), strict=True):
        np.testing.assert_allclose(shifted, base, rtol=0, atol=1e-12 * np.abs(base).max())
    assert cam.fit_residual_rms < 1e-3 * LIFT


@pytest.mark.parametrize("angle, lift, harmonics, field", [
    (np.linspace(-1, 1, 20), np.zeros(21), 5, "lift"),
    (np.linspace(1, -1, 20), np.zeros(20), 5, "angle"),
    (np.linspace(-1, 4, 20), np.zeros(20), 5, "angle"),
    (np.linspace(-1, 1, 20), np.full(20, np.nan), 5, "lift[0]"),
    (np.linspace(-1, 1, 20), np.zeros(20), 0, "harmonics"),
    (np.linspace(-1, 1, 20), np.zeros(20), 100, "harmonics"),
    (np.linspace(-1, 1, 4), np.zeros(4), 1, "angle"),
])
def test_lift_table_input_checks(angle, lift, harmonics, field):
    with pytest.raises(ParameterError) as info:
        LiftTableCam(angle, lift, harmonics)
    assert info.value.field == field


# --- fit_polynomial_cam ----------------------------------------------------------------------------------


@pytest.mark.parametrize("degree", [10, 12])
def test_fit_polynomial_cam_recovers_polynomial_cam_exactly(degree):
    """A degree-10 cam tabulated at 181 event points (plus junk outside the event, which must be ignored) is
    recovered by a fit of degree >= 10: s, s', s'' to 1e-10 of their peaks (conditioning of the basis)."""
    original = symmetric_polynomial_cam(LIFT, BETA, (1.35, 1.4))
    angle = np.linspace(-math.pi, math.pi, 361)
    lift = np.where(np.abs(angle) <= BETA, original.lift(angle), 1.0)
    fitted = fit_polynomial_cam(angle, lift, degree, -BETA, BETA)
    assert isinstance(fitted, PolynomialCam)
    theta = np.linspace(-BETA, BETA, 1001)
    for got, expected in zip(fitted.derivatives(theta), original.derivatives(theta), strict=True):
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-10 * np.abs(expected).max())


def test_fit_polynomial_cam_recovers_asymmetric_cam():
    """s = A (t - t_o)^3 (t_c - t)^3 (1 + 0.3 t) on [-0.9, 1.2] (degree 7) is recovered by a degree-8 fit to 1e-10."""
    t_o, t_c, amplitude = -0.9, 1.2, 0.02
    npoly = np.polynomial.polynomial
    coefficients = npoly.polymul(npoly.polypow([-t_o, 1.0], 3),
                                 npoly.polymul(npoly.polypow([t_c, -1.0], 3), [amplitude, 0.3 * amplitude]))
    original = PolynomialCam(coefficients, t_o, t_c)
    angle = np.linspace(t_o, t_c, 150)
    fitted = fit_polynomial_cam(angle, original.lift(angle), 8, t_o, t_c)
    theta = np.linspace(t_o, t_c, 501)
    for got, expected in zip(fitted.derivatives(theta), original.derivatives(theta), strict=True):
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-10 * np.abs(expected).max())


def test_fit_polynomial_cam_with_too_low_degree_is_not_exact():
    """Control for the exactness test: degree 6 cannot represent the degree-10 cam (error > 1e-3 of L)."""
    original = symmetric_polynomial_cam(LIFT, BETA, (1.35, 1.4))
    angle = np.linspace(-BETA, BETA, 181)
    fitted = fit_polynomial_cam(angle, original.lift(angle), 6, -BETA, BETA)
    assert np.abs(fitted.lift(angle) - original.lift(angle)).max() > 1e-3 * LIFT
    s, ds, d2s = fitted.derivatives(np.array([-BETA, BETA]))
    assert np.abs(s).max() < 1e-15 and np.abs(ds).max() < 1e-13 and np.abs(d2s).max() < 1e-11  # ends still matched


@pytest.mark.parametrize("degree", [5, 31])
def test_fit_polynomial_cam_degree_range(degree):
    angle = np.linspace(-1, 1, 50)
    with pytest.raises(ParameterError) as info:
        fit_polynomial_cam(angle, np.zeros(50), degree, -1.0, 1.0)
    assert info.value.field == "degree" and "6 .. 30" in str(info.value)


# --- flat follower: undercut ------------------------------------------------------------------------------


def test_undercut_raises_naming_the_angle():
    """A cam with s''(0) = -6 L / beta^2 = -0.14 m/rad^2 on rb = 2 mm undercuts; the error names the first angle."""
    cam = symmetric_polynomial_cam(LIFT, 0.5)
    rb = 2.0e-3
    theta = np.linspace(-0.5, 0.5, 1001)
    s, _, d2s = hand_cam(theta, 0.5)
    first_bad = theta[np.flatnonzero(rb + s + d2s <= 0)[0]]
    with pytest.raises(ParameterError) as info:
        flat_follower_kinematics(cam, theta, rb, 100.0)
    message = str(info.value)
    assert "Rc" in message and "[m]" in message and "> 0" in message
    found = re.search(r"cam angle (-?\d+\.\d+) rad \((-?\d+\.\d+) deg\)", message)
    assert found is not None, message
    assert float(found.group(1)) == pytest.approx(first_bad, abs=1e-5)
    assert float(found.group(2)) == pytest.approx(math.degrees(first_bad), abs=1e-2)
    with pytest.raises(ParameterError, match="undercut"):
        check_no_undercut(cam, rb)
    unchecked = flat_follower_kinematics(cam, theta, rb, 100.0, check_undercut=False)
    assert unchecked.radius_of_curvature.min() < 0
    check_no_undercut(cam, 0.15)  # a large base circle does not undercut


@pytest.mark.parametrize("base_radius, cam_speed, field", [
    (0.0, 10.0, "base_radius"), (-1e-3, 10.0, "base_radius"), (float("nan"), 10.0, "base_radius"),
    (0.01, float("inf"), "cam_speed"), (0.01, float("nan"), "cam_speed"),
])
def test_flat_follower_input_checks(poly_cam, base_radius, cam_speed, field):
    with pytest.raises(ParameterError) as info:
        flat_follower_kinematics(poly_cam, np.zeros(3), base_radius, cam_speed)
    assert info.value.field == field


# --- helpers ----------------------------------------------------------------------------------------------


def test_wrap_angle_maps_to_half_open_interval():
    theta = np.array([0.0, math.pi, -math.pi, 1.5 * math.pi, -1.5 * math.pi, 7.0, 100.0])
    wrapped = wrap_angle(theta)
    assert np.all((wrapped >= -math.pi) & (wrapped < math.pi))
    np.testing.assert_allclose(np.cos(wrapped), np.cos(theta), atol=1e-12)
    np.testing.assert_allclose(np.sin(wrapped), np.sin(theta), atol=1e-12)
    assert wrapped[1] == pytest.approx(-math.pi) and wrapped[3] == pytest.approx(-0.5 * math.pi)
