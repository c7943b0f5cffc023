"""Parameter dataclasses: validation on construction, errors that name field/unit/range, SI conversions."""

import dataclasses
import json
import math

import numpy as np
import pytest

import contact
import vtmodel
from contact.asperity import Surfaces
from contact.errors import ParameterError
from contact.rheology import Lubricant
from vtmodel import engines
from vtmodel.cam import DwellRiseReturnCam, LiftTableCam, symmetric_polynomial_cam
from vtmodel.parameters import (
    CamContactParameters,
    CamParameters,
    Material,
    OperatingPoint,
    PushrodParameters,
    RockerParameters,
    SeatParameters,
    TappetParameters,
    ValveParameters,
    ValveSpringParameters,
    reduced_modulus,
)

NAN, INF = float("nan"), float("inf")


def _bases():
    """One valid instance of every parameter dataclass (from the default engine)."""
    engine = engines.get()
    return {
        Material: engine.tappet.material,
        CamParameters: engine.cam,
        TappetParameters: engine.tappet,
        PushrodParameters: engine.pushrod,
        RockerParameters: engine.rocker,
        ValveParameters: engine.valve,
        ValveSpringParameters: engine.spring,
        SeatParameters: engine.seat,
        CamContactParameters: engine.cam_contact,
        OperatingPoint: engine.operating_point,
        Lubricant: engine.lubricant,
        Surfaces: engine.surfaces,
    }


BASES = _bases()


def _interval(cls, name, unit, low, high, *, low_open=False, high_open=False):
    """Rows for a field allowed in [low, high]: NaN, +-inf, below, above and any open end are rejected."""
    below = low - 1.0 if low == 0.0 else low / 10.0
    bad = [NAN, INF, -INF, below, -abs(high), high * 10.0]
    if low_open:
        bad.append(low)
    if high_open:
        bad.append(high)
    return [(cls, name, unit, value, (f"{low:g}", f"{high:g}")) for value in bad]


def _positive(cls, name, unit):
    return [(cls, name, unit, value, ("> 0",)) for value in (NAN, INF, -INF, 0.0, -1.0)]


def _non_negative(cls, name, unit):
    return [(cls, name, unit, value, (">= 0",)) for value in (NAN, INF, -INF, -1e-9, -1.0)]


CASES = (
    _interval(Material, "youngs_modulus", "Pa", 1e8, 1.2e12)
    + _interval(Material, "poisson_ratio", "-", 0.0, 0.5, high_open=True)
    + _interval(Material, "density", "kg/m^3", 100.0, 25000.0)
    + _interval(CamParameters, "base_radius", "m", 1e-3, 0.2)
    + _interval(CamParameters, "width", "m", 1e-3, 0.1)
    + _interval(TappetParameters, "mass", "kg", 1e-4, 2.0)
    + _interval(TappetParameters, "bore_friction_coefficient", "-", 0.0, 1.0)
    + _positive(TappetParameters, "bore_length", "m")
    + _interval(PushrodParameters, "mass", "kg", 1e-4, 2.0)
    + _interval(PushrodParameters, "stiffness", "N/m", 1e4, 1e11)
    + _interval(PushrodParameters, "damping", "N s/m", 0.0, 1e5)
    + _interval(RockerParameters, "inertia", "kg m^2", 0.0, 1e-2)
    + _interval(RockerParameters, "pushrod_arm", "m", 1e-3, 0.2)
    + _interval(RockerParameters, "valve_arm", "m", 1e-3, 0.2)
    + _interval(RockerParameters, "stiffness", "N/m", 1e4, 1e11)
    + _interval(RockerParameters, "damping", "N s/m", 0.0, 1e5)
    + _interval(ValveParameters, "mass", "kg", 1e-4, 2.0)
    + _interval(ValveParameters, "lash", "m", 0.0, 2e-3)
    + _interval(ValveParameters, "stem_stiffness", "N/m", 1e4, 1e11)
    + _interval(ValveParameters, "stem_damping", "N s/m", 0.0, 1e5)
    + _interval(ValveSpringParameters, "stiffness", "N/m", 100.0, 1e7)
    + _interval(ValveSpringParameters, "preload", "N", 0.0, 5000.0)
    + _interval(ValveSpringParameters, "mass", "kg", 0.0, 1.0)
    + _interval(ValveSpringParameters, "damping", "N s/m", 0.0, 1e4)
    + _interval(SeatParameters, "stiffness", "N/m", 1e5, 1e11)
    + _interval(SeatParameters, "damping", "N s/m", 0.0, 1e5)
    + _interval(CamContactParameters, "local_stiffness", "N/m", 1e5, 1e11)
    + _interval(CamContactParameters, "damping", "N s/m", 0.0, 1e5)
    + _interval(OperatingPoint, "cam_speed", "rad/s", 0.0, 2000.0, low_open=True)
    + _interval(OperatingPoint, "oil_temperature", "K", 200.0, 500.0)
    + _interval(Lubricant, "eta0", "Pa s", 1e-5, 10.0, low_open=True)
    + _interval(Lubricant, "alpha", "1/Pa", 0.0, 1e-7)
    + _interval(Lubricant, "rho0", "kg/m^3", 100.0, 3000.0)
    + _positive(Lubricant, "eyring_stress", "Pa")
    + _interval(Lubricant, "limiting_shear_slope", "-", 0.0, 1.0)
    + _interval(Lubricant, "inlet_temperature", "K", 200.0, 600.0)
    + _interval(Lubricant, "temperature_viscosity_coefficient", "1/K", 0.0, 0.2)
    + _interval(Lubricant, "limiting_shear_temperature_coefficient", "1/K", 0.0, 0.2)
    + _interval(Lubricant, "thermal_conductivity", "W/m/K", 0.01, 10.0)
    + _interval(Surfaces, "roughness", "m", 0.0, 1e-4, low_open=True)
    + _positive(Surfaces, "asperity_density", "1/m^2")
    + _positive(Surfaces, "asperity_radius", "m")
    + _non_negative(Surfaces, "boundary_shear_strength", "Pa")
    + _interval(Surfaces, "boundary_pressure_coefficient", "-", 0.0, 1.0)
)


def _case_id(case):
    cls, name, _, value, _ = case
    return f"{cls.__name__}.{name}={value:g}"


@pytest.mark.parametrize("case", CASES, ids=[_case_id(c) for c in CASES])
def test_invalid_value_is_rejected_naming_field_unit_and_range(case):
    """dataclasses.replace re-runs __post_init__, so this also proves that sweeps re-validate."""
    cls, name, unit, value, allowed = case
    with pytest.raises(ParameterError) as info:
        dataclasses.replace(BASES[cls], **{name: value})
    message = str(info.value)
    assert info.value.field == f"{cls.__name__}.{name}"
    assert f"{cls.__name__}.{name}" in message
    assert f"[{unit}]" in message
    assert "allowed:" in message
    if not math.isfinite(value):
        assert "finite" in message, message  # a NaN / inf is told it must be finite (the range is not repeated)
        return
    for fragment in allowed:
        assert fragment in message, (fragment, message)


def test_every_numeric_field_is_covered():
    """Guard on the table above: every float field of every dataclass has rejection cases."""
    covered = {(cls, name) for cls, name, *_ in CASES}
    for cls, base in BASES.items():
        for f in dataclasses.fields(cls):
            if isinstance(getattr(base, f.name), float):
                assert (cls, f.name) in covered, f"{cls.__name__}.{f.name}"


@pytest.mark.parametrize("value", ["abc", None, True, [1.0, 2.0], object()])
def test_non_numbers_are_rejected(value):
    with pytest.raises(ParameterError, match=r"TappetParameters\.mass"):
        dataclasses.replace(BASES[TappetParameters], mass=value)


def test_numeric_strings_are_rejected_at_construction():
    with pytest.raises(ParameterError, match="Material.youngs_modulus"):
        Material(youngs_modulus="206e9", poisson_ratio=0.3)


def test_dataclasses_are_frozen_and_replace_revalidates():
    point = OperatingPoint(cam_speed=100.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        point.cam_speed = 200.0
    assert dataclasses.replace(point, cam_speed=200.0).cam_speed == 200.0
    with pytest.raises(ParameterError, match="OperatingPoint.cam_speed"):
        dataclasses.replace(point, cam_speed=-200.0)


def test_parameter_error_is_shared_and_a_value_error():
    assert vtmodel.ParameterError is contact.ParameterError is ParameterError
    assert issubclass(ParameterError, ValueError)
    error = ParameterError("Thing.length", -1.0, "m", "> 0", "because")
    assert (error.field, error.value, error.unit, error.allowed) == ("Thing.length", -1.0, "m", "> 0")
    assert str(error) == "Thing.length = -1.0 [m] is invalid; allowed: > 0 (because)"
    with pytest.raises(ValueError):
        OperatingPoint(cam_speed=NAN)


# --- conversions ------------------------------------------------------------------------------------------


def test_operating_point_from_engine_rpm_is_half_the_crank_speed():
    """3600 engine rpm = 3600 * 2 pi / 60 rad/s of crank; the camshaft turns at half: 3600 pi / 60 rad/s."""
    point = OperatingPoint.from_engine_rpm(3600.0)
    assert point.cam_speed == pytest.approx(3600.0 * math.pi / 60.0, rel=1e-15)
    assert point.cam_speed == pytest.approx(188.49555921538757, rel=1e-12)
    assert point.engine_speed_rpm == pytest.approx(3600.0, rel=1e-15)
    assert OperatingPoint.from_engine_rpm(1400.0, oil_temperature=330.0).oil_temperature == 330.0


@pytest.mark.parametrize("rpm", [0.0, -100.0, NAN, INF, 40000.0])
def test_operating_point_from_engine_rpm_rejects_bad_speed(rpm):
    with pytest.raises(ParameterError) as info:
        OperatingPoint.from_engine_rpm(rpm)
    assert info.value.field == "engine_speed_rpm" and "[rpm]" in str(info.value)


def test_reduced_modulus_steel_steel():
    """E' = 2 E* = 2 / (2 (1 - nu^2) / E) = E / (1 - nu^2) for identical materials."""
    steel = Material(youngs_modulus=206e9, poisson_ratio=0.3)
    assert reduced_modulus(steel, steel) == pytest.approx(206e9 / (1 - 0.3**2), rel=1e-14)


def test_reduced_modulus_dissimilar_pair_and_symmetry():
    iron = Material(youngs_modulus=170e9, poisson_ratio=0.26, density=7200.0)
    steel = Material(youngs_modulus=206e9, poisson_ratio=0.3)
    expected = 2.0 / ((1 - 0.26**2) / 170e9 + (1 - 0.3**2) / 206e9)
    assert reduced_modulus(iron, steel) == pytest.approx(expected, rel=1e-14)
    assert reduced_modulus(steel, iron) == pytest.approx(expected, rel=1e-14)
    engine = engines.get()
    assert engine.reduced_modulus == pytest.approx(expected, rel=1e-14)  # cast-iron lobe on a steel tappet


def test_with_engine_speed_copies_and_converts():
    engine = engines.get()
    slow = engine.with_engine_speed(1400.0)
    assert slow.operating_point.cam_speed == pytest.approx(1400.0 * math.pi / 60.0, rel=1e-15)
    assert slow.operating_point.oil_temperature == engine.operating_point.oil_temperature
    assert engine.operating_point.cam_speed == pytest.approx(3600.0 * math.pi / 60.0, rel=1e-15)
    assert slow.cam is engine.cam and slow.tappet == engine.tappet
    with pytest.raises(ParameterError, match="engine_speed_rpm"):
        engine.with_engine_speed(-1.0)


# --- to_dict --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", engines.available())
def test_to_dict_is_json_serialisable(name):
    engine = engines.get(name)
    data = json.loads(json.dumps(engine.to_dict(), allow_nan=False))
    assert data["__type__"] == "EngineParameters" and data["name"] == engine.name
    assert data["operating_point"]["cam_speed"] == engine.operating_point.cam_speed
    assert data["lubricant"]["eta0"] == engine.lubricant.eta0
    assert data["surfaces"]["roughness"] == engine.surfaces.roughness
    law, law_data = engine.cam.law, data["cam"]["law"]
    if law_data["__type__"] == "RampedCam":  # the polynomial main event sits inside the ramped law
        law, law_data = law.main, law_data["main"]
    assert law_data["__type__"] == "PolynomialCam"
    np.testing.assert_array_equal(law_data["coefficients"], law.coefficients)
    assert [list(pair) for pair in engine.sources] == data["sources"]


@pytest.mark.parametrize("law", [
    DwellRiseReturnCam(5.0e-3, -1.3, 1.3, "4-5-6-7", ramp_height=0.1e-3, ramp_length=0.1),
    LiftTableCam(np.linspace(-math.pi, math.pi, 360, endpoint=False),
                 symmetric_polynomial_cam(5.0e-3, 1.2).lift(np.linspace(-math.pi, math.pi, 360, endpoint=False)),
                 harmonics=40),
], ids=["dwell_rise_return", "lift_table"])
def test_to_dict_of_other_cam_laws_is_json_serialisable(law):
    engine = engines.get()
    engine = dataclasses.replace(engine, cam=dataclasses.replace(engine.cam, law=law, base_radius=0.03))
    data = json.loads(json.dumps(engine.to_dict(), allow_nan=False))
    assert data["cam"]["law"]["__type__"] == type(law).__name__
    assert data["cam"]["law"]["theta_open"] == law.theta_open


def test_to_dict_of_lift_table_law_is_reproducible_and_complete():
    angle = np.linspace(-math.pi, math.pi, 360, endpoint=False)
    lift = symmetric_polynomial_cam(5.0e-3, 1.2).lift(angle)
    engine = engines.get()

    def law_dict():
        law = LiftTableCam(angle, lift, harmonics=40)
        cam = dataclasses.replace(engine.cam, law=law, base_radius=0.03)
        return dataclasses.replace(engine, cam=cam).to_dict()["cam"]["law"]

    first = law_dict()
    assert first == law_dict()
    assert any(isinstance(value, list) and len(value) >= 2 * 40 + 1 for value in first.values())


# --- cross-field checks ------------------------------------------------------------------------------------


def test_cam_parameters_reject_undercut_and_wrong_types():
    engine = engines.get()
    sharp = symmetric_polynomial_cam(6.0e-3, 0.5)  # s''(0) = -0.144 m/rad^2
    with pytest.raises(ParameterError, match="undercut"):
        dataclasses.replace(engine.cam, law=sharp, base_radius=5.0e-3)
    with pytest.raises(ParameterError, match="CamParameters.law"):
        dataclasses.replace(engine.cam, law=lambda theta: 0.0)
    with pytest.raises(ParameterError, match="CamParameters.material"):
        dataclasses.replace(engine.cam, material=206e9)


def test_rocker_ratio_and_its_range():
    rocker = RockerParameters(inertia=3.6e-6, pushrod_arm=0.018, valve_arm=0.020, stiffness=1e7, damping=10.0)
    assert rocker.ratio == pytest.approx(0.020 / 0.018, rel=1e-15)
    assert rocker.equivalent_mass_pushrod_side == pytest.approx(3.6e-6 / 0.018**2, rel=1e-15)
    with pytest.raises(ParameterError) as info:
        dataclasses.replace(rocker, valve_arm=0.1)
    assert "rocker ratio" in info.value.field and "0.5, 3" in str(info.value)


def test_engine_layout_consistency():
    engine = engines.get()
    with pytest.raises(ParameterError, match="best matches: pushrod"):
        dataclasses.replace(engine, layout="push_rod")
    with pytest.raises(ParameterError, match="EngineParameters.pushrod/rocker"):
        dataclasses.replace(engine, rocker=None)
    with pytest.raises(ParameterError, match="EngineParameters.pushrod/rocker"):
        dataclasses.replace(engine, layout="two_mass")  # keeps its pushrod
    with pytest.raises(ParameterError, match="EngineParameters.pushrod/rocker"):
        dataclasses.replace(engine, layout="bucket")
    with pytest.raises(ParameterError, match="EngineParameters.lash_location"):
        dataclasses.replace(engine, lash_location="tappet")
    with pytest.raises(ParameterError, match=r"EngineParameters\.spring"):
        dataclasses.replace(engine, spring=engine.seat)


def test_lubricant_and_surface_choices():
    lubricant = BASES[Lubricant]
    with pytest.raises(ParameterError, match="best matches: roelands"):
        dataclasses.replace(lubricant, viscosity="roeland")
    with pytest.raises(ParameterError, match="Lubricant.shear_law"):
        dataclasses.replace(lubricant, shear_law="plastic")
    with pytest.raises(ParameterError, match="Lubricant.compressible"):
        dataclasses.replace(lubricant, compressible=1)
    with pytest.raises(ParameterError, match=r"zeta beta sigma"):
        dataclasses.replace(BASES[Surfaces], asperity_density=1.0e12)  # zeta beta sigma = 40
