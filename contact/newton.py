"""Damped semismooth Newton solver of the discrete Reynolds-elasticity system (see :mod:`contact.reynolds`).

The complementarity form min(P, -c R) = 0 (Reynolds outlet condition) with the
load balance in load mode is solved by a primal-dual active-set Newton method
with a backtracking line search; the linear systems by GMRES preconditioned by
recent LU factors or the two-grid cycle of :mod:`contact.precondition` (dense
LU as the fallback).

References
----------
Hintermueller, M., Ito, K., Kunisch, K. (2002) The primal-dual active set strategy as a
    semismooth Newton method. SIAM J. Optim. 13, 865-888.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import lapack

from . import ehl_kernels as kernels
from .precondition import TwoGridPreconditioner, Workspace, gmres
from .reynolds import (
    STIFFNESS_TOLERANCE,
    TWO_GRID_MAX_KRYLOV,
    TWO_GRID_REFRESH_AFTER,
    Evaluation,
    NewtonFailure,
    Operating,
    ReynoldsSystem,
    system_uses_two_grid,
)

__all__ = ["NewtonResult", "solve"]

_NONE = np.empty(0)  # an absent optional array in the kernels' arguments


@dataclass
class NewtonResult:
    """Converged discrete state."""

    P: np.ndarray
    H0: float
    evaluation: Evaluation
    iterations: int
    residual: float
    active: np.ndarray
    stiffness: float | None  # -dW/dH0 (dimensionless); None when not asked for


class _NewtonMatrix:
    """The (scaled, active-set) Newton matrix at one iterate, as an operator and densely."""

    def __init__(self, system: ReynoldsSystem, ev: Evaluation, scale_c, active, load_scale, load_mode):
        self.system = system
        self.ev = ev
        self.scale_c = scale_c
        self.active = active
        self.load_scale = load_scale
        self.load_mode = load_mode
        n = system.nodes
        self.n = n
        self.size = n + 1 if load_mode else n
        # Scaled bands (P and H) with the active rows replaced by identity rows (for fast products), and the
        # scaled h0 column (zero on the active rows).
        bands = np.empty((2, 5, n))
        self._column_scaled = np.empty(n)
        kernels.newton_bands(ev.jac_p, ev.jac_h, scale_c, active, bands, self._column_scaled)
        self._bands = bands
        self._bands_p = bands[0]
        self._bands_h = bands[1]
        self.load_row, self.load_corner = _NONE, 0.0
        if load_mode:
            if system.surfaces is not None:
                dpa = ev.asperity_derivative
                self.load_row = system.dX * (1.0 + system.elastic(dpa))
                self.load_corner = system.dX * float(dpa.sum())
            else:  # smooth: d(load)/dP = dX, no asperity load
                self.load_row = _uniform_row(system)

    @property
    def rows(self) -> np.ndarray:
        """Indices of the active rows (identity rows of the matrix)."""
        return np.flatnonzero(self.active)

    def matvec(self, v: np.ndarray) -> np.ndarray:
        """The product A v (compiled band product, :func:`contact.ehl_kernels.band_product`)."""
        n = self.n
        kernel = self.system.kernel
        vp = v[:n]
        if kernel is None:
            kv = _NONE
        else:
            kv = kernel.apply(vp)
        out = np.empty(self.size)
        kernels.band_product(self._bands, v, kv, self._column_scaled, self.load_row, float(self.load_corner),
                             float(self.load_scale), out)
        return out

    def dense(self, J: np.ndarray | None = None, out: np.ndarray | None = None) -> np.ndarray:
        """The matrix as a dense C-ordered array (``J``: a given unscaled dR/dP instead of the system's;
        ``out``: a C-ordered (size, size) array to fill instead of a new one)."""
        n = self.n
        A = np.empty((self.size, self.size)) if out is None else out
        if J is None:  # D B_h K by rows of K, then the D B_p bands added on their diagonals
            system = self.system
            if system.kernel is None:
                A[:n, :n] = 0.0
            else:
                system.banded_kernel_product(self._bands_h, A[:n, :n])
            flat = A.reshape(-1)
            stride = self.size + 1  # flat step along a diagonal of A
            for o in range(-2, 3):
                lo, hi = max(0, -o), min(n, n - o)
                flat[lo * self.size + lo + o: (hi - 1) * self.size + hi + o: stride] += self._bands_p[o + 2, lo:hi]
        else:
            A[:n, :n] = J * self.scale_c[:, None]
            A[self.rows, :n] = 0.0
            A[self.rows, self.rows] = 1.0
        if self.load_mode:
            A[:n, n] = self._column_scaled
            A[n, :n] = self.load_row / self.load_scale
            A[n, n] = self.load_corner / self.load_scale
        return A


def _kernel_diagonal(system: ReynoldsSystem) -> tuple[float, float, float]:
    """K[i, i], K[i, i +- 1], K[i, i +- 2] (zeros when rigid): the elastic part of the Jacobian's diagonal."""
    if system.kernel is None:
        return 0.0, 0.0, 0.0
    k = system.kernel.column
    return float(k[0]), float(k[1]) if k.size > 1 else 0.0, float(k[2]) if k.size > 2 else 0.0


def _uniform_row(system: ReynoldsSystem) -> np.ndarray:
    """The load row of smooth surfaces, dX at every node (kept on the system; read-only)."""
    row = system._uniform_load_row
    if row is None:
        row = np.full(system.nodes, system.dX)
        row.flags.writeable = False
        system._uniform_load_row = row
    return row


def _scaling(system: ReynoldsSystem, ev: Evaluation, P: np.ndarray, interior: np.ndarray, rhs=None):
    """Row scaling c = 1/|diag dR/dP| (bounded), the active set, (max |phi|, sum phi^2) of the merit and the
    Newton right-hand side in ``rhs[:N]`` (:func:`contact.ehl_kernels.newton_scaling`)."""
    n = system.nodes
    scale_c = np.empty(n)
    active = np.empty(n, dtype=bool)
    rhs = np.empty(n) if rhs is None else rhs
    k0, k1, k2 = _kernel_diagonal(system)
    worst, total = kernels.newton_scaling(ev.jac_p, ev.jac_h, k0, k1, k2, ev.residual, P, interior, scale_c, active,
                                          rhs)
    return scale_c, active, worst, total


def _linear_solve(matrix: _NewtonMatrix, rhs: np.ndarray, workspace: Workspace, stats: dict,
                  tolerance: float | None = None) -> np.ndarray:
    """Solve the Newton system.

    On fine elastic grids (N >= TWO_GRID_MIN_NODES) GMRES is preconditioned by a
    fresh two-grid cycle (:mod:`contact.precondition`); otherwise, or if that
    fails, by the stored LU factors of a recent Newton matrix, refactored when
    GMRES is slow or fails (the refactorised system is solved directly).
    """
    if system_uses_two_grid(matrix.system) and workspace.two_grid:
        try:
            preconditioner = workspace.cycle
            if preconditioner is None or workspace.cycle_stale or preconditioner.matrix.size != matrix.size:
                preconditioner = TwoGridPreconditioner(matrix, matrix.system.transfer(),
                                                       matrix.system.kernel.column)
                workspace.cycle, workspace.cycle_stale = preconditioner, False
                workspace.cycles_built += 1
            x, converged, its = gmres(matrix.matvec, preconditioner, rhs,
                                      workspace.krylov_tolerance if tolerance is None else tolerance,
                                      TWO_GRID_MAX_KRYLOV)
            workspace.krylov_iterations += its
            stats["krylov"] = stats.get("krylov", 0) + its
            # Like the LU factors, the cycle of an older matrix is reused until GMRES slows down.
            workspace.cycle_stale = its > TWO_GRID_REFRESH_AFTER
            if converged and np.isfinite(x).all():
                return x
            workspace.cycle_stale = True
        except np.linalg.LinAlgError:
            workspace.cycle_stale = True
    if workspace.lu is not None and workspace.size == matrix.size and not workspace.stale:
        lu = workspace.lu
        # Precondition with the old Jacobian under the current row scaling: the rows of
        # the stored matrix were scaled by c_old, those of the current one by c_new.
        ratio = np.empty(matrix.size)
        kernels.scaling_ratio(workspace.scale, workspace.active, matrix.scale_c, matrix.active, ratio)
        x, converged, its = gmres(matrix.matvec, _factor_preconditioner(lu, ratio), rhs,
                                  workspace.krylov_tolerance if tolerance is None else tolerance,
                                  workspace.max_krylov(matrix.size))
        workspace.krylov_iterations += its
        stats["krylov"] = stats.get("krylov", 0) + its
        if converged and np.isfinite(x).all():
            # A slowly converging GMRES marks the factors stale: the next Newton system is factorised.
            workspace.stale = its > workspace.refresh_after(matrix.size)
            return x
    A = matrix.dense(out=workspace.buffer(matrix.size))
    if not np.isfinite(A).all():
        raise np.linalg.LinAlgError("non-finite Newton matrix")
    # A is C-ordered: its transpose is a Fortran array LAPACK factorises in place (A.T = P L U, no copy); A x = b
    # is then solved as the transposed system of those factors (dgetrs trans=1).  The factors live in the
    # workspace's buffer (the ones it held are those being replaced).
    factors, pivots, info = lapack.dgetrf(A.T, overwrite_a=True)
    if info != 0 or not np.isfinite(np.diag(factors)).all():
        workspace.lu = workspace.size = None
        raise np.linalg.LinAlgError(f"singular Newton matrix (dgetrf info {info})")
    workspace.lu, workspace.size, workspace.stale = (factors, pivots), matrix.size, False
    workspace.scale, workspace.active = matrix.scale_c.copy(), matrix.active.copy()
    workspace.factorisations += 1
    stats["factorisations"] = stats.get("factorisations", 0) + 1
    return lapack.dgetrs(factors, pivots, rhs, trans=1)[0]


def _factor_preconditioner(lu, ratio):
    """r -> A_f^-1 (ratio r) with the stored factors of A_f^T (ratio None = 1)."""
    factors, pivots = lu

    def precondition(r):
        if ratio is None:
            return lapack.dgetrs(factors, pivots, r, trans=1)[0]
        return lapack.dgetrs(factors, pivots, ratio * r, trans=1, overwrite_b=1)[0]  # the product is a temporary

    return precondition


def solve(system: ReynoldsSystem, P: np.ndarray, H0: float, op: Operating, *, tolerance: float = 1e-8,
          max_iterations: int = 60, workspace: Workspace | None = None, stiffness: bool = True) -> NewtonResult:
    """Damped semismooth Newton for min(P, -c R) = 0 (and the load balance in load mode).

    ``stiffness=False`` skips the extra linear solve of -dW/dH0 (``NewtonResult.stiffness`` is then None).

    Raises
    ------
    NewtonFailure
        No convergence within ``max_iterations``, or a non-finite iterate.
    """
    n = system.nodes
    workspace = Workspace() if workspace is None else workspace
    load_mode = op.load is not None
    P = np.maximum(np.asarray(P, dtype=float).copy(), 0.0)
    P[0] = P[-1] = 0.0
    if op.dry is not None:
        P[op.dry] = 0.0
    H0 = float(H0)
    interior = np.zeros(n, dtype=bool)
    interior[1:-1] = True
    if op.dry is not None:
        interior &= ~op.dry
    load_scale = max(abs(op.load), 1e-300) if load_mode else 1.0
    stats: dict = {}
    if load_mode and not P.any():
        # With P = 0 the linearised load balance does not see H0 (a uniform shift has no
        # Couette effect): first find the pressure for the guessed H0, then balance the load.
        fixed = replace(op, load=None)
        P = solve(system, P, H0, fixed, tolerance=1e-4, max_iterations=max_iterations,
                  workspace=Workspace(krylov_tolerance=workspace.krylov_tolerance)).P

    def load_residual(ev, P_):
        if not load_mode:
            return 0.0
        w_film, w_asp = system.load(P_, ev.asperity)
        return (w_film + w_asp - op.load) / load_scale

    ev = system.evaluate(P, H0, op)
    res_value = np.inf
    for iteration in range(1, max_iterations + 1):
        # local scaling c_i = 1/|J_ii| (bounded to 1e12 times the smallest scaling), the active set and the
        # merit phi = min(P, -c R)
        rhs = np.empty(n + 1 if load_mode else n)
        scale_c, active, phi_max, phi_sum = _scaling(system, ev, P, interior, rhs)
        load_res = load_residual(ev, P)
        p_scale = max(float(P.max()), 1e-12)
        res_value = max(phi_max / p_scale, abs(load_res))
        stats.update(iteration=iteration, residual=res_value)
        if not np.isfinite(res_value):
            raise NewtonFailure("non-finite residual", _failure_state(P, H0, ev, stats))
        if (res_value <= tolerance and iteration > 1) or res_value <= 0.01 * tolerance:
            break
        matrix = _NewtonMatrix(system, ev, scale_c, active, load_scale, load_mode)
        if load_mode:
            rhs[n] = -load_res
        try:
            step = _linear_solve(matrix, rhs, workspace, stats)
        except (ValueError, np.linalg.LinAlgError) as err:
            raise NewtonFailure(f"Newton linear solve failed: {err}", _failure_state(P, H0, ev, stats)) from None
        if not np.isfinite(step).all():
            raise NewtonFailure("non-finite Newton step", _failure_state(P, H0, ev, stats))
        dP = step[:n]
        dH0 = step[n] if load_mode else 0.0
        merit0 = float(phi_sum / p_scale**2 + load_res**2)
        omega = 1.0
        best = None
        for _ in range(12):
            P_try = P + omega * dP
            np.maximum(P_try, 0.0, out=P_try)
            H0_try = H0 + omega * dH0
            with np.errstate(over="ignore", invalid="ignore"):  # wild trial steps are rejected below
                ev_try = system.evaluate(P_try, H0_try, op, jacobian=False)
            if ev_try.film.min() > system.film_limit:
                _, phi_t = kernels.merit(P_try, ev_try.residual, scale_c)  # nan unless the residual is finite
                merit_t = float(phi_t / p_scale**2 + load_residual(ev_try, P_try) ** 2)
                if np.isfinite(merit_t):
                    if best is None or merit_t < best[0]:
                        best = (merit_t, P_try, H0_try, ev_try)
                    if merit_t <= (1.0 - 1e-4 * omega) * merit0:
                        break
            omega *= 0.5
        if best is None:
            raise NewtonFailure("line search found no admissible iterate (film <= 0 or non-finite)",
                                _failure_state(P, H0, ev, stats))
        _, P, H0, ev = best
        system.complete(ev)
    else:
        raise NewtonFailure(f"no convergence in {max_iterations} iterations (residual {res_value:.3g})",
                            _failure_state(P, H0, ev, stats))
    value = None
    if stiffness:  # the Newton matrix at the solution (not needed otherwise)
        value = _stiffness(system, _NewtonMatrix(system, ev, scale_c, active, load_scale, load_mode), workspace,
                           stats)
    return NewtonResult(P, H0, ev, iteration, res_value, active=active & (P <= 0.0), stiffness=value)


def _stiffness(system: ReynoldsSystem, matrix: _NewtonMatrix, workspace: Workspace, stats: dict) -> float:
    """-dW/dH0 at the solution with the active set frozen (dimensionless).

    Load mode: the bordered matrix M gives M [y; z] = [0; 1] -> dW/dH0 = load_scale / z.
    H0 mode: A y = -dR/dH0 (scaled), dW/dH0 = dX (sum y + sum dpa (1 + K y)).
    """
    n = system.nodes
    try:
        if matrix.load_mode:
            rhs = np.zeros(n + 1)
            rhs[n] = 1.0
            z = _warm_solve(matrix, rhs, workspace, stats, matrix.load_scale)[n]
            return float(-matrix.load_scale / z) if z != 0.0 and np.isfinite(z) else 0.0
        rhs = -matrix._column_scaled  # zero on the active rows
        y = _warm_solve(matrix, rhs, workspace, stats, 1.0)
    except (ValueError, np.linalg.LinAlgError):
        return 0.0
    dpa = matrix.ev.asperity_derivative
    dW = system.dX * (y.sum() + np.sum(dpa * (1.0 + system.elastic(y))))
    return float(-dW) if np.isfinite(dW) else 0.0


def _warm_solve(matrix: _NewtonMatrix, rhs: np.ndarray, workspace: Workspace, stats: dict,
                scale: float) -> np.ndarray:
    """The sensitivity solve of :func:`_stiffness` to STIFFNESS_TOLERANCE, started from the previous one.

    Its solution does not depend on the row scaling (the right-hand side is zero in the scaled rows) and is
    proportional to ``scale`` (the load scale of the bordered row), so the solution of the previous step,
    kept in the workspace per unit ``scale``, is a close start: GMRES then only reduces the remaining
    residual to STIFFNESS_TOLERANCE of ``rhs``.
    """
    guess = workspace.sensitivity
    if guess is None or guess.size != rhs.size or not np.isfinite(guess).all():
        y = _linear_solve(matrix, rhs, workspace, stats, STIFFNESS_TOLERANCE)
    else:
        y = guess * scale
        residual = rhs - matrix.matvec(y)
        ratio = float(np.linalg.norm(residual)) / max(float(np.linalg.norm(rhs)), 1e-300)
        if ratio > STIFFNESS_TOLERANCE:
            y = y + _linear_solve(matrix, residual, workspace, stats, STIFFNESS_TOLERANCE / ratio)
    workspace.sensitivity = y / scale
    return y


def _failure_state(P, H0, ev, stats) -> dict:
    return {"P": np.array(P, copy=True), "H0": float(H0),
            "H": None if ev is None else np.array(ev.film, copy=True), **stats}

