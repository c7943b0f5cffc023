"""Unit tests of vtmodel.results: the container, HDF5 round trip and event detection."""


import numpy as np
import pytest

from contact.errors import ParameterError, SimulationError
from vtmodel.results import REQUIRED, Results, SeparationEvent, detect_events, load_results
from vtmodel.separations import SeparationThresholds


def synthetic(n=50, **extra):
    time = np.linspace(0.0, 0.01, n)
    channels = {name: np.sin(time * (i + 1) * 100.0) for i, name in enumerate(REQUIRED)}
    channels["time"] = time
    channels.update(extra)
    units = {name: "m" for name in channels}
    units["time"] = "s"
    return channels, units


def test_results_expose_channels_as_attributes_and_check_them():
    channels, units = synthetic()
    results = Results(channels, units, [], {"a": 1})
    assert np.array_equal(results.valve_lift, channels["valve_lift"])
    assert len(results) == 50
    with pytest.raises(AttributeError):
        _ = results.no_such_channel
    with pytest.raises(ParameterError, match="valve_lif"):
        results.channel("valve_lif")


def test_missing_required_channel_or_unit_is_rejected():
    channels, units = synthetic()
    del channels["seat_force"]
    with pytest.raises(ParameterError, match="seat_force"):
        Results(channels, units)
    channels, units = synthetic(extra_channel=np.zeros(50))
    del units["extra_channel"]
    with pytest.raises(ParameterError, match="extra_channel"):
        Results(channels, units)


def test_nan_never_reaches_a_results_object():
    channels, units = synthetic()
    channels["valve_velocity"][7] = np.nan
    with pytest.raises(SimulationError, match="valve_velocity"):
        Results(channels, units)


def test_save_load_round_trip_without_exudyn(tmp_path):
    channels, units = synthetic(flag=np.arange(50, dtype=np.int8))
    units["flag"] = "1"
    events = [SeparationEvent("valve_float", -0.1, 0.2, 0.001, 0.003, 1e-4, True)]
    results = Results(channels, units, events, {"parameters": {"x": (1, 2)}, "versions": {"numpy": np.__version__}})
    path = tmp_path / "r.h5"
    results.save(path)
    loaded = load_results(path)
    assert loaded == results
    assert loaded.flag.dtype == np.int8
    assert loaded.events[0].duration == pytest.approx(0.002)
    import h5py

    with h5py.File(path) as handle:
        assert handle["channels/time"].attrs["unit"] == "s"
        assert handle.attrs["format"] == "valvetrain-results"


def test_load_rejects_foreign_files(tmp_path):
    import h5py

    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as handle:
        handle.attrs["format"] = "something-else"
    with pytest.raises(ParameterError, match="format"):
        load_results(path)


def test_detect_events_finds_jump_float_bounce_with_interpolated_angles():
    time = np.linspace(0.0, 1.0, 1001)
    angle = time * 2.0
    zero = np.zeros_like(time)
    cam_gap = np.where((time > 0.2) & (time < 0.3), 1e-5, -1e-6)
    valve = np.where((time > 0.1) & (time < 0.6), 5e-3, -1e-6)
    valve[(time > 0.7) & (time < 0.75)] = 2e-5  # lifts again while not driven: valve bounce
    kinematic = np.where((time > 0.1) & (time < 0.6), 4.7e-3, -1e-4)  # valve 0.3 mm ahead: float
    events = detect_events(time, angle, cam_gap, zero - 1e-6, valve, kinematic, SeparationThresholds())
    kinds = [e.kind for e in events]
    assert kinds == ["valve_float", "follower_jump", "valve_bounce"]
    jump = events[1]
    assert jump.start_angle == pytest.approx(0.4, abs=0.003) and jump.end_angle == pytest.approx(0.6, abs=0.003)
    assert events[2].max_gap == pytest.approx(2e-5)
    assert all(e.ended for e in events) and {e.valve_state for e in events} == {"off_seat"}


def test_unfinished_separation_is_marked():
    time = np.linspace(0.0, 1.0, 101)
    gap = np.where(time > 0.5, 1e-5, -1e-6)
    events = detect_events(time, time, gap, -np.ones_like(time), -np.ones_like(time) * 1e-6,
                           -np.ones_like(time), SeparationThresholds(float_lead=1e-4))
    assert len(events) == 1 and not events[0].ended and events[0].end_time == 1.0
    assert events[0].kind == "base_circle_hop" and events[0].valve_state == "seated"


def test_seating_velocity_is_interpolated_at_the_landing():
    channels, units = synthetic(100)
    time = channels["time"]
    channels["valve_lift"] = 1e-3 - 0.5 * time  # crosses zero at t = 2 ms
    channels["valve_velocity"] = -0.5 - 10.0 * time
    results = Results(channels, units)
    assert results.valve_seating_velocity == pytest.approx(-0.5 - 10.0 * 0.002, rel=1e-9)
