"""Unit tests of the vtmodel.sweep package without Dask (synchronous runner, synthetic results)."""

import json
import math
import os
import socket
import subprocess
import sys
import types
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import vtmodel.spring
from contact.errors import ParameterError, SimulationError
from vtmodel import engines, sweep, sweep_analysis
from vtmodel.sweep import cli as sweep_cli

ROOT = Path(__file__).resolve().parents[2]

# --- a tiny synthetic simulate: deterministic, cheap, counts its calls through a log file ---------------------


class TinyResults(types.SimpleNamespace):
    def save(self, path):
        with h5py.File(path, "w") as handle:
            for name in sweep_analysis.REQUIRED_ARRAYS:
                handle[name] = getattr(self, name)


SEAT_OFFSET = 0.3e-3  # [m] the synthetic valve leaves its seat where the cam lift exceeds this


def tiny_simulate(params, *, engine_speed_rpm, contact="hertz", log=None, fail_at=(), interrupt_at=(), samples=721):
    """Valve follows the lift law rigidly, offset by SEAT_OFFSET; it is seated where its lift is <= 0."""
    if log is not None:
        with open(log, "a") as handle:
            handle.write(f"{engine_speed_rpm!r}\n")
    if engine_speed_rpm in fail_at:
        raise SimulationError(f"synthetic failure at {engine_speed_rpm} rpm")
    if engine_speed_rpm in interrupt_at:
        raise KeyboardInterrupt
    omega = engine_speed_rpm * math.pi / 60.0
    theta = np.linspace(-math.pi, math.pi, samples)
    s, ds, _ = params.cam.law.derivatives(theta)
    lifted = s > SEAT_OFFSET
    return TinyResults(time=(theta - theta[0]) / omega, cam_angle=theta, valve_lift=s - SEAT_OFFSET,
                       valve_velocity=ds * omega,
                       seat_force=np.where(lifted, 0.0, params.spring.preload),
                       cam_contact_force=np.where(lifted, 100.0, 0.0), events=[])


def read_log(path):
    return [float(line) for line in path.read_text().split()] if path.exists() else []


# --- cases and keys -------------------------------------------------------------------------------------------


def test_case_key_is_stable_and_canonical():
    a = sweep.Case("gx160_ohv", 3000, {"spring.preload": 60, "valve.mass": 0.025}, settings={"revolutions": 1})
    b = sweep.Case("gx160_ohv", 3000.0, (("valve.mass", 0.025), ("spring.preload", 60.0)),
                   settings={"revolutions": 1.0})
    assert a.key == b.key
    assert a.key != sweep.Case("gx160_ohv", 3000.5, {"spring.preload": 60}).key
    assert a.key != sweep.Case("gx160_ohv", 3000, {"spring.preload": 60, "valve.mass": 0.025},
                               contact="ehl", settings={"revolutions": 1}).key
    assert a.design_key == sweep.Case("gx160_ohv", 5000, a.overrides, settings=a.settings).design_key
    # Golden value: a change of the hashing scheme would orphan every existing results folder.
    assert sweep.Case("gx160_ohv", 3000.0).key == sweep.cases.stable_hash(
        {"schema": 1, "scenario": "gx160_ohv", "engine_speed_rpm": 3000.0, "overrides": {}, "contact": "hertz",
         "settings": {}})
    assert sweep.Case("gx160_ohv", 3000.0).key == "b26dbd3b3db878e7"
    assert sweep.Case.from_dict(json.loads(json.dumps(a.to_dict()))) == a
    # mappings in settings (contact_options): key independent of order and int/float, dicts again in JSON
    c = sweep.Case("gx160_ohv", 3000, settings={"contact_options": {"nodes": 81, "scheme": "bdf2"}})
    d = sweep.Case("gx160_ohv", 3000, settings={"contact_options": {"scheme": "bdf2", "nodes": 81.0}})
    assert c.key == d.key and c.to_dict()["settings"] == {"contact_options": {"nodes": 81, "scheme": "bdf2"}}
    assert sweep.Case.from_dict(json.loads(json.dumps(c.to_dict()))).key == c.key


@pytest.mark.parametrize("kwargs, field", [
    (dict(engine_speed_rpm=0.0), "Case.engine_speed_rpm"),
    (dict(engine_speed_rpm=float("nan")), "Case.engine_speed_rpm"),
    (dict(contact="ehll"), "Case.contact"),
    (dict(overrides={"spring.preload": float("nan")}), "Case.overrides['spring.preload']"),
    (dict(overrides={"operating_point.cam_speed": 10.0}), "Case.overrides['operating_point.cam_speed']"),
    (dict(settings={"contact": "ehl"}), "Case.settings['contact']"),
    (dict(settings={"table": object()}), "Case.settings['table']"),
])
def test_case_rejects_bad_input(kwargs, field):
    values = dict(scenario="gx160_ohv", engine_speed_rpm=3000.0) | kwargs
    with pytest.raises(ParameterError) as info:
        sweep.Case(**values)
    assert info.value.field == field


def test_apply_overrides_nested_and_validated():
    base = engines.get("gx160_ohv")
    changed = sweep.apply_overrides(base, {"spring.preload": 70.0, "rocker.valve_arm": 0.022,
                                           "cam_contact.damping": 10.0})
    assert (changed.spring.preload, changed.rocker.valve_arm, changed.cam_contact.damping) == (70.0, 0.022, 10.0)
    assert changed.spring.stiffness == base.spring.stiffness and base.spring.preload == 55.0
    assert changed.rocker_ratio == pytest.approx(0.022 / 0.018)


def test_apply_overrides_unknown_path_suggests_best_matches():
    with pytest.raises(ParameterError, match="best matches: spring.preload") as info:
        sweep.apply_overrides(engines.get(), {"spring.prelaod": 60.0})
    assert info.value.value == "spring.prelaod"
    with pytest.raises(ParameterError, match="best matches: spring.preload"):
        sweep.apply_overrides(engines.get(), {"preload": 60.0})
    with pytest.raises(ParameterError, match="group of parameters"):
        sweep.apply_overrides(engines.get(), {"spring": 60.0})
    with pytest.raises(ParameterError, match="pushrod is None"):
        sweep.apply_overrides(engines.get("ohc_bucket"), {"pushrod.mass": 0.01})


def test_apply_overrides_out_of_range_names_field_unit_range():
    with pytest.raises(ParameterError) as info:
        sweep.apply_overrides(engines.get(), {"spring.preload": -5.0})
    assert (info.value.field, info.value.unit, info.value.allowed) == ("ValveSpringParameters.preload", "N",
                                                                       "[0, 5000]")


def test_make_cases_grid_parse_speeds():
    designs = sweep.design_grid({"spring.preload": [50, 60], "valve.mass": [0.02, 0.03, 0.04]})
    assert len(designs) == 6 and designs[1] == {"spring.preload": 50, "valve.mass": 0.03}
    speeds = sweep_cli.parse_speeds("1000:4000:250")
    assert speeds[0] == 1000.0 and speeds[-1] == 4000.0 and len(speeds) == 13
    assert sweep_cli.parse_speeds("1000, 1500") == [1000.0, 1500.0]
    cases = sweep.make_cases("gx160_ohv", speeds + [1000.0], designs)
    assert len(cases) == 6 * 13 and len({c.key for c in cases}) == len(cases)
    with pytest.raises(ParameterError, match="best matches: spring.preload"):
        sweep.make_cases("gx160_ohv", [1000.0], [{"spring.prelod": 50}])
    with pytest.raises(ParameterError, match="best matches: gx160_ohv"):
        sweep.make_cases("gx160_oh", [1000.0])
    for bad in ("1000:500:10", "1000:2000", "a:b:c", "1000:2000:0"):
        with pytest.raises(ParameterError):
            sweep_cli.parse_speeds(bad)


# --- summary metrics --------------------------------------------------------------------------------------------


def test_seating_velocity_is_the_closing_speed_at_landing():
    """Rigid synthetic valve: it lands where s(theta_c) = SEAT_OFFSET on the closing flank, at -omega |s'(theta_c)|
    (negative: closing, the sign of Results.valve_seating_velocity)."""
    params = engines.get()
    law = params.cam.law
    closing = brentq(lambda t: float(law.lift(np.array([t]))[0]) - SEAT_OFFSET, 0.0, law.theta_close)
    slope = float(law.derivatives(np.array([closing]))[1][0])
    for rpm in (2000.0, 4000.0):
        summary = sweep_analysis.summarize_results(tiny_simulate(params, engine_speed_rpm=rpm, samples=20001),
                                                   params=params, engine_speed_rpm=rpm)
        assert summary["seat_impacts"] == 1
        # linear interpolation between samples 0.018 deg apart: relative error ~1e-5; 1e-4 stated
        assert summary["seating_velocity"] == pytest.approx(-rpm * math.pi / 60.0 * abs(slope), rel=1e-4)
    assert summary["valve_lift_max"] == pytest.approx(law.max_lift - SEAT_OFFSET, rel=1e-6)
    assert summary["seat_force_max"] == params.spring.preload
    assert {"friction_energy_per_revolution", "film_thickness_min"} <= set(summary["unavailable"])
    assert "film_thickness_min" not in summary
    json.dumps(summary, allow_nan=False)  # JSON-safe, no NaN


def test_frictionless_contact_reports_friction_as_unavailable():
    params = engines.get()
    results = tiny_simulate(params, engine_speed_rpm=3000.0)
    results.cam_friction_force = np.zeros(results.time.size)
    summary = sweep_analysis.summarize_results(results, params=params, engine_speed_rpm=3000.0)
    assert "frictionless" in summary["unavailable"]["mean_friction_torque"]
    assert "mean_friction_torque" not in summary


def test_friction_energy_per_revolution_against_quadrature():
    """Constant friction force F: E = F * integral of omega (rb + s) dt = F (2 pi rb + integral of s dtheta)."""
    params = engines.get()
    results = tiny_simulate(params, engine_speed_rpm=3000.0, samples=40001)
    results.friction_force = np.full(results.time.size, 2.5)
    summary = sweep_analysis.summarize_results(results, params=params, engine_speed_rpm=3000.0)
    lift_integral = quad(lambda t: float(params.cam.law.lift(np.array([t]))[0]), params.cam.law.theta_open,
                         params.cam.law.theta_close, limit=200)[0]
    expected = 2.5 * (2.0 * math.pi * params.cam.base_radius + lift_integral)
    assert summary["friction_energy_per_revolution"] == pytest.approx(expected, rel=1e-6)
    assert summary["mean_friction_torque"] == pytest.approx(expected / (2.0 * math.pi), rel=1e-6)
    assert summary["friction_channel"] == "friction_force"
    # a contact law's own friction power takes precedence: constant 3 W over one revolution of 0.04 s
    results.friction_power = np.full(results.time.size, 3.0)
    summary = sweep_analysis.summarize_results(results, params=params, engine_speed_rpm=3000.0)
    assert summary["friction_energy_per_revolution"] == pytest.approx(3.0 * 0.04, rel=1e-12)
    assert summary["friction_power_source"] == "friction_power"


def test_summary_rejects_non_finite_and_counts_events():
    params = engines.get()
    results = tiny_simulate(params, engine_speed_rpm=3000.0)
    results.events = [{"kind": "valve_float", "start_angle": 0.1, "end_angle": 0.3, "max_gap": 2e-4},
                      types.SimpleNamespace(kind="valve_float", start_angle=0.5, end_angle=0.6, max_gap=1e-3),
                      types.SimpleNamespace(kind="valve_bounce", start_angle=1.5, end_angle=1.6, max_gap=5e-3)]
    summary = sweep_analysis.summarize_results(results, params=params, engine_speed_rpm=3000.0)
    assert summary["event_counts"] == {"valve_float": 2, "valve_bounce": 1}
    assert summary["separation_angle"]["valve_float"] == pytest.approx(0.3)
    assert summary["separation_max_gap"] == {"valve_float": 1e-3, "valve_bounce": 5e-3}
    assert sweep_analysis.separates(summary) and not sweep_analysis.separates(summary, kinds=("follower_jump",))
    assert sweep_analysis.separates(summary, min_gap=1e-3) and not sweep_analysis.separates(summary, min_gap=2e-3)
    with pytest.raises(ParameterError, match="min_gap"):
        sweep_analysis.separates(summary, min_gap=-1.0)
    results.valve_velocity = results.valve_velocity.copy()
    results.valve_velocity[7] = np.nan
    with pytest.raises(SimulationError, match="valve_velocity is not finite at sample 7"):
        sweep_analysis.summarize_results(results, params=params, engine_speed_rpm=3000.0)


# --- synchronous runner: files, failure, resume -----------------------------------------------------------------


def test_failed_case_is_recorded_and_the_sweep_goes_on(tmp_path):
    cases = sweep.make_cases("gx160_ohv", [1000.0, 2000.0, 3000.0], settings={"fail_at": [2000.0]})
    report = sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    assert len(report.computed) == 3 and len(report.failed) == 1
    failed = report.records[report.failed[0]]
    assert failed["case"]["engine_speed_rpm"] == 2000.0
    assert failed["error"]["type"] == "SimulationError" and "synthetic failure" in failed["error"]["message"]
    assert "Traceback" in failed["error"]["traceback"]
    index = sweep.read_index(tmp_path)
    assert index["counts"] == {"ok": 2, "failed": 1, "pending": 0}
    for record in report.ok_records():
        with h5py.File(tmp_path / record["results_file"]) as handle:
            assert handle["valve_lift"].shape == (721,)
    assert not sweep.results_path(tmp_path, report.failed[0]).exists()
    assert not list((tmp_path / "cases").glob(".*"))  # no temporary files left


def test_interrupted_sweep_resumes_without_recomputing(tmp_path):
    log = tmp_path / "calls.log"
    speeds = [1000.0, 1500.0, 2000.0, 2500.0, 3000.0]
    settings = {"log": str(log), "interrupt_at": [2000.0]}
    cases = sweep.make_cases("gx160_ohv", speeds, settings=settings)
    with pytest.raises(KeyboardInterrupt):
        sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    assert read_log(log) == [1000.0, 1500.0, 2000.0]
    index = sweep.read_index(tmp_path)
    assert index["counts"] == {"ok": 2, "failed": 0, "pending": 3}
    stamps = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "cases").iterdir()}

    def resumed_simulate(params, *, interrupt_at, **kwargs):  # the interruption is gone on the second run
        return tiny_simulate(params, interrupt_at=(), **kwargs)

    report = sweep.run_sweep(cases, tmp_path, simulate=resumed_simulate, scheduler="synchronous", progress=False)
    assert read_log(log) == [1000.0, 1500.0, 2000.0, 2000.0, 2500.0, 3000.0]
    assert len(report.skipped) == 2 and len(report.computed) == 3 and not report.failed
    assert all((tmp_path / "cases" / name).stat().st_mtime_ns == stamp for name, stamp in stamps.items())
    assert sweep.read_index(tmp_path)["counts"] == {"ok": 5, "failed": 0, "pending": 0}
    again = sweep.run_sweep(cases, tmp_path, simulate=resumed_simulate, scheduler="synchronous", progress=False)
    assert len(again.skipped) == 5 and not again.computed and len(read_log(log)) == 6


def test_retry_failed_runs_only_failed_cases(tmp_path):
    log = tmp_path / "calls.log"
    cases = sweep.make_cases("gx160_ohv", [1000.0, 2000.0], settings={"log": str(log), "fail_at": [2000.0]})
    sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    report = sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    assert not report.computed and len(report.failed) == 1
    report = sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False,
                             retry_failed=True)
    assert len(report.computed) == 1 and read_log(log) == [1000.0, 2000.0, 2000.0]


def test_unknown_setting_fails_before_anything_runs(tmp_path):
    cases = sweep.make_cases("gx160_ohv", [1000.0], settings={"sample": 100})
    with pytest.raises(ParameterError, match="best matches: samples"):
        sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    assert not sweep.read_records(tmp_path)
    with pytest.raises(ParameterError, match="best matches: revolutions"):  # the real simulate's signature
        sweep.run_sweep(sweep.make_cases("gx160_ohv", [1000.0], settings={"revolution": 1}), tmp_path,
                        scheduler="synchronous", progress=False)


def test_missing_results_file_is_recomputed(tmp_path):
    cases = sweep.make_cases("gx160_ohv", [1000.0])
    sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    sweep.results_path(tmp_path, cases[0].key).unlink()
    report = sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    assert report.computed == [cases[0].key]
    assert sweep.results_path(tmp_path, cases[0].key).is_file()


def test_curves_table_and_plots(tmp_path):
    designs = sweep.design_grid({"spring.preload": [50.0, 60.0]})
    cases = sweep.make_cases("gx160_ohv", [1000.0, 2000.0, 3000.0], designs)
    sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    curves = sweep_analysis.speed_curves(tmp_path)
    assert [c.label for c in curves] == ["gx160_ohv [hertz] spring.preload=50.0",
                                         "gx160_ohv [hertz] spring.preload=60.0"]
    speeds, velocity = curves[0].values("seating_velocity")
    assert list(speeds) == [1000.0, 2000.0, 3000.0] and np.all(np.diff(velocity) < 0)  # harder landings (< 0)
    assert curves[0].values("film_thickness_min")[0].size == 0
    table = sweep_analysis.summary_table(curves)
    assert "v_seat[m/s]" in table and table.count("\n") == 2 * (1 + 1 + 3) - 1
    files = sweep_analysis.plot_sweep(tmp_path, tmp_path / "plots")
    assert sorted(p.name for p in files) == ["seating_velocity.png", "separation.png"]  # no friction, no film
    assert all(p.stat().st_size > 1000 for p in files)


def test_film_minimum_only_where_the_ehl_solver_is_active():
    params = engines.get()
    results = tiny_simulate(params, engine_speed_rpm=3000.0)
    n = results.time.size
    results.ehl_active = np.where(np.abs(results.cam_angle) < 1.0, 1.0, 0.0)
    results.film_thickness_min = np.where(results.ehl_active > 0, 0.2e-6 + 0.1e-6 * np.cos(results.cam_angle), 0.0)
    results.film_thickness_central = 2.0 * results.film_thickness_min
    results.lambda_min = results.film_thickness_min / 0.2e-6
    results.pressure_max = np.full(n, 0.5e9)
    summary = sweep_analysis.summarize_results(results, params=params, engine_speed_rpm=3000.0)
    edge = 0.2e-6 + 0.1e-6 * np.cos(results.cam_angle[np.abs(results.cam_angle) < 1.0]).min()
    assert summary["film_thickness_min"] == pytest.approx(edge, rel=1e-12) and edge > 0.2e-6
    assert abs(summary["film_thickness_min_angle"]) == pytest.approx(1.0, abs=2 * math.pi / 720)
    assert summary["film_thickness_central_min"] == pytest.approx(2.0 * edge, rel=1e-12)
    assert summary["lambda_min"] == pytest.approx(edge / 0.2e-6, rel=1e-12) and summary["pressure_max"] == 0.5e9
    results.ehl_active = np.zeros(n)
    summary = sweep_analysis.summarize_results(results, params=params, engine_speed_rpm=3000.0)
    assert "never active" in summary["unavailable"]["film_thickness_min"] and "film_thickness_min" not in summary


def test_separation_angle_is_the_union_of_large_events():
    summary = {"engine_speed_rpm": 5000.0, "events": [
        {"kind": "follower_jump", "start_angle": 0.0, "end_angle": 1.0, "max_gap": 2e-3},
        {"kind": "valve_float", "start_angle": 0.5, "end_angle": 1.5, "max_gap": 3e-3},  # overlaps the jump
        {"kind": "valve_float", "start_angle": 2.0, "end_angle": 2.1, "max_gap": 1e-4},  # chatter: below min_gap
        {"kind": "valve_bounce", "start_angle": 3.0, "end_angle": 4.0, "max_gap": 5e-3}],  # not a float kind
        "separation_max_gap": {"follower_jump": 2e-3, "valve_float": 3e-3, "valve_bounce": 5e-3}}
    curve = sweep_analysis.SpeedCurve("k", "label", np.array([5000.0]), (summary,))
    assert curve.separation_angle(min_gap=5e-4)[1][0] == pytest.approx(1.5)
    assert curve.separation_angle()[1][0] == pytest.approx(1.6)
    assert curve.max_gap()[1][0] == 3e-3


def test_partial_revolution_gives_window_energy_but_no_per_revolution_values():
    params = engines.get()
    results = tiny_simulate(params, engine_speed_rpm=3000.0)
    half = results.cam_angle <= 0.0
    for name in ("time", "cam_angle", "valve_lift", "valve_velocity", "seat_force", "cam_contact_force"):
        setattr(results, name, getattr(results, name)[half])
    results.friction_power = np.full(results.time.size, 3.0)
    results.friction_force = np.full(results.time.size, 1.0)
    summary = sweep_analysis.summarize_results(results, params=params, engine_speed_rpm=3000.0)
    assert summary["revolutions_analysed"] == pytest.approx(0.5)
    assert summary["friction_energy"] == pytest.approx(3.0 * 0.02, rel=1e-12)  # half of a 0.04 s revolution
    assert "0.500 camshaft revolutions" in summary["unavailable"]["mean_friction_torque"]
    assert "friction_energy_per_revolution" not in summary


def step_float_simulate(params, *, engine_speed_rpm, contact="hertz", onset_rpm=4321.0):
    """tiny_simulate plus a 1 mm valve float from onset_rpm upwards (a step in speed)."""
    results = tiny_simulate(params, engine_speed_rpm=engine_speed_rpm)
    if engine_speed_rpm >= onset_rpm:
        results.events = [{"kind": "valve_float", "start_angle": 0.2, "end_angle": 0.4, "max_gap": 1e-3}]
    return results


def test_float_onset_bisection_logic_and_input_checks(tmp_path):
    onset = sweep_analysis.find_float_onset("gx160_ohv", 1000.0, 8000.0, tmp_path, tolerance_rpm=1.0,
                                            simulate=step_float_simulate, scheduler="synchronous", strategy="full")
    assert onset.status == "bracketed" and onset.lower_rpm < 4321.0 <= onset.upper_rpm
    assert onset.upper_rpm - onset.lower_rpm <= 1.0 and abs(onset.speed_rpm - 4321.0) <= 0.5
    assert onset.rounds == 1 + math.ceil(math.log2(1750.0 / 1.0))  # 5-point scan, then halving 1750 rpm to 1
    assert "float onset 43" in str(onset)
    # the quick search starts at the quasi-static estimate (6668 rpm), far from this synthetic onset: same answer
    quick = sweep_analysis.find_float_onset("gx160_ohv", 1000.0, 8000.0, tmp_path / "quick", tolerance_rpm=1.0,
                                            simulate=step_float_simulate, scheduler="synchronous")
    assert quick.status == "bracketed" and quick.lower_rpm < 4321.0 <= quick.upper_rpm
    assert quick.upper_rpm - quick.lower_rpm <= 1.0 and abs(quick.speed_rpm - onset.speed_rpm) <= 1.0
    assert quick.evaluations[-1][0] <= 6669.0  # it never ran above its start, the estimate (which separates)
    below = sweep_analysis.find_float_onset("gx160_ohv", 5000.0, 6000.0, tmp_path, simulate=step_float_simulate,
                                            scheduler="synchronous")
    assert below.status == "below_range" and below.upper_rpm == 5000.0 and below.speed_rpm is None
    small = sweep_analysis.find_float_onset("gx160_ohv", 5000.0, 6000.0, tmp_path, simulate=step_float_simulate,
                                            scheduler="synchronous", min_gap=2e-3)  # the 1 mm float is too small
    assert small.status == "above_range"
    for kwargs, field in ((dict(low_rpm=3000.0, high_rpm=2000.0), "high_rpm"),
                          (dict(tolerance_rpm=0.0), "tolerance_rpm"),
                          (dict(overrides={"spring.prelod": 1.0}), "parameter path"),
                          (dict(kinds=()), "kinds")):
        arguments = dict(low_rpm=1000.0, high_rpm=8000.0) | kwargs
        with pytest.raises(ParameterError) as info:
            sweep_analysis.find_float_onset("gx160_ohv", arguments.pop("low_rpm"), arguments.pop("high_rpm"),
                                            tmp_path, simulate=step_float_simulate, scheduler="synchronous",
                                            **arguments)
        assert info.value.field == field


def banded_float_simulate(params, *, engine_speed_rpm, contact="hertz"):
    """tiny_simulate with surge-like loss of control: a 1 um float (the contact opens, control kept) from
    5000 rpm, a 1 mm float (control lost) in the band [5200, 5300) rpm and from 6000 rpm upwards."""
    results = tiny_simulate(params, engine_speed_rpm=engine_speed_rpm)
    gap = 1e-3 if 5200.0 <= engine_speed_rpm < 5300.0 or engine_speed_rpm >= 6000.0 else 1e-6
    if engine_speed_rpm >= 5000.0:
        results.events = [{"kind": "valve_float", "start_angle": 0.2, "end_angle": 0.4, "max_gap": gap}]
    return results


def test_float_onset_of_a_spring_of_masses_is_the_lowest_band(tmp_path):
    """Loss of control in a band below the monotonic onset: with coil masses both strategies find the band's
    lower edge (5200 rpm), the quick one walking down from a lost speed at the surge steps and stopping two speeds
    below where the contact first opens (5000 rpm); the massless spring keeps the bisection, which finds an edge
    of loss of control, here the upper one (6000 rpm)."""
    spring = sweep.Case("gx160_ohv", 5000.0, {"spring.elements": 10}).parameters().spring
    step = sweep_analysis.surge_scan_step(spring, 5200.0)
    f1 = float(vtmodel.spring.surge_frequencies(spring, 1)[0])
    orders = 120.0 * f1 / 5200.0  # the cam harmonic meeting the first surge mode at 5200 rpm
    assert step == pytest.approx(5200.0 / (orders + 1.0) / 16.0, rel=1e-12) and 25.0 < step < 35.0
    common = dict(tolerance_rpm=10.0, simulate=banded_float_simulate, scheduler="synchronous",
                  overrides={"spring.elements": 10})
    quick = sweep_analysis.find_float_onset("gx160_ohv", 4800.0, 6500.0, tmp_path / "quick", **common)
    full = sweep_analysis.find_float_onset("gx160_ohv", 4800.0, 6500.0, tmp_path / "full", strategy="full",
                                           **common)
    assert (quick.search, full.search) == ("surge walk", "surge scan")
    for onset in (quick, full):
        assert onset.status == "bracketed" and onset.lower_rpm < 5200.0 <= onset.upper_rpm, onset
        assert onset.upper_rpm - onset.lower_rpm <= 10.0 and "surge" in str(onset)
    assert abs(quick.speed_rpm - full.speed_rpm) <= 10.0
    walked = [rpm for rpm, _ in quick.evaluations if rpm < 5000.0]
    assert len(walked) == 2 and min(walked) > 5000.0 - 2.5 * step  # two quiet speeds, then it stopped
    assert len(quick.evaluations) < len(full.evaluations) and quick.revolutions == len(quick.evaluations)
    massless = sweep_analysis.find_float_onset("gx160_ohv", 4800.0, 6500.0, tmp_path / "massless",
                                               **(common | {"overrides": {}}))
    assert massless.search == "monotonic" and abs(massless.speed_rpm - 6000.0) <= 5.0
    none = sweep_analysis.find_float_onset("gx160_ohv", 4500.0, 5150.0, tmp_path / "none", **common)
    assert none.status == "above_range" and none.lower_rpm == 5150.0 and none.search == "surge walk"
    assert min(rpm for rpm, _ in none.evaluations) < 5000.0  # walked down from the top of the range


def test_float_onset_stops_on_a_failed_run(tmp_path):
    with pytest.raises(SimulationError, match="float-onset run .* failed: SimulationError: synthetic failure"):
        sweep_analysis.find_float_onset("gx160_ohv", 1000.0, 3000.0, tmp_path, simulate=tiny_simulate,
                                        settings={"fail_at": [2000.0]}, scheduler="synchronous", strategy="full")
    with pytest.raises(SimulationError, match="float-onset run .* failed: SimulationError: synthetic failure"):
        sweep_analysis.find_float_onset("gx160_ohv", 1000.0, 3000.0, tmp_path / "quick", simulate=tiny_simulate,
                                        settings={"fail_at": [3000.0]}, scheduler="synchronous")


# --- resume verification, incomplete records, the folder lock ----------------------------------------------------


def test_truncated_results_file_is_recomputed_on_resume(tmp_path):
    log = tmp_path / "calls.log"
    cases = sweep.make_cases("gx160_ohv", [1000.0, 2000.0], settings={"log": str(log)})
    sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    path = sweep.results_path(tmp_path, cases[0].key)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])  # truncated after the sweep finished; its record still says "ok"
    assert sweep.verify_results_file(path) is not None
    report = sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    assert report.computed == [cases[0].key] and report.skipped == [cases[1].key]
    assert list(report.broken) == [cases[0].key] and "OSError" in report.broken[cases[0].key]
    assert read_log(log) == [1000.0, 2000.0, 1000.0]
    assert sweep.verify_results_file(path) is None and path.read_bytes() != data[: len(data) // 2]


def test_verification_is_strict_for_the_default_simulate(tmp_path):
    """A file the default simulate could not have written (not in Results.save's format) is broken for it."""
    cases = sweep.make_cases("gx160_ohv", [1000.0])
    sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    path = sweep.results_path(tmp_path, cases[0].key)
    assert sweep.verify_results_file(path) is None
    assert "not a valvetrain results file" in sweep.verify_results_file(path, strict=True)
    todo, skipped, broken = sweep.run.finished_cases({c.key: c for c in cases}, sweep.read_records(tmp_path),
                                                    tmp_path, retry_failed=False, strict=True)
    assert todo == [cases[0].key] and not skipped and list(broken) == [cases[0].key]


@pytest.mark.parametrize("damage", ["no_status", "unknown_status", "no_case", "ok_without_file", "not_a_dict",
                                    "wrong_key", "not_json"])
def test_incomplete_record_counts_as_unfinished(tmp_path, damage):
    log = tmp_path / "calls.log"
    cases = sweep.make_cases("gx160_ohv", [1000.0], settings={"log": str(log)})
    sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    path = sweep.record_path(tmp_path, cases[0].key)
    record = json.loads(path.read_text())
    if damage == "no_status":
        del record["status"]
    elif damage == "unknown_status":
        record["status"] = "done"
    elif damage == "no_case":
        del record["case"]
    elif damage == "ok_without_file":
        record["results_file"] = None
    elif damage == "not_a_dict":
        record = [record]
    elif damage == "wrong_key":
        record["key"] = "0" * 16
    path.write_text("{" if damage == "not_json" else json.dumps(record))
    assert sweep.read_records(tmp_path) == {}
    report = sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    assert report.computed == [cases[0].key] and not report.failed and read_log(log) == [1000.0, 1000.0]
    assert sweep.read_records(tmp_path)[cases[0].key]["status"] == "ok"


def test_second_sweep_into_a_folder_in_use_is_refused(tmp_path):
    cases = sweep.make_cases("gx160_ohv", [1000.0])
    with sweep.sweep_lock(tmp_path, command="first sweep") as lock:
        owner = json.loads(lock.read_text())
        assert owner["pid"] == os.getpid() and owner["host"] == socket.gethostname()
        with pytest.raises(sweep.SweepLockedError) as info:
            sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
        message = str(info.value)
        assert f"pid {os.getpid()}" in message and socket.gethostname() in message and "sweep.lock" in message
        assert not sweep.read_records(tmp_path)
    assert not (tmp_path / sweep.LOCK_NAME).exists()
    report = sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    assert report.computed == [cases[0].key] and not (tmp_path / sweep.LOCK_NAME).exists()


def test_lock_held_by_another_process_then_stale_after_it_dies(tmp_path):
    code = ("import sys, time; from vtmodel.sweep.store import acquire_lock; acquire_lock(sys.argv[1]); "
            "print('locked', flush=True); time.sleep(60)")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    holder = subprocess.Popen([sys.executable, "-c", code, str(tmp_path)], stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert holder.stdout.readline().strip() == "locked"
        cases = sweep.make_cases("gx160_ohv", [1000.0])
        with pytest.raises(sweep.SweepLockedError, match=f"pid {holder.pid}"):
            sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    finally:
        holder.kill()
        holder.wait(timeout=30)
        holder.stdout.close()
    assert (tmp_path / sweep.LOCK_NAME).exists()  # a killed owner leaves its lock behind: stale, taken over
    report = sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    assert report.computed == [cases[0].key] and not (tmp_path / sweep.LOCK_NAME).exists()


def test_lock_from_another_host_or_unreadable_is_refused_and_own_pid_unheld_is_stale(tmp_path):
    lock = tmp_path / sweep.LOCK_NAME
    cases = sweep.make_cases("gx160_ohv", [1000.0])
    lock.write_text(json.dumps({"pid": 1, "host": "some-other-host", "started_at": "x"}))
    with pytest.raises(sweep.SweepLockedError, match="some-other-host.*delete the lock file"):
        sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    lock.write_text("{")
    with pytest.raises(sweep.SweepLockedError, match="unreadable"):
        sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    # this pid on this host, but not held by this process: an earlier run (killed) whose pid was reused
    lock.write_text(json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "started_at": "x"}))
    report = sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    assert report.computed == [cases[0].key] and not lock.exists()


def test_results_folder_that_is_a_file_is_refused(tmp_path):
    target = tmp_path / "afile"
    target.write_text("")
    with pytest.raises(ParameterError, match="results_dir"):
        sweep.run_sweep(sweep.make_cases("gx160_ohv", [1000.0]), target, simulate=tiny_simulate,
                        scheduler="synchronous", progress=False)


@pytest.mark.parametrize("text", ["{", "[1, 2]", '{"cases": 3}', "\udcff"])
def test_corrupt_index_is_a_named_error_and_the_next_sweep_rewrites_it(tmp_path, text):
    cases = sweep.make_cases("gx160_ohv", [1000.0])
    sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    (tmp_path / sweep.INDEX_NAME).write_bytes(text.encode("utf-8", "surrogateescape"))
    with pytest.raises(ParameterError, match="index.json"):
        sweep.read_index(tmp_path)
    report = sweep.run_sweep(cases, tmp_path, simulate=tiny_simulate, scheduler="synchronous", progress=False)
    assert report.skipped == [cases[0].key] and sweep.read_index(tmp_path)["counts"]["ok"] == 1
