"""Film and separation channels of a coupled run whose mean planes interpenetrate (Patir-Cheng, gamma = 9).

With longitudinal roughness (gamma = 9) the average flow model leaks pressure flow along the ridges and the nose
of the paper's engine at 1400 rpm runs at a mean-plane separation of about -0.05 sigma: a nominal separation below
zero with the asperities carrying 8 % of the load, while the mean gap sigma F_1(-h / sigma) stays about 75 nm. The
film channels report the mean gap, the separation channels the separation; the reference is the steady average flow
solve at the nose's load, radius and speeds, and Greenwood-Tripp's F_1 for the mean gap.
"""

import dataclasses
import math

import numpy as np
import pytest

import vtmodel
from contact.asperity import gt_integral
from contact.ehl import solve_steady
from vtmodel import engines
from vtmodel.scenario import QUICK


@pytest.fixture(scope="module")
def longitudinal():
    params = engines.get()
    surfaces = dataclasses.replace(params.surfaces, flow_factors="patir-cheng", surface_pattern=9.0)
    params = dataclasses.replace(params, surfaces=surfaces)
    # from the base circle (the chain starts at rest there) to 1 deg past the nose, quick EHL settings
    results = vtmodel.simulate(params, engine_speed_rpm=1400.0, contact="ehl", revolutions=80.0 / 360.0,
                               start_angle=-1.38, nodes=QUICK["nodes"], output_angle=math.radians(0.5),
                               contact_options={"ehl_step_angle": QUICK["ehl_step_angle"]})
    return params, results


def test_nose_film_is_the_mean_gap_of_the_steady_average_flow_solve(longitudinal):
    params, r = longitudinal
    sigma = params.surfaces.roughness
    k = len(r) - 1
    assert abs(math.degrees(r.cam_angle[k])) < 1.5 and r.ehl_active[k] == 1.0
    steady = solve_steady(r.ehl_load[k] / params.cam.width, r.radius_of_curvature[k], params.reduced_modulus,
                          r.entrainment_speed[k], params.lubricant, surfaces=params.surfaces,
                          sliding_speed=r.sliding_speed[k])
    # the case: the mean planes interpenetrate at the nose (steady and coupled alike)
    assert steady.h_central < 0.0 and r.separation_central[k] < 0.0
    assert r.separation_central[k] == pytest.approx(steady.h_central, abs=0.02 * sigma)  # measured 0.003 sigma
    mean_gap = sigma * float(gt_integral(1.0, -steady.h_central / sigma))
    assert r.film_thickness_central[k] == pytest.approx(mean_gap, rel=0.02)  # measured 0.3 %
    assert r.film_thickness_min[k] == pytest.approx(sigma * float(gt_integral(1.0, -steady.h_min / sigma)), rel=0.02)


def test_film_channels_are_positive_and_the_separation_has_its_own(longitudinal):
    params, r = longitudinal
    sigma = params.surfaces.roughness
    active = r.ehl_active > 0.5
    assert r.separation_min[active].min() < 0.0 < r.film_thickness_min.min()
    assert np.all(r.film_thickness_min >= r.separation_min) and np.all(r.film_thickness_central > 0.0)
    np.testing.assert_allclose(r.lambda_min, r.separation_min / sigma, rtol=1e-12)
    assert r.units["separation_min"] == r.units["film_thickness_min"] == "m"
    # the nose lies below the fits' range (h / sigma >= 0.5 for gamma = 9): flagged as the factors' extension
    assert r.flow_factor_extrapolated[-1] == 1.0 and r.units["flow_factor_extrapolated"] == "1"
    np.testing.assert_array_equal(r.flow_factor_extrapolated[active], (r.lambda_min[active] < 0.5).astype(float))
    fields = np.asarray(r.fields["film"])
    assert fields.size and fields.min() > 0.0  # the stored film distributions are films too


def test_a_film_that_is_not_positive_stops_the_run_with_a_named_error():
    """Without the contact factor the average flow model's film is the separation itself; at 700 rpm with
    gamma = 9 it falls below zero before the nose (steady solve at half the nose speeds: h_min = -14 nm), and the
    run stops with ContactSolverError naming the film, instead of reporting it."""
    from contact.errors import ContactSolverError

    params = engines.get()
    surfaces = dataclasses.replace(params.surfaces, flow_factors="patir-cheng", surface_pattern=9.0,
                                   contact_factor=False)
    with pytest.raises(ContactSolverError, match="film is not positive.*interpenetrate"):
        vtmodel.simulate(dataclasses.replace(params, surfaces=surfaces), engine_speed_rpm=700.0, contact="ehl",
                         revolutions=80.0 / 360.0, start_angle=-1.38, nodes=QUICK["nodes"],
                         output_angle=math.radians(0.5), contact_options={"ehl_step_angle": QUICK["ehl_step_angle"]})


def test_the_inlet_thermal_correction_never_thickens_the_film(longitudinal):
    """Wilson & Sheu's factor C < 1 thins a positive separation; a negative one (mean planes interpenetrating) is
    left as solved: scaling it by C would move it towards zero and make the mean gap larger, not smaller."""
    from contact.flow_factors import lubricant_film
    from vtmodel.thermal_channels import ThermalChannels

    params, r = longitudinal
    k = len(r) - 1
    state = (r.ehl_load[k] / params.cam.width, r.radius_of_curvature[k], params.reduced_modulus,
             r.entrainment_speed[k], params.lubricant)
    rough = solve_steady(*state, surfaces=params.surfaces, sliding_speed=r.sliding_speed[k])
    smooth_surfaces = dataclasses.replace(params.surfaces, flow_factors="none")
    smooth = solve_steady(*state, surfaces=smooth_surfaces, sliding_speed=r.sliding_speed[k])
    for surfaces, solution in ((params.surfaces, rough), (smooth_surfaces, smooth)):
        channels = ThermalChannels.for_contact(dataclasses.replace(params, surfaces=surfaces), True, True)
        out = channels.update(solution, float(r.time[k]), float(r.sliding_speed[k]))
        factor = out["thermal_film_factor"]
        assert 0.5 < factor < 1.0  # the nose at 1400 rpm: C about 0.9
        uncorrected = float(lubricant_film(solution.h_min, surfaces))
        assert out["film_thickness_min"] <= uncorrected
        if solution.h_min < 0.0:
            assert out["separation_min"] == solution.h_min and out["film_thickness_min"] == uncorrected
        else:
            assert out["separation_min"] == pytest.approx(factor * solution.h_min, rel=1e-12)
            assert out["film_thickness_min"] < uncorrected
    assert rough.h_min < 0.0 < smooth.h_min  # both branches taken
