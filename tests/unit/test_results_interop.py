"""The results file's CF units and dimension scales, pandas/xarray routes, and older files (vtmodel.results_file)."""

import json

import numpy as np
import pytest

from contact.errors import ResultsFileError
from vtmodel.results import REQUIRED, Results, load_results


def synthetic(n=40):
    time = np.linspace(0.0, 0.01, n)
    channels = {name: np.cos(time * (i + 1) * 300.0) for i, name in enumerate(REQUIRED)}
    channels["time"] = time
    channels["cam_angle"] = -np.pi + 100.0 * time
    units = {name: "m" for name in channels}
    units.update(time="s", cam_angle="rad", cam_contact_force="N", seat_force="N")
    steps = [5, 9, 20]
    fields = {"x": np.linspace(-1e-4, 1e-4, 7), "time": time[steps], "cam_angle": channels["cam_angle"][steps],
              "pressure": np.ones((3, 7)) * 1e8, "stress_depth": np.linspace(0.0, 1e-4, 4),
              "stress_tau1_max_at_depth": np.array([1e7, 3e7, 2e7, 1e7]), "stress_tau1_depth": np.full(3, 5e-5)}
    field_units = {"x": "m", "time": "s", "cam_angle": "rad", "pressure": "Pa", "stress_depth": "m",
                   "stress_tau1_max_at_depth": "Pa", "stress_tau1_depth": "m"}
    return Results(channels, units, [], {"run_id": "ab" * 16}, fields, field_units)


def test_every_dataset_has_cf_units_and_the_old_unit_and_time_is_a_dimension_scale(tmp_path):
    import h5py

    results = synthetic()
    path = tmp_path / "r.h5"
    results.save(path)
    with h5py.File(path) as handle:
        assert handle.attrs["format_version"] == 3
        for group in ("channels", "fields"):
            for name, dataset in handle[group].items():
                assert dataset.attrs["units"] == dataset.attrs["unit"] == (results.units if group == "channels"
                                                                           else results.field_units)[name]
        time = handle["channels/time"]
        assert time.is_scale
        for name in results.channel_names:
            if name != "time":
                assert handle["channels"][name].dims[0][0] == time
        assert handle["channels/valve_lift"].attrs["coordinates"] == "cam_angle"
        assert handle["fields/pressure"].dims[1][0] == handle["fields/x"]
        assert handle["fields/stress_tau1_max_at_depth"].dims[0][0] == handle["fields/stress_depth"]
    assert load_results(path) == results


def test_dataframe_and_xarray_in_one_line(tmp_path):
    pytest.importorskip("pandas")
    xarray = pytest.importorskip("xarray")
    results = synthetic()
    path = tmp_path / "r.h5"
    results.save(path)
    frame = load_results(path).to_dataframe()
    assert list(frame.columns) == list(results.channel_names[1:])
    np.testing.assert_array_equal(frame.index.to_numpy(), results.time)
    assert frame.attrs["units"]["cam_contact_force"] == "N"
    memory = load_results(path).to_xarray()
    with xarray.open_dataset(path, engine="h5netcdf", group="channels") as data:
        assert set(data.data_vars) == set(memory.data_vars)
        for name in memory.data_vars:
            np.testing.assert_array_equal(data[name].values, memory[name].values)
            assert data[name].attrs["units"] == memory[name].attrs["units"] == results.units[name]
        np.testing.assert_array_equal(data["cam_angle"].values, results.cam_angle)
        assert data["time"].attrs["units"] == "s" and "cam_angle" in data.coords


def test_a_units_attribute_changed_after_writing_is_refused(tmp_path):
    import h5py

    path = tmp_path / "r.h5"
    synthetic().save(path)
    with h5py.File(path, "a") as handle:
        handle["channels/valve_lift"].attrs["units"] = "mm"
    with pytest.raises(ResultsFileError, match="units 'mm' but unit 'm'"):
        load_results(path)


def test_version_2_files_load_and_their_stress_depth_maxima_are_relabelled_pa(tmp_path):
    """A version-2 file (only ``unit``, no scales, ``*_at_depth`` labelled m) loads, its checksum verified."""
    import h5py

    from vtmodel.results_file import header_digest

    results = synthetic()
    path = tmp_path / "v2.h5"
    old_units = dict(results.field_units, stress_tau1_max_at_depth="m")
    metadata_json = json.dumps(results.metadata, sort_keys=True)
    order_json = json.dumps(list(results.channel_names))
    with h5py.File(path, "w", libver=("v110", "latest")) as handle:
        handle.attrs.update(format="valvetrain-results", format_version=2, run_id="ab" * 16,
                            metadata_json=metadata_json)
        group = handle.create_group("channels")
        group.attrs["order"] = order_json
        for name in results.channel_names:
            group.create_dataset(name, data=results.channel(name), fletcher32=True).attrs["unit"] = results.units[name]
        stored = handle.create_group("fields")
        for name, values in results.fields.items():
            stored.create_dataset(name, data=values, fletcher32=True).attrs["unit"] = old_units[name]
        handle.create_group("events").attrs["json"] = "[]"
        handle.attrs["header_sha256"] = header_digest(metadata_json, order_json, "[]", results.units, old_units)
    loaded = load_results(path)
    assert loaded.field_units["stress_tau1_max_at_depth"] == "Pa" and loaded.field_units["stress_tau1_depth"] == "m"
    assert loaded == results


def test_missing_optional_dependency_is_a_named_error(monkeypatch):
    import sys

    from contact.errors import ParameterError

    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas now raises ImportError
    with pytest.raises(ParameterError, match=r"valvetrain\[interop\]"):
        synthetic().to_dataframe()
