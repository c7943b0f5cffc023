"""Unit tests of vtmodel.results: the container, HDF5 round trip and event detection."""

import json

import numpy as np
import pytest

from contact.errors import ParameterError, ResultsFileError, SimulationError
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
    with pytest.raises(ResultsFileError, match="format"):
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


# --- integrity of results files ------------------------------------------------------------------------------


def saved(tmp_path, n=2000, name="r.h5", **metadata):
    channels, units = synthetic(n)
    results = Results(channels, units, [SeparationEvent("valve_float", -0.1, 0.2, 0.001, 0.003, 1e-4, True)],
                      {"run_id": "ab" * 16, **metadata},
                      fields={"x": np.linspace(0, 1e-3, 64), "time": np.arange(3.0), "pressure": np.ones((3, 64))},
                      field_units={"x": "m", "time": "s", "pressure": "Pa"})
    path = tmp_path / name
    results.save(path)
    return results, path


def test_results_file_error_is_the_named_error_of_the_api():
    import pickle

    import vtmodel
    import vtmodel.results
    from contact.errors import ValveTrainError

    assert vtmodel.ResultsFileError is vtmodel.results.ResultsFileError is ResultsFileError
    assert issubclass(ResultsFileError, ValveTrainError)
    error = pickle.loads(pickle.dumps(ResultsFileError("a.h5", "is empty")))
    assert (error.path, error.problem, str(error)) == ("a.h5", "is empty", "a.h5: is empty")


def test_every_dataset_carries_a_fletcher32_checksum(tmp_path):
    import h5py

    _, path = saved(tmp_path)
    with h5py.File(path) as handle:
        datasets = []
        handle.visititems(lambda name, node: datasets.append(node) if isinstance(node, h5py.Dataset) else None)
        assert len(datasets) == len(REQUIRED) + 3
        assert all(d.fletcher32 and d.chunks for d in datasets)
        assert handle.attrs["run_id"] == "ab" * 16 and len(handle.attrs["header_sha256"]) == 64


def rewrite(path, change):
    import h5py

    with h5py.File(path, "a") as handle:
        change(handle)


def huge_channel(handle):
    del handle["channels/valve_lift"]
    handle["channels"].create_dataset("valve_lift", shape=(3_750_000_000,), dtype="f8", chunks=(1 << 16,),
                                      fletcher32=True)  # 30 GB declared, no chunk written


def string_channel(handle):
    del handle["channels/valve_lift"]
    handle["channels"].create_dataset("valve_lift", data=np.array([b"a"] * 2000))
    handle["channels/valve_lift"].attrs["unit"] = "m"


def two_d_channel(handle):
    del handle["channels/valve_lift"]
    handle["channels"].create_dataset("valve_lift", data=np.zeros((2000, 2)), fletcher32=True)


def nan_channel(handle):
    handle["channels/valve_lift"][5] = np.nan


def unchecked_channel(handle):
    del handle["channels/valve_lift"]
    handle["channels"].create_dataset("valve_lift", data=np.zeros(2000))


@pytest.mark.parametrize("change, problem", [
    (lambda h: h.attrs.__setitem__("metadata_json", "{bad json"), "not valid JSON"),
    (lambda h: h.attrs.__setitem__("metadata_json", "[1, 2]"), "not a dict"),
    (lambda h: h.attrs.__setitem__("metadata_json", '{"run_id": "' + "ab" * 16 + '", "x": 2}'), "checksum"),
    (lambda h: h.attrs.__setitem__("format_version", 99), "not supported"),
    (lambda h: h.attrs.__setitem__("format_version", "one"), "not an integer"),
    (lambda h: h.__delitem__("channels"), "no group 'channels'"),
    (lambda h: h.__delitem__("events"), "no group 'events'"),
    (lambda h: h["channels"].attrs.__setitem__("order", '["time", "nothere"]'), "missing"),
    (lambda h: h["events"].attrs.__setitem__("json", '[{"kind": 1}]'), "event 0"),
    (lambda h: h.attrs.__delitem__("header_sha256"), "header_sha256"),
    (huge_channel, "declares shape"),
    (string_channel, "not numbers"),
    (two_d_channel, "dimensions"),
    (nan_channel, "non-finite"),
    (unchecked_channel, "no Fletcher32"),
])
def test_a_damaged_or_inconsistent_file_gets_the_named_error(tmp_path, change, problem):
    _, path = saved(tmp_path)
    rewrite(path, change)
    with pytest.raises(ResultsFileError, match=problem) as caught:
        load_results(path)
    assert str(path) in str(caught.value)


def test_small_file_declaring_a_huge_dataset_is_refused_before_reading(tmp_path, monkeypatch):
    import h5py

    _, path = saved(tmp_path)
    rewrite(path, huge_channel)
    assert path.stat().st_size < 1_000_000
    read = []
    monkeypatch.setattr(h5py.Dataset, "__getitem__", lambda self, key: read.append(self.name) or np.zeros(1))
    with pytest.raises(ResultsFileError, match="more than a"):
        load_results(path)
    assert "/channels/valve_lift" not in read


@pytest.mark.parametrize("content, problem", [
    (None, "no such file"),
    (b"", "empty"),
    (b"time,valve_lift\n0,0\n", "not an HDF5 file"),
])
def test_missing_empty_and_foreign_files_get_the_named_error(tmp_path, content, problem):
    path = tmp_path / "r.h5"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(ResultsFileError, match=problem):
        load_results(path)
    with pytest.raises(ResultsFileError, match="folder"):
        load_results(tmp_path)


def test_another_programs_hdf5_file_gets_the_named_error(tmp_path):
    import h5py

    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as handle:
        handle["data"] = np.arange(10.0)
    with pytest.raises(ResultsFileError, match="not a valvetrain results file"):
        load_results(path)


def test_every_truncation_gets_the_named_error(tmp_path):
    _, path = saved(tmp_path)
    content = path.read_bytes()
    cut = tmp_path / "cut.h5"
    for length in np.linspace(1, len(content) - 1, 40).astype(int):
        cut.write_bytes(content[:length])
        with pytest.raises(ResultsFileError, match=r"cut\.h5"):
            load_results(cut)


def test_flipped_bytes_raise_or_change_nothing(tmp_path):
    """2000 flipped bytes anywhere: the checksums catch them, or the flips hit unused bytes (then equal)."""
    original, path = saved(tmp_path, n=20000)
    content = np.frombuffer(path.read_bytes(), dtype=np.uint8)
    rng = np.random.default_rng(2024)
    damaged = tmp_path / "damaged.h5"
    caught = 0
    for _ in range(12):
        copy = content.copy()
        positions = rng.choice(copy.size, size=2000, replace=False)
        copy[positions] ^= rng.integers(1, 256, size=2000, dtype=np.uint8)
        damaged.write_bytes(copy.tobytes())
        try:
            loaded = load_results(damaged)
        except ResultsFileError:
            caught += 1
        else:
            assert loaded == original
    assert caught == 12
    channel_bytes = content.copy()  # a single flipped byte inside the channel data is caught as well
    channel_bytes[content.size // 2] ^= 0x01
    damaged.write_bytes(channel_bytes.tobytes())
    with pytest.raises(ResultsFileError):
        load_results(damaged)


def test_nothing_non_finite_or_impossible_reaches_a_file(tmp_path):
    results, path = saved(tmp_path)
    before = path.read_bytes()
    results.valve_lift[3] = np.inf  # arrays are mutable after the checks of the constructor
    with pytest.raises(SimulationError, match="valve_lift"):
        results.save(path)
    results.valve_lift[3] = 0.0
    results.time[7] = results.time[6]
    with pytest.raises(SimulationError, match="does not increase"):
        results.save(path)
    results.time[7] = 0.5 * (results.time[6] + results.time[8])
    results.metadata["bad"] = float("nan")
    with pytest.raises(ParameterError, match="metadata"):
        results.save(path)
    del results.metadata["bad"]
    results.events.append(SeparationEvent("valve_float", 0.0, float("nan"), 0.0, 0.0, 0.0))
    with pytest.raises(SimulationError, match="non-finite"):
        results.save(path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.h5"]
    channels, units = synthetic()
    channels["valve_lift"] = np.array(["a"] * 50)
    with pytest.raises(ParameterError, match="real numbers"):
        Results(channels, units)


def test_save_into_a_folder_or_a_missing_folder_is_refused(tmp_path):
    results, _ = saved(tmp_path)
    with pytest.raises(ParameterError, match="not a folder"):
        results.save(tmp_path)
    with pytest.raises(ParameterError, match="existing folder"):
        results.save(tmp_path / "no" / "r.h5")


def test_an_error_during_save_keeps_the_old_file(tmp_path, monkeypatch):
    import h5py

    results, path = saved(tmp_path)
    before = path.read_bytes()

    def broken(self, *args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(h5py.Group, "create_dataset", broken)
    with pytest.raises(OSError, match="disk full"):
        results.save(path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.h5"]


def test_version_1_files_without_checksums_still_load(tmp_path):
    import json

    import h5py

    channels, units = synthetic()
    path = tmp_path / "v1.h5"
    with h5py.File(path, "w") as handle:  # the layout of format version 1
        handle.attrs["format"] = "valvetrain-results"
        handle.attrs["format_version"] = 1
        handle.attrs["metadata_json"] = json.dumps({"engine": "x"})
        group = handle.create_group("channels")
        group.attrs["order"] = json.dumps(list(channels))
        for name, values in channels.items():
            group.create_dataset(name, data=values).attrs["unit"] = units[name]
        handle.create_group("events").attrs["json"] = "[]"
    loaded = load_results(path)
    assert loaded == Results(channels, units, [], {"engine": "x"}) and loaded.source == path


KILLED_WRITER = """
import sys, types
root, path, version = sys.argv[1], sys.argv[2], int(sys.argv[3])
package = types.ModuleType("vtmodel")  # vtmodel.results without the package's Exudyn import: a fast start
package.__path__ = [root + "/vtmodel"]
sys.modules["vtmodel"] = package
sys.path.insert(0, root)
import numpy as np
from vtmodel.results import REQUIRED, Results
n = 250_000
channels = {name: np.full(n, float(version)) for name in REQUIRED}
channels["time"] = np.arange(n, dtype=float)
results = Results(channels, {name: "m" for name in channels}, [], {"version": version})
print("ready", flush=True)
while True:
    results.save(path)
"""


def test_a_writer_killed_mid_save_leaves_the_old_or_the_new_file(tmp_path):
    """SIGKILL at random moments of repeated saves (9 channels x 250 000 samples) over a valid file."""
    import os
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    if os.name == "nt":
        pytest.skip("SIGKILL is POSIX")
    root = str(Path(__file__).resolve().parents[2])
    path = tmp_path / "r.h5"
    rng = np.random.default_rng(11)
    stale, previous = 0, None
    for trial in range(5):
        writer = subprocess.Popen([sys.executable, "-c", KILLED_WRITER, root, str(path), str(trial + 1)],
                                  stdout=subprocess.PIPE, text=True)
        assert writer.stdout.readline().strip() == "ready"
        deadline = time.monotonic() + 20.0
        while not list(tmp_path.glob(".r.*.tmp.h5")) and time.monotonic() < deadline:
            time.sleep(0.002)  # until a save is under way
        time.sleep(float(rng.uniform(0.0, 0.05)))
        writer.send_signal(signal.SIGKILL)
        writer.wait()
        writer.stdout.close()
        if path.exists() or previous is not None:
            loaded = load_results(path)  # raises ResultsFileError on a partial file
            assert loaded.metadata["version"] in (previous, trial + 1)  # the old file or the new one
            assert np.all(loaded.valve_lift == loaded.metadata["version"])
            previous = loaded.metadata["version"]
        left = [p for p in tmp_path.iterdir() if p.name != "r.h5"]
        stale += bool(left)
        for extra in left:  # a killed writer leaves at most its temporary file
            assert extra.name.startswith(".r.") and extra.name.endswith(".tmp.h5")
            extra.unlink()
    assert stale > 0, "no kill fell inside a save: the test did not exercise an interrupted write"


def test_a_dataset_declared_but_never_written_is_refused(tmp_path):
    def unwritten(handle):
        del handle["channels/valve_lift"]
        handle["channels"].create_dataset("valve_lift", shape=(2000,), dtype="f8", fletcher32=True)
        handle["channels/valve_lift"].attrs["unit"] = "m"

    _, path = saved(tmp_path)
    rewrite(path, unwritten)
    with pytest.raises(ResultsFileError, match="never written"):
        load_results(path)


def test_many_datasets_declaring_more_than_the_file_in_all_are_refused(tmp_path):
    def many(handle):
        order = json.loads(handle["channels"].attrs["order"])
        size = path.stat().st_size
        for index in range(40):
            name = f"extra_{index}"
            handle["channels"].create_dataset(name, shape=(size // 10,), dtype="f8", chunks=(4096,), fletcher32=True)
            order.append(name)
        handle["channels"].attrs["order"] = json.dumps(order)

    _, path = saved(tmp_path)
    rewrite(path, many)
    with pytest.raises(ResultsFileError, match="declare"):
        load_results(path)


def test_an_attribute_declared_as_an_array_is_refused_before_reading(tmp_path):
    _, path = saved(tmp_path)
    rewrite(path, lambda h: h.attrs.__setitem__("metadata_json", np.array([b"{}"] * 4)))
    with pytest.raises(ResultsFileError, match="not a single text"):
        load_results(path)


def test_camshaft_torque_does_the_work_of_the_normal_force_on_the_follower():
    """Power balance of a flat follower (docs/physics.md section 3): T omega = F_n ds/dt without friction, so
    over the opening flank the integral of T over the cam angle equals the work of F_n over the lift
    (trapezoid rule on 20001 samples, 1e-5); the friction part is F_f times the face distance r_b + s."""
    from vtmodel import engines
    from vtmodel.results import cam_channels, camshaft_torques

    params = engines.get()
    time = np.linspace(0.0, 2 * np.pi / 100.0, 20001)
    theta, s, ds, _ = cam_channels(params.cam.law, -np.pi, 100.0, time)
    normal = 500.0 + 2e6 * s  # any force profile
    torque, _ = camshaft_torques(normal, np.zeros_like(s), ds, s, 0.018)
    rising = slice(None, int(np.argmax(s)) + 1)
    work_cam = np.trapezoid(torque[rising], theta[rising])
    work_follower = np.trapezoid(normal[rising] * np.gradient(s, theta)[rising], theta[rising])
    exact = 500.0 * s.max() + 1e6 * s.max() ** 2  # the integral of F_n ds from 0 to the peak lift
    assert work_cam == pytest.approx(exact, rel=1e-5) and work_follower == pytest.approx(exact, rel=1e-4)
    _, friction_torque = camshaft_torques(normal, np.full_like(s, 30.0), ds, s, 0.018)
    np.testing.assert_allclose(friction_torque, 30.0 * (0.018 + s), rtol=1e-15)


@pytest.mark.parametrize("value", [0.0, -1.0e-8])
def test_a_film_channel_that_is_not_positive_is_refused(value, tmp_path):
    """A film thickness of 0 or below never reaches a Results object or a results file; a separation may be
    negative (rough surfaces interpenetrating) in its own channel."""
    film = np.full(50, 5e-8)
    channels, units = synthetic(film_thickness_min=film, film_thickness_central=film.copy(),
                                separation_min=np.full(50, -1e-8))
    results = Results(channels, units)
    path = tmp_path / "run.h5"
    results.save(path)
    assert load_results(path).separation_min.min() == -1e-8
    for name in ("film_thickness_min", "film_thickness_central"):
        bad = dict(channels)
        bad[name] = film.copy()
        bad[name][7] = value
        with pytest.raises(SimulationError, match=f"{name}.*sample 7.*positive"):
            Results(bad, units)
