"""The fast paths of the coupled run give the results of the general ones (bit for bit or to round-off)."""

import dataclasses
import math

import numpy as np
import pytest

from contact.asperity import Surfaces
from contact.ehl import TransientLineContact, solve_steady
from contact.rheology import Lubricant, viscosity_at_temperature
from contact.squeeze import martin_rolling_load, rigid_squeeze_load, separated_film_load
from contact.thermal_contact import thermal_contact_state

CASES = [  # film [m], approach speed [m/s], radius [m], viscosity [Pa s], cavitation tension [Pa]
    (1e-6, 0.1, 0.01, 0.01, 1e5),  # closing: full film
    (1e-6, -0.1, 0.01, 0.01, 1e5),  # opening: clipped
    (1e-5, -1e-3, 0.02, 0.05, 1e5),  # opening slowly: no clipping (x_c = 0)
    (2e-7, -3.0, 0.01, 0.01, 1e5),  # opening fast: strongly clipped
    (1e-6, -0.1, 0.01, 0.01, math.inf),  # full film tension
    (1e-6, 0.0, 0.01, 0.01, 1e5),
]


@pytest.mark.parametrize("case", CASES)
def test_scalar_squeeze_load_equals_the_array_form(case):
    film, speed, radius, eta, tension = case
    scalar = rigid_squeeze_load(film, speed, radius, eta, tension)
    array = rigid_squeeze_load(np.array([film]), np.array([speed]), np.array([radius]), eta, tension)[0]
    assert isinstance(scalar, float)
    assert scalar == pytest.approx(array, rel=1e-14, abs=0.0)
    rolling = martin_rolling_load(film, -2.0, radius, eta)
    assert isinstance(rolling, float)
    assert rolling == pytest.approx(martin_rolling_load(np.array([film]), -2.0, radius, eta)[0], rel=1e-15)
    total = separated_film_load(film, speed, 1.5, radius, eta, tension)
    assert total == pytest.approx(scalar + martin_rolling_load(film, 1.5, radius, eta), rel=1e-15)


def test_scalar_squeeze_load_keeps_nan_visible():
    assert math.isnan(rigid_squeeze_load(math.nan, -0.1, 0.01, 0.01, 1e5))


@pytest.mark.parametrize("viscosity", ["roelands", "barus", "isoviscous"])
@pytest.mark.parametrize("shear_law", ["limiting", "paper", "eyring", "newtonian"])
def test_compiled_shear_at_film_temperature_solves_the_general_laws(viscosity, shear_law):
    """The compiled iteration's root satisfies tau = law(eta(p, dT), dT), dT = T_wall + |tau u_s| h / (12 K_f), with
    the viscosity and shear written by contact.rheology and contact.friction, to its 1e-8, for every viscosity and
    shear law and a negative sliding speed."""
    from contact.friction import lubricant_shear_stress, shear_at_film_temperature

    lub = Lubricant(eta0=0.0125, alpha=1.4e-8, viscosity=viscosity, shear_law=shear_law,
                    temperature_viscosity_coefficient=0.03, limiting_shear_temperature_coefficient=0.01)
    p = np.array([0.0, 1e6, 1e8, 3e8, 5e8, 7e8, 9e8, 1.1e9])
    h = np.array([1e-5, 2e-6, 5e-7, 2e-7, 1e-7, 8e-8, 5e-8, 4e-8])
    wall = np.linspace(0.0, 30.0, p.size)
    us = -2.5
    tau, rise = shear_at_film_temperature(p, h, wall, us, lub)
    assert np.array_equal(rise, wall + np.abs(tau) * (abs(us) * h / (12.0 * lub.thermal_conductivity)))
    law = lubricant_shear_stress(p, h, viscosity_at_temperature(p, rise, lub), us, lub, rise)
    top = np.abs(lubricant_shear_stress(p, h, viscosity_at_temperature(p, wall, lub), us, lub, wall))
    assert np.all(np.abs(tau - law) <= 1e-8 * top)
    assert np.all(tau <= 0.0) and np.all(np.abs(tau) <= top)


def test_shear_at_film_temperature_refuses_the_roelands_pole():
    from contact.errors import ParameterError
    from contact.friction import shear_at_film_temperature

    lub = Lubricant(eta0=0.0125, alpha=1.4e-8)
    with pytest.raises(ParameterError, match="temperature_rise"):
        shear_at_film_temperature(np.zeros(3), np.full(3, 1e-7), np.full(3, -1000.0), 1.0, lub)


def test_thermal_state_reuses_the_solved_area_fraction_only_for_its_own_film():
    lub = Lubricant(eta0=0.0125, alpha=1.4e-8, rho0=850.0)
    surfaces = Surfaces()
    solution = solve_steady(1.5e5, 6e-3, 2.26e11, 2.0, lub, nodes=256, sliding_speed=3.0, surfaces=surfaces)
    assert solution.extra["area_fraction"][1] is solution.h
    kept = thermal_contact_state(solution, lub, surfaces, 3.5, 0.5)
    bare = dataclasses.replace(solution, extra={"shear_film": solution.extra["shear_film"]})  # recomputes it
    again = thermal_contact_state(bare, lub, surfaces, 3.5, 0.5)
    assert again.viscous_friction == kept.viscous_friction
    assert np.array_equal(again.partition.temperature, kept.partition.temperature)
    # another film (a copy with h changed) or other surfaces: the stored fraction is not used
    thinner = dataclasses.replace(solution, h=0.5 * solution.h)
    rougher = Surfaces(roughness=2.0 * surfaces.roughness)
    for case, surf in ((thinner, surfaces), (solution, rougher)):
        fresh = dataclasses.replace(case, extra={"shear_film": case.extra["shear_film"]})
        assert (thermal_contact_state(case, lub, surf, 3.5, 0.5).viscous_friction
                == thermal_contact_state(fresh, lub, surf, 3.5, 0.5).viscous_friction)


def test_snapshot_is_unchanged_by_later_steps_and_regrids():
    lub = Lubricant(eta0=0.0125, alpha=1.4e-8, rho0=850.0)
    contact = TransientLineContact(2.26e11, lub, nodes=128, domain=(-6e-4, 3e-4))
    contact.initialise(0.02, 2.0, load_per_length=1e5)
    contact.step(2e-5, radius=0.02, entrainment_speed=2.0, load_per_length=1.05e5)
    saved = contact.snapshot()
    history = saved["state"]
    frozen = {f.name: (value.copy() if isinstance(value := getattr(history, f.name), np.ndarray) else value)
              for f in dataclasses.fields(history)}
    solution = history.solution
    extra = dict(solution.extra)
    for _ in range(2):
        contact.step(2e-5, radius=0.021, entrainment_speed=1.5, load_per_length=1.1e5)
    contact.regrid(domain=(-7e-4, 4e-4), nodes=160)
    contact.solution.extra["marker"] = 1.0
    for key, value in frozen.items():
        if isinstance(value, np.ndarray):
            assert np.array_equal(getattr(history, key), value), key
        else:
            assert getattr(history, key) is value or getattr(history, key) == value, key
    assert solution.extra == extra
    contact.restore(saved)
    assert contact.nodes == 128 and contact.solution.p.size == 128
    first = contact.step(2e-5, radius=0.021, entrainment_speed=1.5, load_per_length=1.1e5)
    contact.restore(saved)
    second = contact.step(2e-5, radius=0.021, entrainment_speed=1.5, load_per_length=1.1e5)
    # the solver's scratch (recent LU factors) is not history: equal to the Newton tolerance, not bit for bit
    np.testing.assert_allclose(second.p, first.p, rtol=1e-6, atol=1e-6 * first.p_max)
