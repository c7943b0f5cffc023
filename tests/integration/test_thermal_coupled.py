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


def test_paper_engine_thermal_report(runs, tmp_path, capsys, monkeypatch):
    """``scenarios/gx160_ohv.py --thermal`` end to end, with the two runs above standing in for its simulations:
    the thermal summary states Blok's margin; the comparison puts the isothermal and thermal nose viscous friction,
    friction energy, peak flash temperature and margin side by side; the thermal files and figures are written."""
    import runpy
    from pathlib import Path

    import vtmodel.simulation

    _, iso, hot = runs
    calls = []

    def fake_simulate(params, **kwargs):
        calls.append(bool(kwargs["contact_options"].get("thermal", False)))
        assert kwargs["engine_speed_rpm"] == 3000.0 and kwargs["contact"] == "ehl"
        return hot if calls[-1] else iso

    monkeypatch.setattr(vtmodel.simulation, "simulate", fake_simulate)
    script = Path(__file__).resolve().parents[2] / "scenarios" / "gx160_ohv.py"
    module = runpy.run_path(str(script))
    assert module["main"](["--quick", "--thermal", "--speeds", "3000", "--out", str(tmp_path)]) == 0
    assert calls == [False, True]
    from vtmodel.scenario import build_parser

    assert build_parser("gx160_ohv").parse_args([]).thermal is False   # off by default: the main job is unchanged
    printed = capsys.readouterr().out
    assert "scuffing (Blok)" in printed and "peak flash temperature" in printed
    table = printed[printed.index("--- 3000 rpm, isothermal | thermal"):].splitlines()
    friction = table[1].split()
    assert friction[:3] == ["nose", "viscous", "friction"]
    assert 0.0 < float(friction[5]) < float(friction[3])   # heat lowers the nose's viscous friction
    assert table[3].split()[:3] == ["peak", "flash", "temperature"] and table[4].startswith("scuffing margin")
    assert vtmodel.load_results(tmp_path / "gx160_ohv_3000rpm_thermal.h5") == hot
    for name in ("thermal_cycle.png", "thermal_friction.png"):
        assert (tmp_path / name).stat().st_size > 10_000

