"""The coupled tribo-dynamics (vtmodel.coupling): Exudyn chain + transient mixed EHL at every EHL step.

Runs are kept few: one revolution at 1400 rpm (default 320 nodes, 0.5 deg EHL steps) and the quick scenario is the
paper's engine at rated speed with a coarse EHL step (256 nodes, 0.5 deg steps), as ``scenarios/gx160_ohv.py
--quick`` runs it.
"""

import math
import pickle
import sys

import numpy as np
import pytest

import vtmodel
from contact.ehl import TransientLineContact, moes_central_film, solve_steady
from contact.elasticity import hertz_half_width
from contact.errors import ParameterError
from vtmodel import engines
from vtmodel.cam import reversal_angles
from vtmodel.laws import ehl_grid
from vtmodel.laws.ehl import CHANNELS, EhlContact
from vtmodel.scenario import QUICK, summarise, wrapped_angle


def recording_ehl(params, **options):
    """An EhlContact whose public observer ``on_solve`` keeps, for every EHL solve, the cam angle, the chain's
    force and the EHL solution in ``law.record``."""
    record = []
    law = EhlContact(params, on_solve=lambda time, theta, force, solution: record.append((theta, force, solution)),
                     **options)
    law.record = record
    return law


@pytest.fixture(scope="module")
def low_speed():
    params = engines.get()
    law = recording_ehl(params, ehl_step_angle=math.radians(0.5))
    results = vtmodel.simulate(params, engine_speed_rpm=1400.0, contact=law, revolutions=1.0)
    return params, law, results


@pytest.fixture(scope="module")
def rated():
    params = engines.get()
    law = recording_ehl(params, nodes=QUICK["nodes"], ehl_step_angle=QUICK["ehl_step_angle"])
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
    # the SI unit of each channel by what it is (stated here, not read from the law's own table)
    lengths = ("film_thickness_min", "film_thickness_central", "separation_min", "separation_central",
               "film_min_position", "cave_depth", "cave_position", "radius_of_curvature", "rigid_separation")
    expected = {**dict.fromkeys(lengths, "m"), **dict.fromkeys(("ehl_active", "lambda_min", "lubrication_regime",
                                                                 "asperity_load_share",
                                                                 "friction_coefficient"), "1"),
                **dict.fromkeys(("friction_force", "viscous_friction", "boundary_friction", "ehl_load"), "N"),
                **dict.fromkeys(("squeeze_velocity_central", "entrainment_speed", "sliding_speed"), "m/s"),
                "pressure_max": "Pa", "friction_power": "W"}
    assert set(CHANNELS) <= set(results.channel_names)
    for name in CHANNELS:
        assert results.units[name] == expected[name], name
        assert np.all(np.isfinite(results.channel(name))), name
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


REFERENCE = {  # C++ chain, 0.1 deg chain step, EHL step growth 2.5, Newton 1e-4; earlier model in brackets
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
    from contact.stress import principal_shear
    from contact.subsurface import stress_field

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


def test_the_solve_observer_sees_every_committed_solve_and_stays_with_its_process(low_speed):
    """on_solve is called once per committed EHL solve (law.solves), with increasing cam angles; a law sent to a
    worker drops it; a non-callable observer is refused."""
    params, law, _ = low_speed
    assert len(law.record) == law.solves > 50
    assert np.all(np.diff([theta for theta, _, _ in law.record]) > 0.0)
    assert pickle.loads(pickle.dumps(law)).on_solve is None and law.on_solve is not None
    with pytest.raises(ParameterError, match="on_solve"):
        EhlContact(params, on_solve=3)


def test_ehl_step_is_fine_near_the_reversals_only(rated):
    """ehl_step_angle within reversal_step_window of each reversal, step_growth x it elsewhere; bad values refused."""
    params, law, _ = rated
    for reversal in reversal_angles(params.cam.law, params.cam.base_radius):
        assert law.step_angle_at(reversal) == law.ehl_step_angle
        assert law.step_angle_at(reversal + 0.99 * law.reversal_step_window) == law.ehl_step_angle
    assert law.step_angle_at(0.0) == pytest.approx(law.step_growth * law.ehl_step_angle)
    assert law.step_growth == 2.5
    for bad in ({"step_growth": 0.5}, {"reversal_step_window": -0.1}, {"newton_tolerance": 0.5},
                {"separation_load_fraction": 0.0}, {"length_factor": 0.0}, {"grid_margin": math.nan},
                {"grid_slack": 1.1}, {"grid_margin": 2.0, "grid_slack": 1.8}):
        with pytest.raises(ParameterError):
            EhlContact(params, **bad)


def test_stress_during_the_run_equals_stress_after_it_and_a_map_cutting_the_contact_is_refitted():
    """The stored steps' stress maps are computed by a forked process (Linux; elsewhere a thread) while the run
    goes on (default) or after it (stress_workers=1, as in sweep workers): the same blocks on the same planned
    map give identical results.
    When a step's maximum falls on the planned map's sides or bottom the maps are made again on a map fitted
    to the stored fields (contact.stress.maps.default_map_region)."""
    from contact.stress import default_map_region

    class CuttingMap(EhlContact):
        def stress_map_grid(self):
            x_map, depths = super().stress_map_grid()
            return x_map[x_map >= 0.0], depths     # cuts through every contact

    params = engines.get()
    coarse = dict(nodes=128, ehl_step_angle=math.radians(1.0))
    runs = {}
    for key, law in (("thread", EhlContact(params, **coarse)), ("after", EhlContact(params, stress_workers=1,
                                                                                          **coarse)),
                     ("cut", CuttingMap(params, **coarse))):
        runs[key] = (law, vtmodel.simulate(params, engine_speed_rpm=3000.0, contact=law, revolutions=1.0).fields)
    law, fields = runs["thread"]
    half = law.storage_domain[1]
    assert fields["stress_x"][0] == pytest.approx(-half * (1.0 + 1.0 / law.domain_factor), rel=1e-12)
    assert fields["stress_depth"][-1] == pytest.approx(3.0 * half / law.domain_factor, rel=1e-12)
    assert law.stress_stream.mode == ("process" if sys.platform.startswith("linux") else "thread")
    assert runs["after"][0].stress_stream.mode == "serial"
    assert law.describe()["stress_maps"] == law.stress_stream.mode   # recorded in the results' contact-law description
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
    law = EhlContact(params, nodes=128, ehl_step_angle=math.radians(1.0), domain_factor=2.5)
    fields = vtmodel.simulate(params, engine_speed_rpm=3000.0, contact=law, revolutions=1.0).fields
    assert np.all(np.isfinite(fields["stress_tau1_max"])) and fields["stress_tau1_max"].max() > 0.0
    x_map = fields["stress_x"]
    assert np.min(np.abs(np.abs(x_map) - law.storage_domain[1])) > 0.4 * (x_map[1] - x_map[0])

    class Failing(EhlContact):
        def stored_fields(self, **options):
            raise AssertionError("not reached")

    failing = Failing(params, nodes=128, ehl_step_angle=math.radians(1.0))
    with pytest.raises(vtmodel.SimulationError):
        # the drive check fails after the run: tolerance far below what the integrator delivers
        vtmodel.simulate(params, engine_speed_rpm=3000.0, contact=failing, revolutions=1.0, max_steps=2000)
    stream = failing.stress_stream
    assert stream is None or stream.closed
    assert stream is None or not stream.worker_alive(timeout=5.0)


def test_a_failing_stress_stream_warns_and_the_fields_are_mapped_again():
    """A planned map with surface points on the EHL grid ends (where the shear jumps) makes the stream's maps fail:
    the run warns and maps the stored fields on a fitted map instead of losing them."""

    class EndMap(EhlContact):
        def stress_map_grid(self):
            half = self.storage_domain[1]
            return np.linspace(-half, half, 41), np.linspace(0.0, half, 11)

    params = engines.get()
    law = EndMap(params, nodes=128, ehl_step_angle=math.radians(1.0))
    with pytest.warns(RuntimeWarning, match="stress maps made during the run failed"):
        fields = vtmodel.simulate(params, engine_speed_rpm=3000.0, contact=law, revolutions=1.0).fields
    assert fields["stress_x"].size == 120 and np.all(np.isfinite(fields["stress_tau1_max"]))


# ---------------------------------------------------------------- flooded through the whole event (issue 14)
def _flooded_steady(params, solution):
    """Steady film of the coupled solve's instantaneous load, radius and entrainment speed on a long fine grid:
    inlet 30 sqrt(2 R h), outlet 3 sqrt(2 R h) with Moes' film h (10-20 % above the solved one), 2048 nodes
    (measured: within 0.1 % of 20 rigid lengths of inlet)."""
    lub = params.lubricant
    u = solution.entrainment_speed
    h = moes_central_film(solution.load_per_length, solution.radius, params.reduced_modulus, abs(u), lub.eta0,
                          lub.alpha)
    a = math.sqrt(2.0 * solution.radius * h)
    domain = (-30.0 * a, 3.0 * a) if u > 0 else (-3.0 * a, 30.0 * a)
    return solve_steady(solution.load_per_length, solution.radius, params.reduced_modulus, u, lub,
                        surfaces=params.surfaces, sliding_speed=solution.sliding_speed, nodes=2048, domain=domain)


def _solve_near(law, angle_deg):
    angles = np.degrees([wrapped_angle(theta) for theta, _, _ in law.record])
    k = int(np.argmin(np.abs(angles - angle_deg)))
    assert abs(angles[k] - angle_deg) <= 0.51 * math.degrees(law.step_angle_at(math.radians(angle_deg))) + 0.05
    return law.record[k][2]


@pytest.mark.validation
@pytest.mark.parametrize("fixture", ["low_speed", "rated"])
def test_flank_films_are_flooded(fixture, request):
    """The coupled central film on the flanks against the steady flooded film at the same instantaneous load,
    radius and entrainment speed (contact.ehl.solve_steady on a 30-rigid-length inlet), at 1400 and 3600 rpm.

    The tolerance is the transient physics, measured with a transient solve of the same load history on a
    fixed grid of 13 mm (2048 nodes, 0.05 deg steps) at 1400, 3000 and 3600 rpm: on the closing flank (+45 to
    +60 deg) the film follows the slowly changing kinematics and is 0.946-1.008 of the steady film (the coupled
    film within 2.5 % of that transient; measured here 0.936-0.997): tolerance 8 %.  On the opening flank the
    curvature jumps from 12 to 43 mm in the 5 deg after the opening ramp and the chain's load still rings after
    the lash take-up, so the film lags the steady one by up to its inlet transit time: 0.80-1.22 of it (coupled
    within 3.5 % of the transient; measured here 0.91-1.08): band 0.75-1.3, except within 6 deg after the
    tappet lands again from a separation, where the open gap's oil is still squeezing out.  The starved fixed grid of
    +-3 b_max gave 0.39-0.63 at +-50 and +-60 deg (3000 rpm)."""
    params, law, results = request.getfixturevalue(fixture)
    recontacts = [math.degrees(e.end_angle) for e in results.events if e.kind in ("lash_takeup_bounce",
                                                                                 "base_circle_hop")]
    for angle in (45.0, 50.0, 60.0, -45.0, -50.0, -60.0):
        if any(0.0 <= angle - end < 6.0 for end in recontacts):
            # within 6 deg after the tappet lands again from a separation (3600 rpm: a lash take-up bounce ends
            # at -64 deg) the film still squeezes out the oil of the open gap: 1.45 of the steady film at -60
            # deg, physics that a steady reference does not hold
            continue
        coupled = _solve_near(law, angle)
        ratio = coupled.h_central / _flooded_steady(params, coupled).h_central
        if angle > 0:
            assert ratio == pytest.approx(1.0, abs=0.08), (angle, ratio)
        else:
            assert 0.75 < ratio < 1.3, (angle, ratio)


@pytest.mark.parametrize("fixture", ["low_speed", "rated"])
def test_every_ehl_step_is_flooded_and_the_nose_is_resolved(fixture, request):
    """At every EHL solve the grid reaches the flooded inlet max(4.5 b, 10 sqrt(2 R h_c)) and outlet
    max(1.5 b, 3 sqrt(2 R h_c)) of the solved film (both sides the inlet within reversal_step_window of a
    reversal), and at the nose the grid has at least 12 (256 nodes) or 15 (320, the default) nodes per Hertz
    semi-width (measured 12.3 at 3600 rpm with 256 nodes; 25 at 1400 rpm with 320)."""
    params, law, _ = request.getfixturevalue(fixture)
    for theta, _, solution in law.record:
        required = ehl_grid.flooded_lengths(solution.load_per_length, solution.radius, params.reduced_modulus,
                                            solution.h_central, solution.entrainment_speed,
                                            symmetric=law.near_reversal(theta))
        assert ehl_grid.covers((solution.x[0], solution.x[-1]), required), (math.degrees(wrapped_angle(theta)),
                                                                           solution.x[[0, -1]], required)
    nose = _solve_near(law, 0.0)
    b = hertz_half_width(nose.load_per_length, nose.radius, params.reduced_modulus)
    assert b / (nose.x[1] - nose.x[0]) >= 12.0 * law.nodes / 256
    assert 10 < len(law.grid_changes) < 0.3 * law.solves


@pytest.mark.slow
@pytest.mark.validation
def test_opening_flank_follows_a_transient_reference(low_speed):
    """The departures of the opening flank from the steady film are the transient physics: the coupled film
    equals, within 3 %, a transient solve driven by the same loads, radii and speeds on one long fixed grid
    (12 mm, 1024 nodes, over 30 rigid lengths of inlet) with 0.1 deg steps (measured 0.2-0.7 % at -60, -55,
    -50 and -45 deg, where the film is 0.93-1.04 of the steady one)."""
    params, law, _ = low_speed
    records = [(wrapped_angle(theta), solution) for theta, _, solution in law.record]
    records = [(theta, s) for theta, s in records if math.radians(-66.0) <= theta <= math.radians(-40.0)]
    angle = np.array([theta for theta, _ in records])
    inputs = {key: np.array([getattr(s, key) for _, s in records])
              for key in ("load_per_length", "radius", "entrainment_speed")}
    omega = 1400.0 / 60.0 * math.pi
    start = math.radians(-64.5)
    theta = np.arange(start, angle[-1], math.radians(0.1))
    solver = TransientLineContact(params.reduced_modulus, params.lubricant, nodes=1024, domain=(-9e-3, 3e-3),
                                  surfaces=params.surfaces, load_stiffness=False, tolerance=1e-6)
    value = {key: np.interp(theta, angle, series) for key, series in inputs.items()}
    solver.initialise(value["radius"][0], value["entrainment_speed"][0], load_per_length=value["load_per_length"][0])
    films = [solver.solution.h_central]
    dt = math.radians(0.1) / omega
    for k in range(1, theta.size):
        films.append(solver.step(dt, radius=value["radius"][k], entrainment_speed=value["entrainment_speed"][k],
                                 load_per_length=value["load_per_length"][k]).h_central)
    for target in (-60.0, -55.0, -50.0, -45.0):
        coupled = _solve_near(law, target)
        at = wrapped_angle(next(t for t, _, s in law.record if s is coupled))
        reference = float(np.interp(at, theta, films))
        assert coupled.h_central == pytest.approx(reference, rel=0.03), target


def test_film_channels_are_positive_from_the_first_sample(rated):
    """No film channel holds 0 or a negative value, the first output sample (before any EHL solve: the
    separation gap) included."""
    _, law, results = rated
    for name in ("film_thickness_min", "film_thickness_central", "lambda_min"):
        values = results.channel(name)
        assert values.min() > 0.0, name
    assert results.film_thickness_min[0] == law.separation_gap


def test_loaded_view_gives_the_summary_figures(rated):
    """Results.loaded(): the EHL-active samples carrying >= 5 % of the peak force; the README snippet's minimum
    film and maximum coefficient of friction from it equal the summary's."""
    _, _, results = rated
    mask = results.loaded_mask()
    assert mask.any() and not mask.all()
    assert np.all(results.ehl_active[mask] > 0)
    assert np.all(results.cam_contact_force[mask] >= 0.05 * results.cam_contact_force.max())
    view = results.loaded()
    assert len(view) == int(mask.sum()) and view.channel_names == results.channel_names
    summary = summarise(results)
    assert view.film_thickness_min.min() == summary.film_min
    assert view.friction_coefficient.max() == summary.friction_coefficient_max
    # load_fraction 0: every EHL-active sample that carries load (the open gap's oil may pull a little)
    carrying = (results.ehl_active > 0) & (results.cam_contact_force >= 0.0)
    assert results.loaded(0.0).film_thickness_min.size == int(carrying.sum())
    with pytest.raises(ParameterError, match="load_fraction"):
        results.loaded(1.5)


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


def test_scenario_and_sweep_summaries_take_their_metrics_from_the_run_summary(rated):
    """vtmodel.run_summary is the one home of the run metrics: the scenario summary (window "run") and the sweep
    summary (window "last_revolution") equal window_metrics over their windows; on this one-revolution run the
    windows coincide, so the two summaries agree with each other.  Independent checks: the friction energy is
    numpy's trapezoid of the friction power (1e-12), and the mean friction torque (energy per revolution / 2 pi)
    equals the time mean of the friction force times the arm rb + s (1e-4: the flat follower's sliding speed is
    omega (rb + s))."""
    from vtmodel import sweep_analysis
    from vtmodel.run_summary import LAST_REVOLUTION, RUN, metric_channels, summary_window, window_metrics

    params, _, results = rated
    channels = metric_channels(results)
    whole = window_metrics(channels, summary_window(results.cam_angle, RUN))
    last = window_metrics(channels, summary_window(results.cam_angle, LAST_REVOLUTION))
    summary = summarise(results)
    swept = sweep_analysis.summarize_results(results, params=params, engine_speed_rpm=3600.0)
    assert summary.film_min == whole["film_thickness_min"] == swept["film_thickness_min"]
    assert summary.film_min_angle == wrapped_angle(whole["film_thickness_min_angle"])
    assert swept["film_thickness_min_angle"] == last["film_thickness_min_angle"]
    assert summary.pressure_max == whole["pressure_max"] == swept["pressure_max"]
    assert summary.friction_energy_per_revolution == whole["friction_energy_per_revolution"]
    assert swept["friction_energy_per_revolution"] == last["friction_energy_per_revolution"]
    assert summary.mean_friction_torque == whole["mean_friction_torque"]
    assert swept["mean_friction_torque"] == pytest.approx(summary.mean_friction_torque, rel=1e-12)
    assert summary.valve_seating_velocity == whole["seating_velocity"] == swept["seating_velocity"]
    revolutions = (results.cam_angle[-1] - results.cam_angle[0]) / (2.0 * math.pi)
    energy = np.trapezoid(results.friction_power, results.time) / revolutions
    assert summary.friction_energy_per_revolution == pytest.approx(energy, rel=1e-12)
    arm = results.cam_lift + params.cam.base_radius
    mean_torque = np.trapezoid(np.abs(results.friction_force) * arm, results.time) / results.time[-1]
    assert summary.mean_friction_torque == pytest.approx(mean_torque, rel=1e-4)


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
