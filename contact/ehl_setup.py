"""Set-up of the EHL line-contact solvers: input checks, grids and domains, initial guesses, the robust steady
discrete solve (shared by :mod:`contact.ehl` and :mod:`contact.ehl_transient`)."""

from __future__ import annotations

import math

import numpy as np

from . import validation as check
from .asperity import Surfaces
from .ehl_formulas import martin_load, moes_central_film
from .ehl_grid import OUTLET_RIGID_LENGTHS, flooded_lengths
from .ehl_solution import LineContactSolution
from .elasticity import hertz_half_width
from .errors import ContactSolverError, ParameterError
from .newton import solve
from .reynolds import NewtonFailure, Operating, ReynoldsSystem
from .rheology import Lubricant

#: Inlet / outlet lengths in Hertz semi-widths of the former fixed rule (kept for callers; the elastic
#: defaults now follow :func:`contact.ehl_grid.flooded_lengths`).
STEADY_INLET, STEADY_OUTLET = 4.5, 1.5
#: Half-length of the symmetric domain of :func:`transient_grid`, in Hertz semi-widths.
TRANSIENT_HALF_LENGTH = 4.5
#: Inlet / outlet lengths in units of the rigid length sqrt(2 R h) for rigid
#: solutions (the inlet pressure decays only as |x|^-3, so a 30-length inlet
#: costs ~0.3 % of the load); the elastic minimum lengths are in :mod:`contact.ehl_grid`.
RIGID_INLET, RIGID_OUTLET = 30.0, 3.0
ELASTIC_MIN_INLET, ELASTIC_MIN_OUTLET = 12.0, OUTLET_RIGID_LENGTHS


__all__ = ["COARSE_GRID_NODES", "ELASTIC_MIN_INLET", "ELASTIC_MIN_OUTLET", "RIGID_INLET", "RIGID_OUTLET",
           "STEADY_INLET", "STEADY_OUTLET", "TRANSIENT_HALF_LENGTH", "check_domain", "check_lubricant",
           "check_nodes", "check_surfaces", "dry_nodes", "ensure_finite", "film_estimate", "node_grid",
           "steady_discrete", "steady_domain", "transient_grid"]


# ---------------------------------------------------------------------- input checks
def check_lubricant(lubricant):
    """The lubricant if it is a :class:`contact.rheology.Lubricant`, else ParameterError."""
    if not isinstance(lubricant, Lubricant):
        raise ParameterError("lubricant", type(lubricant).__name__, "", "a contact.rheology.Lubricant")
    return lubricant


def check_surfaces(surfaces):
    """None or a :class:`contact.asperity.Surfaces`, else ParameterError."""
    if surfaces is not None and not isinstance(surfaces, Surfaces):
        raise ParameterError("surfaces", type(surfaces).__name__, "", "None or a contact.asperity.Surfaces")
    return surfaces


def check_nodes(nodes, default):
    """Grid nodes [-]: ``default`` for None, else an integer in [16, 8192] (ParameterError otherwise)."""
    if nodes is None:
        return default
    if isinstance(nodes, bool) or not isinstance(nodes, (int, np.integer)) or not 16 <= nodes <= 8192:
        raise ParameterError("nodes", nodes, "-", "an integer in [16, 8192]")
    return int(nodes)


def check_domain(domain):
    """None or a pair (x_start, x_end) [m] with x_start < 0 < x_end (the contact centre inside)."""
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


def ensure_finite(solution: LineContactSolution, inputs: dict) -> LineContactSolution:
    """Raise ContactSolverError rather than return a solution with NaN or inf in it."""
    arrays = ("p", "h", "p_asperity", "tau_viscous", "tau_boundary", "film_rate")
    scalars = ("h_central", "h_min", "p_max", "h0", "load_per_length", "friction_force",
               "friction_coefficient", "load_stiffness", "squeeze_velocity_central", "residual")
    # Fast path: a sum is finite only if every term is (a NaN or an infinity propagates; a finite sum that
    # overflowed only sends the check to the exact per-field test below).
    with np.errstate(over="ignore", invalid="ignore"):
        total = sum(float(np.add.reduce(getattr(solution, name), axis=None)) for name in arrays)
        total += sum(getattr(solution, name) or 0.0 for name in scalars)
    if math.isfinite(total):
        return solution
    bad = [name for name in arrays if not np.all(np.isfinite(getattr(solution, name)))]
    bad += [name for name in scalars
            if getattr(solution, name) is not None and not np.isfinite(getattr(solution, name))]
    if bad:
        raise ContactSolverError(f"non-finite solution fields: {', '.join(bad)}", inputs=inputs,
                                 state={"p": solution.p, "h": solution.h})
    return solution


def node_grid(domain, nodes):
    """``nodes`` equally spaced positions [m] over ``domain`` (both ends included)."""
    return np.linspace(domain[0], domain[1], nodes)


def film_estimate(load, radius, e_red, speed, lubricant, rigid):
    """A cheap film estimate [m] for choosing the domain and the initial guess."""
    if speed == 0.0:
        return None
    if rigid:
        return martin_load(1.0, radius, speed, lubricant.eta0) / load
    alpha = 0.0 if lubricant.viscosity == "isoviscous" else lubricant.alpha
    return moes_central_film(load, radius, e_red, speed, lubricant.eta0, alpha)


# ---------------------------------------------------------------------- steady
def steady_domain(load, radius, e_red, speed, lubricant, rigid):
    """(x_start, x_end) [m] of a flooded steady solve: inlet upstream of the entrainment ``speed`` [m/s],
    from the Hertz semi-width and the film estimate (rigid: Martin's lengths)."""
    b = hertz_half_width(load, radius, e_red)
    h_est = film_estimate(load, radius, e_red, speed, lubricant, rigid)
    a = np.sqrt(2.0 * radius * h_est)
    if rigid:
        inlet, outlet = RIGID_INLET * a, RIGID_OUTLET * a
    else:
        inlet, outlet = flooded_lengths(b, h_est, radius)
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


def dry_nodes(x, inlet_meniscus, speed):
    """Nodes beyond the inlet meniscus at distance ``inlet_meniscus`` [m] upstream of the centre (None: flooded)."""
    if inlet_meniscus is None:
        return None
    dry = x < -inlet_meniscus if speed >= 0.0 else x > inlet_meniscus
    return dry if dry.any() else None


def steady_discrete(system: ReynoldsSystem, load, h_est, b, curvature, kappa_u, tolerance, max_iterations,
                    workspace=None, inlet_meniscus=None, sliding_speed=0.0):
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
    op = Operating(curvature, kappa_u, load=target, dry=dry_nodes(system.x, inlet_meniscus, kappa_u),
                   kappa_s=system.shear_flow_coefficient(sliding_speed))
    iterations = 0
    if system.nodes > COARSE_GRID_NODES:
        coarse = ReynoldsSystem(np.linspace(system.x[0], system.x[-1], (system.nodes + 1) // 2), scales,
                                system.lubricant, rigid=system.rigid, surfaces=system.surfaces)
        try:
            coarse_result, iterations = steady_discrete(coarse, load, h_est, b, curvature, kappa_u,
                                                         max(tolerance, 1e-6), max_iterations,
                                                         inlet_meniscus=inlet_meniscus, sliding_speed=sliding_speed)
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
        stage = Operating(curvature, kappa_u, load=target * fraction, dry=op.dry, kappa_s=op.kappa_s)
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
