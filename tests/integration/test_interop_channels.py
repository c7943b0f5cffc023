"""Results of a coupled run into pandas and xarray; the camshaft torque and lambda channels (docs/physics.md 3, 5)."""

import math

import numpy as np
import pytest

import vtmodel
from vtmodel import engines

OMEGA = 3600.0 * math.pi / 60.0  # camshaft speed at 3600 engine rpm [rad/s]


def test_normal_torque_is_the_power_given_through_the_normal_force(quick_ehl_run):
    """(T - T_f) omega = F_n ds/dt with ds/dt by finite differences of the lift channel (0.1 % of the peak)."""
    r = quick_ehl_run
    normal_torque = r.camshaft_torque - r.camshaft_friction_torque
    power = r.cam_contact_force * np.gradient(r.cam_lift, r.time)
    assert np.abs(normal_torque * OMEGA - power).max() < 1e-3 * np.abs(power).max()


def test_friction_torque_energy_is_the_ehl_friction_energy(quick_ehl_run):
    """int T_f omega dt over the revolution equals the EHL law's own friction energy int F u_s dt (1 %)."""
    r = quick_ehl_run
    from_torque = np.trapezoid(r.camshaft_friction_torque * OMEGA, r.time)
    from_ehl = np.trapezoid(r.friction_power, r.time)
    assert from_ehl > 0.0 and from_torque == pytest.approx(from_ehl, rel=0.01)
    rb = engines.get().cam.base_radius
    np.testing.assert_allclose(r.camshaft_friction_torque, r.cam_friction_force * (rb + r.cam_lift), rtol=1e-12)
    assert r.units["camshaft_friction_torque"] == "N m"


def test_lambda_min_is_the_film_over_the_composite_roughness(quick_ehl_run):
    r = quick_ehl_run
    sigma = engines.get().surfaces.roughness
    assert r.units["lambda_min"] == "1"
    np.testing.assert_allclose(r.lambda_min, r.film_thickness_min / sigma, rtol=1e-12)
    assert 0.05 < r.loaded().lambda_min.min() < 3.0  # mixed lubrication at the nose (38 nm / 0.2 um)


def test_pandas_and_xarray_read_the_coupled_run(quick_ehl_run, tmp_path):
    pytest.importorskip("xarray")
    import xarray

    path = tmp_path / "run.h5"
    quick_ehl_run.save(path)
    frame = vtmodel.load_results(path).to_dataframe()
    assert frame.index.name == "time" and frame.shape == (len(quick_ehl_run), len(quick_ehl_run.channel_names) - 1)
    np.testing.assert_array_equal(frame["camshaft_friction_torque"], quick_ehl_run.camshaft_friction_torque)
    with xarray.open_dataset(path, engine="h5netcdf", group="channels") as data:
        assert dict(data.sizes) == {"time": len(quick_ehl_run)} and "cam_angle" in data.coords
        assert data["lambda_min"].attrs["units"] == "1"
        np.testing.assert_array_equal(data["lambda_min"].values, quick_ehl_run.lambda_min)
    with xarray.open_dataset(path, engine="h5netcdf", group="fields") as fields:
        assert fields["pressure"].dims == ("time", "x")
        assert fields["stress_tau1_max_at_depth"].dims == ("stress_depth",)
        assert fields["stress_tau1_max_at_depth"].attrs["units"] == "Pa"
        assert fields["stress_tau1_depth"].attrs["units"] == "m"
