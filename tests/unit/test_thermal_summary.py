"""vtmodel.thermal_summary (Blok's scuffing margin, the thermal/isothermal comparison), the scenario summary of a
run with heat and vtmodel.thermal_plots (the plotted Line2D data are the thermal channels on the loaded samples), on
synthetic Results (hand-computed expectations)."""

import dataclasses
import math

import numpy as np
import pytest

from contact.errors import ParameterError
from contact.rheology import DEFAULT_SCUFFING_TEMPERATURE, Lubricant
from vtmodel.results import REQUIRED, Results
from vtmodel.scenario import summarise
from vtmodel.thermal_plots import thermal_comparison_figure, thermal_cycle_figure
from vtmodel.thermal_summary import (
    contact_temperature,
    friction_energy_per_revolution,
    lubricant_of,
    nose_viscous_friction,
    scuffing_margin,
    thermal_comparison,
)

LUB = Lubricant(eta0=0.0125, alpha=1.4e-8, rho0=850.0, inlet_temperature=363.15, scuffing_temperature=423.15)
DEG = np.arange(-180.0, 180.0, 10.0)  # 36 samples over one revolution, the nose at index 18


def synthetic(flash=None, *, viscous_scale=1.0, lubricant=LUB, rpm=3000.0, parameters=True):
    n = DEG.size
    angle = np.radians(DEG)
    time = (angle - angle[0]) / (rpm / 2.0 * 2.0 * math.pi / 60.0)
    channels = {name: np.zeros(n) for name in REQUIRED}
    channels["time"] = time
    channels["cam_angle"] = angle
    force = np.where(np.abs(DEG) <= 60.0, 400.0 * np.cos(np.radians(DEG) * 1.2) + 50.0, 0.0)
    channels["cam_contact_force"] = force
    units = {name: "-" for name in channels}
    extra = {"ehl_active": (force > 0).astype(float), "film_thickness_min": np.full(n, 1e-7),
             "pressure_max": np.full(n, 3e8), "friction_coefficient": np.full(n, 0.02),
             "viscous_friction": viscous_scale * 0.01 * force, "friction_force": 0.02 * force,
             "friction_power": 0.02 * force * 3.0}
    if flash is not None:
        t0 = lubricant.inlet_temperature
        extra.update({"flash_temperature": flash, "cam_surface_temperature": t0 + flash,
                      "tappet_surface_temperature": t0 + 0.95 * flash, "film_temperature": t0 + 1.3 * flash})
    channels.update(extra)
    units.update({name: "K" if "temperature" in name else "-" for name in extra})
    metadata = {"engine_speed_rpm": rpm, "engine": "synthetic", "geometry": {"base_radius": 0.014}}
    if parameters:
        metadata["parameters"] = {"lubricant": {"__type__": "Lubricant", **dataclasses.asdict(lubricant)}}
    return Results(channels, units, [], metadata)


def _flash():
    flash = np.zeros(DEG.size)
    flash[12:25] = np.linspace(1.0, 7.0, 13)   # -60 ... +60 deg, rising to 7 K at +60 deg
    flash[16] = 21.5                           # the hottest sample: -20 deg
    return flash


def test_scuffing_margin_by_hand():
    margin = scuffing_margin(synthetic(_flash()))
    # by hand: contact 363.15 + 21.5 = 384.65 K against 423.15 K -> margin 38.5 K at -20 deg
    assert margin.contact_temperature_max == pytest.approx(384.65, abs=1e-9)
    assert margin.margin == pytest.approx(38.5, abs=1e-9)
    assert math.degrees(margin.angle) == pytest.approx(-20.0, abs=1e-9)
    assert margin.flash_temperature_max == 21.5 and not margin.scuffs
    assert margin.bulk_temperature == 363.15 and margin.critical_temperature == 423.15


def test_a_stated_bulk_temperature_and_a_lower_critical_temperature():
    results = synthetic(_flash())
    hot_bulk = scuffing_margin(results, bulk_temperature=410.0)   # 410 + 21.5 = 431.5 K > 423.15 K
    assert hot_bulk.margin == pytest.approx(-8.35, abs=1e-9) and hot_bulk.scuffs
    assert np.allclose(contact_temperature(results, bulk_temperature=410.0), 410.0 + _flash())
    weak = dataclasses.replace(LUB, scuffing_temperature=380.0)   # 380 - 384.65
    assert scuffing_margin(results, weak).margin == pytest.approx(-4.65, abs=1e-9)
    for bad in (math.nan, 100.0, 1e4, "hot"):
        with pytest.raises(ParameterError, match="bulk_temperature"):
            scuffing_margin(results, bulk_temperature=bad)


def test_the_lubricant_comes_from_the_metadata_and_older_files_get_the_default_critical_temperature():
    results = synthetic(_flash())
    assert lubricant_of(results) == LUB
    del results.metadata["parameters"]["lubricant"]["scuffing_temperature"]   # a file written before the field
    assert lubricant_of(results).scuffing_temperature == DEFAULT_SCUFFING_TEMPERATURE
    bare = synthetic(_flash(), parameters=False)
    with pytest.raises(ParameterError, match="lubricant"):
        scuffing_margin(bare)
    assert scuffing_margin(bare, LUB).margin == pytest.approx(38.5, abs=1e-9)
    with pytest.raises(ParameterError, match="flash_temperature"):
        scuffing_margin(synthetic(None))
    with pytest.raises(ParameterError, match="lubricant"):
        scuffing_margin(results, lubricant="SAE 30")


def test_comparison_by_hand():
    iso = synthetic(None)
    hot = synthetic(_flash(), viscous_scale=0.8)
    comparison = thermal_comparison(iso, hot)
    # nose band +-5 deg holds the single sample at 0 deg: F = 400 + 50 = 450 N, viscous 0.01 F
    assert nose_viscous_friction(iso) == pytest.approx(4.5, rel=1e-12)
    assert comparison.nose_viscous_friction == pytest.approx((4.5, 3.6), rel=1e-12)
    # friction power 0.06 F over one revolution less one 10-deg step (35/36 rev)
    expected = np.trapezoid(0.06 * iso.cam_contact_force, iso.time) / (350.0 / 360.0)
    assert friction_energy_per_revolution(iso) == pytest.approx(expected, rel=1e-12)
    assert comparison.scuffing.margin == pytest.approx(38.5, abs=1e-9)
    lines = comparison.lines()
    assert "3000 rpm" in lines[0]
    assert "4.500 |    3.600 N" in lines[1] and "-20.0 %" in lines[1]
    assert "21.5 K" in lines[3] and "-20.00 deg" in lines[3] and "+38.5 K" in lines[4]
    with pytest.raises(ParameterError, match="engine_speed_rpm"):
        thermal_comparison(synthetic(None, rpm=2500.0), hot)


def test_the_scenario_summary_of_a_thermal_run_states_the_scuffing_margin():
    hot = summarise(synthetic(_flash()))
    assert hot.scuffing is not None and hot.scuffing.margin == pytest.approx(38.5, abs=1e-9)
    lines = hot.lines()
    flash_line = next(line for line in lines if line.startswith("peak flash temperature"))
    assert "21.5 K at -20.00 deg cam" in flash_line
    blok = next(line for line in lines if line.startswith("scuffing (Blok)"))
    assert "contact 111.5 C" in blok and "bulk 90.0 C" in blok and "critical 150.0 C" in blok
    assert "margin +38.5 K" in blok and "below the critical temperature" in blok
    scuffed = summarise(synthetic(_flash(), lubricant=dataclasses.replace(LUB, scuffing_temperature=380.0)))
    assert "SCUFFING PREDICTED" in scuffed.lines()[-1]
    iso = summarise(synthetic(None))
    assert iso.scuffing is None and not any("scuffing" in line or "flash" in line for line in iso.lines())


@pytest.fixture
def captured(monkeypatch):
    """The figures as drawn (the PNG is still written; the figure is kept open for inspection)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    close = plt.close
    figures = []
    monkeypatch.setattr(plt, "close", lambda fig=None: figures.append(fig))
    yield figures
    for fig in figures:
        close(fig)


def _lines(fig):
    return {line.get_gid(): line for ax in fig.axes for line in ax.get_lines() if line.get_gid()}


def test_cycle_figure_plots_the_four_channels_on_the_loaded_samples(tmp_path, captured):
    results = synthetic(_flash())
    path = thermal_cycle_figure(results, tmp_path / "cycle.png")
    assert path.stat().st_size > 10_000
    fig = captured[-1]
    lines = _lines(fig)
    mask = results.loaded_mask()
    assert 0 < mask.sum() < mask.size  # the synthetic run has unloaded samples the figure must leave out
    for name in ("cam_surface_temperature", "tappet_surface_temperature", "film_temperature"):
        x, y = (np.asarray(v, dtype=float) for v in lines[name].get_data())
        assert np.allclose(x, DEG)
        assert np.array_equal(np.isfinite(y), mask), name
        assert np.allclose(y[mask], results.channel(name)[mask] - 273.15), name   # degC
    x, y = (np.asarray(v, dtype=float) for v in lines["flash_temperature"].get_data())
    assert np.allclose(y[mask], results.flash_temperature[mask]) and np.all(np.isnan(y[~mask]))
    peak = lines["flash_temperature_max"].get_data()
    assert float(peak[0][0]) == pytest.approx(-20.0) and float(peak[1][0]) == pytest.approx(21.5)
    critical = np.asarray(lines["scuffing_temperature"].get_data()[1], dtype=float)
    assert np.allclose(critical, 150.0)
    assert "3000 rpm" in fig.axes[0].get_title()
    assert fig.axes[0].get_ylabel() == "temperature [C]" and "[K]" in fig.axes[1].get_ylabel()
    assert any("+38.5 K" in text.get_text() for text in fig.axes[0].texts)


def test_cycle_figure_in_kelvin_with_a_stated_critical_temperature(tmp_path, captured):
    results = synthetic(_flash())
    thermal_cycle_figure(results, tmp_path / "cycle_k.png", unit="K", critical_temperature=400.15)
    lines = _lines(captured[-1])
    mask = results.loaded_mask()
    y = np.asarray(lines["film_temperature"].get_data()[1], dtype=float)
    assert np.allclose(y[mask], results.film_temperature[mask])
    assert np.allclose(np.asarray(lines["scuffing_temperature"].get_data()[1], dtype=float), 400.15)
    assert any("+15.5 K" in text.get_text() for text in captured[-1].axes[0].texts)   # 400.15 - 384.65 K


def test_cycle_figure_refusals(tmp_path, captured):
    with pytest.raises(ParameterError, match="flash_temperature|cam_surface_temperature"):
        thermal_cycle_figure(synthetic(None), tmp_path / "x.png")
    with pytest.raises(ParameterError, match="unit"):
        thermal_cycle_figure(synthetic(_flash()), tmp_path / "x.png", unit="F")
    with pytest.raises(ParameterError, match="critical_temperature"):
        thermal_cycle_figure(synthetic(_flash()), tmp_path / "x.png", critical_temperature=float("nan"))
    bare = synthetic(_flash(), parameters=False)   # no lubricant: drawn without the critical line
    thermal_cycle_figure(bare, tmp_path / "bare.png")
    assert "scuffing_temperature" not in _lines(captured[-1])
    assert not (tmp_path / "x.png").exists()


def test_comparison_figure_plots_both_runs(tmp_path, captured):
    iso = synthetic(None)
    hot = synthetic(_flash(), viscous_scale=0.8, lubricant=dataclasses.replace(LUB))
    thermal_comparison_figure(iso, hot, tmp_path / "friction.png")
    lines = _lines(captured[-1])
    mask = hot.loaded_mask()
    for which, run in (("isothermal", iso), ("thermal", hot)):
        for name in ("friction_force", "viscous_friction"):
            y = np.asarray(lines[f"{name}:{which}"].get_data()[1], dtype=float)
            assert np.allclose(y[mask], run.channel(name)[mask]) and np.all(np.isnan(y[~mask]))
    assert (tmp_path / "friction.png").stat().st_size > 10_000
