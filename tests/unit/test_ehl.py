"""Unit tests of contact.ehl and contact.reynolds: API contract, history handling, robustness."""

import numpy as np
import pytest

from contact import ContactSolverError, ParameterError
from contact.asperity import Surfaces
from contact.ehl import LineContactSolution, TransientLineContact, solve_steady
from contact.reynolds import Operating, ReynoldsSystem, Scales
from contact.rheology import Lubricant

E_RED = 2.3e11  # [Pa]
RADIUS = 0.01  # [m]
LOAD = 1.0e5  # [N/m]
OIL = Lubricant(0.01, 1.5e-8)  # SAE 10W-30 near 90 C (issue 5 operating point)

SOLUTION_ARRAYS = ("x", "p", "h", "p_asperity", "tau_viscous", "tau_boundary")
SOLUTION_SCALARS = ("h_central", "h_min", "h_min_position", "p_max", "h0", "load_per_length",
                    "asperity_load_fraction", "asperity_load_per_length", "friction_force",
                    "viscous_friction", "boundary_friction", "friction_coefficient", "load_stiffness",
                    "squeeze_velocity_central", "iterations", "residual")


def _all_finite(solution: LineContactSolution) -> bool:
    arrays = all(np.all(np.isfinite(getattr(solution, name))) for name in SOLUTION_ARRAYS)
    scalars = all(np.isfinite(getattr(solution, name)) for name in SOLUTION_SCALARS)
    return arrays and scalars


@pytest.fixture(scope="module")
def steady():
    return solve_steady(LOAD, RADIUS, E_RED, 1.0, OIL, nodes=256, sliding_speed=0.5)


def test_steady_solution_fields_and_load_balance(steady):
    assert _all_finite(steady)
    assert steady.load_per_length == pytest.approx(LOAD, rel=1e-7)
    assert np.all(steady.p >= 0.0)
    assert steady.h_min <= steady.h_central
    assert steady.residual < 1e-7
    assert steady.load_stiffness > 0.0
    # smooth surfaces: no asperity load, no boundary friction
    assert steady.asperity_load_per_length == 0.0 and steady.boundary_friction == 0.0
    assert steady.friction_force == pytest.approx(steady.viscous_friction)
    assert steady.friction_coefficient == pytest.approx(steady.friction_force / LOAD)
    assert steady.viscous_friction > 0.0  # positive sliding speed


def test_steady_mirror_symmetry_in_speed_sign(steady):
    mirrored = solve_steady(LOAD, RADIUS, E_RED, -1.0, OIL, nodes=256, sliding_speed=0.5)
    assert mirrored.h_central == pytest.approx(steady.h_central, rel=1e-8)
    assert mirrored.h_min_position == pytest.approx(-steady.h_min_position, rel=1e-8)
    np.testing.assert_allclose(mirrored.p[::-1], steady.p, atol=1e-8 * steady.p_max)


def test_steady_load_stiffness_matches_finite_difference(steady):
    """-dW/dh0 against a central difference of the rigid-approach-driven solution."""
    contact = TransientLineContact(E_RED, OIL, nodes=256)
    contact.initialise(RADIUS, 1.0, load_per_length=LOAD)
    # A very long step makes the transient step the steady problem at fixed h0.
    dh = 1e-3 * contact.solution.h_central
    base = contact.solution.h0
    up = contact.step(1e3, radius=RADIUS, entrainment_speed=1.0, h0=base + dh, commit=False)
    down = contact.step(1e3, radius=RADIUS, entrainment_speed=1.0, h0=base - dh, commit=False)
    centre = contact.step(1e3, radius=RADIUS, entrainment_speed=1.0, h0=base, commit=False)
    fd = -(up.load_per_length - down.load_per_length) / (2 * dh)
    assert centre.load_stiffness == pytest.approx(fd, rel=2e-2)


@pytest.mark.parametrize("bad", [dict(load_per_length=-1.0), dict(radius=0.0), dict(entrainment_speed=0.0),
                                 dict(entrainment_speed=float("nan")), dict(nodes=3), dict(domain=(1.0, 2.0))])
def test_steady_rejects_bad_input(bad):
    args = dict(load_per_length=LOAD, radius=RADIUS, reduced_modulus=E_RED, entrainment_speed=1.0,
                lubricant=OIL)
    keywords = {k: bad.pop(k) for k in list(bad) if k in ("nodes", "domain")}
    args.update(bad)
    with pytest.raises(ParameterError):
        solve_steady(**args, **keywords)


@pytest.fixture()
def transient():
    contact = TransientLineContact(E_RED, OIL, nodes=128)
    contact.initialise(RADIUS, 1.0, load_per_length=LOAD)
    return contact


def test_step_with_load_and_with_h0(transient):
    by_load = transient.step(2e-5, radius=RADIUS, entrainment_speed=0.9, load_per_length=LOAD)
    assert _all_finite(by_load)
    assert by_load.load_per_length == pytest.approx(LOAD, rel=1e-7)
    by_gap = transient.step(2e-5, radius=RADIUS, entrainment_speed=0.9, h0=by_load.h0 - 1e-9)
    assert _all_finite(by_gap)
    assert by_gap.h0 == pytest.approx(by_load.h0 - 1e-9)
    assert by_gap.load_per_length > LOAD  # closing the gap raises the load
    assert by_gap.squeeze_velocity_central < 0.0
    assert transient.time == pytest.approx(4e-5)


def test_step_without_load_stiffness_gives_the_same_film():
    """load_stiffness=False skips one linear solve per step: same film, load_stiffness None."""
    films = []
    for flag in (True, False):
        contact = TransientLineContact(E_RED, OIL, nodes=128, load_stiffness=flag)
        contact.initialise(RADIUS, 1.0, load_per_length=LOAD)
        films.append(contact.step(2e-5, radius=RADIUS, entrainment_speed=0.9, load_per_length=1.1 * LOAD))
    np.testing.assert_array_equal(films[0].h, films[1].h)
    assert films[0].load_stiffness > 0.0 and films[1].load_stiffness is None


def test_commit_false_leaves_history_untouched(transient):
    reference = transient.step(2e-5, radius=RADIUS, entrainment_speed=0.5, load_per_length=LOAD, commit=False)
    for _ in range(3):  # trial evaluations with other inputs
        transient.step(2e-5, radius=RADIUS, entrainment_speed=-0.5, load_per_length=2 * LOAD, commit=False)
    assert transient.time == 0.0
    again = transient.step(2e-5, radius=RADIUS, entrainment_speed=0.5, load_per_length=LOAD)
    np.testing.assert_allclose(again.h, reference.h, rtol=1e-7)
    assert transient.time == pytest.approx(2e-5)


def test_snapshot_restore_round_trip(transient):
    saved = transient.snapshot()
    first = transient.step(2e-5, radius=RADIUS, entrainment_speed=0.2, load_per_length=LOAD)
    transient.step(2e-5, radius=RADIUS, entrainment_speed=0.0, load_per_length=LOAD)
    transient.restore(saved)
    assert transient.time == 0.0
    repeat = transient.step(2e-5, radius=RADIUS, entrainment_speed=0.2, load_per_length=LOAD)
    np.testing.assert_allclose(repeat.p, first.p, rtol=1e-7, atol=1e-7 * first.p_max)
    transient.restore(saved)  # a snapshot can be restored twice
    assert transient.time == 0.0


def test_shared_snapshot_is_not_altered_by_steps(transient):
    """snapshot(shared=True) holds the committed state by reference: steps build new states, so restoring it
    gives back exactly the state it was taken at (its arrays untouched)."""
    saved = transient.snapshot(shared=True)
    kept = {name: getattr(saved["state"], name).copy() for name in ("P", "q", "H")}
    time = transient.time
    first = transient.step(2e-5, radius=RADIUS, entrainment_speed=0.2, load_per_length=LOAD)
    transient.step(2e-5, radius=RADIUS, entrainment_speed=0.1, load_per_length=LOAD)
    for name, value in kept.items():
        np.testing.assert_array_equal(getattr(saved["state"], name), value)
    transient.restore(saved)
    assert transient.time == time
    repeat = transient.step(2e-5, radius=RADIUS, entrainment_speed=0.2, load_per_length=LOAD)
    np.testing.assert_allclose(repeat.p, first.p, rtol=1e-7, atol=1e-7 * first.p_max)
    transient.restore(saved)


def test_step_requires_exactly_one_driver(transient):
    with pytest.raises(ParameterError):
        transient.step(1e-5, radius=RADIUS, entrainment_speed=1.0)
    with pytest.raises(ParameterError):
        transient.step(1e-5, radius=RADIUS, entrainment_speed=1.0, load_per_length=LOAD, h0=1e-7)
    with pytest.raises(ParameterError):
        transient.step(-1e-5, radius=RADIUS, entrainment_speed=1.0, load_per_length=LOAD)


def test_uninitialised_and_u_zero_initialisation():
    contact = TransientLineContact(E_RED, OIL, nodes=64)
    with pytest.raises(ContactSolverError):
        contact.step(1e-5, radius=RADIUS, entrainment_speed=0.0, h0=1e-6)
    with pytest.raises(ParameterError):
        contact.initialise(RADIUS, 0.0, load_per_length=LOAD)
    start = contact.initialise(RADIUS, 0.0, h0=1e-6)
    assert start.load_per_length == 0.0 and start.p_max == 0.0
    squeezed = contact.step(1e-5, radius=RADIUS, entrainment_speed=0.0, h0=0.99e-6)
    assert squeezed.load_per_length > 0.0
    # the elastic deflection grows with the squeeze pressure and slows the central approach
    assert -1e-3 < squeezed.squeeze_velocity_central < 0.0
    rigid = TransientLineContact(E_RED, OIL, nodes=64, rigid=True)
    rigid.initialise(RADIUS, 0.0, h0=1e-6)
    squeezed = rigid.step(1e-5, radius=RADIUS, entrainment_speed=0.0, h0=0.99e-6)
    assert squeezed.squeeze_velocity_central == pytest.approx(-1e-3, rel=1e-9)


def test_failure_raises_contact_solver_error_with_state(monkeypatch, transient):
    """A Newton failure at every substep level ends in ContactSolverError carrying inputs and state."""
    import contact.ehl_transient as ehl_module
    from contact.reynolds import NewtonFailure

    def failing(*args, **kwargs):
        raise NewtonFailure("forced", {"P": np.zeros(3), "iteration": 1})

    monkeypatch.setattr(ehl_module, "solve", failing)
    with pytest.raises(ContactSolverError) as info:
        transient.step(1e-5, radius=RADIUS, entrainment_speed=1.0, load_per_length=LOAD)
    assert info.value.inputs["dt"] == 1e-5
    assert "P" in info.value.state
    assert transient.time == 0.0


def test_rough_surfaces_share_the_load():
    surfaces = Surfaces(roughness=0.2e-6, asperity_density=1e10, asperity_radius=5e-6)
    rough = solve_steady(LOAD, RADIUS, E_RED, 0.05, OIL, nodes=256, surfaces=surfaces, sliding_speed=0.1)
    assert _all_finite(rough)
    assert 0.0 < rough.asperity_load_fraction < 1.0
    assert rough.film_load_per_length + rough.asperity_load_per_length == pytest.approx(LOAD, rel=1e-7)
    assert rough.boundary_friction > 0.0


def test_reynolds_jacobian_matches_finite_differences():
    """The banded local Jacobians times the influence matrix reproduce dR/dP and dR/dH0 (Barus, Roelands with
    Dowson-Higginson, isoviscous incompressible; smooth and rough surfaces, whose regularised flow film
    sigma ln(1 + e^(k H / sigma)) / k is exercised where H ~ sigma)."""
    rng = np.random.default_rng(3)
    scales = Scales(1e-4, RADIUS, E_RED)
    x = np.linspace(-4e-4, 4e-4, 41)
    rough = Surfaces(roughness=0.5e-6)  # sigma = 0.5 film scales; H0 = -0.45 puts the centre at H ~ 0.15
    cases = [(Lubricant(0.01, 2e-8, viscosity="barus"), None, 0.3), (OIL, None, 0.3),
             (Lubricant(0.01, 2e-8, viscosity="isoviscous", compressible=False), rough, -0.45), (OIL, rough, -0.45)]
    for lubricant, surfaces, H0 in cases:
        for kappa_u in (3.0, -3.0):
            system = ReynoldsSystem(x, scales, lubricant, surfaces=surfaces)
            P = 0.5 * np.sqrt(np.clip(1 - (x / 1e-4) ** 2, 0, None)) + 0.01 * rng.random(41)
            P[0] = P[-1] = 0.0
            op = Operating(0.5, kappa_u, time_coefficient=2.0, history=rng.random(41))
            ev = system.evaluate(P, H0, op)
            J = system.dense_jacobian(ev)
            numeric = np.empty_like(J)
            for j in range(41):
                d = np.zeros(41)
                d[j] = 1e-7
                numeric[:, j] = (system.evaluate(P + d, H0, op, jacobian=False).residual
                                 - system.evaluate(P - d, H0, op, jacobian=False).residual) / 2e-7
            assert np.abs(J - numeric).max() < 1e-8 * np.abs(J).max()


def test_regrid_keeps_the_film_and_the_load():
    contact = TransientLineContact(E_RED, OIL, nodes=128)
    start = contact.initialise(RADIUS, 1.0, load_per_length=LOAD)
    wider = (1.2 * contact.x[0], 1.2 * contact.x[-1])
    moved = contact.regrid(domain=wider, nodes=257)
    assert contact.x.size == 257 and contact.x[0] == pytest.approx(wider[0])
    assert moved.load_per_length == pytest.approx(LOAD, rel=0.02)  # interpolation of p only
    assert moved.h0 == start.h0
    after = contact.step(1e-5, radius=RADIUS, entrainment_speed=1.0, load_per_length=LOAD)
    assert after.load_per_length == pytest.approx(LOAD, rel=1e-6)
    assert after.h_central == pytest.approx(start.h_central, rel=0.05)


def test_cam_like_event_with_rough_surfaces_and_friction():
    """Radius, speed (through two reversals) and load all vary each step; rough surfaces share the load."""
    surfaces = Surfaces(roughness=0.2e-6)
    contact = TransientLineContact(E_RED, OIL, nodes=192, surfaces=surfaces, domain=(-7e-4, 7e-4))
    phase = np.linspace(-1.0, 1.0, 120)
    radii = 0.002 + 0.038 * phase**2
    speeds = 5.0 * (1.6 * phase**2 - 0.6)
    loads = 2e4 + 2.8e5 * np.cos(0.5 * np.pi * phase) ** 2
    contact.initialise(radii[0], speeds[0], load_per_length=loads[0])
    friction = []
    for r, u, w in zip(radii, speeds, loads, strict=True):
        solution = contact.step(4e-5, radius=r, entrainment_speed=u, load_per_length=w, sliding_speed=-1.0)
        assert _all_finite(solution)
        assert solution.load_per_length == pytest.approx(w, rel=1e-5)
        assert solution.film_load_per_length + solution.asperity_load_per_length == pytest.approx(
            solution.load_per_length)
        friction.append(solution.friction_coefficient)
    assert np.all(np.array(friction) < 0.0)  # friction opposes the (negative) sliding speed
    assert contact.time == pytest.approx(120 * 4e-5)


@pytest.mark.parametrize("nodes", [512, 1024])
def test_two_grid_preconditioner_is_mesh_independent(nodes):
    """GMRES with the two-grid cycle solves a transient Newton system in a few iterations at any N."""
    import contact.newton as newton
    from contact.precondition import TwoGridPreconditioner, gmres

    contact = TransientLineContact(E_RED, OIL, nodes=nodes)
    contact.initialise(RADIUS, 1.0, load_per_length=LOAD)
    system = contact.system
    state = contact.history
    sc = system.scales
    op = Operating(sc.radius / (2 * RADIUS), sc.kappa_u(OIL.eta0, 0.8), sc.kappa_t(OIL.eta0) / 2e-5,
                   -sc.kappa_t(OIL.eta0) * state.q / 2e-5, LOAD / sc.load)
    ev = system.evaluate(state.P, state.H0, op)
    scale = newton._scaling(system, ev, state.P, np.arange(nodes) % (nodes - 1) != 0)[0]
    active = np.zeros(nodes, bool)
    active[[0, -1]] = True
    active |= (state.P <= -scale * ev.residual) & (np.arange(nodes) > 0)
    matrix = newton._NewtonMatrix(system, ev, scale, active, LOAD / sc.load, True)
    rhs = np.random.default_rng(1).standard_normal(matrix.size)
    preconditioner = TwoGridPreconditioner(matrix, system.transfer(), system.kernel.column)
    x, converged, iterations = gmres(matrix.matvec, preconditioner, rhs, 1e-8, 40)
    assert converged and iterations <= 15
    np.testing.assert_allclose(x, np.linalg.solve(matrix.dense(), rhs), rtol=1e-5,
                               atol=1e-6 * np.abs(x).max())


def test_transient_load_stiffness_matches_finite_difference():
    """-dW/dh0 of one implicit step (history fixed), load mode, against h0-driven trial steps (1 %)."""
    contact = TransientLineContact(E_RED, OIL, nodes=128, tolerance=1e-10)
    contact.initialise(RADIUS, 1.0, load_per_length=LOAD)
    contact.step(2e-5, radius=RADIUS, entrainment_speed=0.9, load_per_length=LOAD)
    base = contact.step(2e-5, radius=RADIUS, entrainment_speed=0.8, load_per_length=LOAD, commit=False)
    dh = 1e-4 * base.h_central
    up = contact.step(2e-5, radius=RADIUS, entrainment_speed=0.8, h0=base.h0 + dh, commit=False)
    down = contact.step(2e-5, radius=RADIUS, entrainment_speed=0.8, h0=base.h0 - dh, commit=False)
    finite_difference = -(up.load_per_length - down.load_per_length) / (2 * dh)
    assert base.load_stiffness == pytest.approx(finite_difference, rel=1e-2)
    assert up.load_stiffness == pytest.approx(finite_difference, rel=2e-2)  # h0 mode reports it too


def test_rough_reversal_with_a_long_stop_rebuilds_the_film():
    """Heavy load held at u = 0: the film collapses locally, asperities take load, the film rebuilds."""
    contact = TransientLineContact(E_RED, OIL, nodes=192, surfaces=Surfaces(roughness=0.2e-6))
    radius, load = 0.01, 3.0e5
    contact.initialise(radius, 1.0, load_per_length=load)
    speeds = np.concatenate([np.linspace(1.0, 0.0, 40), np.zeros(60), np.linspace(0.0, -1.0, 60)])
    shares, films = [], []
    for u in speeds:
        solution = contact.step(2e-5, radius=radius, entrainment_speed=u, load_per_length=load)
        assert _all_finite(solution)
        assert solution.load_per_length == pytest.approx(load, rel=1e-5)
        shares.append(solution.asperity_load_fraction)
        films.append(solution.h_min)
    assert max(shares[40:100]) > shares[0]  # the asperities carry more during the stop
    assert films[-1] > min(films)  # and the film recovers once entrainment resumes


def test_h0_driven_replay_of_a_load_driven_reversal():
    """Driving the contact with the h0 history of a load-driven run returns the same load at every step."""
    speeds = np.linspace(1.0, -1.0, 30)
    by_load = TransientLineContact(E_RED, OIL, nodes=128, tolerance=1e-9)
    by_gap = TransientLineContact(E_RED, OIL, nodes=128, tolerance=1e-9)
    by_load.initialise(RADIUS, 1.0, load_per_length=LOAD)
    by_gap.initialise(RADIUS, 1.0, load_per_length=LOAD)
    for u in speeds:
        reference = by_load.step(2e-5, radius=RADIUS, entrainment_speed=u, load_per_length=LOAD)
        replay = by_gap.step(2e-5, radius=RADIUS, entrainment_speed=u, h0=reference.h0)
        assert replay.load_per_length == pytest.approx(LOAD, rel=1e-5)
        assert replay.h_min == pytest.approx(reference.h_min, rel=1e-5)


def test_restore_across_a_regrid():
    contact = TransientLineContact(E_RED, OIL, nodes=128)
    contact.initialise(RADIUS, 1.0, load_per_length=LOAD)
    saved = contact.snapshot()
    contact.regrid(nodes=200)
    assert contact.nodes == 200 and contact.x.size == 200
    contact.restore(saved)
    assert contact.nodes == 128 and contact.x.size == 128
    solution = contact.step(2e-5, radius=RADIUS, entrainment_speed=1.0, load_per_length=LOAD)
    assert solution.x.size == 128 and solution.load_per_length == pytest.approx(LOAD, rel=1e-6)


def test_transient_grid_covers_the_widest_and_resolves_the_narrowest_contact():
    from contact.ehl import transient_grid
    from contact.elasticity import hertz_half_width

    loads = np.array([0.0, 2e4, 1e5, 3e5])
    radii = np.array([0.04, 0.04, 0.01, 0.002])
    domain, nodes = transient_grid(loads, radii, E_RED, nodes_per_half_width=20)
    widths = [hertz_half_width(w, r, E_RED) for w, r in zip(loads[1:], radii[1:], strict=True)]
    widest, narrowest = max(widths), min(widths)
    assert domain == pytest.approx((-4.5 * widest, 4.5 * widest))
    assert nodes % 2 == 1
    assert (domain[1] - domain[0]) / (nodes - 1) <= narrowest / 20
    with pytest.raises(ParameterError):
        transient_grid([0.0], [0.01], E_RED)
