"""The Exudyn chain against an independent scipy integration of the same equations (physics.md section 2).

The reference is written here, in physical coordinates with the rocker ratio as a lever
(the package refers the valve side to the pushrod side instead), with the Hertz line-contact
force interpolated from a dense table of the Palmgren compliance delta(Q) (the package solves
it by Newton), the cam lift and its slope interpolated linearly in tables of the cam law every
0.0005 deg, looked up by bisection (the package uses quintic Hermite interpolation every 0.05 deg) and scipy's adaptive
DOP853 at rtol 1e-10.
Tolerance: 1 % of the peak of each compared signal (issue 4), over the whole valve event
including the lash take-up impact, the seat landing and its bounces.
"""

import bisect
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import vtmodel
from vtmodel import engines

GRAVITY = 9.81


def hertz_force_table(params):
    """Q(delta) from delta = Q / k_local + 1.36 (2 Q / E')^0.9 / B^0.8 (Harris & Kotzalas 2007, eq. 6.44).

    Tabulated on 20001 log-spaced forces 1e-6 ... 1e5 N and inverted by interpolation in log-log.
    """
    k_local = params.cam_contact.local_stiffness
    coefficient = 1.36 * (2.0 / params.reduced_modulus) ** 0.9 / params.cam.width ** 0.8
    forces = np.logspace(-6.0, 5.0, 20001)
    approaches = forces / k_local + coefficient * forces ** 0.9
    log_q, log_d = np.log(forces).tolist(), np.log(approaches).tolist()
    check = brentq(lambda q: q / k_local + coefficient * q ** 0.9 - approaches[7777], 0.0, 1e6, xtol=1e-15)
    assert check == pytest.approx(forces[7777], rel=1e-9)

    def force(approach):
        if approach <= 0.0:
            return 0.0
        return math.exp(interpolate(math.log(approach), log_d, log_q))

    return force


def interpolate(x, xs, ys):
    """Linear interpolation in increasing lists (scalar, clamped at the ends)."""
    i = bisect.bisect_right(xs, x)
    if i <= 0:
        return ys[0]
    if i >= len(xs):
        return ys[-1]
    w = (x - xs[i - 1]) / (xs[i] - xs[i - 1])
    return ys[i - 1] + w * (ys[i] - ys[i - 1])


def series(a, b):
    return a * b / (a + b) if a > 0 and b > 0 else 0.0


def pushrod_chain_rhs(params, omega, start_angle):
    """Right-hand side of the pushrod chain in physical coordinates z = (tappet, pushrod, rocker cup, valve)."""
    cam = params.cam.law
    rocker, pushrod, valve, spring, seat = params.rocker, params.pushrod, params.valve, params.spring, params.seat
    r = rocker.ratio
    masses = np.array([params.tappet.mass, pushrod.mass, rocker.inertia / rocker.pushrod_arm ** 2,
                       valve.mass + spring.mass / 3.0])
    k_tip = series(rocker.stiffness, valve.stem_stiffness)
    c_tip = series(rocker.damping, valve.stem_damping)
    z_rest = -spring.preload / seat.stiffness
    c_cam = params.cam_contact.damping
    hertz_force = hertz_force_table(params)
    table_angle = np.linspace(-math.pi, math.pi, 720001)
    table_lift, table_slope, _ = cam.derivatives(table_angle)
    table_angle, table_lift, table_slope = table_angle.tolist(), table_lift.tolist(), table_slope.tolist()

    def lift(theta):
        """s and ds/dtheta of the cam, theta within [-pi, pi]."""
        return interpolate(theta, table_angle, table_lift), interpolate(theta, table_angle, table_slope)

    def rhs(t, y):
        z, w = y[:4], y[4:]
        s, ds = lift(start_angle + omega * t)
        approach = s - z[0]
        cam_force = 0.0
        if approach > 0.0:
            cam_force = max(hertz_force(approach) + c_cam * (omega * ds - w[0]), 0.0)
        lower = 2 * pushrod.stiffness * (z[0] - z[1]) + 2 * pushrod.damping * (w[0] - w[1])
        upper = 2 * pushrod.stiffness * (z[1] - z[2]) + 2 * pushrod.damping * (w[1] - w[2])
        closure = r * z[2] - z[3] - valve.lash
        tip = max(k_tip * closure + c_tip * (r * w[2] - w[3]), 0.0) if closure > 0.0 else 0.0
        spring_force = spring.preload + spring.stiffness * (z[3] - z_rest) + spring.damping * w[3]
        seat_force = max(-seat.stiffness * z[3] - seat.damping * w[3], 0.0) if z[3] < 0.0 else 0.0
        forces = np.array([cam_force - lower - masses[0] * GRAVITY,
                           lower - upper - masses[1] * GRAVITY,
                           upper - r * tip,
                           tip - spring_force + seat_force])
        return np.concatenate([w, forces / masses])

    return rhs, z_rest


@pytest.mark.validation
@pytest.mark.slow
def test_exudyn_chain_agrees_with_independent_solve_ivp_within_one_percent():
    params = engines.get()
    rpm = 3000.0
    omega = rpm * math.pi / 60.0
    start = math.radians(-85.0)
    revolutions = 175.0 / 360.0
    # the reference writes the dry chain: no oil in the open cam-tappet gap, none in the tappet bore
    results = vtmodel.simulate(params, engine_speed_rpm=rpm, revolutions=revolutions, start_angle=start,
                               contact_options={"separated_film": False}, bore_damping=0.0)
    rhs, z_rest = pushrod_chain_rhs(params, omega, start)
    y0 = np.zeros(8)
    y0[3] = z_rest
    reference = solve_ivp(rhs, (0.0, results.time[-1]), y0, method="DOP853", rtol=1e-10, atol=1e-13,
                          t_eval=results.time, max_step=1e-5)
    assert reference.success
    tappet, valve = reference.y[0], reference.y[3]
    assert results.valve_lift.max() > 6e-3  # the event is inside the compared window
    assert results.valve_seated[-1] == 1 and np.any(results.valve_seated[results.cam_angle > 0.5] == 1)
    compared = (("tappet_lift", results.tappet_lift, tappet), ("valve_lift", results.valve_lift, valve),
                ("tappet_velocity", results.tappet_velocity, reference.y[4]),
                ("valve_velocity", results.valve_velocity, reference.y[7]))
    for name, mine, theirs in compared:
        error = np.max(np.abs(mine - theirs)) / np.max(np.abs(theirs))
        assert error < 0.01, f"{name}: max error {error:.2%} of the peak"
