"""Engine registry: names, fresh copies, the documented numbers of each variant, and the two-mass lumping."""

import dataclasses
import math

import numpy as np
import pytest

from contact.errors import ParameterError
from vtmodel import engines
from vtmodel.cam import flat_follower_kinematics, reversal_angles
from vtmodel.parameters import EngineParameters


def test_available_lists_sorted_names_including_default():
    names = engines.available()
    assert isinstance(names, tuple) and len(names) >= 3
    assert list(names) == sorted(names)
    assert {"gx160_ohv", "gx160_two_mass", "ohc_bucket"} <= set(names)
    assert engines.DEFAULT in names


@pytest.mark.parametrize("name", engines.available())
def test_get_returns_fresh_equal_parameter_sets(name):
    first, second = engines.get(name), engines.get(name)
    assert isinstance(first, EngineParameters)
    assert first is not second and first.cam.law is not second.cam.law
    assert first.to_dict() == second.to_dict()
    # Mutating one copy's (mutable) cam coefficients must not leak into the next get().
    law, law_second = first.cam.law, second.cam.law
    law, law_second = getattr(law, "main", law), getattr(law_second, "main", law_second)
    law.coefficients[0] += 1.0
    fresh = engines.get(name).cam.law
    np.testing.assert_array_equal(getattr(fresh, "main", fresh).coefficients, law_second.coefficients)


def test_get_without_name_is_the_default():
    assert engines.get().to_dict() == engines.get(engines.DEFAULT).to_dict()


@pytest.mark.parametrize("name", engines.available())
def test_registered_name_is_the_parameter_set_name(name):
    assert engines.get(name).name == name


@pytest.mark.parametrize("bad, hint", [("gx160_ohc", "gx160_ohv"), ("ohc-bucket", "ohc_bucket")])
def test_unknown_name_suggests_best_matches(bad, hint):
    with pytest.raises(ParameterError) as info:
        engines.get(bad)
    message = str(info.value)
    assert "engine name" in message and repr(bad) in message
    assert "best matches:" in message and hint in message
    for name in engines.available():
        assert name in message  # the allowed list


# --- the documented numbers (module docstring, gx160_cam docstring, sources) ---------------------------------


def _kinematics(engine, points=26001):
    theta = np.linspace(-math.pi, math.pi, points)
    return theta, flat_follower_kinematics(engine.cam.law, theta, engine.cam.base_radius,
                                           engine.operating_point.cam_speed)


def test_default_engine_reversal_angles_are_the_documented_ones():
    """Module docstring: reversals at +-36.2 deg camshaft = +-72.4 deg crank (paper: 'around +-70 deg').

    Band +-(30..45) deg camshaft; documented value 36.23 deg to 0.01 deg; crank angle 2x to 0.5 deg.
    """
    engine = engines.get()
    roots = np.degrees(reversal_angles(engine.cam.law, engine.cam.base_radius))
    assert roots.size == 2
    low, high = roots
    assert -45.0 <= low <= -30.0 and 30.0 <= high <= 45.0
    assert high == pytest.approx(36.23, abs=0.01) and low == pytest.approx(-36.23, abs=0.01)
    assert 2 * high == pytest.approx(72.4, abs=0.5)


def test_default_cam_documented_shape():
    """gx160_cam docstring: main event 5.75 mm over +-65 deg with ramps to +-79 deg, peak lift 6.13 mm, rb = 12 mm,
    minimum Rc 3.39 mm at the nose, peak flank acceleration 32 mm/rad^2 and nose deceleration -15 mm/rad^2
    (tolerances: last quoted digit, +-0.5)."""
    engine = engines.get()
    assert engine.cam.base_radius == 12.0e-3
    assert engine.cam.law.event_angles() == pytest.approx((-math.radians(79.0), math.radians(79.0)), rel=1e-12)
    assert engine.cam.law.main.event_angles() == pytest.approx((-math.radians(65.0), math.radians(65.0)), rel=1e-15)
    assert engine.cam.law.max_lift == pytest.approx(6.13e-3, abs=0.005e-3)
    theta, kin = _kinematics(engine)
    radius = kin.radius_of_curvature
    assert radius.min() > 0.0
    assert radius.min() * 1e3 == pytest.approx(3.39, abs=0.005)
    assert abs(theta[np.argmin(radius)]) < math.radians(0.1)  # at the nose
    d2s = engine.cam.law.derivatives(theta)[2] * 1e3  # [mm/rad^2]
    assert d2s.max() == pytest.approx(32.0, abs=0.5)
    assert d2s.min() == pytest.approx(-15.0, abs=0.5)
    assert engine.operating_point.engine_speed_rpm == pytest.approx(3600.0)


def test_bucket_engine_documented_shape():
    """ohc_bucket sources: minimum Rc 4.05 mm, reversals +-33.8 deg cam, peak lift 8.05 mm, event +-82 deg."""
    engine = engines.get("ohc_bucket")
    assert engine.layout == "bucket" and engine.pushrod is None and engine.rocker is None
    assert engine.cam.law.max_lift == pytest.approx(8.05e-3, abs=0.005e-3)
    assert engine.cam.law.event_angles() == pytest.approx((-math.radians(82.0), math.radians(82.0)), rel=1e-12)
    _, kin = _kinematics(engine)
    assert kin.radius_of_curvature.min() * 1e3 == pytest.approx(4.05, abs=0.005)
    roots = np.degrees(reversal_angles(engine.cam.law, engine.cam.base_radius))
    np.testing.assert_allclose(roots, [-33.84, 33.84], atol=0.01)


@pytest.mark.parametrize("name", engines.available())
def test_every_engine_has_positive_curvature_and_paper_roughness(name):
    """No undercut anywhere on the lobe; composite roughness 0.2 um (paper); every source note is (key, text)."""
    engine = engines.get(name)
    _, kin = _kinematics(engine)
    assert kin.radius_of_curvature.min() > 0.0
    assert engine.surfaces.roughness == pytest.approx(0.2e-6, rel=1e-15)
    assert all(len(pair) == 2 and all(isinstance(item, str) and item for item in pair) for pair in engine.sources)


# --- lumped two-mass chain --------------------------------------------------------------------------------


def test_lumped_two_mass_conserves_equivalent_mass_and_series_stiffness():
    """lumped_two_mass docstring: m1 = tappet + pushrod + (I/2)/a^2, m2 = valve + (I/2)/b^2, so the rocker's
    kinetic energy I phi'^2 / 2 is kept: (m1 - m_t - m_p) a^2 + (m2 - m_v) b^2 = I; and the whole chain's
    pushrod-side equivalent mass m1 + r^2 m2 = m_t + m_p + I/a^2 + r^2 m_v.  Link: 1/k = r^2/k_p + 1/k_r."""
    engine = engines.get("gx160_ohv")
    lumped = engines.lumped_two_mass(engine)
    rocker, pushrod = engine.rocker, engine.pushrod
    a, b, inertia = rocker.pushrod_arm, rocker.valve_arm, rocker.inertia
    r = b / a
    m1, m2 = lumped.tappet.mass, lumped.valve.mass
    mt, mp, mv = engine.tappet.mass, pushrod.mass, engine.valve.mass
    assert (m1 - mt - mp) * a**2 + (m2 - mv) * b**2 == pytest.approx(inertia, rel=1e-12)
    assert m1 - mt - mp == pytest.approx((m2 - mv) * r**2, rel=1e-12)  # split evenly
    assert m1 + r**2 * m2 == pytest.approx(mt + mp + inertia / a**2 + r**2 * mv, rel=1e-12)
    assert lumped.rocker.stiffness == pytest.approx(1.0 / (r**2 / pushrod.stiffness + 1.0 / rocker.stiffness),
                                                   rel=1e-12)
    assert lumped.rocker.damping == pytest.approx(1.0 / (r**2 / pushrod.damping + 1.0 / rocker.damping), rel=1e-12)
    assert lumped.rocker.ratio == pytest.approx(r, rel=1e-15) and lumped.rocker.inertia == 0.0
    assert lumped.layout == "two_mass" and lumped.pushrod is None
    # Everything else is carried over unchanged.
    for name in ("cam", "spring", "seat", "cam_contact", "surfaces", "lubricant", "operating_point"):
        assert getattr(lumped, name) == getattr(engine, name), name
    assert dataclasses.replace(lumped.valve, mass=mv) == engine.valve
    assert dataclasses.replace(lumped.tappet, mass=mt) == engine.tappet


def test_registered_two_mass_engine_is_the_lumped_default():
    lumped = engines.lumped_two_mass(engines.get("gx160_ohv"), name="gx160_two_mass")
    assert engines.get("gx160_two_mass").to_dict() == lumped.to_dict()


def test_lumping_needs_a_pushrod_engine():
    with pytest.raises(ParameterError) as info:
        engines.lumped_two_mass(engines.get("ohc_bucket"))
    assert info.value.field == "engine.layout" and "pushrod" in str(info.value)
