"""Physics checks of the chain: quasi-static kinematics, energy conservation, valve float onset.

Sources: the lever/series-spring kinematics of a valve train (Norton 2009, Cam Design and
Manufacturing Handbook, ch. 10: valve lift = r (tappet lift - lash) minus the elastic
deflection under the spring load); conservation of mechanical energy in an undamped elastic
system (all contact laws here are elastic when their damping is zero); the quasi-static float
criterion (Norton 2009, ch. 10: the train leaves the cam where the spring force falls below
the effective mass times the commanded deceleration).  Tolerances are stated in each test.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

import vtmodel
from vtmodel import engines


def series(a, b):
    return a * b / (a + b)


@pytest.mark.validation
@pytest.mark.slow
def test_at_low_speed_tappet_follows_cam_and_valve_lift_is_ratio_times_tappet_lift_less_lash_and_deflections():
    params = engines.get()
    results = vtmodel.simulate(params, engine_speed_rpm=300.0, revolutions=175.0 / 360.0,
                               start_angle=math.radians(-85.0))
    r = params.rocker_ratio
    open_ = results.valve_lift > 0.5e-3
    assert open_.sum() > 500
    # the tappet stays on the cam (within the Hertz + local approach, < 3 um at these loads)
    assert np.all(results.cam_contact_closed[open_] == 1)
    gap = results.cam_lift[open_] - results.tappet_lift[open_]
    assert np.all(gap > 0.0) and gap.max() < 3e-6
    assert not results.events_of("follower_jump") or all(
        e.end_angle < math.radians(-60.0) or e.start_angle > math.radians(70.0)
        for e in results.events_of("follower_jump"))
    # quasi-static elastic deflection: pushrod (carries r F) and rocker + stem in series (carry F)
    force = results.tip_contact_force[open_]
    k_tip = series(params.rocker.stiffness, params.valve.stem_stiffness)
    deflection = r * (r * force / params.pushrod.stiffness) + force / k_tip
    predicted = r * results.tappet_lift[open_] - params.valve.lash - deflection
    assert deflection.max() > 10e-6  # the deflection is not negligible against the tolerance below
    np.testing.assert_allclose(results.valve_lift[open_], predicted, rtol=0, atol=1e-6)
    # and, once the lash take-up rattle has died out, the tip force is the spring force (inertia < 1 %)
    settled = results.valve_lift > 4.0e-3
    np.testing.assert_allclose(results.tip_contact_force[settled], results.spring_force[settled], rtol=0.01)


def _undamped(params):
    return replace(
        params,
        pushrod=replace(params.pushrod, damping=0.0), rocker=replace(params.rocker, damping=0.0),
        valve=replace(params.valve, stem_damping=0.0), spring=replace(params.spring, damping=0.0),
        seat=replace(params.seat, damping=0.0), cam_contact=replace(params.cam_contact, damping=0.0))


def mechanical_energy(params, results):
    """Kinetic + elastic energy [J] from the results arrays (physical coordinates, no gravity)."""
    rocker, pushrod, valve, spring, seat = params.rocker, params.pushrod, params.valve, params.spring, params.seat
    r = rocker.ratio
    z_t, z_p, z_r, z_v = (results.tappet_lift, results.pushrod_displacement, results.rocker_displacement,
                          results.valve_lift)
    kinetic = 0.5 * (params.tappet.mass * results.tappet_velocity ** 2
                     + pushrod.mass * results.pushrod_velocity ** 2
                     + rocker.inertia / rocker.pushrod_arm ** 2 * results.rocker_velocity ** 2
                     + (valve.mass + spring.mass / 3.0) * results.valve_velocity ** 2)
    z_rest = -spring.preload / seat.stiffness
    k_tip = series(rocker.stiffness, valve.stem_stiffness)
    elastic = (pushrod.stiffness * ((z_t - z_p) ** 2 + (z_p - z_r) ** 2)
               + 0.5 * k_tip * np.maximum(r * z_r - z_v - valve.lash, 0.0) ** 2
               + 0.5 * seat.stiffness * np.maximum(-z_v, 0.0) ** 2
               + spring.preload * (z_v - z_rest) + 0.5 * spring.stiffness * (z_v - z_rest) ** 2)
    # Hertz + local compliance: potential = Q delta - integral_0^Q delta(q) dq
    force = results.cam_contact_force
    approach = results.cam_lift - z_t
    coefficient = 1.36 * (2.0 / params.reduced_modulus) ** 0.9 / params.cam.width ** 0.8
    k_local = params.cam_contact.local_stiffness
    contact = np.where(approach > 0.0,
                       force * approach - (force ** 2 / (2 * k_local) + coefficient * force ** 1.9 / 1.9), 0.0)
    return kinetic + elastic + contact


@pytest.mark.validation
def test_undamped_free_vibration_conserves_energy():
    """Tolerance: drift below 5e-4 of the energy over 40 ms with ~25 contact impacts (default DOPRI5, rtol 1e-7,
    step bound 2 / omega_max), and below 2e-6 at rtol 1e-10 (the integrator converges).

    Measured 3.6e-4 at the default (5.4e-5 with a 0.02 deg step bound), 2.3e-5 at rtol 1e-8, 3e-7 to 4e-7 at
    rtol 1e-10.  At rtol 1e-9 the drift scatters from 0.9e-6 to 5.6e-6 with where the steps fall against the
    contact kinks (rtol 0.8e-9 to 1.2e-9, or a 1e-11 change of the Hertz force), too close to a 5e-6 bound.
    """
    params = _undamped(engines.get())
    # on the base circle the cam is a fixed flat: throw the tappet side up into the lash and the valve
    start_velocity = np.array([0.6, 0.6, 0.6, 0.0])
    # no oil: the squeeze film and the bore's oil dissipate, like the contact damping set to zero above
    dry = {"contact_options": {"separated_film": False}, "bore_damping": 0.0}
    results = vtmodel.simulate(params, engine_speed_rpm=600.0, revolutions=0.12, gravity=0.0,
                               initial_velocities=start_velocity, **dry)
    assert np.all(results.cam_lift == 0.0)
    assert results.valve_lift.max() > 20e-6  # the valve is knocked off its seat
    assert results.cam_contact_closed.sum() > 0 and results.tip_contact_closed.sum() > 0
    energy = mechanical_energy(params, results)
    drift = np.max(np.abs(energy - energy[0])) / energy[0]
    assert drift < 5e-4, f"energy drift {drift:.2e}"
    tight = vtmodel.simulate(params, engine_speed_rpm=600.0, revolutions=0.12, gravity=0.0,
                             initial_velocities=start_velocity, tolerance=1e-10, **dry)
    energy = mechanical_energy(params, tight)
    drift = np.max(np.abs(energy - energy[0])) / energy[0]
    assert drift < 2e-6, f"energy drift {drift:.2e} at rtol 1e-10"


def quasi_static_float_speed(params):
    """Engine speed [rpm] where spring force = effective mass x commanded deceleration (valve side)."""
    r = params.rocker_ratio
    mass = (params.valve.mass + params.spring.mass / 3.0
            + (params.tappet.mass + params.pushrod.mass + params.rocker.equivalent_mass_pushrod_side) / r ** 2)
    theta = np.linspace(-1.0, 1.0, 4001)
    s, _, d2s = params.cam.law.derivatives(theta)
    decelerating = (d2s < 0.0) & (s > params.valve.lash)
    spring_force = params.spring.preload + params.spring.stiffness * r * (s - params.valve.lash)
    cam_speed_squared = spring_force[decelerating] / (mass * r * -d2s[decelerating])
    return math.sqrt(cam_speed_squared.min()) * 60.0 / math.pi


@pytest.mark.validation
@pytest.mark.slow
def test_default_engine_valve_floats_at_high_speed_and_the_onset_is_detected_near_the_quasi_static_estimate():
    """Onset within -15 % / +5 % of the quasi-static estimate (dynamics lower it, never raise it much)."""
    params = engines.get()
    estimate = quasi_static_float_speed(params)
    assert 5000.0 < estimate < 9000.0

    def floats(rpm):
        results = vtmodel.simulate(params, engine_speed_rpm=rpm, revolutions=230.0 / 360.0,
                                   start_angle=math.radians(-85.0))
        return results.events_of("valve_float"), results

    below, rated = floats(3600.0)
    assert not below
    speeds = estimate * np.array([0.85, 0.90, 0.95, 1.00, 1.05])
    onset = None
    for rpm in speeds:
        events, results = floats(rpm)
        if events:
            onset = rpm
            break
    assert onset is not None, "no valve float up to 1.05 x the quasi-static float speed"
    assert onset > 0.85 * estimate
    event = events[0]
    assert event.kind == "valve_float" and event.end_angle > event.start_angle
    # the float ends with a hard landing: the seating velocity exceeds the rated-speed one
    assert abs(results.valve_seating_velocity) > abs(rated.valve_seating_velocity)
