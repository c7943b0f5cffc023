"""The coupled tribo-dynamics (vtmodel.coupling): Exudyn chain + transient mixed EHL at every EHL step.

Runs are kept short: the low-speed run stops just past the nose; the quick scenario is the paper's engine at
rated speed with a coarse EHL step (256 nodes, 0.5 deg steps), as ``scenarios/gx160_ohv.py --quick`` runs it.
"""

import math
import pickle
import sys

import numpy as np
import pytest

import vtmodel
from contact.ehl import solve_steady
from contact.errors import ParameterError
from vtmodel import engines
from vtmodel.cam import reversal_angles
from vtmodel.coupling import CHANNELS, EhlContact
from vtmodel.scenario import QUICK, summarise, wrapped_angle


class RecordingEhl(EhlContact):
    """EhlContact that keeps, for every EHL solve, the chain's force and the EHL solution."""

    def setup(self, context):
        super().setup(context)
        self.record = []

    def _commit(self, time, theta, solution, us):
        self.record.append((theta, self._pending_force, solution))
        super()._commit(time, theta, solution, us)

    def _advance(self, time, theta, force, radius, u, us):
        self._pending_force = force
        super()._advance(time, theta, force, radius, u, us)


@pytest.fixture(scope="module")
def low_speed():
    params = engines.get()
    law = RecordingEhl(params, nodes=512, ehl_step_angle=math.radians(0.5))
    results = vtmodel.simulate(params, engine_speed_rpm=1400.0, contact=law, revolutions=0.52)
    return params, law, results


@pytest.fixture(scope="module")
def rated():
    params = engines.get()
    law = RecordingEhl(params, nodes=QUICK["nodes"], ehl_step_angle=QUICK["ehl_step_angle"])
    results = vtmodel.simulate(params, engine_speed_rpm=3600.0, contact=law, revolutions=1.0)
    return params, law, results


@pytest.mark.validation
def test_low_speed_nose_film_matches_the_steady_solver(low_speed):
    """At 1400 rpm the nose contact is quasi-steady: the coupled central and minimum film at the EHL solve nearest
    the nose equal contact.ehl.solve_steady for the same load, radius, entrainment speed and surfaces (its own,
    converged grid) within 3 % (issue 5, item 8)."""
    params, law, _ = low_speed
    angles = np.array([wrapped_angle(theta) for theta, _, _ in law.record])
    nearest = int(np.argmin(np.abs(angles)))
    assert abs(angles[nearest]) <= 0.5 * law.step_angle_at(0.0) * 1.01  # within half an EHL step of the nose
    _, _, coupled = law.record[nearest]
    steady = solve_steady(coupled.load_per_length, coupled.radius, params.reduced_modulus,
                          coupled.entrainment_speed, params.lubricant, surfaces=params.surfaces,
                          sliding_speed=coupled.sliding_speed, nodes=1024)
    assert coupled.entrainment_speed < 0.0  # the nose lies between the reversals
    assert coupled.h_central == pytest.approx(steady.h_central, rel=0.03)
    assert coupled.h_min == pytest.approx(steady.h_min, rel=0.03)


def test_the_ehl_carries_the_force_the_chain_feels(low_speed, rated):
    """At every EHL solve the film + asperity load equals the chain's cam-tappet force, to the Newton tolerance
    of the load balance (law.newton_tolerance, default 1e-4 relative; measured up to 4e-6)."""
    for _, law, _ in (low_speed, rated):
        assert len(law.record) > 50
        for _, chain_force, solution in law.record:
            assert solution.load_per_length * law.width == pytest.approx(chain_force, rel=law.newton_tolerance)


def test_result_channels_are_complete_finite_and_consistent(rated):
    _, law, results = rated
    for name, unit in CHANNELS.items():
        values = results.channel(name)
        assert results.units[name] == unit
        assert np.all(np.isfinite(values)), name
    for name in ("film_thickness_min", "film_thickness_central", "pressure_max", "friction_force",
                 "friction_coefficient"):
        assert results.channel(name).shape == results.time.shape
    active = results.ehl_active > 0
    assert active.sum() > 100
    # the samples where the EHL ran cover the loaded event, both reversals included
    for reversal in reversal_angles(engines.get().cam.law, engines.get().cam.base_radius):
        near = np.abs(wrapped_angle(results.cam_angle) - reversal) < math.radians(2.0)
        assert np.all(active[near])


def test_film_survives_both_reversals(rated):
    """h_min > 0 and finite through both entrainment reversals (u = 0), with the film history carried."""
    params, _, results = rated
    for reversal in reversal_angles(params.cam.law, params.cam.base_radius):
        near = np.abs(wrapped_angle(results.cam_angle) - reversal) < math.radians(3.0)
        film = results.film_thickness_min[near]
        assert film.size > 5
        assert np.all(np.isfinite(film)) and film.min() > 0.0
        # the squeeze film keeps a film of the order of the nose film (no collapse to zero at u = 0)
        assert film.min() > 0.2 * np.median(results.film_thickness_min[results.ehl_active > 0])


def test_friction_is_lowest_on_the_flanks_and_highest_between_the_reversals(rated):
    """Paper Fig. 9: low coefficient of friction on the flanks (thick hydrodynamic films), highest between the
    reversals (mixed regime near the nose)."""
    params, _, results = rated
    low, high = reversal_angles(params.cam.law, params.cam.base_radius)
    angle = wrapped_angle(results.cam_angle)
    mu = results.friction_coefficient
    active = results.ehl_active > 0
    between = active & (angle > low + math.radians(3.0)) & (angle < high - math.radians(3.0))
    # the flanks proper: 10 deg past the reversals up to 60 deg (beyond, the lash take-up and the ends of the
    # EHL window carry light loads on thin films)
    flanks = active & (np.abs(angle) > abs(low) + math.radians(10.0)) & (np.abs(angle) < math.radians(60.0))
    assert between.sum() > 50 and flanks.sum() > 20
    assert np.median(mu[flanks]) < 0.5 * np.median(mu[between])
    assert np.percentile(mu[flanks], 90) < np.median(mu[between])


def test_quick_scenario_regression(rated):
    """Key scalars of the quick run of the paper's engine at 3600 rpm (256 nodes, 0.5 deg EHL steps near the
    reversals, 1.25 deg elsewhere).

    Reference values from this code at commit time; tolerances allow for integrator and BLAS round-off, not for
    changes of the physics: films +-10 %, peak pressure +-5 %, maximum coefficient of friction +-20 %, friction
    energy per revolution +-10 %, seating velocity +-10 %.  (The two reversal films are within 1 % of each
    other, so the angle of the global minimum is not compared: it may sit at either reversal.)
    """
    params, _, results = rated
    summary = summarise(results)
    assert summary.film_min == pytest.approx(REFERENCE["film_min"], rel=0.10)
    angle = wrapped_angle(results.cam_angle)
    for reversal, key in zip(reversal_angles(params.cam.law, params.cam.base_radius),
                             ("film_wind_up", "film_unwind"), strict=True):
        near = np.abs(angle - reversal) < math.radians(5.0)
        assert results.film_thickness_min[near].min() == pytest.approx(REFERENCE[key], rel=0.10)
    assert summary.pressure_max == pytest.approx(REFERENCE["pressure_max"], rel=0.05)
    assert summary.friction_coefficient_max == pytest.approx(REFERENCE["friction_coefficient_max"], rel=0.20)
    assert summary.friction_energy_per_revolution == pytest.approx(REFERENCE["friction_energy"], rel=0.10)
    assert summary.valve_seating_velocity == pytest.approx(REFERENCE["seating_velocity"], rel=0.10)


REFERENCE = {  # session 2 (C++ chain, 0.1 deg chain step, EHL step growth 2.5, Newton 1e-4); session 1 in brackets
    "film_min": 39.5e-9,  # (39.8)
    "film_wind_up": 39.9e-9,  # (39.8)
    "film_unwind": 39.5e-9,  # (40.1)
    "pressure_max": 0.315e9,  # (0.316)
    "friction_coefficient_max": 0.0469,  # (0.0468)
    "friction_energy": 63.6e-3,  # (63.6)
    "seating_velocity": -0.186,  # (-0.189)
}


def test_fields_and_stress_summary_are_stored_and_survive_the_file(rated, tmp_path):
    """The EHL fields (every 5th EHL step and every step within 4 deg of a reversal) and the subsurface stress
    summary reach the results file with units and load back equal; the stored maximum principal shear of the
    nose step equals an independent evaluation of contact.subsurface.stress_field on a fine map of the stored
    pressure and shear (2 %: the stored summary uses a 120 x 60 map), and lies below the Hertz value
    0.300 p_max of a semi-elliptic load (the EHL pressure at this light load is broader than Hertz)."""
    from contact.subsurface import stress_field
    from contact.subsurface_cycle import principal_shear

    params, law, results = rated
    fields = results.fields
    assert fields["pressure"].shape == (fields["time"].size, law.nodes)
    assert results.field_units["pressure"] == "Pa" and results.field_units["stress_tau1_max"] == "Pa"
    angle = wrapped_angle(fields["cam_angle"])
    for reversal in reversal_angles(params.cam.law, params.cam.base_radius):
        assert np.sum(np.abs(angle - reversal) < math.radians(4.0)) >= 10
    step = int(np.argmin(np.abs(angle)))
    p = fields["pressure"][step] + fields["p_asperity"][step]
    tau = fields["tau_viscous"][step] + fields["tau_boundary"][step]
    loaded = fields["x"][p > 0.01 * p.max()]
    width = loaded[-1] - loaded[0]
    X, Y = np.meshgrid(np.linspace(loaded[0], loaded[-1], 161), np.linspace(0.0, 0.6 * width, 121))
    tau1 = principal_shear(*stress_field(fields["x"], p, tau, X, Y))
    assert fields["stress_tau1_max"][step] == pytest.approx(tau1.max(), rel=0.02)  # stored map is 120 x 60
    assert 0.2 < fields["stress_tau1_max"][step] / fields["stress_p_max"][step] < 0.300
    path = tmp_path / "run.h5"
    results.save(path)
    assert vtmodel.load_results(path) == results


def test_report_command_rebuilds_the_figures_and_stress_maps_from_the_file(rated, tmp_path, capsys):
    """valvetrain report: summary and figures from a results file alone (no re-run), Fig. 10 maps included."""
    from vtmodel.cli import main

    _, _, results = rated
    path = tmp_path / "gx160_ohv_3600rpm.h5"
    results.save(path)
    assert main(["report", str(path), "--out", str(tmp_path / "report")]) == 0
    printed = capsys.readouterr().out
    assert "minimum film" in printed and "friction energy / rev" in printed
    names = {p.name for p in (tmp_path / "report").glob("*.png")}
    for expected in ("tappet_velocity.png", "film_and_pressure.png", "friction_coefficient.png",
                     "squeeze_cave.png", "reversal_sequence.png"):
        assert expected in names
    assert any(name.startswith("stress_map") for name in names)


def test_ehl_step_is_fine_near_the_reversals_only(rated):
    """ehl_step_angle within reversal_step_window of each reversal, step_growth x it elsewhere; bad values refused."""
    params, law, _ = rated
    for reversal in reversal_angles(params.cam.law, params.cam.base_radius):
        assert law.step_angle_at(reversal) == law.ehl_step_angle
        assert law.step_angle_at(reversal + 0.99 * law.reversal_step_window) == law.ehl_step_angle
    assert law.step_angle_at(0.0) == pytest.approx(law.step_growth * law.ehl_step_angle)
    assert law.step_growth == 2.5
    for bad in ({"step_growth": 0.5}, {"reversal_step_window": -0.1}, {"newton_tolerance": 0.5},
                {"separation_load_fraction": 0.0}):
        with pytest.raises(ParameterError):
            RecordingEhl(params, **bad)


def test_stress_during_the_run_equals_stress_after_it_and_a_map_cutting_the_contact_is_refitted():
    """The stored steps' stress maps are computed by a forked process (Linux; elsewhere a thread) while the run
    goes on (default) or after it (stress_workers=1, as in sweep workers): the same blocks on the same planned
    map give identical results.
    When a step's maximum falls on the planned map's sides or bottom the maps are made again on a map fitted
    to the stored fields (contact.subsurface_cycle.default_map_region)."""
    from contact.subsurface_cycle import default_map_region

    class CuttingMap(EhlContact):
        def _stress_map(self):
            x_map, depths = super()._stress_map()
            return x_map[x_map >= 0.0], depths     # cuts through every contact

    params = engines.get()
    coarse = dict(nodes=96, ehl_step_angle=math.radians(1.0))
    runs = {}
    for key, law in (("thread", EhlContact(params, **coarse)), ("after", EhlContact(params, stress_workers=1,
                                                                                          **coarse)),
                     ("cut", CuttingMap(params, **coarse))):
        runs[key] = (law, vtmodel.simulate(params, engine_speed_rpm=3000.0, contact=law, revolutions=1.0).fields)
    law, fields = runs["thread"]
    half = law._domain[1]
    assert fields["stress_x"][0] == pytest.approx(-half * (1.0 + 1.0 / law.domain_factor), rel=1e-12)
    assert fields["stress_depth"][-1] == pytest.approx(3.0 * half / law.domain_factor, rel=1e-12)
    assert law._stress.mode == ("process" if sys.platform.startswith("linux") else "thread")
    assert runs["after"][0]._stress.mode == "serial"
    assert law.describe()["stress_maps"] == law._stress.mode   # recorded in the results' contact-law description
    after = runs["after"][1]
    copied = pickle.loads(pickle.dumps(law)).stored_fields()[0]   # a law sent to a worker keeps its summary
    for name in fields:
        if name.startswith("stress_"):
            np.testing.assert_array_equal(fields[name], after[name], err_msg=name)
            np.testing.assert_array_equal(fields[name], copied[name], err_msg=name)
    cut = runs["cut"][1]
    p = cut["pressure"] + cut["p_asperity"]
    fitted_x, fitted_depths = default_map_region([cut["x"]] * len(p), list(p), (120, 60))
    np.testing.assert_allclose(cut["stress_x"], fitted_x, rtol=1e-12)
    np.testing.assert_allclose(cut["stress_depth"], fitted_depths, rtol=1e-12)


def test_a_planned_map_on_the_grid_ends_and_a_failed_run_leave_no_worker_behind():
    """domain_factor 2.5 puts planned map points on the ends of the EHL grid, where the shear jumps: the map is
    shifted off them.  A run that fails after its stress worker started ends the worker."""
    params = engines.get()
    law = EhlContact(params, nodes=96, ehl_step_angle=math.radians(1.0), domain_factor=2.5)
    fields = vtmodel.simulate(params, engine_speed_rpm=3000.0, contact=law, revolutions=1.0).fields
    assert np.all(np.isfinite(fields["stress_tau1_max"])) and fields["stress_tau1_max"].max() > 0.0
    x_map = fields["stress_x"]
    assert np.min(np.abs(np.abs(x_map) - law._domain[1])) > 0.4 * (x_map[1] - x_map[0])

    class Failing(EhlContact):
        def stored_fields(self, **options):
            raise AssertionError("not reached")

    failing = Failing(params, nodes=96, ehl_step_angle=math.radians(1.0))
    with pytest.raises(vtmodel.SimulationError):
        # the drive check fails after the run: tolerance far below what the integrator delivers
        vtmodel.simulate(params, engine_speed_rpm=3000.0, contact=failing, revolutions=1.0, max_steps=2000)
    stream = failing._stress
    assert stream is None or stream.closed
    if stream is not None and stream.mode == "process":
        stream._process.join(timeout=5.0)
        assert not stream._process.is_alive()


def test_a_failing_stress_stream_warns_and_the_fields_are_mapped_again():
    """A planned map with surface points on the EHL grid ends (where the shear jumps) makes the stream's maps fail:
    the run warns and maps the stored fields on a fitted map instead of losing them."""

    class EndMap(EhlContact):
        def _stress_map(self):
            half = self._domain[1]
            return np.linspace(-half, half, 41), np.linspace(0.0, half, 11)

    params = engines.get()
    law = EndMap(params, nodes=96, ehl_step_angle=math.radians(1.0))
    with pytest.warns(RuntimeWarning, match="stress maps made during the run failed"):
        fields = vtmodel.simulate(params, engine_speed_rpm=3000.0, contact=law, revolutions=1.0).fields
    assert fields["stress_x"].size == 120 and np.all(np.isfinite(fields["stress_tau1_max"]))


def test_scenario_summary_and_sweep_agree_on_the_events_of_a_coupled_run(rated):
    """The same coupled run through the scenario summary and the sweep summary: the same events (kind, start,
    gap, valve state), the same verdict and the same (negative) seating velocity; no jump or float at 3600 rpm."""
    from vtmodel import sweep_analysis

    params, _, results = rated
    summary = summarise(results)
    swept = sweep_analysis.summarize_results(results, params=params, engine_speed_rpm=3600.0)
    assert [(e.kind, e.start_angle, e.max_gap, e.valve_state) for e in summary.events] == [
        (e["kind"], e["start_angle"], e["max_gap"], e["valve_state"]) for e in swept["events"]]
    assert {line.split()[0]: int(line.split()[1]) for line in summary.event_lines()} == swept["event_counts"]
    assert summary.loses_control is swept["loses_control"] is False
    assert summary.valve_seating_velocity == pytest.approx(swept["seating_velocity"], rel=1e-12)
    assert summary.valve_seating_velocity < 0.0
    assert summary.jump_onset_estimate_rpm == pytest.approx(6668.0, rel=1e-3)
    assert not {e.kind for e in summary.events} & {"follower_jump", "valve_float"}


def test_the_ehl_law_keeps_the_oil_of_the_open_gap(rated):
    """The EHL law takes its normal force from the dry law with its film: the same force while apart
    (1e-12), and the follower rides on the rest film on the base circle."""
    params, law, results = rated
    assert law.has_film and law.allows_tension
    for approach, rate in ((-5e-6, 0.1), (-30e-6, -0.2), (2e-6, 0.05)):
        expected = law.dry.evaluate(0.0, 0.0, approach, rate, 0.012, 0.9, 0.0, law.width)[0]
        assert law.evaluate(0.0, 0.0, approach, rate, 0.012, 0.9, 0.0, law.width)[0] == pytest.approx(
            expected, rel=1e-12)
    assert 10e-6 < results.cam_rest_gap.max() < 60e-6
