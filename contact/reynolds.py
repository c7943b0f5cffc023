"""Discrete Reynolds-elasticity system of the line contact and its damped Newton solver.

This module holds the numerics behind :mod:`contact.ehl`; it works in fixed
dimensionless variables

    X = x / l,  P = p / p_ref,  H = h / h_ref,  rho_bar = rho / rho0,  eta_bar = eta / eta0,

with l, p_ref = E' l / (4 R_ref) and h_ref = l^2 / R_ref fixed when the problem
is set up (for l = b, the Hertz semi-width of a reference load, these are the
usual Hertz scales).  Nothing is scaled by the instantaneous entrainment speed,
so u may pass through zero.

Discretisation (uniform nodes X_i, i = 0..N-1, spacing dX), conservative finite
volumes for

    d/dX(eps dP/dX) - kappa_u d(rho_bar H)/dX - kappa_t d(rho_bar H)/dt = 0,
    eps = rho_bar H^3 / eta_bar,  kappa_u = 12 eta0 u l / (p_ref h_ref^2),
    kappa_t = 12 eta0 l^2 / (p_ref h_ref^2)  [s],

* Poiseuille flux: face coefficient the mean of the two nodal eps;
* Couette flux: second-order upwind face value (1.5 q_i - 0.5 q_{i-1} for u >= 0,
  mirrored for u < 0), first order on the faces next to the ends;
* time: backward Euler or variable-step BDF2 of the nodal mass rho_bar H, so both
  the rigid approach dh0/dt and the local elastic rate d(delta)/dt (and the
  change of curvature) are contained in the difference of the nodal films;
* Reynolds outlet (cavitation) condition as the complementarity problem
  P >= 0, R <= 0, P R = 0, written as min(P, -c R) = 0 with the local scaling
  c_i = 1/|J_ii| and solved by a semismooth (primal-dual active set) Newton
  method with a backtracking line search, followed by the projection P >= 0;
* film H = H0 + X^2 R_ref/(2 R) + K P with the exact piecewise-constant influence
  coefficients of :mod:`contact.elasticity` (coefficient -1/pi in these scales).

References
----------
Venner, C.H., Lubrecht, A.A. (2000) Multilevel Methods in Lubrication. Elsevier, ch. 4-7.
Hintermueller, M., Ito, K., Kunisch, K. (2002) The primal-dual active set strategy as a
    semismooth Newton method. SIAM J. Optim. 13, 865-888.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from . import rheology
from .asperity import Surfaces, asperity_pressure, asperity_pressure_derivative
from .elasticity import InfluenceMatrix
from .rheology import Lubricant

#: Exponent cap for the viscosity evaluation (the pressure is capped so that
#: eta/eta0 <= exp(_LOG_VISCOSITY_CAP)); only reached by absurd Newton trial iterates.
_LOG_VISCOSITY_CAP = 600.0


class NewtonFailure(Exception):
    """Internal: the Newton iteration did not converge (caught by the drivers)."""

    def __init__(self, message: str, state: dict):
        self.state = state
        super().__init__(message)


@dataclass(frozen=True)
class Scales:
    """Fixed reference scales of a discrete problem.

    Attributes
    ----------
    length : float
        l [m] (also the datum length of the deflection logarithm).
    radius : float
        R_ref [m].
    reduced_modulus : float
        E' [Pa].
    """

    length: float
    radius: float
    reduced_modulus: float

    @property
    def pressure(self) -> float:
        """p_ref = E' l / (4 R_ref) [Pa]."""
        return self.reduced_modulus * self.length / (4.0 * self.radius)

    @property
    def film(self) -> float:
        """h_ref = l^2 / R_ref [m]."""
        return self.length**2 / self.radius

    @property
    def load(self) -> float:
        """Load per unit length scale p_ref l [N/m]."""
        return self.pressure * self.length

    def kappa_u(self, eta0: float, entrainment_speed: float) -> float:
        """Couette coefficient 12 eta0 u l / (p_ref h_ref^2) [-]."""
        return 12.0 * eta0 * entrainment_speed * self.length / (self.pressure * self.film**2)

    def kappa_t(self, eta0: float) -> float:
        """Squeeze coefficient 12 eta0 l^2 / (p_ref h_ref^2) [s]."""
        return 12.0 * eta0 * self.length**2 / (self.pressure * self.film**2)


@dataclass
class Operating:
    """Operating inputs of one discrete solve (dimensionless).

    Attributes
    ----------
    curvature : float
        Coefficient of X^2 in H, R_ref / (2 R) [-].
    kappa_u : float
        Couette coefficient [-] (signed with u).
    time_coefficient : float
        kappa_t a0 / dt [-] multiplying the new nodal mass (0 for steady).
    history : ndarray or None
        kappa_t (a1 q^n + a2 q^{n-1}) / dt, the old-time part of the rate [-].
    load : float or None
        Target dimensionless load W / (p_ref l) (load mode), or None (H0 given).
    """

    curvature: float
    kappa_u: float
    time_coefficient: float = 0.0
    history: np.ndarray | None = None
    load: float | None = None


@dataclass
class Evaluation:
    """Residual and local Jacobian bands of the discrete system at one iterate."""

    residual: np.ndarray
    film: np.ndarray
    jac_p: np.ndarray
    jac_h: np.ndarray
    asperity: np.ndarray
    asperity_derivative: np.ndarray


class ReynoldsSystem:
    """The discrete Reynolds + film + elasticity system on a fixed uniform grid.

    Parameters
    ----------
    x : ndarray
        Node positions [m], uniform, relative to the contact centre.
    scales : Scales
        Fixed reference scales.
    lubricant : Lubricant
        Rheology.
    rigid : bool
        Omit the elastic deflection.
    surfaces : Surfaces or None
        Greenwood-Tripp asperity contact (None: smooth surfaces).
    """

    def __init__(self, x: np.ndarray, scales: Scales, lubricant: Lubricant, *, rigid: bool = False,
                 surfaces: Surfaces | None = None):
        self.x = np.asarray(x, dtype=float)
        self.nodes = self.x.size
        self.scales = scales
        self.lubricant = lubricant
        self.rigid = bool(rigid)
        self.surfaces = surfaces
        self.X = self.x / scales.length
        self.dX = float(self.X[1] - self.X[0])
        self.X2 = self.X**2
        self.kernel = None if self.rigid else InfluenceMatrix(self.nodes, self.dX, -1.0 / np.pi)
        alpha = lubricant.alpha if lubricant.viscosity != "isoviscous" else 0.0
        self._pressure_cap = (_LOG_VISCOSITY_CAP / alpha / scales.pressure) if alpha > 0 else np.inf
        self._couette_bands = {1: self._upwind_bands(+1), -1: self._upwind_bands(-1)}

    # ------------------------------------------------------------------ pieces
    def _upwind_bands(self, direction: int) -> np.ndarray:
        """Bands C[o+2, i] so that dq/dX at node i = sum_o C[o+2, i] q_{i+o} / dX."""
        n = self.nodes
        bands = np.zeros((5, n))
        interior = np.arange(1, n - 1)
        if direction > 0:
            bands[2, interior] = 1.5
            bands[1, interior] = -2.0
            bands[0, interior] = 0.5
            bands[1, 1] = -1.5  # first-order face at the left end
            bands[0, 1] = 0.0
        else:
            bands[2, interior] = -1.5
            bands[3, interior] = 2.0
            bands[4, interior] = -0.5
            bands[3, n - 2] = 1.5
            bands[4, n - 2] = 0.0
        return bands / self.dX

    def elastic(self, P: np.ndarray) -> np.ndarray:
        """Scaled deflection K P [-] (zeros when rigid)."""
        if self.kernel is None:
            return np.zeros(self.nodes)
        return self.kernel.apply(P)

    def film(self, P: np.ndarray, H0: float, curvature: float) -> np.ndarray:
        """Scaled film H = H0 + curvature X^2 + K P [-]."""
        return H0 + curvature * self.X2 + self.elastic(P)

    def properties(self, P: np.ndarray):
        """rho_bar, d rho_bar/dP, 1/eta_bar, d(1/eta_bar)/dP at scaled pressures P."""
        p_ref = self.scales.pressure
        lub = self.lubricant
        p = np.minimum(P, self._pressure_cap) * p_ref
        rho = rheology.density(p, lub) / lub.rho0
        drho = rheology.density_derivative(p, lub) * (p_ref / lub.rho0)
        eta = rheology.viscosity(p, lub) / lub.eta0
        deta = rheology.viscosity_derivative(p, lub) * (p_ref / lub.eta0)
        deta = np.where(P > self._pressure_cap, 0.0, deta)
        inv_eta = 1.0 / eta
        return rho, drho, inv_eta, -deta * inv_eta**2

    def asperity(self, H: np.ndarray):
        """Scaled asperity pressure and its H-derivative (zeros for smooth surfaces)."""
        if self.surfaces is None:
            zero = np.zeros(self.nodes)
            return zero, zero
        h = np.maximum(H, 0.0) * self.scales.film
        e_red = self.scales.reduced_modulus
        pa = asperity_pressure(h, self.surfaces, e_red) / self.scales.pressure
        dpa = asperity_pressure_derivative(h, self.surfaces, e_red) * self.scales.film / self.scales.pressure
        return pa, dpa

    # ------------------------------------------------------------------ system
    def evaluate(self, P: np.ndarray, H0: float, op: Operating, *, jacobian: bool = True) -> Evaluation:
        """Residual R (boundary rows: P) and the banded local Jacobians w.r.t. P and H."""
        n = self.nodes
        dx2 = self.dX**2
        H = self.film(P, H0, op.curvature)
        rho, drho, inv_eta, dinv_eta = self.properties(P)
        Hc = np.maximum(H, 0.0)
        eps = rho * Hc**3 * inv_eta
        q = rho * H
        face = 0.5 * (eps[:-1] + eps[1:])
        residual = np.empty(n)
        dP_right = P[2:] - P[1:-1]
        dP_left = P[1:-1] - P[:-2]
        residual[1:-1] = (face[1:] * dP_right - face[:-1] * dP_left) / dx2
        bands = self._couette_bands[1 if op.kappa_u >= 0.0 else -1]
        couette = bands[2] * q
        couette[2:] += bands[0, 2:] * q[:-2]
        couette[1:] += bands[1, 1:] * q[:-1]
        couette[:-1] += bands[3, :-1] * q[1:]
        couette[:-2] += bands[4, :-2] * q[2:]
        residual -= op.kappa_u * couette
        if op.time_coefficient:
            residual -= op.time_coefficient * q
            if op.history is not None:
                residual -= op.history
        residual[0] = P[0]
        residual[-1] = P[-1]
        pa, dpa = self.asperity(H)
        if not jacobian:
            return Evaluation(residual, H, None, None, pa, dpa)
        # d residual / d eps_{i+o} and / d q_{i+o}, then chain rule to P and H.
        d_eps = np.zeros((5, n))
        d_eps[1, 1:-1] = -dP_left / (2 * dx2)
        d_eps[2, 1:-1] = (dP_right - dP_left) / (2 * dx2)
        d_eps[3, 1:-1] = dP_right / (2 * dx2)
        d_q = -op.kappa_u * bands
        d_q[2] -= op.time_coefficient
        d_q[:, 0] = 0.0
        d_q[:, -1] = 0.0
        deps_dP = Hc**3 * (drho * inv_eta + rho * dinv_eta)
        deps_dH = 3.0 * rho * Hc**2 * inv_eta
        dq_dP = drho * H
        dq_dH = rho
        jac_p = np.zeros((5, n))
        jac_h = np.zeros((5, n))
        for o in range(-2, 3):
            lo, hi = max(0, -o), min(n, n - o)
            rows = slice(lo, hi)
            cols = slice(lo + o, hi + o)
            jac_p[o + 2, rows] = d_eps[o + 2, rows] * deps_dP[cols] + d_q[o + 2, rows] * dq_dP[cols]
            jac_h[o + 2, rows] = d_eps[o + 2, rows] * deps_dH[cols] + d_q[o + 2, rows] * dq_dH[cols]
        jac_p[1, 1:-1] += face[:-1] / dx2
        jac_p[2, 1:-1] -= (face[:-1] + face[1:]) / dx2
        jac_p[3, 1:-1] += face[1:] / dx2
        jac_p[2, 0] = 1.0
        jac_p[2, -1] = 1.0
        return Evaluation(residual, H, jac_p, jac_h, pa, dpa)

    def dense_jacobian(self, ev: Evaluation) -> np.ndarray:
        """dR/dP as a dense matrix: local bands plus the H bands times the influence matrix."""
        n = self.nodes
        J = np.zeros((n, n))
        idx = np.arange(n)
        for o in range(-2, 3):
            lo, hi = max(0, -o), min(n, n - o)
            J[idx[lo:hi], idx[lo:hi] + o] += ev.jac_p[o + 2, lo:hi]
        if self.kernel is not None:
            K = self.kernel.dense
            for o in range(-2, 3):
                lo, hi = max(0, -o), min(n, n - o)
                J[lo:hi] += ev.jac_h[o + 2, lo:hi, None] * K[lo + o:hi + o]
        return J

    def load(self, P: np.ndarray, pa: np.ndarray) -> tuple[float, float]:
        """Dimensionless film and asperity loads (element sums times dX)."""
        return float(P.sum() * self.dX), float(pa.sum() * self.dX)


@dataclass
class NewtonResult:
    """Converged discrete state."""

    P: np.ndarray
    H0: float
    evaluation: Evaluation
    iterations: int
    residual: float
    active: np.ndarray
    stiffness: float  # -dW/dH0 (dimensionless)


def solve(system: ReynoldsSystem, P: np.ndarray, H0: float, op: Operating, *, tolerance: float = 1e-8,
          max_iterations: int = 60) -> NewtonResult:
    """Damped semismooth Newton for min(P, -c R) = 0 (and the load balance in load mode).

    Raises
    ------
    NewtonFailure
        No convergence within ``max_iterations``, or a non-finite iterate.
    """
    n = system.nodes
    load_mode = op.load is not None
    P = np.maximum(np.asarray(P, dtype=float).copy(), 0.0)
    P[0] = P[-1] = 0.0
    H0 = float(H0)
    interior = np.zeros(n, dtype=bool)
    interior[1:-1] = True
    load_scale = max(abs(op.load), 1e-300) if load_mode else 1.0
    if load_mode and not P.any():
        # With P = 0 the linearised load balance does not see H0 (a uniform shift has no
        # Couette effect): first find the pressure for the guessed H0, then balance the load.
        fixed = Operating(op.curvature, op.kappa_u, op.time_coefficient, op.history, None)
        P = solve(system, P, H0, fixed, tolerance=1e-4, max_iterations=max_iterations).P

    def merit_parts(ev, P_, scale_c):
        phi = np.where(interior, np.minimum(P_, -scale_c * ev.residual), P_)
        if load_mode:
            w_film, w_asp = system.load(P_, ev.asperity)
            load_res = (w_film + w_asp - op.load) / load_scale
        else:
            load_res = 0.0
        return phi, load_res

    ev = system.evaluate(P, H0, op)
    last_stats = {}
    for iteration in range(1, max_iterations + 1):
        J = system.dense_jacobian(ev)
        diag = np.abs(np.diag(J))
        scale_c = 1.0 / np.maximum(diag, 1e-300)
        phi, load_res = merit_parts(ev, P, scale_c)
        p_scale = max(float(P.max()), 1e-12)
        res_value = max(float(np.abs(phi).max()) / p_scale, abs(load_res))
        last_stats = {"iteration": iteration, "residual": res_value}
        if not np.isfinite(res_value):
            raise NewtonFailure("non-finite residual", _failure_state(P, H0, ev, last_stats))
        if res_value <= tolerance and iteration > 1 or res_value <= 0.01 * tolerance:
            break
        active = interior & (P <= -scale_c * ev.residual)
        active[0] = active[-1] = True
        dRdH0 = ev.jac_h.sum(axis=0)
        dRdH0[~interior] = 0.0
        size = n + 1 if load_mode else n
        A = np.empty((size, size))
        rhs = np.empty(size)
        A[:n, :n] = J * scale_c[:, None]
        rhs[:n] = -ev.residual * scale_c
        rows = np.flatnonzero(active)
        A[rows, :n] = 0.0
        A[rows, rows] = 1.0
        rhs[rows] = -P[rows]
        if load_mode:
            A[:n, n] = dRdH0 * scale_c
            A[rows, n] = 0.0
            dpa_k = ev.asperity_derivative
            row = system.dX * (1.0 + (system.elastic(dpa_k) if system.kernel is not None else 0.0))
            A[n, :n] = row / load_scale
            A[n, n] = system.dX * dpa_k.sum() / load_scale
            rhs[n] = -load_res
        try:
            lu = linalg.lu_factor(A, check_finite=True)
        except (ValueError, linalg.LinAlgError) as err:
            raise NewtonFailure(f"singular Newton matrix: {err}", _failure_state(P, H0, ev, last_stats)) from None
        step = linalg.lu_solve(lu, rhs)
        if not np.all(np.isfinite(step)):
            raise NewtonFailure("non-finite Newton step", _failure_state(P, H0, ev, last_stats))
        dP = step[:n]
        dH0 = step[n] if load_mode else 0.0
        merit0 = float(np.sum(phi**2) / p_scale**2 + load_res**2)
        omega = 1.0
        best = None
        for _ in range(12):
            P_try = np.maximum(P + omega * dP, 0.0)
            H0_try = H0 + omega * dH0
            ev_try = system.evaluate(P_try, H0_try, op)
            if np.all(np.isfinite(ev_try.residual)) and ev_try.film.min() > 0.0:
                phi_t, load_t = merit_parts(ev_try, P_try, scale_c)
                merit_t = float(np.sum(phi_t**2) / p_scale**2 + load_t**2)
                if best is None or merit_t < best[0]:
                    best = (merit_t, P_try, H0_try, ev_try)
                if merit_t <= (1.0 - 1e-4 * omega) * merit0:
                    break
            omega *= 0.5
        if best is None:
            raise NewtonFailure("line search found no admissible iterate (film <= 0 or non-finite)",
                                _failure_state(P, H0, ev, last_stats))
        _, P, H0, ev = best
    else:
        raise NewtonFailure(f"no convergence in {max_iterations} iterations (residual {res_value:.3g})",
                            _failure_state(P, H0, ev, last_stats))
    stiffness = _stiffness(system, ev, P, H0, op, J, scale_c, interior)
    return NewtonResult(P, H0, ev, iteration, res_value, active=interior & (P <= 0.0), stiffness=stiffness)


def _stiffness(system, ev, P, H0, op, J, scale_c, interior) -> float:
    """-dW/dH0 at the solution with the active set frozen (dimensionless)."""
    n = system.nodes
    active = ~interior | (P <= -scale_c * ev.residual)
    A = J * scale_c[:, None]
    rows = np.flatnonzero(active)
    A[rows, :] = 0.0
    A[rows, rows] = 1.0
    dRdH0 = ev.jac_h.sum(axis=0) * scale_c
    dRdH0[active] = 0.0
    try:
        dP = linalg.solve(A, -dRdH0, check_finite=True)
    except (ValueError, linalg.LinAlgError):
        return float("nan")
    dpa = ev.asperity_derivative
    dH = 1.0 + system.elastic(dP)
    dW = system.dX * (dP.sum() + np.sum(dpa * dH))
    del n, H0, op
    return float(-dW)


def _failure_state(P, H0, ev, stats) -> dict:
    return {"P": np.array(P, copy=True), "H0": float(H0),
            "H": None if ev is None else np.array(ev.film, copy=True), **stats}
