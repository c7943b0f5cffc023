"""The coupled EHL contact with heat (contact_options={"thermal": True}, vtmodel.thermal_channels).

Quick settings (256 nodes, 0.5 deg EHL steps, as the quick scenario) at 3000 rpm over one revolution, thermal and
isothermal side by side.
"""

import numpy as np
import pytest

import vtmodel
from contact.errors import ParameterError
from vtmodel import engines
from vtmodel.scenario import QUICK
from vtmodel.thermal_channels import THERMAL_CHANNELS

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs():
    params = engines.get()
    options = {"nodes": QUICK["nodes"], "ehl_step_angle": QUICK["ehl_step_angle"]}
    iso = vtmodel.simulate(params, engine_speed_rpm=3000.0, contact="ehl", contact_options=dict(options))
    hot = vtmodel.simulate(params, engine_speed_rpm=3000.0, contact="ehl",
                           contact_options={**options, "thermal": True})
    return params, iso, hot


def test_thermal_channels_are_finite_and_non_negative(runs):
    params, _, hot = runs
    t0 = params.lubricant.inlet_temperature
    for name in THERMAL_CHANNELS:
        values = hot.channel(name)
        assert np.all(np.isfinite(values)), name
    assert np.all(hot.flash_temperature >= 0.0)
    assert hot.flash_temperature.max() > 1.0  # the nose heats the surfaces by several kelvin
    for name in ("cam_surface_temperature", "tappet_surface_temperature"):
        assert np.all(hot.channel(name) >= t0)
        assert np.allclose(hot.channel(name) - t0, hot.flash_temperature, atol=0.2)  # Blok: equal surfaces
    assert np.all(hot.film_temperature >= hot.cam_surface_temperature - 0.2)  # film = surface + its own heating
    assert np.all(hot.flash_temperature[hot.ehl_active == 0] == 0.0)


def test_nose_viscous_friction_is_below_the_isothermal_run(runs):
    _, iso, hot = runs
    nose = np.abs(np.degrees(hot.cam_angle)) < 5.0
    assert nose.sum() > 3
    assert np.mean(hot.viscous_friction[nose]) < np.mean(iso.viscous_friction[nose])
    assert "flash_temperature" not in iso.channel_names


def test_thermal_option_must_be_a_bool():
    with pytest.raises(ParameterError):
        vtmodel.simulate(engines.get(), engine_speed_rpm=3000.0, contact="ehl", contact_options={"thermal": "yes"})


def test_thermal_channels_survive_the_results_file(runs, tmp_path):
    _, _, hot = runs
    path = tmp_path / "hot.h5"
    hot.save(path)
    again = vtmodel.load_results(path)
    for name, unit in THERMAL_CHANNELS.items():
        assert np.array_equal(again.channel(name), hot.channel(name))
        assert again.units[name] == unit
