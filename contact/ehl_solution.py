"""Result object of the EHL line-contact solvers and its construction from a discrete state."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .asperity import asperity_area_fraction
from .ehl_kernels import FLOW_FILM
from .elasticity import hertz_half_width
from .flow_factors import lubricant_film
from .friction import shear_stresses
from .newton import NewtonResult
from .reynolds import ASPERITY_LAMBDA_CUTOFF, ReynoldsSystem

__all__ = ["LineContactSolution", "build_solution"]


@dataclass
class LineContactSolution:
    """Solution of the line contact at one instant (SI units).

    Attributes
    ----------
    x : ndarray
        Node positions from the contact centre [m].
    p : ndarray
        Film (hydrodynamic) pressure [Pa].
    h : ndarray
        Film thickness [m] (mean-plane separation; with rough surfaces it may be
        negative where the asperities are in contact).
    p_asperity : ndarray
        Greenwood-Tripp asperity pressure on the nominal area [Pa].
    tau_viscous, tau_boundary : ndarray
        Viscous and boundary shear stress on the nominal area [Pa] (physics.md section 5,
        :func:`contact.friction.shear_stresses`); the viscous shear is integrated
        over the whole domain, the cavitated outlet included (a full film is
        assumed there: no film-rupture fraction).
    film_rate : ndarray
        dh/dt at the nodes [m/s] (zeros for a steady solution).
    h_central, h_min, h_min_position : float
        Mean-plane separation at x = 0 [m], its minimum [m] and the minimum's position [m] (the film of the
        smooth-surface equations; with rough surfaces it may be negative).
    film_central, film_min : float
        The lubricant film at x = 0 and its minimum [m], > 0 whenever the solution is admissible
        (:func:`contact.flow_factors.lubricant_film`: the mean gap sigma F_1(-h / sigma) with the average flow
        model's contact factor, else the separation h).
    p_max : float
        Maximum film pressure [Pa].
    h0 : float
        Rigid separation [m] (deflection datum: ``deflection_datum``).
    load_per_length : float
        Total load per unit length, film + asperities [N/m].
    film_load_per_length, asperity_load_per_length : float
        The two shares [N/m]; ``asperity_load_fraction`` = asperity / total [-].
    friction_force, viscous_friction, boundary_friction : float
        Friction force per unit length [N/m] (signed with the sliding speed).
    friction_coefficient : float
        friction_force / load_per_length [-] (0 when the load is 0).
    load_stiffness : float or None
        -dW/dh0 [N/m per m] (None from a transient solver built with ``load_stiffness=False``); for a
        transient step the derivative of the implicit
        step with the history fixed (it contains the squeeze term ~ 1/dt).
        Computed from the converged Newton matrix with the active set frozen
        (GMRES to 1 %; accurate to ~0.1 % in tests); 0 if that matrix is
        singular, and 0 for a state built without a solve (initialise from h0,
        regrid keeps the previous value).
    squeeze_velocity_central : float
        dh/dt at x = 0 [m/s].
    iterations : int
        Newton iterations (summed over substeps).
    residual : float
        Final scaled residual (max |min(P, -c R)| / max P and load balance) [-].
    substeps : int
        Number of substeps the step needed (1 = none).
    boundary_pressure_ratio : float
        max(p at the second and last-but-one node) / p_max [-]: should be ~0;
        a large value means the domain is too short.
    nodes_per_half_width : float
        Hertz semi-width of the current load over the node spacing [-].
    extra : dict
        ``"viscosity"`` [Pa s] and ``"shear_film"`` [m] at the nodes: the viscosity and the film thickness the
        viscous shear was computed with (for post-processing such as :mod:`contact.thermal_contact`);
        ``"area_fraction"``: (surfaces, film array, A_a/A at the nodes), the asperity area fraction of that film.
    """

    x: np.ndarray
    p: np.ndarray
    h: np.ndarray
    p_asperity: np.ndarray
    tau_viscous: np.ndarray
    tau_boundary: np.ndarray
    film_rate: np.ndarray
    h_central: float
    h_min: float
    h_min_position: float
    p_max: float
    h0: float
    load_per_length: float
    film_load_per_length: float
    asperity_load_per_length: float
    asperity_load_fraction: float
    friction_force: float
    viscous_friction: float
    boundary_friction: float
    friction_coefficient: float
    load_stiffness: float | None
    squeeze_velocity_central: float
    iterations: int
    residual: float
    radius: float
    entrainment_speed: float
    sliding_speed: float
    time: float = 0.0
    substeps: int = 1
    boundary_pressure_ratio: float = 0.0
    nodes_per_half_width: float = float("inf")
    deflection_datum: float = 0.0
    extra: dict = field(default_factory=dict)
    film_central: float = float("nan")
    film_min: float = float("nan")


def build_solution(system: ReynoldsSystem, result: NewtonResult, *, radius, speed, sliding, time=0.0,
                    film_rate=None, substeps=1, iterations=None) -> LineContactSolution:
    sc = system.scales
    ev = result.evaluation
    x = system.x
    p = result.P * sc.pressure
    h = ev.film * sc.film
    pa = ev.asperity * sc.pressure
    lub = system.lubricant
    eta = lub.viscosity_at(np.minimum(result.P, system._pressure_cap) * sc.pressure)
    surfaces = system.surfaces
    if surfaces is None:
        area = np.zeros_like(h)
        tau0, mcoef = 0.0, 0.0
    else:
        # a fraction: at most the whole area; zero beyond h = ASPERITY_LAMBDA_CUTOFF sigma, as the asperity
        # pressure (F_2 there is below 1e-14 of its value at h = 0)
        area = np.zeros_like(h)
        near = h < ASPERITY_LAMBDA_CUTOFF * surfaces.roughness
        if near.all():
            area = np.minimum(asperity_area_fraction(h, surfaces), 1.0)
        elif near.any():
            area[near] = np.minimum(asperity_area_fraction(h[near], surfaces), 1.0)
        tau0, mcoef = surfaces.boundary_shear_strength, surfaces.boundary_pressure_coefficient
    # the viscous shear acts across the lubricant film (the regularised flow film, rough surfaces): the
    # evaluation's own nodal flow film where it has one
    nodal = None if ev.parts is None else ev.parts.get("nodal")
    h_shear = (system.flow_film(ev.film)[0] if nodal is None else nodal[FLOW_FILM]) * sc.film
    tau_v, tau_b = shear_stresses(p, h_shear, eta, pa, area, sliding, lub, tau0, mcoef)
    dx = x[1] - x[0]
    w_film = float(p.sum() * dx)
    w_asp = float(pa.sum() * dx)
    w_total = w_film + w_asp
    f_visc = float(tau_v.sum() * dx)
    f_bound = float(tau_b.sum() * dx)
    f_total = f_visc + f_bound
    i_min = int(np.argmin(h))
    rate = np.zeros_like(h) if film_rate is None else film_rate
    p_max = float(p.max())
    edge = max(p[1], p[-2]) / p_max if p_max > 0 else 0.0
    b_now = hertz_half_width(max(w_total, 0.0), radius, sc.reduced_modulus)
    return LineContactSolution(
        x=x.copy(), p=p, h=h, p_asperity=pa, tau_viscous=tau_v, tau_boundary=tau_b, film_rate=rate,
        h_central=float(np.interp(0.0, x, h)), h_min=float(h[i_min]), h_min_position=float(x[i_min]),
        p_max=p_max, h0=float(result.H0 * sc.film), load_per_length=w_total, film_load_per_length=w_film,
        asperity_load_per_length=w_asp, asperity_load_fraction=w_asp / w_total if w_total > 0 else 0.0,
        friction_force=f_total, viscous_friction=f_visc, boundary_friction=f_bound,
        friction_coefficient=f_total / w_total if w_total > 0 else 0.0,
        load_stiffness=None if result.stiffness is None else float(result.stiffness * sc.load / sc.film),
        squeeze_velocity_central=float(np.interp(0.0, x, rate)),
        iterations=int(result.iterations if iterations is None else iterations),
        residual=float(result.residual), radius=float(radius), entrainment_speed=float(speed),
        sliding_speed=float(sliding), time=float(time), substeps=int(substeps),
        boundary_pressure_ratio=float(edge), nodes_per_half_width=float(b_now / dx),
        deflection_datum=float(sc.length),
        extra={"viscosity": eta, "shear_film": h_shear, "area_fraction": (surfaces, h, area)},
        film_central=float(lubricant_film(np.interp(0.0, x, h), surfaces)),
        film_min=float(lubricant_film(h[i_min], surfaces)))
