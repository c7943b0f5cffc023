"""Steady and transient elastohydrodynamic line contact of the cam-tappet pair (SPEC sections 4-5).

Public entry points

* :func:`solve_steady` -- steady fully flooded line contact for a load per unit
  length (h0 found by load balance);
* :class:`TransientLineContact` -- implicit time marching with the film
  history, driven by the load per unit length or by the rigid separation h0;
* :func:`moes_central_film` -- Moes' central film thickness formula, and
  :func:`martin_load` / :func:`rigid_squeeze_load` (rigid isoviscous closed forms).

Conventions: SI throughout; x is measured from the contact centre (the point
of closest rigid approach) in the direction of positive entrainment speed u;
the film is h(x) = h0 + x^2 / (2 R) + delta(x) with the deflection datum equal
to the fixed length scale l of the problem (see :mod:`contact.elasticity`):
h0 is therefore a rigid separation defined up to that datum, while h(x),
p(x), the load and all derivatives of the load with respect to h0 are
datum-independent.

The length scale l is the Hertz semi-width of the load given to
:func:`solve_steady` / :meth:`TransientLineContact.initialise` (rigid, or
initialised from h0: the rigid length sqrt(2 R h)); it is fixed for the life
of a transient contact.

Design choices of the transient solver (for the multibody coupling)

* The grid is uniform and fixed in metres from ``initialise`` on (pass a
  ``domain`` covering the widest contact of the event on both sides);
  :meth:`TransientLineContact.regrid` moves the history to another grid on
  request.  Radius, speed and load change freely from step to step: the rate
  d(rho h)/dt is the difference of nodal films, so the rigid approach, the
  elastic rate and the change of curvature are all in it.
* ``step(..., commit=False)`` evaluates a trial state without touching the
  history; ``snapshot()`` / ``restore()`` save and restore it.  Trial calls may
  refresh the cached preconditioner (not history): results agree with
  committed steps to the solver tolerance.
* ``load_stiffness`` = -dW/dh0 of the implicit step with the history fixed
  (from the converged Newton matrix; it contains the squeeze term ~1/dt).
* Rough surfaces (``surfaces=``): Greenwood-Tripp asperities share the load
  (film + asperity = applied); where the film collapses (u ~ 0 under load)
  the mean-plane separation may become negative down to -4 sigma, with a
  regularised positive flow film (see ReynoldsSystem.flow_film).
* BLAS threads only add overhead at these sizes: run with
  OPENBLAS_NUM_THREADS=1 (or the MKL equivalent) for the best step times.
  A contact object is not thread-safe (scratch buffers); separate objects are
  independent.

The discretisation and the Newton method are described in :mod:`contact.reynolds`,
the preconditioners in :mod:`contact.precondition`.

References
----------
Moes, H. (1992) Optimum similarity analysis with applications to elastohydrodynamic
    lubrication. Wear 159, 57-66 (line-contact formula as quoted by Venner & Lubrecht 2000, ch. 8).
Martin, H.M. (1916) Lubrication of gear teeth. Engineering 102, 119-121.
Venner, C.H., Lubrecht, A.A. (2000) Multilevel Methods in Lubrication. Elsevier.
Teodorescu, M. et al. (2007) Proc. IMechE K 221, 349-361, eqs (3)-(17).
"""

from __future__ import annotations

import copy

import numpy as np

from . import validation as check
from .asperity import Surfaces
from .ehl_formulas import (  # noqa: F401  (re-exported: part of the contact.ehl namespace)
    MARTIN_COEFFICIENT,
    martin_load,
    moes_central_film,
    moes_dimensionless_film,
    moes_parameters,
    rigid_squeeze_load,
)
from .ehl_solution import LineContactSolution, build_solution
from .elasticity import check_coating, hertz_half_width, sizing_modulus
from .errors import ContactSolverError, ParameterError
from .reynolds import NewtonFailure, NewtonResult, Operating, ReynoldsSystem, Scales, Workspace, solve
from .rheology import Lubricant

__all__ = ["LineContactSolution", "TransientLineContact", "solve_steady", "transient_grid", "moes_central_film",
           "moes_parameters", "moes_dimensionless_film", "martin_load", "rigid_squeeze_load",
           "MARTIN_COEFFICIENT"]

#: Default inlet / outlet lengths of the automatic steady domain, in Hertz semi-widths.
STEADY_INLET, STEADY_OUTLET = 4.5, 1.5
#: Default half-length of the symmetric transient domain, in Hertz semi-widths.
TRANSIENT_HALF_LENGTH = 4.5
#: Inlet / outlet lengths in units of the rigid length sqrt(2 R h): for rigid
#: solutions (the inlet pressure decays only as |x|^-3, so a 30-length inlet
#: costs ~0.3 % of the load) and as minimum lengths for elastic ones.
RIGID_INLET, RIGID_OUTLET = 30.0, 3.0
ELASTIC_MIN_INLET, ELASTIC_MIN_OUTLET = 12.0, 3.0


# ---------------------------------------------------------------------- input checks
def _check_lubricant(lubricant):
    if not isinstance(lubricant, Lubricant):
        raise ParameterError("lubricant", type(lubricant).__name__, "", "a contact.rheology.Lubricant")
    return lubricant


def _check_surfaces(surfaces):
    if surfaces is not None and not isinstance(surfaces, Surfaces):
        raise ParameterError("surfaces", type(surfaces).__name__, "", "None or a contact.asperity.Surfaces")
    return surfaces


def _check_nodes(nodes, default):
    if nodes is None:
        return default
    if isinstance(nodes, bool) or not isinstance(nodes, (int, np.integer)) or not 16 <= nodes <= 8192:
        raise ParameterError("nodes", nodes, "-", "an integer in [16, 8192]")
    return int(nodes)


def _check_domain(domain):
    if domain is None:
        return None
    try:
        start, end = (check.finite("domain[0]", domain[0], "m"), check.finite("domain[1]", domain[1], "m"))
    except (TypeError, IndexError):
        raise ParameterError("domain", domain, "m", "a pair (x_start, x_end)") from None
    if not (start < 0.0 < end):
        raise ParameterError("domain", domain, "m", "x_start < 0 < x_end (the contact centre inside)")
    return start, end


def transient_grid(load_per_length, radius, reduced_modulus, *, nodes_per_half_width=30.0,
                   half_length=TRANSIENT_HALF_LENGTH, max_nodes=4096):
    """Fixed grid for a transient contact over an event: the domain and the node count.

    The domain is symmetric, +-``half_length`` times the widest Hertz semi-width
    of the event; the spacing resolves the narrowest one with
    ``nodes_per_half_width`` nodes (see the resolution note of
    :class:`TransientLineContact`).

    Parameters
    ----------
    load_per_length : array_like
        Loads per unit length over the event [N/m] (non-positive entries ignored).
    radius : array_like
        Radii of curvature at the same instants [m].
    reduced_modulus : float
        E' [Pa].
    nodes_per_half_width : float
        Nodes per Hertz semi-width at the narrowest loaded state [-].
    half_length : float
        Half-length of the domain in widest semi-widths [-].
    max_nodes : int
        Upper bound of the node count.

    Returns
    -------
    domain : (float, float)
        (x_start, x_end) [m].
    nodes : int
        Node count (odd, so that a node sits at x = 0).
    """
    loads = check.finite_array("load_per_length", load_per_length, "N/m", ndim=None)
    radii = check.finite_array("radius", radius, "m", ndim=None)
    if loads.shape != radii.shape:
        raise ParameterError("radius", f"array with shape {radii.shape}", "m",
                             f"the shape of load_per_length {loads.shape}")
    e_red = check.positive("reduced_modulus", reduced_modulus, "Pa")
    resolution = check.in_range("nodes_per_half_width", nodes_per_half_width, "-", 2.0, 1000.0)
    half_length = check.in_range("half_length", half_length, "-", 1.5, 100.0)
    loaded = (loads > 0.0) & (radii > 0.0)
    if not loaded.any():
        raise ParameterError("load_per_length", "no positive load with a positive radius", "N/m",
                             "at least one loaded state")
    widths = np.sqrt(8.0 * loads[loaded] * radii[loaded] / (np.pi * e_red))
    half = half_length * float(widths.max())
    nodes = int(np.ceil(2.0 * half / (float(widths.min()) / resolution))) + 1
    nodes = min(nodes + (nodes + 1) % 2, int(max_nodes) - (int(max_nodes) + 1) % 2)
    return (-half, half), nodes


def _ensure_finite(solution: LineContactSolution, inputs: dict) -> LineContactSolution:
    """Raise ContactSolverError rather than return a solution with NaN or inf in it."""
    arrays = ("p", "h", "p_asperity", "tau_viscous", "tau_boundary", "film_rate")
    scalars = ("h_central", "h_min", "p_max", "h0", "load_per_length", "friction_force",
               "friction_coefficient", "load_stiffness", "squeeze_velocity_central", "residual")
    bad = [name for name in arrays if not np.all(np.isfinite(getattr(solution, name)))]
    bad += [name for name in scalars
            if getattr(solution, name) is not None and not np.isfinite(getattr(solution, name))]
    if bad:
        raise ContactSolverError(f"non-finite solution fields: {', '.join(bad)}", inputs=inputs,
                                 state={"p": solution.p, "h": solution.h})
    return solution


def _grid(domain, nodes):
    return np.linspace(domain[0], domain[1], nodes)


def _film_estimate(load, radius, e_red, speed, lubricant, rigid):
    """A cheap film estimate [m] for choosing the domain and the initial guess."""
    if speed == 0.0:
        return None
    if rigid:
        return martin_load(1.0, radius, speed, lubricant.eta0) / load
    alpha = 0.0 if lubricant.viscosity == "isoviscous" else lubricant.alpha
    return moes_central_film(load, radius, e_red, speed, lubricant.eta0, alpha)


# ---------------------------------------------------------------------- steady
def _steady_domain(load, radius, e_red, speed, lubricant, rigid):
    b = hertz_half_width(load, radius, e_red)
    h_est = _film_estimate(load, radius, e_red, speed, lubricant, rigid)
    a = np.sqrt(2.0 * radius * h_est)
    if rigid:
        inlet, outlet = RIGID_INLET * a, RIGID_OUTLET * a
    else:
        inlet = max(STEADY_INLET * b, ELASTIC_MIN_INLET * a)
        outlet = max(STEADY_OUTLET * b, ELASTIC_MIN_OUTLET * a)
    return (-inlet, outlet) if speed > 0 else (-outlet, inlet)


def _initial_guess(system: ReynoldsSystem, load_scaled, h_est, curvature, b):
    sc = system.scales
    if system.rigid:
        P = np.zeros(system.nodes)
        return P, h_est / sc.film
    ratio = system.x / b
    P = np.sqrt(np.clip(1.0 - ratio**2, 0.0, None))
    total = P.sum() * system.dX
    P *= load_scaled / total if total > 0 else 0.0
    centre = int(np.argmin(np.abs(system.x)))
    H0 = h_est / sc.film - system.elastic(P)[centre]
    return P, H0


#: Steady solves on grids finer than this start from the solution on a grid half as fine.
COARSE_GRID_NODES = 200


def _steady_discrete(system: ReynoldsSystem, load, h_est, b, curvature, kappa_u, tolerance, max_iterations,
                     workspace=None):
    """Steady discrete solution in load mode, robustly.

    Grid sequencing: on fine grids the initial guess is the solution on a grid
    half as fine (recursively), which converges from the Hertz guess far more
    reliably; if that fails, the Hertz guess and then a load continuation from
    1/64 of the load are tried.

    Returns
    -------
    (NewtonResult, int)
        The result and the Newton iterations spent (all stages).

    Raises
    ------
    NewtonFailure
        When every strategy failed (the last failure).
    """
    scales = system.scales
    target = load / scales.load
    op = Operating(curvature, kappa_u, load=target)
    iterations = 0
    if system.nodes > COARSE_GRID_NODES:
        coarse = ReynoldsSystem(np.linspace(system.x[0], system.x[-1], (system.nodes + 1) // 2), scales,
                                system.lubricant, rigid=system.rigid, surfaces=system.surfaces)
        try:
            coarse_result, iterations = _steady_discrete(coarse, load, h_est, b, curvature, kappa_u,
                                                         max(tolerance, 1e-6), max_iterations)
            P = np.interp(system.x, coarse.x, coarse_result.P)
            result = solve(system, P, coarse_result.H0, op, tolerance=tolerance, max_iterations=max_iterations,
                           workspace=workspace)
            return result, iterations + result.iterations
        except NewtonFailure as err:
            iterations += err.state.get("iteration", 0)
    P, H0 = _initial_guess(system, target, h_est, curvature, b)
    try:
        result = solve(system, P, H0, op, tolerance=tolerance, max_iterations=max_iterations,
                       workspace=workspace)
        return result, iterations + result.iterations
    except NewtonFailure as err:
        iterations += err.state.get("iteration", 0)
    # Load continuation from a light load, where the Newton iteration converges easily.
    fractions = (1.0 / 64, 1.0 / 16, 1.0 / 4, 0.5, 1.0)
    e_red = scales.reduced_modulus
    radius = scales.radius
    result = None
    for k, fraction in enumerate(fractions):
        stage = Operating(curvature, kappa_u, load=target * fraction)
        if k == 0:
            h_stage = h_est * fraction ** -0.13 if h_est is not None else None
            P, H0 = _initial_guess(system, stage.load, h_stage, curvature,
                                   hertz_half_width(load * fraction, radius, e_red))
        else:
            P, H0 = result.P * (fraction / fractions[k - 1]), result.H0
        result = solve(system, P, H0, stage, tolerance=tolerance, max_iterations=max_iterations,
                       workspace=workspace)
        iterations += result.iterations
    return result, iterations


def solve_steady(load_per_length, radius, reduced_modulus, entrainment_speed, lubricant, *, rigid=False,
                 nodes=None, domain=None, sliding_speed=0.0, surfaces=None, tolerance=1e-8,
                 max_iterations=80, coating=None) -> LineContactSolution:
    """Steady fully flooded EHL (or rigid) line contact with a given load per unit length.

    Parameters
    ----------
    load_per_length : float
        Applied load per unit length w [N/m] (film + asperity), > 0.
    radius : float
        Reduced radius of curvature R [m], > 0.
    reduced_modulus : float
        E' = 2/((1-nu1^2)/E1 + (1-nu2^2)/E2) [Pa].
    entrainment_speed : float
        Mean entrainment speed u [m/s], nonzero (its sign sets the inlet side).
    lubricant : Lubricant
        Rheology (``viscosity="isoviscous"`` for the isoviscous option).
    rigid : bool
        Omit the elastic deflection.
    nodes : int, optional
        Number of uniform nodes (default 512).
    domain : (float, float), optional
        (x_start, x_end) [m] relative to the contact centre; default from the
        Hertz semi-width b and the rigid length sqrt(2 R h_est):
        inlet max(4.5 b, 12 a), outlet max(1.5 b, 3 a) with a = sqrt(2 R h_est)
        (h_est from Moes' formula); rigid: inlet 30 a, outlet 3 a (h_est from Martin).
        With a coating b (also the length scale and the width of the Hertz start)
        is the wider of the uncoated and the coating half-space's Hertz semi-widths
        (:func:`contact.elasticity.sizing_modulus`).
    sliding_speed : float
        u_s [m/s] for the friction (signed).
    surfaces : Surfaces, optional
        Greenwood-Tripp roughness (None = smooth).
    tolerance : float
        Newton tolerance on the scaled residual [-].
    max_iterations : int
        Newton iteration limit per continuation stage.
    coating : Coating, optional
        A coated tappet (:class:`contact.elasticity.Coating`); ``reduced_modulus`` is then
        the uncoated pair's E' (cam against substrate).  None: homogeneous bodies.

    Returns
    -------
    LineContactSolution

    Raises
    ------
    ParameterError
        Bad input.
    ContactSolverError
        No convergence (also after load continuation).
    """
    load = check.positive("load_per_length", load_per_length, "N/m")
    radius = check.positive("radius", radius, "m")
    e_red = check.positive("reduced_modulus", reduced_modulus, "Pa")
    speed = check.finite("entrainment_speed", entrainment_speed, "m/s")
    if speed == 0.0:
        raise ParameterError("entrainment_speed", speed, "m/s", "nonzero (no steady film at u = 0)")
    sliding = check.finite("sliding_speed", sliding_speed, "m/s")
    lubricant = _check_lubricant(lubricant)
    surfaces = _check_surfaces(surfaces)
    nodes = _check_nodes(nodes, 512)
    coating = check_coating(coating, e_red)
    domain = _check_domain(domain) or _steady_domain(load, radius, sizing_modulus(e_red, coating), speed,
                                                     lubricant, rigid)
    b = hertz_half_width(load, radius, sizing_modulus(e_red, coating))
    scales = Scales(length=b, radius=radius, reduced_modulus=e_red, coating=coating)
    system = ReynoldsSystem(_grid(domain, nodes), scales, lubricant, rigid=rigid, surfaces=surfaces)
    curvature = 0.5
    kappa_u = scales.kappa_u(lubricant.eta0, speed)
    h_est = _film_estimate(load, radius, e_red, speed, lubricant, rigid)
    inputs = dict(load_per_length=load, radius=radius, reduced_modulus=e_red, entrainment_speed=speed,
                  lubricant=lubricant, rigid=rigid, nodes=nodes, domain=domain, surfaces=surfaces, coating=coating)
    try:
        result, iterations = _steady_discrete(system, load, h_est, b, curvature, kappa_u, tolerance,
                                              max_iterations)
    except NewtonFailure as err:
        raise ContactSolverError(f"steady EHL solve failed: {err}", inputs=inputs, state=err.state) from None
    solution = build_solution(system, result, radius=radius, speed=speed, sliding=sliding, iterations=iterations)
    return _ensure_finite(solution, inputs)


# ---------------------------------------------------------------------- transient
_SCHEMES = ("bdf2", "euler")


class TransientLineContact:
    """Transient line contact marched in time with an implicit scheme.

    The grid is fixed in physical size (metres) from :meth:`initialise` on;
    the radius of curvature, the entrainment speed and the load (or h0) may
    change at every step.  Choose ``domain`` to cover the widest contact of the
    event on both sides (the inlet swaps ends when u changes sign) and
    ``nodes`` to resolve the narrowest; :attr:`LineContactSolution.nodes_per_half_width`
    and ``boundary_pressure_ratio`` report whether a given state is resolved.
    Resolution: the scheme converges at second order but with a large
    constant at high load parameter M (the film is a small difference of
    large deflections).  At a cam nose (R = 2 mm, w = 3e5 N/m, u = 3 m/s,
    M ~ 60) the film error is -50 % at 15 nodes per Hertz semi-width, -13 %
    at 30, -5 % at 50 and -2 % at 80; at moderate M (~15) 256 nodes over
    +-4.5 b are within 1 %.  Below ~15 nodes per semi-width the outlet
    constriction is under-resolved and a step may end in ContactSolverError.
    :meth:`regrid` moves the state to another grid when the event requires it
    (the design choice is a grid fixed in metres, re-gridded on request).

    Parameters
    ----------
    reduced_modulus : float
        E' [Pa].
    lubricant : Lubricant
        Rheology.
    rigid : bool
        Omit the elastic deflection.
    nodes : int, optional
        Number of uniform nodes (default 256).
    domain : (float, float), optional
        (x_start, x_end) [m]; default symmetric +-max(4.5 b, 12 a), a = sqrt(2 R h_est),
        for the state given to :meth:`initialise` (rigid: +-30 a; from h0: +-30 sqrt(2 R h0)).
    surfaces : Surfaces, optional
        Greenwood-Tripp roughness (None = smooth surfaces).
    scheme : str
        ``"bdf2"`` (variable-step BDF2, backward Euler for the first step and
        after a step-size jump > 2) or ``"euler"``.
    tolerance : float
        Newton tolerance [-].
    max_iterations : int
        Newton iteration limit per (sub)step.
    max_substep_levels : int
        On failure the step is retried with 2, 4, ... 2^levels substeps.
    load_stiffness : bool
        Compute ``load_stiffness`` of every step (one more linear solve per step); False leaves it
        None in the solutions of :meth:`step` (the coupled chain does not use it).
    coating : Coating, optional
        A coated tappet (:class:`contact.elasticity.Coating`); ``reduced_modulus`` is then the
        uncoated pair's E'.  None: homogeneous bodies.
    """

    def __init__(self, reduced_modulus, lubricant, *, rigid=False, nodes=None, domain=None, surfaces=None,
                 scheme="bdf2", tolerance=1e-6, max_iterations=40, max_substep_levels=4, load_stiffness=True,
                 coating=None):
        self.load_stiffness = bool(load_stiffness)
        self.reduced_modulus = check.positive("reduced_modulus", reduced_modulus, "Pa")
        self.coating = check_coating(coating, self.reduced_modulus)
        self.lubricant = _check_lubricant(lubricant)
        self.rigid = bool(rigid)
        self.nodes = _check_nodes(nodes, 256)
        self._domain_override = _check_domain(domain)
        self.surfaces = _check_surfaces(surfaces)
        self.scheme = check.choice("scheme", scheme, _SCHEMES)
        self.tolerance = check.in_range("tolerance", tolerance, "-", 1e-14, 1e-2)
        self.max_iterations = int(max_iterations)
        self.max_substep_levels = int(max_substep_levels)
        self.system: ReynoldsSystem | None = None
        self._state: dict | None = None
        # Cache of LU factors used as the preconditioner (not part of the history).
        self.workspace = Workspace()

    # ------------------------------------------------------------ properties
    @property
    def x(self) -> np.ndarray:
        """Node positions [m]."""
        self._require_initialised()
        return self.system.x

    @property
    def time(self) -> float:
        """Time of the committed state [s] (0 at :meth:`initialise`)."""
        self._require_initialised()
        return self._state["time"]

    @property
    def solution(self) -> LineContactSolution:
        """The committed solution."""
        self._require_initialised()
        return self._state["solution"]

    def _require_initialised(self):
        if self._state is None:
            raise ContactSolverError("TransientLineContact used before initialise()")

    # ------------------------------------------------------------ set-up
    def initialise(self, radius, entrainment_speed, *, load_per_length=None, h0=None,
                   sliding_speed=0.0) -> LineContactSolution:
        """Set the grid, the scales and the initial film.

        Parameters
        ----------
        radius : float
            R [m].
        entrainment_speed : float
            u [m/s].
        load_per_length : float, optional
            Start from the steady solution for this load [N/m] (u must be nonzero).
        h0 : float, optional
            Start from a rigid gap h0 [m] with no pressure and no deflection (for
            example at u = 0, where no steady film exists).  Exactly one of
            ``load_per_length`` and ``h0`` is given.
        sliding_speed : float
            u_s [m/s] for the reported friction.
        """
        radius = check.positive("radius", radius, "m")
        speed = check.finite("entrainment_speed", entrainment_speed, "m/s")
        sliding = check.finite("sliding_speed", sliding_speed, "m/s")
        if (load_per_length is None) == (h0 is None):
            raise ParameterError("load_per_length/h0", (load_per_length, h0), "N/m | m", "exactly one given")
        e_red = self.reduced_modulus
        lub = self.lubricant
        if load_per_length is not None:
            load = check.positive("load_per_length", load_per_length, "N/m")
            if speed == 0.0:
                raise ParameterError("entrainment_speed", speed, "m/s",
                                     "nonzero when starting from a load (use h0= at u = 0)")
            b = hertz_half_width(load, radius, sizing_modulus(e_red, self.coating))
            a = np.sqrt(2.0 * radius * _film_estimate(load, radius, e_red, speed, lub, self.rigid))
            length = a if self.rigid else b
            half = RIGID_INLET * a if self.rigid else max(TRANSIENT_HALF_LENGTH * b, ELASTIC_MIN_INLET * a)
        else:
            gap = check.positive("h0", h0, "m")
            a = np.sqrt(2.0 * radius * gap)
            length = a
            half = RIGID_INLET * a
        domain = self._domain_override or (-half, half)
        scales = Scales(length=length, radius=radius, reduced_modulus=e_red, coating=self.coating)
        self.workspace = Workspace()
        self.system = ReynoldsSystem(_grid(domain, self.nodes), scales, lub, rigid=self.rigid,
                                     surfaces=self.surfaces)
        curvature = scales.radius / (2.0 * radius)
        if load_per_length is not None:
            h_est = _film_estimate(load, radius, e_red, speed, lub, self.rigid)
            try:
                result, _ = _steady_discrete(self.system, load, h_est, b, curvature,
                                             scales.kappa_u(lub.eta0, speed), self.tolerance, 80,
                                             workspace=self.workspace)
            except NewtonFailure as err:
                raise ContactSolverError(f"transient initialisation failed: {err}",
                                         inputs=dict(stage="initialise", radius=radius, entrainment_speed=speed,
                                                     load_per_length=load), state=err.state) from None
            mode_value = ("load", load)
        else:
            P = np.zeros(self.nodes)
            H0 = gap / scales.film
            ev = self.system.evaluate(P, H0, Operating(curvature, 0.0), jacobian=False)
            result = NewtonResult(P, H0, ev, 0, 0.0, active=np.ones(self.nodes, bool), stiffness=0.0)
            mode_value = ("h0", gap)
        q = self._mass(result)
        solution = build_solution(self.system, result, radius=radius, speed=speed, sliding=sliding)
        self._state = {"time": 0.0, "q": q, "q_old": None, "dt_old": None, "P": result.P.copy(),
                       "H0": float(result.H0), "H": result.evaluation.film.copy(), "radius": radius,
                       "speed": speed, "load": solution.load_per_length, "h0": solution.h0,
                       "mode": mode_value, "solution": solution, "steps": 0}
        return solution

    def _mass(self, result: NewtonResult) -> np.ndarray:
        return self.system.mass(result.P, result.evaluation.film)

    # ------------------------------------------------------------ re-gridding
    def regrid(self, *, domain=None, nodes=None) -> LineContactSolution:
        """Move the committed state to a new uniform grid (other extent and/or node count).

        The pressure is interpolated linearly (zero outside the old domain); the
        film and the nodal mass are rebuilt on the new grid from that pressure,
        the rigid separation h0 and the current radius, so the new history is
        consistent with the new discretisation.  The scales and the deflection
        datum are kept, so h0 keeps its meaning.  The next step uses backward
        Euler (the older BDF2 level is not carried over).

        Parameters
        ----------
        domain : (float, float), optional
            New (x_start, x_end) [m]; default the current one.
        nodes : int, optional
            New node count; default the current one.

        Returns
        -------
        LineContactSolution
            The committed state on the new grid (its load is recomputed there).
        """
        self._require_initialised()
        old = self.system
        domain = _check_domain(domain) or (float(old.x[0]), float(old.x[-1]))
        nodes = _check_nodes(nodes, old.nodes)
        state = self._state
        system = ReynoldsSystem(_grid(domain, nodes), old.scales, old.lubricant, rigid=old.rigid,
                                surfaces=old.surfaces)
        P = np.interp(system.x, old.x, state["P"], left=0.0, right=0.0)
        P[0] = P[-1] = 0.0
        curvature = old.scales.radius / (2.0 * state["radius"])
        ev = system.evaluate(P, state["H0"], Operating(curvature, 0.0), jacobian=False)
        result = NewtonResult(P, state["H0"], ev, 0, state["solution"].residual,
                              active=np.zeros(nodes, bool), stiffness=0.0)
        self.system = system
        self.workspace = Workspace()
        solution = build_solution(system, result, radius=state["radius"], speed=state["speed"],
                                   sliding=state["solution"].sliding_speed, time=state["time"])
        solution.load_stiffness = state["solution"].load_stiffness
        w_film, w_asp = system.load(P, ev.asperity)
        state.update(q=self._mass(result), q_old=None, dt_old=None, P=P, P_old=None, H0_old=None,
                     H=ev.film.copy(), load=(w_film + w_asp) * old.scales.load, solution=solution)
        self._domain_override = domain
        self.nodes = nodes
        return solution

    # ------------------------------------------------------------ history
    def snapshot(self) -> dict:
        """A deep copy of the full history state (restore with :meth:`restore`)."""
        self._require_initialised()
        # The discrete system is immutable after initialise() (only scratch buffers), so it is
        # shared, not copied; the history state is deep-copied.
        return {"state": copy.deepcopy(self._state), "system": self.system}

    def restore(self, snapshot: dict) -> None:
        """Return to a state saved by :meth:`snapshot` (the snapshot stays reusable)."""
        if not isinstance(snapshot, dict) or "state" not in snapshot:
            raise ParameterError("snapshot", type(snapshot).__name__, "", "a dict from snapshot()")
        self._state = copy.deepcopy(snapshot["state"])
        if self.system is not snapshot["system"]:
            self.system = snapshot["system"]
            self.nodes = self.system.nodes
            self.workspace = Workspace()

    # ------------------------------------------------------------ stepping
    def step(self, dt, *, radius, entrainment_speed, sliding_speed=0.0, load_per_length=None, h0=None,
             commit=True) -> LineContactSolution:
        """Advance by ``dt`` and return the solution at the new time.

        Parameters
        ----------
        dt : float
            Time step [s], > 0.
        radius : float
            R at the new time [m].
        entrainment_speed : float
            u at the new time [m/s] (any sign, zero allowed).
        sliding_speed : float
            u_s at the new time [m/s] (friction only).
        load_per_length : float, optional
            Load per unit length at the new time [N/m] (h0 is then solved for).
        h0 : float, optional
            Rigid separation at the new time [m] (the load is then an output).
            Exactly one of ``load_per_length`` and ``h0`` is given.
        commit : bool
            If False, the history is left untouched (trial evaluation).

        Raises
        ------
        ContactSolverError
            No convergence even with 2^max_substep_levels substeps; carries the
            inputs and the last iterate.  The stored history is unchanged.
        """
        self._require_initialised()
        dt = check.positive("dt", dt, "s")
        radius = check.positive("radius", radius, "m")
        speed = check.finite("entrainment_speed", entrainment_speed, "m/s")
        sliding = check.finite("sliding_speed", sliding_speed, "m/s")
        if (load_per_length is None) == (h0 is None):
            raise ParameterError("load_per_length/h0", (load_per_length, h0), "N/m | m", "exactly one given")
        if load_per_length is not None:
            mode = ("load", check.positive("load_per_length", load_per_length, "N/m"))
        else:
            mode = ("h0", check.finite("h0", h0, "m"))
        state = self._state
        last_error = None
        total_iterations = 0
        for level in range(self.max_substep_levels + 1):
            count = 2**level
            trial = dict(state)
            try:
                for k in range(1, count + 1):
                    fraction = k / count
                    sub_radius = state["radius"] + fraction * (radius - state["radius"])
                    sub_speed = state["speed"] + fraction * (speed - state["speed"])
                    start = state["load"] if mode[0] == "load" else state["h0"]
                    sub_value = start + fraction * (mode[1] - start)
                    trial, result = self._advance(trial, dt / count, sub_radius, sub_speed, (mode[0], sub_value),
                                                  allow_bdf2=(count == 1))
                    total_iterations += result.iterations
                break
            except NewtonFailure as err:
                last_error = err
                total_iterations += err.state.get("iteration", 0)
        else:
            raise ContactSolverError(
                f"transient step failed with up to {2 ** self.max_substep_levels} substeps: {last_error}",
                inputs=dict(dt=dt, radius=radius, entrainment_speed=speed, sliding_speed=sliding,
                            load_per_length=load_per_length, h0=h0, time=state["time"]),
                state=last_error.state)
        H_old = state["H"]
        rate = (result.evaluation.film - H_old) * self.system.scales.film / dt
        solution = build_solution(self.system, result, radius=radius, speed=speed, sliding=sliding,
                                   time=state["time"] + dt, film_rate=rate, substeps=count,
                                   iterations=total_iterations)
        _ensure_finite(solution, dict(dt=dt, radius=radius, entrainment_speed=speed, sliding_speed=sliding,
                                      load_per_length=load_per_length, h0=h0, time=state["time"]))
        if commit:
            trial["solution"] = solution
            trial["mode"] = mode
            self._state = trial
        return solution

    def _advance(self, state, dt, radius, speed, mode, *, allow_bdf2):
        """One implicit (sub)step from ``state``; returns the new state dict and the Newton result."""
        sc = self.system.scales
        lub = self.lubricant
        kappa_t = sc.kappa_t(lub.eta0)
        use_bdf2 = (self.scheme == "bdf2" and allow_bdf2 and state["q_old"] is not None
                    and dt / state["dt_old"] <= 2.0)
        if use_bdf2:
            omega = dt / state["dt_old"]
            a0 = (1.0 + 2.0 * omega) / (1.0 + omega)
            a1 = -(1.0 + omega)
            a2 = omega**2 / (1.0 + omega)
            history = kappa_t * (a1 * state["q"] + a2 * state["q_old"]) / dt
        else:
            a0 = 1.0
            history = -kappa_t * state["q"] / dt
        op = Operating(curvature=sc.radius / (2.0 * radius), kappa_u=sc.kappa_u(lub.eta0, speed),
                       time_coefficient=kappa_t * a0 / dt, history=history)
        if mode[0] == "load":
            op.load = mode[1] / sc.load
            H0 = state["H0"]
        else:
            H0 = mode[1] / sc.film
        guesses = [(state["P"], H0)]
        if state.get("P_old") is not None and state["dt_old"]:
            # First try a linear extrapolation of the history (projected on P >= 0).
            ratio = dt / state["dt_old"]
            P_guess = np.maximum(state["P"] + ratio * (state["P"] - state["P_old"]), 0.0)
            H0_guess = state["H0"] + ratio * (state["H0"] - state["H0_old"]) if mode[0] == "load" else H0
            guesses.insert(0, (P_guess, H0_guess))
        for k, (P_guess, H0_guess) in enumerate(guesses):
            try:
                result = solve(self.system, P_guess, H0_guess, op, tolerance=self.tolerance,
                               max_iterations=self.max_iterations, workspace=self.workspace,
                               stiffness=self.load_stiffness)
                break
            except NewtonFailure:
                if k == len(guesses) - 1:
                    raise
        new = dict(state)
        new.update(time=state["time"] + dt, q_old=state["q"], dt_old=dt, q=self._mass(result),
                   P_old=state["P"], H0_old=state["H0"],
                   P=result.P.copy(), H0=float(result.H0), H=result.evaluation.film.copy(), radius=radius,
                   speed=speed, steps=state["steps"] + 1)
        w_film, w_asp = self.system.load(result.P, result.evaluation.asperity)
        new["load"] = (w_film + w_asp) * sc.load
        new["h0"] = float(result.H0) * sc.film
        return new, result
