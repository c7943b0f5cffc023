"""The Newton linear algebra of the EHL solvers: dense refresh, kept factors, GMRES, checks."""

import numpy as np
import pytest

import contact.reynolds  # noqa: F401  (first: contact.newton is imported through it)
from contact import newton
from contact.asperity import Surfaces
from contact.ehl import TransientLineContact, solve_steady
from contact.ehl_setup import ensure_finite
from contact.errors import ContactSolverError
from contact.precondition import Workspace, gmres
from contact.reynolds import Operating, ReynoldsSystem, Scales
from contact.rheology import Lubricant

E_RED = 2.3e11
OIL = Lubricant(0.01, 1.5e-8)
RADIUS = 0.01
LOAD = 1e5


def _newton_matrix(nodes=65, rough=True, load_mode=True):
    """A Newton matrix of a Hertz-like pressure with a few active (cavitated) rows."""
    scales = Scales(1e-4, RADIUS, E_RED)
    x = np.linspace(-4e-4, 4e-4, nodes)
    surfaces = Surfaces(roughness=0.05e-6) if rough else None
    system = ReynoldsSystem(x, scales, OIL, surfaces=surfaces)
    P = np.sqrt(np.clip(1 - (x / 1e-4) ** 2, 0, None))
    op = Operating(0.5, 3.0, time_coefficient=2.0, history=np.full(nodes, 0.1),
                   load=float(P.sum() * system.dX) if load_mode else None)
    ev = system.evaluate(P, 0.3, op)
    scale = newton._scaling(system, ev, P, np.arange(P.size) % (P.size - 1) != 0)[0]
    active = np.zeros(nodes, bool)
    active[[0, 1, 2, -3, -2, -1]] = True
    return newton._NewtonMatrix(system, ev, scale, active, 2.0, load_mode)


@pytest.mark.parametrize("rough,load_mode", [(True, True), (False, False)])
def test_dense_newton_matrix_is_its_operator(rough, load_mode):
    """The dense refresh (B_h K by rows of K, bands on the diagonals) equals the matrix-free product, also
    built into a reused buffer and from an explicit dR/dP."""
    matrix = _newton_matrix(rough=rough, load_mode=load_mode)
    rng = np.random.default_rng(0)
    A = matrix.dense()
    buffer = np.full((matrix.size, matrix.size), np.nan)
    assert matrix.dense(out=buffer) is buffer
    np.testing.assert_array_equal(buffer, A)
    np.testing.assert_allclose(matrix.dense(J=matrix.system.dense_jacobian(matrix.ev)), A, rtol=1e-12,
                               atol=1e-14 * np.abs(A).max())
    for _ in range(3):
        v = rng.standard_normal(matrix.size)
        np.testing.assert_allclose(A @ v, matrix.matvec(v), rtol=1e-12, atol=1e-12 * np.abs(A @ v).max())


def test_refresh_factorises_in_the_kept_buffer_and_solves_exactly():
    """A refresh builds the matrix and its factors in the workspace's buffer (no new N x N arrays) and solves
    the system directly; the next solve is preconditioned by those factors."""
    matrix = _newton_matrix()
    rhs = np.random.default_rng(1).standard_normal(matrix.size)
    workspace = Workspace()
    x = newton._linear_solve(matrix, rhs, workspace, {})
    assert workspace.factorisations == 1 and workspace.lu[0].base is workspace.buffer(matrix.size)
    np.testing.assert_allclose(x, np.linalg.solve(matrix.dense(), rhs), rtol=1e-9, atol=1e-12 * np.abs(x).max())
    y = newton._linear_solve(matrix, 2.0 * rhs, workspace, {}, 1e-10)
    assert workspace.factorisations == 1 and workspace.krylov_iterations <= 2
    np.testing.assert_allclose(y, 2.0 * x, rtol=1e-8, atol=1e-10 * np.abs(x).max())


def test_workspace_copy_keeps_its_factors_when_the_original_refreshes():
    first, second = _newton_matrix(), _newton_matrix()
    second.ev.jac_p *= 2.0
    second = newton._NewtonMatrix(second.system, second.ev, second.scale_c, second.active, 2.0, True)
    workspace = Workspace()
    rhs = np.ones(first.size)
    newton._linear_solve(first, rhs, workspace, {})
    copy = workspace.copy()
    kept = copy.lu[0].copy()
    workspace.stale = True
    newton._linear_solve(second, rhs, workspace, {})
    assert workspace.factorisations == 2
    np.testing.assert_array_equal(copy.lu[0], kept)


def test_gmres_beyond_one_block_of_krylov_vectors():
    """A system needing many more iterations than one block of Krylov vectors (8) is solved exactly."""
    rng = np.random.default_rng(3)
    n = 60
    A = np.eye(n) + 0.4 * rng.standard_normal((n, n)) / np.sqrt(n)
    b = rng.standard_normal(n)
    x, converged, iterations = gmres(lambda v: A @ v, lambda r: r.copy(), b, 1e-12, n)
    assert converged and iterations > 16
    np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-9, atol=1e-10)
    x, converged, iterations = gmres(lambda v: A @ v, lambda r: r.copy(), b, 1e-12, 5)
    assert not converged and iterations == 5


def test_load_stiffness_from_a_warm_start_matches_a_cold_one():
    contact = TransientLineContact(E_RED, OIL, nodes=128)
    contact.initialise(RADIUS, 1.0, load_per_length=LOAD)
    for u in (0.95, 0.9, 0.85):
        warm = contact.step(2e-5, radius=RADIUS, entrainment_speed=u, load_per_length=LOAD)
    assert contact.workspace.sensitivity is not None
    contact.workspace = Workspace()
    contact.restore(contact.snapshot())
    snapshot = contact.snapshot()
    cold = contact.step(2e-5, radius=RADIUS, entrainment_speed=0.8, load_per_length=LOAD, commit=False)
    contact.restore(snapshot)
    again = contact.step(2e-5, radius=RADIUS, entrainment_speed=0.8, load_per_length=LOAD, commit=False)
    assert warm.load_stiffness > 0.0
    assert again.load_stiffness == pytest.approx(cold.load_stiffness, rel=2e-2)
    assert again.h_central == pytest.approx(cold.h_central, rel=1e-6)


def test_finiteness_check_names_every_bad_field():
    solution = solve_steady(LOAD, RADIUS, E_RED, 1.0, OIL, nodes=128)
    assert ensure_finite(solution, {}) is solution
    bad = solution.__class__(**{**solution.__dict__, "p": np.where(solution.p > 0, np.nan, 0.0),
                                "friction_force": np.inf, "load_stiffness": None})
    with pytest.raises(ContactSolverError, match="p, .*friction_force"):
        ensure_finite(bad, {"case": 1})
    cancelling = solution.__class__(**{**solution.__dict__, "h_min": np.inf, "h0": -np.inf})
    with pytest.raises(ContactSolverError, match="h_min, h0"):
        ensure_finite(cancelling, {})
    huge = solution.__class__(**{**solution.__dict__, "tau_viscous": np.full_like(solution.p, 1e308)})
    assert ensure_finite(huge, {}) is huge  # a sum that overflows is not a non-finite field
