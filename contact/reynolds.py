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
  coefficients of :mod:`contact.elasticity` (coefficient -1/pi in these scales);
  the asperity pressure shares the load but does not deflect the bodies (SPEC
  section 4 writes delta from the film pressure);
* rough surfaces: the flow and mass terms use a regularised positive film
  (:meth:`ReynoldsSystem.flow_film`), equal to H for H > 0.5 sigma.

Linear algebra: the Newton matrix D (B_p + B_h K) (D the row scaling, B_p, B_h
five-diagonal, K dense Toeplitz; bordered by the h0 column and the load row in
load mode) is applied matrix-free (bands + FFT/dense product with K) inside
GMRES, preconditioned by the LU factors of a recent Newton matrix on coarse
grids (refreshed when GMRES slows down, cost model in
:class:`contact.precondition.Workspace`) and by a fresh two-grid cycle on fine
grids (:class:`contact.precondition.TwoGridPreconditioner`), with a dense LU as
the fallback.

References
----------
Venner, C.H., Lubrecht, A.A. (2000) Multilevel Methods in Lubrication. Elsevier, ch. 4-7.
Hintermueller, M., Ito, K., Kunisch, K. (2002) The primal-dual active set strategy as a
    semismooth Newton method. SIAM J. Optim. 13, 865-888.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy.linalg import lapack

from . import rheology
from .asperity import Surfaces, asperity_pressure_with_derivative
from .elasticity import Coating, influence_matrix
from .precondition import GridTransfer, TwoGridPreconditioner, Workspace, gmres  # noqa: F401
from .rheology import Lubricant

#: Exponent cap for the viscosity evaluation (the pressure is capped so that
#: eta/eta0 <= exp(_LOG_VISCOSITY_CAP)); only reached by absurd Newton trial iterates.
_LOG_VISCOSITY_CAP = 600.0
#: Rough surfaces: lowest admissible film (mean-plane separation), in units of the
#: composite roughness sigma.
FILM_LIMIT = 4.0
#: Sharpness k of the regularised flow film sigma ln(1 + exp(k h / sigma)) / k (rough surfaces).
FLOW_FILM_SHARPNESS = 10.0
#: Film ratio above which the Greenwood-Tripp functions are not evaluated (negligible).
ASPERITY_LAMBDA_CUTOFF = 8.0
#: Elastic grids with at least this many nodes use the two-grid preconditioner.
TWO_GRID_MIN_NODES = 384
#: GMRES iterations allowed with the two-grid preconditioner before the dense fallback.
TWO_GRID_MAX_KRYLOV = 40
#: The two-grid cycle of an older Newton matrix is rebuilt when GMRES needs more iterations.
TWO_GRID_REFRESH_AFTER = 6
#: Relative GMRES tolerance of the load-stiffness sensitivity solve.
STIFFNESS_TOLERANCE = 1e-2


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
        E' [Pa] (of the uncoated pair when ``coating`` is given).
    coating : Coating or None
        A coated tappet (:class:`contact.elasticity.Coating`): the deflection uses its layered kernel.
    """

    length: float
    radius: float
    reduced_modulus: float
    coating: Coating | None = None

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
    jac_p: np.ndarray | None
    jac_h: np.ndarray | None
    asperity: np.ndarray
    asperity_derivative: np.ndarray
    parts: dict | None = None  # intermediates kept for :meth:`ReynoldsSystem.complete`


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
        self.kernel = None if self.rigid else influence_matrix(
            self.nodes, self.dX, -1.0 / np.pi, coating=scales.coating, reduced_modulus=scales.reduced_modulus,
            length=scales.length)
        alpha = lubricant.alpha if lubricant.viscosity != "isoviscous" else 0.0
        self._pressure_cap = (_LOG_VISCOSITY_CAP / alpha / scales.pressure) if alpha > 0 else np.inf
        self._couette_bands = {1: self._upwind_bands(+1), -1: self._upwind_bands(-1)}
        # Work buffer and its (5, N) sliding view for band products: window[k, i] = v[i + k - 2].
        self._pad = np.zeros(self.nodes + 4)
        self._transfer = None
        # Smooth surfaces: the film must stay positive (h <= 0 is a failure).  Rough surfaces:
        # the asperities carry the load where the film collapses and h (the mean-plane
        # separation) may go down to -FILM_LIMIT sigma; see :meth:`flow_film`.
        if surfaces is None:
            self.film_limit = 0.0
            self._sigma = None
        else:
            self._sigma = surfaces.roughness / scales.film
            self.film_limit = -FILM_LIMIT * self._sigma
        self._window = sliding_window_view(self._pad, self.nodes)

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
        """rho_bar, d rho_bar/dP, 1/eta_bar and d(1/eta_bar)/dP at scaled pressures P >= 0.

        Evaluated through ln(eta) so that 1/eta underflows to 0 instead of eta
        overflowing; the laws are those of :mod:`contact.rheology`.
        """
        p_ref = self.scales.pressure
        lub = self.lubricant
        p = P * p_ref
        if lub.viscosity == "roelands":
            c = rheology.ROELANDS_PRESSURE_COEFFICIENT
            ln_ratio = np.log(lub.eta0) - rheology.ROELANDS_LN_ETA_INFINITY
            z = lub.alpha / (c * ln_ratio)
            base = 1.0 + c * p
            power = base**z
            inv_eta = np.exp(-ln_ratio * (power - 1.0))
            dln_eta = ln_ratio * z * c * power / base * p_ref
        elif lub.viscosity == "barus":
            inv_eta = np.exp(-lub.alpha * p)
            dln_eta = lub.alpha * p_ref
        else:
            inv_eta = np.ones_like(P)
            dln_eta = 0.0
        if lub.compressible:
            a, b = rheology.DOWSON_HIGGINSON_A, rheology.DOWSON_HIGGINSON_B
            denominator = 1.0 / (1.0 + b * p)
            rho = 1.0 + a * p * denominator
            drho = a * denominator**2 * p_ref
        else:
            rho = np.ones_like(P)
            drho = np.zeros_like(P)
        return rho, drho, inv_eta, -dln_eta * inv_eta

    def asperity(self, H: np.ndarray):
        """Scaled asperity pressure and its H-derivative (zeros for smooth surfaces).

        Evaluated only where lambda = h/sigma < 8: beyond, F_5/2 and F_3/2 are below
        1e-15 of their lambda = 0 values (an exact zero there changes nothing).
        """
        n = self.nodes
        pa = np.zeros(n)
        dpa = np.zeros(n)
        if self.surfaces is None:
            return pa, dpa
        # h may be negative (asperity contact beyond the mean planes); iterates below
        # -2 FILM_LIMIT sigma are inadmissible anyway and are evaluated at that bound
        # (the parabolic-cylinder form overflows for lambda < ~-50).
        h = np.maximum(H * self.scales.film, -2.0 * FILM_LIMIT * self.surfaces.roughness)
        near = h < ASPERITY_LAMBDA_CUTOFF * self.surfaces.roughness
        e_red = self.scales.reduced_modulus
        if near.all():  # the usual case inside the contact: no gather and scatter
            value, slope = asperity_pressure_with_derivative(h, self.surfaces, e_red)
            return value / self.scales.pressure, slope * (self.scales.film / self.scales.pressure)
        if near.any():
            value, slope = asperity_pressure_with_derivative(h[near], self.surfaces, e_red)
            pa[near] = value / self.scales.pressure
            dpa[near] = slope * self.scales.film / self.scales.pressure
        return pa, dpa

    # ------------------------------------------------------------------ system
    def evaluate(self, P: np.ndarray, H0: float, op: Operating, *, jacobian: bool = True) -> Evaluation:
        """Residual R (boundary rows: P) and, if asked, the banded local Jacobians w.r.t. P and H."""
        n = self.nodes
        inv_dx2 = 1.0 / self.dX**2
        H = self.film(P, H0, op.curvature)
        rho, drho, inv_eta, dinv_eta = self.properties(P)
        Hc, dHc = self.flow_film(H)
        H2 = Hc * Hc
        rho_inv_eta = rho * inv_eta
        eps = rho_inv_eta * H2 * Hc
        q = rho * Hc
        face = 0.5 * (eps[:-1] + eps[1:])
        dP = np.diff(P)
        flux = face * dP
        residual = np.empty(n)
        residual[1:-1] = (flux[1:] - flux[:-1]) * inv_dx2
        bands = self._couette_bands[1 if op.kappa_u >= 0.0 else -1]
        self._pad[2:-2] = q
        couette = np.einsum("ij,ij->j", bands, self._window)
        residual -= op.kappa_u * couette
        if op.time_coefficient:
            residual -= op.time_coefficient * q
            if op.history is not None:
                residual -= op.history
        residual[0] = P[0]
        residual[-1] = P[-1]
        pa, dpa = self.asperity(H)
        parts = dict(H=H, Hc=Hc, dHc=dHc, H2=H2, rho=rho, drho=drho, inv_eta=inv_eta, dinv_eta=dinv_eta,
                     rho_inv_eta=rho_inv_eta, face=face, dP=dP, bands=bands, op=op)
        ev = Evaluation(residual, H, None, None, pa, dpa, parts)
        if jacobian:
            self.complete(ev)
        return ev

    def complete(self, ev: Evaluation) -> Evaluation:
        """Add the Jacobian bands to an evaluation made with ``jacobian=False`` (in place)."""
        if ev.jac_p is not None:
            return ev
        n = self.nodes
        inv_2dx2 = 0.5 / self.dX**2
        k = ev.parts
        op = k["op"]
        dP_left = k["dP"][:-1]
        dP_right = k["dP"][1:]
        # d residual / d eps_{i+o} (o = -1, 0, 1) and / d q_{i+o}, then the chain rule to P and H.
        d_eps = np.zeros((5, n))
        d_eps[1, 1:-1] = -dP_left * inv_2dx2
        d_eps[2, 1:-1] = (dP_right - dP_left) * inv_2dx2
        d_eps[3, 1:-1] = dP_right * inv_2dx2
        d_q = -op.kappa_u * k["bands"]
        d_q[2] -= op.time_coefficient
        d_q[:, 0] = 0.0
        d_q[:, -1] = 0.0
        Hc, H2 = k["Hc"], k["H2"]
        deps_dP = H2 * Hc * (k["drho"] * k["inv_eta"] + k["rho"] * k["dinv_eta"])
        deps_dH = 3.0 * k["rho_inv_eta"] * H2 * k["dHc"]
        dq_dP = k["drho"] * Hc
        dq_dH = k["rho"] * k["dHc"]
        window = self._window
        pad = self._pad
        pad[2:-2] = deps_dP
        jac_p = d_eps * window
        pad[2:-2] = dq_dP
        jac_p += d_q * window
        pad[2:-2] = deps_dH
        jac_h = d_eps * window
        pad[2:-2] = dq_dH
        jac_h += d_q * window
        face = k["face"]
        two = 2.0 * inv_2dx2
        jac_p[1, 1:-1] += face[:-1] * two
        jac_p[2, 1:-1] -= (face[:-1] + face[1:]) * two
        jac_p[3, 1:-1] += face[1:] * two
        jac_p[2, 0] = 1.0
        jac_p[2, -1] = 1.0
        ev.jac_p, ev.jac_h = jac_p, jac_h
        return ev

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

    def transfer(self) -> GridTransfer:
        """Grid transfer for the two-grid preconditioner (built once, on demand)."""
        if self._transfer is None:
            self._transfer = GridTransfer(self.nodes, self.kernel.dense)
        return self._transfer

    def flow_film(self, H: np.ndarray):
        """Film used in the flow and mass terms of the Reynolds equation, and d/dH.

        Smooth surfaces: max(H, 0) (the film stays positive anyway).  Rough
        surfaces: the Reynolds equation of SPEC section 4 uses the mean-plane
        separation h, which may become negative where the asperities carry the
        load; there the flow film is regularised smoothly as
        h_f = sigma ln(1 + exp(k h/sigma)) / k with k = FLOW_FILM_SHARPNESS = 10:
        h_f = h to 0.1 % for h > 0.5 sigma, h_f > 0 always (a thin flow path
        through the contact patches, so the film can rebuild after a reversal).
        """
        if self._sigma is None:
            return np.maximum(H, 0.0), (H > 0.0).astype(float)
        z = FLOW_FILM_SHARPNESS * H / self._sigma
        return self._sigma * np.logaddexp(0.0, z) / FLOW_FILM_SHARPNESS, 0.5 * (1.0 + np.tanh(0.5 * z))

    def mass(self, P: np.ndarray, H: np.ndarray) -> np.ndarray:
        """Nodal mass rho_bar h_f [-] (the quantity under d/dt; see :meth:`flow_film`)."""
        return self.properties(P)[0] * self.flow_film(H)[0]

    def load(self, P: np.ndarray, pa: np.ndarray) -> tuple[float, float]:
        """Dimensionless film and asperity loads (element sums times dX)."""
        return float(P.sum() * self.dX), float(pa.sum() * self.dX)


def system_uses_two_grid(system: ReynoldsSystem) -> bool:
    """True for elastic systems fine enough for the two-grid preconditioner."""
    return system.kernel is not None and system.nodes >= TWO_GRID_MIN_NODES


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
        self.rows = np.flatnonzero(active)
        self.load_scale = load_scale
        self.load_mode = load_mode
        n = system.nodes
        self.n = n
        self.size = n + 1 if load_mode else n
        dRdH0 = ev.jac_h.sum(axis=0)
        dRdH0[0] = dRdH0[-1] = 0.0
        self.column = dRdH0
        # Scaled bands with the active rows replaced by identity rows (for fast products).
        self._bands_p = ev.jac_p * scale_c
        self._bands_p[:, self.rows] = 0.0
        self._bands_p[2, self.rows] = 1.0
        self._bands_h = ev.jac_h * scale_c
        self._bands_h[:, self.rows] = 0.0
        self._column_scaled = dRdH0 * scale_c
        self._column_scaled[self.rows] = 0.0
        if load_mode:
            dpa = ev.asperity_derivative
            self.load_row = system.dX * (1.0 + system.elastic(dpa))
            self.load_corner = system.dX * dpa.sum()

    def _banded(self, bands: np.ndarray, v: np.ndarray) -> np.ndarray:
        self.system._pad[2:-2] = v
        return np.einsum("ij,ij->j", bands, self.system._window)

    def matvec(self, v: np.ndarray) -> np.ndarray:
        n = self.n
        vp = v[:n]
        out = self._banded(self._bands_p, vp)
        if self.system.kernel is not None:
            out += self._banded(self._bands_h, self.system.kernel.apply(vp))
        if not self.load_mode:
            return out
        result = np.empty(n + 1)
        result[:n] = out + self._column_scaled * v[n]
        result[n] = (self.load_row @ vp + self.load_corner * v[n]) / self.load_scale
        return result

    def dense(self, J: np.ndarray | None = None) -> np.ndarray:
        n = self.n
        if J is None:
            J = self.system.dense_jacobian(self.ev)
        A = np.empty((self.size, self.size))
        A[:n, :n] = J * self.scale_c[:, None]
        A[self.rows, :n] = 0.0
        A[self.rows, self.rows] = 1.0
        if self.load_mode:
            A[:n, n] = self.column * self.scale_c
            A[self.rows, n] = 0.0
            A[n, :n] = self.load_row / self.load_scale
            A[n, n] = self.load_corner / self.load_scale
        return A


def _jacobian_diagonal(system: ReynoldsSystem, ev: Evaluation) -> np.ndarray:
    """Diagonal of dR/dP (local bands plus the elastic part) without forming the matrix."""
    diag = ev.jac_p[2].copy()
    if system.kernel is not None:
        k = system.kernel.column
        n = system.nodes
        diag += ev.jac_h[2] * k[0]
        diag[1:] += ev.jac_h[1, 1:] * k[1]
        diag[:-1] += ev.jac_h[3, :-1] * k[1]
        if n > 2:
            diag[2:] += ev.jac_h[0, 2:] * k[2]
            diag[:-2] += ev.jac_h[4, :-2] * k[2]
    return diag


def _linear_solve(matrix: _NewtonMatrix, rhs: np.ndarray, workspace: Workspace, stats: dict,
                  tolerance: float | None = None) -> np.ndarray:
    """Solve the Newton system.

    On fine elastic grids (N >= TWO_GRID_MIN_NODES) GMRES is preconditioned by a
    fresh two-grid cycle (:mod:`contact.precondition`); otherwise, or if that
    fails, by the stored LU factors of a recent Newton matrix, refactored when
    GMRES is slow or fails.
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
        ratio = np.ones(matrix.size)
        both = ~(matrix.active | workspace.active)
        ratio[: matrix.n][both] = workspace.scale[both] / matrix.scale_c[both]

        def precondition(r):
            return lapack.dgetrs(lu[0], lu[1], ratio * r)[0]

        x, converged, its = gmres(matrix.matvec, precondition, rhs,
                                  workspace.krylov_tolerance if tolerance is None else tolerance,
                                  workspace.max_krylov(matrix.size))
        workspace.krylov_iterations += its
        stats["krylov"] = stats.get("krylov", 0) + its
        if converged and np.isfinite(x).all():
            # A slowly converging GMRES marks the factors stale: the next Newton system is factorised.
            workspace.stale = its > workspace.refresh_after(matrix.size)
            return x
    A = matrix.dense()
    if not np.isfinite(A).all():
        raise np.linalg.LinAlgError("non-finite Newton matrix")
    factors, pivots, info = lapack.dgetrf(A, overwrite_a=True)
    if info != 0 or not np.isfinite(np.diag(factors)).all():
        raise np.linalg.LinAlgError(f"singular Newton matrix (dgetrf info {info})")
    lu = (factors, pivots)
    workspace.lu, workspace.size, workspace.stale = lu, matrix.size, False
    workspace.scale, workspace.active = matrix.scale_c.copy(), matrix.active.copy()
    workspace.factorisations += 1
    stats["factorisations"] = stats.get("factorisations", 0) + 1
    return lapack.dgetrs(factors, pivots, rhs)[0]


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
    H0 = float(H0)
    interior = np.zeros(n, dtype=bool)
    interior[1:-1] = True
    load_scale = max(abs(op.load), 1e-300) if load_mode else 1.0
    stats: dict = {}
    if load_mode and not P.any():
        # With P = 0 the linearised load balance does not see H0 (a uniform shift has no
        # Couette effect): first find the pressure for the guessed H0, then balance the load.
        fixed = Operating(op.curvature, op.kappa_u, op.time_coefficient, op.history, None)
        P = solve(system, P, H0, fixed, tolerance=1e-4, max_iterations=max_iterations,
                  workspace=Workspace(krylov_tolerance=workspace.krylov_tolerance)).P

    def merit_parts(ev, P_, scale_c):
        phi = np.minimum(P_, -scale_c * ev.residual)
        phi[0], phi[-1] = P_[0], P_[-1]
        if load_mode:
            w_film, w_asp = system.load(P_, ev.asperity)
            load_res = (w_film + w_asp - op.load) / load_scale
        else:
            load_res = 0.0
        return phi, load_res

    ev = system.evaluate(P, H0, op)
    res_value = np.inf
    for iteration in range(1, max_iterations + 1):
        diagonal = np.abs(_jacobian_diagonal(system, ev))
        # local scaling c_i = 1/|J_ii|, bounded to 1e12 times the smallest scaling
        scale_c = 1.0 / np.maximum(diagonal, 1e-12 * max(float(diagonal.max()), 1e-300))
        phi, load_res = merit_parts(ev, P, scale_c)
        p_scale = max(float(P.max()), 1e-12)
        res_value = max(float(np.abs(phi).max()) / p_scale, abs(load_res))
        stats.update(iteration=iteration, residual=res_value)
        if not np.isfinite(res_value):
            raise NewtonFailure("non-finite residual", _failure_state(P, H0, ev, stats))
        active = ~interior | (P <= -scale_c * ev.residual)
        if (res_value <= tolerance and iteration > 1) or res_value <= 0.01 * tolerance:
            break
        matrix = _NewtonMatrix(system, ev, scale_c, active, load_scale, load_mode)
        rhs = -scale_c * ev.residual
        rhs[matrix.rows] = -P[matrix.rows]
        if load_mode:
            rhs = np.append(rhs, -load_res)
        try:
            step = _linear_solve(matrix, rhs, workspace, stats)
        except (ValueError, np.linalg.LinAlgError) as err:
            raise NewtonFailure(f"Newton linear solve failed: {err}", _failure_state(P, H0, ev, stats)) from None
        if not np.isfinite(step).all():
            raise NewtonFailure("non-finite Newton step", _failure_state(P, H0, ev, stats))
        dP = step[:n]
        dH0 = step[n] if load_mode else 0.0
        merit0 = float(np.sum(phi**2) / p_scale**2 + load_res**2)
        omega = 1.0
        best = None
        for _ in range(12):
            P_try = np.maximum(P + omega * dP, 0.0)
            H0_try = H0 + omega * dH0
            with np.errstate(over="ignore", invalid="ignore"):  # wild trial steps are rejected below
                ev_try = system.evaluate(P_try, H0_try, op, jacobian=False)
            if np.isfinite(ev_try.residual).all() and ev_try.film.min() > system.film_limit:
                phi_t, load_t = merit_parts(ev_try, P_try, scale_c)
                merit_t = float(np.sum(phi_t**2) / p_scale**2 + load_t**2)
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
            z = _linear_solve(matrix, rhs, workspace, stats, STIFFNESS_TOLERANCE)[n]
            return float(-matrix.load_scale / z) if z != 0.0 and np.isfinite(z) else 0.0
        rhs = -matrix.column * matrix.scale_c
        rhs[matrix.rows] = 0.0
        y = _linear_solve(matrix, rhs, workspace, stats, STIFFNESS_TOLERANCE)
    except (ValueError, np.linalg.LinAlgError):
        return 0.0
    dpa = matrix.ev.asperity_derivative
    dW = system.dX * (y.sum() + np.sum(dpa * (1.0 + system.elastic(y))))
    return float(-dW) if np.isfinite(dW) else 0.0


def _failure_state(P, H0, ev, stats) -> dict:
    return {"P": np.array(P, copy=True), "H0": float(H0),
            "H": None if ev is None else np.array(ev.film, copy=True), **stats}
