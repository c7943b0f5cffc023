"""The coated tappet in the EHL solvers: solve_steady(coating=) and TransientLineContact(coating=).

References: the limits of the layered half-plane (Burmister 1945; King & O'Sullivan 1987) applied to the
EHL line contact: a coating of the substrate's material is the uncoated contact; a coating much thicker
than the contact is a contact with the coating's reduced modulus E'_c = 2 / (c_cam + c_c); a vanishingly
thin one the uncoated contact.  Tolerances are stated per test.
"""

import numpy as np
import pytest

from contact import ParameterError
from contact.ehl import TransientLineContact, solve_steady
from contact.elasticity import Coating, hertz_half_width, reduced_modulus
from contact.rheology import Lubricant

pytestmark = pytest.mark.validation

E_PAIR = reduced_modulus(210e9, 0.3, 210e9, 0.3)
STEEL = dict(substrate_modulus=210e9, substrate_poisson=0.3)
LOAD, RADIUS, SPEED = 2e5, 0.01, 2.0
LUBRICANT = Lubricant(0.01, 2e-8)
B = hertz_half_width(LOAD, RADIUS, E_PAIR)
DOMAIN = (-4.5 * B, 1.5 * B)
NODES = 256


def steady(e_red=E_PAIR, **options):
    return solve_steady(LOAD, RADIUS, e_red, SPEED, LUBRICANT, nodes=NODES, domain=DOMAIN, **options)


@pytest.fixture(scope="module")
def uncoated():
    return steady()


def test_substrate_material_coating_is_the_uncoated_contact(uncoated):
    """Same film, pressure and h0 to 1e-12 (the influence column is the same to round-off)."""
    coated = steady(coating=Coating(B, 210e9, 0.3, **STEEL))
    for name in ("h_central", "h_min", "p_max", "h0"):
        assert getattr(coated, name) == pytest.approx(getattr(uncoated, name), rel=1e-12)


def test_thick_coating_is_the_coating_half_space():
    """t = 1000 b, E_c = E_s / 3: h_c, h_min, p_max equal the uncoated solve with E'_c to 1e-4
    (the kernel differs from the E'_c one by O((domain / t)^2))."""
    coating = Coating(1000 * B, 70e9, 0.22, **STEEL)
    coated = steady(coating=coating)
    half_space = steady(e_red=coating.coated_reduced_modulus(E_PAIR))
    for name in ("h_central", "h_min", "p_max"):
        assert getattr(coated, name) == pytest.approx(getattr(half_space, name), rel=1e-4)


def test_thin_coating_is_the_uncoated_contact_and_a_soft_layer_lowers_the_pressure(uncoated):
    """t = 1e-3 b: within 2e-3 of the uncoated h_c, h_min, p_max; t = 0.3 b of E_s / 3: p_max clearly lower
    (between the uncoated and the coating half-space values)."""
    thin = steady(coating=Coating(1e-3 * B, 70e9, 0.22, **STEEL))
    for name in ("h_central", "h_min", "p_max"):
        assert getattr(thin, name) == pytest.approx(getattr(uncoated, name), rel=2e-3)
    soft = Coating(0.3 * B, 70e9, 0.22, **STEEL)
    layer = steady(coating=soft)
    half_space = steady(e_red=soft.coated_reduced_modulus(E_PAIR))
    assert half_space.p_max < 0.98 * layer.p_max < 0.98 * uncoated.p_max


def test_transient_contact_with_a_coating_starts_from_the_coated_steady_state():
    """initialise(load) equals solve_steady(coating=) on the same grid (1e-6), and a step at constant
    conditions keeps it (2e-3: the time discretisation of a state at rest)."""
    coating = Coating(0.3 * B, 630e9, 0.22, **STEEL)
    reference = steady(coating=coating)
    contact = TransientLineContact(E_PAIR, LUBRICANT, nodes=NODES, domain=DOMAIN, coating=coating)
    start = contact.initialise(RADIUS, SPEED, load_per_length=LOAD)
    for name in ("h_central", "h_min", "p_max"):
        assert getattr(start, name) == pytest.approx(getattr(reference, name), rel=1e-6)
    after = contact.step(1e-5, radius=RADIUS, entrainment_speed=SPEED, load_per_length=LOAD)
    assert after.h_central == pytest.approx(reference.h_central, rel=2e-3)
    regridded = contact.regrid(nodes=NODES + 64)
    assert regridded.h_central == pytest.approx(reference.h_central, rel=2e-2)


def test_default_domain_holds_a_thick_soft_coating():
    """E_c = E_s / 10, t = 100 b widens the contact 2.3 times: with the default domain (sized by the softer
    E'_c) solve_steady converges and equals the solve with E'_c to 1e-3 in h_c and p_max; so does the
    transient contact's start against the E'_c transient contact on its own default grid."""
    coating = Coating(100 * B, 21e9, 0.3, **STEEL)
    coated = solve_steady(LOAD, RADIUS, E_PAIR, SPEED, LUBRICANT, nodes=NODES, coating=coating)
    half_space = solve_steady(LOAD, RADIUS, coating.coated_reduced_modulus(E_PAIR), SPEED, LUBRICANT, nodes=NODES)
    assert coated.boundary_pressure_ratio < 1e-3
    for name in ("h_central", "p_max"):
        assert getattr(coated, name) == pytest.approx(getattr(half_space, name), rel=1e-3)
    start = TransientLineContact(E_PAIR, LUBRICANT, nodes=NODES, coating=coating).initialise(
        RADIUS, SPEED, load_per_length=LOAD)
    reference = TransientLineContact(coating.coated_reduced_modulus(E_PAIR), LUBRICANT, nodes=NODES).initialise(
        RADIUS, SPEED, load_per_length=LOAD)
    np.testing.assert_allclose(start.x, reference.x, rtol=1e-12)
    assert start.boundary_pressure_ratio < 1e-3
    for name in ("h_central", "p_max"):
        assert getattr(start, name) == pytest.approx(getattr(reference, name), rel=1e-3)


def test_bad_coating_arguments_are_named():
    with pytest.raises(ParameterError) as info:
        steady(coating="DLC 2 um")
    assert info.value.field == "coating"
    with pytest.raises(ParameterError) as info:
        TransientLineContact(E_PAIR, LUBRICANT, coating=3e-6)
    assert info.value.field == "coating"
    # the uncoated pair's E' must be softer than the substrate alone allows
    with pytest.raises(ParameterError) as info:
        steady(e_red=2.5 * E_PAIR, coating=Coating(B, 70e9, 0.22, **STEEL))
    assert info.value.field == "reduced_modulus"
