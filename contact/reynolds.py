"""Discrete Reynolds-elasticity system of the line contact (its damped Newton solver: :mod:`contact.newton`).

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
  the asperity pressure shares the load but does not deflect the bodies (physics.md
  section 4 writes delta from the film pressure);
* rough surfaces: the flow and mass terms use a regularised positive film
  (:meth:`ReynoldsSystem.flow_film`), equal to H for H > 0.5 sigma;
* average flow model (``Surfaces(flow_factors="patir-cheng")``, physics.md section 9): the pressure
  flow factor multiplies eps, the mass rho_bar H_T uses the mean gap, and the shear flow adds
  kappa_s d(rho_bar sigma_bar V_r Phi_s)/dX (kappa_s = 12 eta0 (u_s/2) l / (p_ref h_ref^2), upwinded by
  the sign of kappa_s V_r) -- all with their H derivatives in the Jacobian (:class:`_AverageFlow`).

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

from . import ehl_kernels as kernels
from . import rheology
from .asperity import Surfaces, asperity_pressure_with_derivative
from .elasticity import Coating, influence_matrix
from .flow_factors import mean_gap_ratio, pressure_flow_factor_with_slope, shear_flow_factor_with_slope
from .precondition import GridTransfer, TwoGridPreconditioner, Workspace, gmres  # noqa: F401
from .rheology import Lubricant

__all__ = ["ASPERITY_LAMBDA_CUTOFF", "FILM_LIMIT", "FLOW_FILM_SHARPNESS", "STIFFNESS_TOLERANCE", "TWO_GRID_MAX_KRYLOV",
           "TWO_GRID_MIN_NODES", "TWO_GRID_REFRESH_AFTER", "Evaluation", "NewtonFailure", "Operating", "ReynoldsSystem",
           "Scales", "system_uses_two_grid"]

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
#: Stand for an absent optional array in the kernels' arguments.
_NONE = np.empty(0)
_NONE2 = np.empty((0, 0))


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
    dry : ndarray of bool or None
        Nodes beyond the inlet meniscus (starved inlet): P = 0 there, the
        Reynolds equation is not solved (None: fully flooded).
    """

    curvature: float
    kappa_u: float
    time_coefficient: float = 0.0
    history: np.ndarray | None = None
    load: float | None = None
    dry: np.ndarray | None = None
    kappa_s: float = 0.0  # shear-flow coefficient of the average flow model (ReynoldsSystem.shear_flow_coefficient)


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
        self._law = _law_parameters(lubricant, scales.pressure)
        self._inv_dx2 = 1.0 / self.dX**2
        self._couette_bands = {1: self._upwind_bands(+1), -1: self._upwind_bands(-1)}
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
        self._flow = _AverageFlow(surfaces, self._sigma) if _AverageFlow.wanted(surfaces) else None
        self._kernel_sigma = 0.0 if self._sigma is None else float(self._sigma)
        self._uniform_load_row = None  # dX at every node, the load row of smooth surfaces (contact.newton)

    def shear_flow_coefficient(self, sliding_speed: float) -> float:
        """kappa_s = 12 eta0 (u_s / 2) l / (p_ref h_ref^2) [-] of the shear flow (0 without one)."""
        if self._flow is None or self._flow.variance_ratio == 0.0:
            return 0.0
        return self.scales.kappa_u(self.lubricant.eta0, 0.5 * float(sliding_speed))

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
        H = self.elastic(P)
        H += curvature * self.X2
        H += H0
        return H

    def _nodal(self, P: np.ndarray, H: np.ndarray) -> np.ndarray:
        """The (6, N) nodal array of :func:`contact.ehl_kernels.nodal_properties` (rho, drho, 1/eta, d(1/eta),
        h_f, dh_f/dH)."""
        out = np.empty((6, P.size))
        kernels.nodal_properties(P, H, self._law, self._kernel_sigma, FLOW_FILM_SHARPNESS, out)
        return out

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
        """Residual R (boundary rows: P) and, if asked, the banded local Jacobians w.r.t. P and H.

        The nodal laws, the residual and the bands are compiled kernels (:mod:`contact.ehl_kernels`); the
        average flow model's factors come from :mod:`contact.flow_factors` between them.
        """
        P = np.ascontiguousarray(P, dtype=float)
        H = self.film(P, H0, op.curvature)
        nodal = self._nodal(P, H)
        flow = _NONE2 if self._flow is None else self._flow.rows(H, nodal[kernels.FLOW_FILM],
                                                                  nodal[kernels.DFLOW_FILM])
        bands = self._couette_bands[1 if op.kappa_u >= 0.0 else -1]
        shear_bands = self._shear_bands(op) if flow.shape[0] else bands
        history = _NONE if op.history is None else np.ascontiguousarray(op.history, dtype=float)
        coefficients = np.array([op.kappa_u, op.kappa_s, op.time_coefficient, self._inv_dx2])
        residual = np.empty(self.nodes)
        eps_q = np.empty((2, self.nodes))
        kernels.reynolds_residual(P, nodal, flow, bands, shear_bands, coefficients, history, residual, eps_q)
        if op.dry is not None:
            residual[op.dry] = P[op.dry]
        pa, dpa = self.asperity(H)
        # the iterate is copied: complete() takes its bands at this P even if the caller's array changes
        parts = dict(P=P.copy(), nodal=nodal, eps_q=eps_q, q=eps_q[1], flow=flow, bands=bands, shear_bands=shear_bands,
                     coefficients=coefficients, op=op)
        ev = Evaluation(residual, H, None, None, pa, dpa, parts)
        if jacobian:
            self.complete(ev)
        return ev

    def complete(self, ev: Evaluation) -> Evaluation:
        """Add the Jacobian bands to an evaluation made with ``jacobian=False`` (in place)."""
        if ev.jac_p is not None:
            return ev
        k = ev.parts
        jac = np.empty((2, 5, self.nodes))
        kernels.jacobian_bands(k["P"], k["nodal"], k["eps_q"], k["flow"], k["bands"], k["shear_bands"],
                               k["coefficients"], jac)
        jac_p, jac_h = jac[0], jac[1]
        dry = k["op"].dry
        if dry is not None:  # P = 0 beyond the meniscus: identity rows
            jac_p[:, dry] = 0.0
            jac_p[2, dry] = 1.0
            jac_h[:, dry] = 0.0
        ev.jac_p, ev.jac_h = jac_p, jac_h
        return ev

    def banded_kernel_product(self, bands: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Fill ``out`` (an (N, N) C-ordered array or a view with contiguous rows) with B K: B the five
        row-indexed bands (``bands[o + 2, i] = B[i, i + o]``), K the dense influence matrix; row i is
        sum_o B[i, i + o] K[i + o, :] (compiled, :func:`contact.ehl_kernels.banded_times_dense`)."""
        kernels.banded_times_dense(np.ascontiguousarray(bands), self.kernel.dense, out)
        return out

    def dense_jacobian(self, ev: Evaluation, out: np.ndarray | None = None) -> np.ndarray:
        """dR/dP as a dense matrix: local bands plus the H bands times the influence matrix.

        ``out``: an (n, n) array (or view) to fill instead of a new one.
        """
        n = self.nodes
        J = np.empty((n, n)) if out is None else out
        if self.kernel is not None:
            self.banded_kernel_product(ev.jac_h, J)
        else:
            J.fill(0.0)
        idx = np.arange(n)
        for o in range(-2, 3):
            lo, hi = max(0, -o), min(n, n - o)
            J[idx[lo:hi], idx[lo:hi] + o] += ev.jac_p[o + 2, lo:hi]
        return J

    def transfer(self) -> GridTransfer:
        """Grid transfer for the two-grid preconditioner (built once, on demand)."""
        if self._transfer is None:
            self._transfer = GridTransfer(self.nodes, self.kernel.dense)
        return self._transfer

    def flow_film(self, H: np.ndarray):
        """Film used in the flow and mass terms of the Reynolds equation, and d/dH.

        Smooth surfaces: max(H, 0) (the film stays positive anyway).  Rough
        surfaces: the Reynolds equation of physics.md section 4 uses the mean-plane
        separation h, which may become negative where the asperities carry the
        load; there the flow film is regularised smoothly as
        h_f = sigma ln(1 + exp(k h/sigma)) / k with k = FLOW_FILM_SHARPNESS = 10:
        h_f = h to 0.1 % for h > 0.5 sigma, h_f > 0 always (a thin flow path
        through the contact patches, so the film can rebuild after a reversal).
        (Compiled: :func:`contact.ehl_kernels.nodal_properties`.)
        """
        H = np.ascontiguousarray(H, dtype=float)
        out = self._nodal(np.zeros_like(H), H)
        return out[kernels.FLOW_FILM], out[kernels.DFLOW_FILM]

    def mass(self, P: np.ndarray, H: np.ndarray) -> np.ndarray:
        """Nodal mass rho_bar h_f [-] (the quantity under d/dt; see :meth:`flow_film`; the mean gap H_T with the
        average flow model's contact factor)."""
        H = np.ascontiguousarray(H, dtype=float)
        nodal = self._nodal(np.ascontiguousarray(P, dtype=float), H)
        Hc = nodal[kernels.FLOW_FILM]
        if self._flow is not None:
            Hc = self._flow.rows(H, Hc, nodal[kernels.DFLOW_FILM])[kernels.MASS_FILM]
        return nodal[kernels.RHO] * Hc

    def _shear_bands(self, op: Operating) -> np.ndarray:
        """Upwind bands of the shear-flow term, by the sign of kappa_s V_r (its transport direction)."""
        return self._couette_bands[1 if op.kappa_s * self._flow.variance_ratio >= 0.0 else -1]

    def load(self, P: np.ndarray, pa: np.ndarray) -> tuple[float, float]:
        """Dimensionless film and asperity loads (element sums times dX)."""
        return float(P.sum() * self.dX), float(pa.sum() * self.dX)


def _law_parameters(lubricant: Lubricant, p_ref: float) -> np.ndarray:
    """The ``law`` array of :func:`contact.ehl_kernels.nodal_properties`: p_ref [Pa], law code, alpha [1/Pa],
    ln(eta0 / eta_inf), Roelands z and c [1/Pa], compressible (1 or 0), Dowson-Higginson A and B [1/Pa]."""
    codes = {"roelands": kernels.VISCOSITY_ROELANDS, "barus": kernels.VISCOSITY_BARUS}
    code = codes.get(lubricant.viscosity, kernels.VISCOSITY_ISO)
    ln_ratio = z = 0.0
    c = rheology.ROELANDS_PRESSURE_COEFFICIENT
    if code == kernels.VISCOSITY_ROELANDS:
        ln_ratio = float(np.log(lubricant.eta0) - rheology.ROELANDS_LN_ETA_INFINITY)
        z = float(lubricant.alpha / (c * ln_ratio))
    return np.array([p_ref, code, lubricant.alpha, ln_ratio, z, c, float(bool(lubricant.compressible)),
                     rheology.DOWSON_HIGGINSON_A, rheology.DOWSON_HIGGINSON_B], dtype=float)


class _AverageFlow:
    """Patir and Cheng's flow factors on the scaled film of a :class:`ReynoldsSystem` (physics.md section 9).

    ``rows(H, Hc, dHc)`` gives, at the nodes: phi = phi_x(Hc / sigma_bar) and its H derivative; the film of the
    mass (the mean gap sigma_bar F_1(-H / sigma_bar) with the contact factor, else Hc) and its derivative; the
    shear-flow film s = sigma_bar V_r Phi_s(Hc / sigma_bar) and ds/dH. Below the fits' range the factors
    are extended (value and slope continuous; :mod:`contact.flow_factors`).
    """

    def __init__(self, surfaces: Surfaces, sigma: float):
        self.sigma = sigma
        self.gamma = float(surfaces.surface_pattern)
        self.variance_ratio = float(surfaces.variance_ratio)
        self.contact_factor = bool(surfaces.contact_factor)

    @staticmethod
    def wanted(surfaces: Surfaces | None) -> bool:
        return surfaces is not None and surfaces.flow_factors == "patir-cheng"

    def rows(self, H: np.ndarray, Hc: np.ndarray, dHc: np.ndarray) -> np.ndarray:
        """The (6, N) array of the kernels (rows PHI, DPHI, MASS_FILM, DMASS_FILM, SHEAR, DSHEAR of
        :mod:`contact.ehl_kernels`; the shear rows zero without a shear flow)."""
        sigma = self.sigma
        ratio = Hc / sigma
        out = np.zeros((6, H.size))
        phi, slope = pressure_flow_factor_with_slope(ratio, self.gamma)
        out[kernels.PHI] = phi
        out[kernels.DPHI] = slope * dHc / sigma
        if self.contact_factor:
            mean, factor = mean_gap_ratio(H / sigma)
            out[kernels.MASS_FILM], out[kernels.DMASS_FILM] = sigma * mean, factor
        else:
            out[kernels.MASS_FILM], out[kernels.DMASS_FILM] = Hc, dHc
        if self.variance_ratio:
            shear, shear_slope = shear_flow_factor_with_slope(ratio, self.gamma)
            out[kernels.SHEAR] = sigma * self.variance_ratio * shear
            out[kernels.DSHEAR] = self.variance_ratio * shear_slope * dHc
        return out


def system_uses_two_grid(system: ReynoldsSystem) -> bool:
    """True for elastic systems fine enough for the two-grid preconditioner."""
    return system.kernel is not None and system.nodes >= TWO_GRID_MIN_NODES
