"""Transient EHL line contact marched in time (:class:`TransientLineContact`; see :mod:`contact.ehl`)."""

from __future__ import annotations

import copy
from dataclasses import dataclass, fields, replace

import numpy as np

from . import validation as check
from .ehl_grid import (
    TRANSIENT_MAX_NODES,
    accurate_nodes,
    check_resolution,
    flooded_lengths,
    grid_error_estimate,
    moes_l,
)
from .ehl_setup import (
    ELASTIC_MIN_INLET,
    RIGID_INLET,
    TRANSIENT_HALF_LENGTH,
    check_domain,
    check_lubricant,
    check_nodes,
    check_surfaces,
    dry_nodes,
    ensure_finite,
    film_estimate,
    node_grid,
    steady_discrete,
)
from .ehl_solution import LineContactSolution, build_solution
from .elasticity import check_coating, hertz_half_width, sizing_modulus
from .errors import ContactSolverError, ParameterError
from .newton import NewtonResult, solve
from .reynolds import NewtonFailure, Operating, ReynoldsSystem, Scales, Workspace
from .threads import limits_blas_threads

__all__ = ["TransientHistory", "TransientLineContact"]

_SCHEMES = ("bdf2", "euler")
#: A step whose peak film pressure exceeds this multiple of the Hertz pressure of its load is rejected
#: (elastic contacts; EHL pressure spikes and squeeze peaks stay below about 2 p_H).
PRESSURE_BOUND = 5.0
#: Relative load-balance error above which a load-driven step is rejected.
LOAD_BALANCE_TOLERANCE = 1e-6


@dataclass(slots=True)
class TransientHistory:
    """The committed state of a :class:`TransientLineContact` and the older time levels its scheme needs.

    Dimensionless quantities use the contact's :class:`contact.reynolds.Scales` (pressure over the Hertz-type
    pressure scale, film over the film scale); the older levels are None until enough steps are taken.

    Attributes
    ----------
    time : float
        Time of the committed state [s] (0 at ``initialise``).
    q : ndarray
        Nodal mass film rho_bar H of the committed state [-] (the history term of the time derivative).
    P : ndarray
        Film pressure P = p / p_scale at the nodes [-].
    H0 : float
        Rigid separation H0 = h0 / h_scale [-].
    H : ndarray
        Film H = h / h_scale at the nodes [-] (the film rate of the next step is taken against it).
    radius : float
        Radius of curvature R [m].
    speed : float
        Entrainment speed u [m/s].
    sliding : float
        Sliding speed u_s [m/s].
    load : float
        Load per unit length carried by film and asperities [N/m].
    h0 : float
        Rigid separation h0 [m].
    mode : tuple
        What drove the last step: ``("load", w [N/m])`` or ``("h0", h0 [m])``.
    solution : LineContactSolution
        The committed solution (what :attr:`TransientLineContact.solution` returns).
    steps : int
        Steps committed since ``initialise`` (substeps counted) [-].
    q_old, dt_old : ndarray or None, float or None
        Nodal mass film one level back [-] and the step [s] that led from it to ``q`` (BDF2).
    P_old, H0_old : ndarray or None, float or None
        Pressure [-] and rigid separation [-] one level back (linear extrapolation of the Newton guess).
    P_old2, H0_old2, dt_old2 : ndarray or None, float or None, float or None
        The same two levels back and the step [s] from there to the level one back (quadratic guess).
    """

    time: float
    q: np.ndarray
    P: np.ndarray
    H0: float
    H: np.ndarray
    radius: float
    speed: float
    sliding: float
    load: float
    h0: float
    mode: tuple
    solution: LineContactSolution
    steps: int = 0
    q_old: np.ndarray | None = None
    dt_old: float | None = None
    P_old: np.ndarray | None = None
    H0_old: float | None = None
    P_old2: np.ndarray | None = None
    H0_old2: float | None = None
    dt_old2: float | None = None

    def copy(self) -> TransientHistory:
        """A copy that no later step or regrid can alter: its arrays copied, its solution copied with its own
        ``extra`` dict (the solution's arrays are results, never written after they are built), the scalars
        and tuples shared.  About 30x cheaper than ``copy.deepcopy``."""
        out = copy.copy(self)
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray):
                setattr(out, f.name, value.copy())
        solution = copy.copy(self.solution)
        solution.extra = dict(solution.extra)
        out.solution = solution
        return out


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
    large deflections; accuracy model in :mod:`contact.ehl_grid`).  At a cam
    nose (R = 2 mm, w = 3e5 N/m, u = 3 m/s, M ~ 60) the film error is -50 % at
    15 nodes per Hertz semi-width, -13 % at 30, -5 % at 50 and -2 % at 80.
    :meth:`regrid` moves the state to another grid when the event requires it
    (the design choice is a grid fixed in metres, re-gridded on request).

    Accuracy by default: with ``nodes`` and ``domain`` left to their defaults,
    :meth:`initialise` from a load chooses a symmetric flooded domain and the
    node count for a modelled film error of 1 % at that operating point
    (at most 2049 nodes), so the films of the initial state and of steps near
    it are within 1.5 % of the grid-converged solution over 0.5 <= M <= 1000,
    0 <= L <= 25 (Moes' parameters; measured worst -1.4 % in h_min, Roelands oil
    at p_H = 3 GPa).  A grid that cannot resolve a state (fewer
    than 3 nodes per max(b, sqrt(2 R h))) is refused with ParameterError
    naming the minimum, at :meth:`initialise` and at every step.

    Checks of every step: the load balance (load mode, 1e-6 relative), a
    positive film (smooth surfaces; rough: above -4 sigma), a pressure
    bound (``PRESSURE_BOUND`` times the Hertz pressure of the step's load,
    elastic contacts) and a Hertz semi-width inside the domain; a failed check is retried with 2, 4, ...
    2^max_substep_levels substeps and then raises ContactSolverError.

    Parameters
    ----------
    reduced_modulus : float
        E' [Pa].
    lubricant : Lubricant
        Rheology.
    rigid : bool
        Omit the elastic deflection.
    nodes : int, optional
        Number of uniform nodes; default chosen by :meth:`initialise` from the
        operating point (accuracy note above; 256 when initialised from h0 or
        rigid).  An explicit count is honoured unless it is below the
        resolution floor (ParameterError naming the minimum).
    domain : (float, float), optional
        (x_start, x_end) [m]; default symmetric +-inlet of the flooded domain of
        :func:`contact.ehl_grid.flooded_lengths` for the state given to
        :meth:`initialise` with the default ``nodes``, +-max(4.5 b, 12 a) with an
        explicit ``nodes`` (a = sqrt(2 R h_est)); rigid: +-30 a; from h0:
        +-30 sqrt(2 R h0).
    surfaces : Surfaces, optional
        Greenwood-Tripp roughness (None = smooth surfaces); ``flow_factors="patir-cheng"``: the average Reynolds
        equation (:class:`contact.asperity.Surfaces`).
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
    inlet_meniscus : float, optional
        Starved inlet: distance [m] upstream of the contact centre at which the
        inlet meniscus sits (on the side the entrainment speed comes from at
        each step; p = 0 beyond it; :mod:`contact.ehl_starvation`).  None
        (default): fully flooded.  The attribute of the same name may be
        changed between steps.
    coating : Coating, optional
        A coated tappet (:class:`contact.elasticity.Coating`); ``reduced_modulus`` is then the
        uncoated pair's E'.  None: homogeneous bodies.
    """

    def __init__(self, reduced_modulus, lubricant, *, rigid=False, nodes=None, domain=None, surfaces=None,
                 scheme="bdf2", tolerance=1e-6, max_iterations=40, max_substep_levels=4, load_stiffness=True,
                 inlet_meniscus=None, coating=None):
        self.load_stiffness = check.boolean("load_stiffness", load_stiffness)
        self.inlet_meniscus = inlet_meniscus
        self.reduced_modulus = check.positive("reduced_modulus", reduced_modulus, "Pa")
        self.coating = check_coating(coating, self.reduced_modulus)
        self._sizing_modulus = sizing_modulus(self.reduced_modulus, self.coating)  # [Pa] of the Hertz widths
        self.lubricant = check_lubricant(lubricant)
        self.rigid = check.boolean("rigid", rigid)
        self._explicit_nodes = nodes is not None
        self.nodes = check_nodes(nodes, 256)
        self._domain_override = check_domain(domain)
        self.surfaces = check_surfaces(surfaces)
        self.scheme = check.choice("scheme", scheme, _SCHEMES)
        self.tolerance = check.in_range("tolerance", tolerance, "-", 1e-14, 1e-2)
        self.max_iterations = check.integer("max_iterations", max_iterations, "-", 1, 10**5)
        self.max_substep_levels = check.integer("max_substep_levels", max_substep_levels, "-", 0, 12)
        self.system: ReynoldsSystem | None = None
        self._history: TransientHistory | None = None
        # Cache of LU factors used as the preconditioner (not part of the history).
        self.workspace = Workspace()

    # ------------------------------------------------------------ properties
    @property
    def inlet_meniscus(self) -> float | None:
        """Distance of the inlet meniscus upstream of the centre [m] (None: fully flooded)."""
        return self._inlet_meniscus

    @inlet_meniscus.setter
    def inlet_meniscus(self, value) -> None:
        self._inlet_meniscus = None if value is None else check.positive("inlet_meniscus", value, "m")

    @property
    def x(self) -> np.ndarray:
        """Node positions [m]."""
        self._require_initialised()
        return self.system.x

    @property
    def time(self) -> float:
        """Time of the committed state [s] (0 at :meth:`initialise`)."""
        self._require_initialised()
        return self._history.time

    @property
    def solution(self) -> LineContactSolution:
        """The committed solution."""
        self._require_initialised()
        return self._history.solution

    @property
    def history(self) -> TransientHistory:
        """The committed history (read it, do not modify it; :meth:`snapshot` gives a copy to keep)."""
        self._require_initialised()
        return self._history

    def _require_initialised(self):
        if self._history is None:
            raise ContactSolverError("TransientLineContact used before initialise()")

    # ------------------------------------------------------------ set-up
    @limits_blas_threads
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
            h_est = film_estimate(load, radius, e_red, speed, lub, self.rigid)
            a = np.sqrt(2.0 * radius * h_est)
            length = a if self.rigid else b
            if self.rigid:
                half = RIGID_INLET * a
            elif self._explicit_nodes:  # the compact domain the explicit node counts were chosen for
                half = max(TRANSIENT_HALF_LENGTH * b, ELASTIC_MIN_INLET * a)
            else:
                half = flooded_lengths(b, h_est, radius)[0]
            extent = self._domain_override or (-half, half)
            if self._explicit_nodes:
                check_resolution(self.nodes, extent[1] - extent[0], b, h_est, radius, self.rigid, "initialise")
            elif not self.rigid:
                self.nodes = accurate_nodes(extent[1] - extent[0], b, h_est, radius,
                                            moes_l(radius, e_red, speed, lub), TRANSIENT_MAX_NODES)
        else:
            gap = check.positive("h0", h0, "m")
            a = np.sqrt(2.0 * radius * gap)
            length = a
            half = RIGID_INLET * a
        domain = self._domain_override or (-half, half)
        scales = Scales(length=length, radius=radius, reduced_modulus=e_red, coating=self.coating)
        self.workspace = Workspace()
        self.system = ReynoldsSystem(node_grid(domain, self.nodes), scales, lub, rigid=self.rigid,
                                     surfaces=self.surfaces)
        curvature = scales.radius / (2.0 * radius)
        if load_per_length is not None:
            h_est = film_estimate(load, radius, e_red, speed, lub, self.rigid)
            try:
                result, _ = steady_discrete(self.system, load, h_est, b, curvature,
                                             scales.kappa_u(lub.eta0, speed), self.tolerance, 80,
                                             workspace=self.workspace, inlet_meniscus=self.inlet_meniscus,
                                             sliding_speed=sliding)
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
        self._history = TransientHistory(time=0.0, q=q, P=result.P.copy(), H0=float(result.H0),
                                         H=result.evaluation.film.copy(), radius=radius, speed=speed,
                                         sliding=sliding, load=solution.load_per_length, h0=solution.h0,
                                         mode=mode_value, solution=solution, steps=0)
        return solution

    def _mass(self, result: NewtonResult) -> np.ndarray:
        parts = result.evaluation.parts
        if parts is not None:  # rho_bar times the mass film of this very state, as system.mass would compute it
            return parts["q"]
        return self.system.mass(result.P, result.evaluation.film)

    # ------------------------------------------------------------ re-gridding
    @limits_blas_threads
    def regrid(self, *, domain=None, nodes=None) -> LineContactSolution:
        """Move the committed state to a new uniform grid (other extent and/or node count).

        The pressure is interpolated linearly (zero outside the old domain); the
        film and the nodal mass are rebuilt on the new grid from that pressure,
        the rigid separation h0 and the current radius, so the new history is
        consistent with the new discretisation.  The scales and the deflection
        datum are kept, so h0 keeps its meaning.  The older BDF2 level is carried
        over as its difference from the current nodal mass (interpolated, held
        constant beyond the old ends), so the next step stays second order.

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
        domain = check_domain(domain) or (float(old.x[0]), float(old.x[-1]))
        nodes = check_nodes(nodes, old.nodes)
        state = self._history
        system = ReynoldsSystem(node_grid(domain, nodes), old.scales, old.lubricant, rigid=old.rigid,
                                surfaces=old.surfaces)
        P = np.interp(system.x, old.x, state.P, left=0.0, right=0.0)
        P[0] = P[-1] = 0.0
        curvature = old.scales.radius / (2.0 * state.radius)
        ev = system.evaluate(P, state.H0, Operating(curvature, 0.0), jacobian=False)
        result = NewtonResult(P, state.H0, ev, 0, state.solution.residual,
                              active=np.zeros(nodes, bool), stiffness=0.0)
        self.system = system
        self.workspace = Workspace()
        solution = build_solution(system, result, radius=state.radius, speed=state.speed,
                                   sliding=state.solution.sliding_speed, time=state.time)
        solution.load_stiffness = state.solution.load_stiffness
        w_film, w_asp = system.load(P, ev.asperity)
        q = self._mass(result)
        q_old = P_old = None
        if state.q_old is not None:
            # the older BDF2 level as its difference from the current one (a rate times dt), interpolated, held
            # constant beyond the old ends: the first step on the new grid keeps the second-order scheme
            q_old = q + np.interp(system.x, old.x, state.q_old - state.q)
        if state.P_old is not None:
            P_old = np.interp(system.x, old.x, state.P_old, left=0.0, right=0.0)
            P_old[0] = P_old[-1] = 0.0
        state.q, state.q_old, state.P, state.P_old = q, q_old, P, P_old
        state.H0_old = state.H0_old if P_old is not None else None
        state.P_old2, state.H = None, ev.film.copy()
        state.load, state.solution = (w_film + w_asp) * old.scales.load, solution
        if q_old is None:
            state.dt_old = None
        self._domain_override = domain
        self.nodes = nodes
        return solution

    # ------------------------------------------------------------ history
    def snapshot(self, *, shared: bool = False) -> dict:
        """A copy of the full history state (restore with :meth:`restore`; later steps leave it unchanged).

        ``shared=True`` keeps the committed state by reference instead of copying it (free): a step never
        writes into the committed state (it builds a new one), so such a snapshot stays valid for
        :meth:`restore` until the next :meth:`regrid`, which rewrites the committed state in place.
        """
        self._require_initialised()
        # The discrete system is immutable after initialise() (only scratch buffers), so it is
        # shared, not copied; the history is copied (:meth:`TransientHistory.copy`) unless shared=True.
        return {"state": self._history if shared else self._history.copy(), "system": self.system}

    def restore(self, snapshot: dict) -> None:
        """Return to a state saved by :meth:`snapshot` (the snapshot stays reusable)."""
        if not isinstance(snapshot, dict) or "state" not in snapshot:
            raise ParameterError("snapshot", type(snapshot).__name__, "", "a dict from snapshot()")
        self._history = snapshot["state"].copy()
        if self.system is not snapshot["system"]:
            self.system = snapshot["system"]
            self.nodes = self.system.nodes
            self.workspace = Workspace()

    # ------------------------------------------------------------ stepping
    @limits_blas_threads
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
            u_s at the new time [m/s] (friction, and the shear flow of the average flow model).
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
        state = self._history
        if mode[0] == "load":  # refuse up front a grid that cannot resolve the contact at the new load and radius
            x = self.system.x
            check_resolution(self.nodes, float(x[-1] - x[0]), hertz_half_width(mode[1], radius, self._sizing_modulus),
                             state.solution.h_central * min(1.0, radius / state.radius), radius, self.rigid,
                             f"step at t = {state.time + dt:.6g} s")
        last_error = None
        total_iterations = 0
        for level in range(self.max_substep_levels + 1):
            count = 2**level
            trial = state
            try:
                for k in range(1, count + 1):
                    fraction = k / count
                    sub_radius = state.radius + fraction * (radius - state.radius)
                    sub_speed = state.speed + fraction * (speed - state.speed)
                    sub_sliding = state.sliding + fraction * (sliding - state.sliding)
                    start = state.load if mode[0] == "load" else state.h0
                    sub_value = start + fraction * (mode[1] - start)
                    trial, result = self._advance(trial, dt / count, sub_radius, sub_speed, (mode[0], sub_value),
                                                  allow_bdf2=(count == 1), sliding=sub_sliding)
                    total_iterations += result.iterations
                    self._check_step(trial, result, (mode[0], sub_value))
                break
            except NewtonFailure as err:
                last_error = err
                total_iterations += err.state.get("iteration", 0)
        else:
            raise ContactSolverError(
                f"transient step failed with up to {2 ** self.max_substep_levels} substeps: {last_error}",
                inputs=dict(dt=dt, radius=radius, entrainment_speed=speed, sliding_speed=sliding,
                            load_per_length=load_per_length, h0=h0, time=state.time),
                state=last_error.state)
        H_old = state.H
        rate = (result.evaluation.film - H_old) * self.system.scales.film / dt
        solution = build_solution(self.system, result, radius=radius, speed=speed, sliding=sliding,
                                   time=state.time + dt, film_rate=rate, substeps=count,
                                   iterations=total_iterations)
        ensure_finite(solution, dict(dt=dt, radius=radius, entrainment_speed=speed, sliding_speed=sliding,
                                      load_per_length=load_per_length, h0=h0, time=state.time))
        x = self.system.x
        b_now = hertz_half_width(max(solution.load_per_length, 0.0), radius, self._sizing_modulus)
        if mode[0] == "load":  # a load-driven contact must resolve its film (h0-driven: the load is an output)
            check_resolution(self.nodes, float(x[-1] - x[0]), b_now, solution.h_central, radius, self.rigid,
                             f"step at t = {state.time + dt:.6g} s")
        solution.extra["grid_error_estimate"] = grid_error_estimate(
            float(x[1] - x[0]), b_now, solution.h_central, radius, moes_l(radius, self.reduced_modulus, speed,
                                                                          self.lubricant))
        if commit:
            trial.solution = solution
            trial.mode = mode
            self._history = trial
        return solution

    def _check_step(self, state, result, mode):
        """Reject (NewtonFailure) a (sub)step with a load imbalance, a non-positive film or a pressure beyond bound."""
        sc = self.system.scales
        load = state.load
        problems = []
        balance = max(LOAD_BALANCE_TOLERANCE, 2.0 * self.tolerance)
        if mode[0] == "load" and abs(load - mode[1]) > balance * mode[1]:
            problems.append(f"load {load:.6g} N/m against {mode[1]:.6g} N/m")
        film_min = float(result.evaluation.film.min())
        if not film_min > self.system.film_limit:
            problems.append(f"film {film_min * sc.film:.3e} m at or below its limit")
        x = self.system.x
        reach = min(-float(x[0]), float(x[-1]))
        if not self.rigid and hertz_half_width(max(load, 0.0), state.radius, self._sizing_modulus) > reach:
            problems.append(f"the Hertz semi-width of the load outgrows the domain (+-{reach:.3e} m)")
        if not self.rigid and load > 0.0:
            p_max = float(result.P.max()) * sc.pressure
            p_hertz = float(np.sqrt(load * self.reduced_modulus / (2.0 * np.pi * state.radius)))
            if p_max > PRESSURE_BOUND * p_hertz:
                problems.append(f"p_max {p_max:.3e} Pa above {PRESSURE_BOUND:g} x the Hertz pressure {p_hertz:.3e} Pa")
        if problems:
            raise NewtonFailure("step rejected: " + "; ".join(problems),
                                {"P": result.P.copy(), "H0": float(result.H0), "iteration": 0})

    def _advance(self, state, dt, radius, speed, mode, *, allow_bdf2, sliding=0.0):
        """One implicit (sub)step from ``state``; returns the new history and the Newton result."""
        sc = self.system.scales
        lub = self.lubricant
        kappa_t = sc.kappa_t(lub.eta0)
        use_bdf2 = (self.scheme == "bdf2" and allow_bdf2 and state.q_old is not None
                    and dt / state.dt_old <= 2.0)
        if use_bdf2:
            omega = dt / state.dt_old
            a0 = (1.0 + 2.0 * omega) / (1.0 + omega)
            a1 = -(1.0 + omega)
            a2 = omega**2 / (1.0 + omega)
            history = kappa_t * (a1 * state.q + a2 * state.q_old) / dt
        else:
            a0 = 1.0
            history = -kappa_t * state.q / dt
        op = Operating(curvature=sc.radius / (2.0 * radius), kappa_u=sc.kappa_u(lub.eta0, speed),
                       time_coefficient=kappa_t * a0 / dt, history=history,
                       dry=dry_nodes(self.system.x, self.inlet_meniscus, speed),
                       kappa_s=self.system.shear_flow_coefficient(sliding))
        if mode[0] == "load":
            op.load = mode[1] / sc.load
            H0 = state.H0
        else:
            H0 = mode[1] / sc.film
        guesses = [(state.P, H0)]
        if state.P_old is not None and state.dt_old:
            # First try a linear extrapolation of the history (projected on P >= 0).
            ratio = dt / state.dt_old
            P_guess = np.maximum(state.P + ratio * (state.P - state.P_old), 0.0)
            H0_guess = state.H0 + ratio * (state.H0 - state.H0_old) if mode[0] == "load" else H0
            guesses.insert(0, (P_guess, H0_guess))
            if state.P_old2 is not None and state.dt_old2:
                # then a quadratic one through the last three levels (fewer Newton passes on smooth histories)
                h, h2, h1 = dt, state.dt_old, state.dt_old2
                w0 = h * (h + h2) / (h1 * (h1 + h2))
                w1 = -h * (h + h1 + h2) / (h1 * h2)
                w2 = (h + h1 + h2) * (h + h2) / ((h1 + h2) * h2)
                P_guess = np.maximum(w0 * state.P_old2 + w1 * state.P_old + w2 * state.P, 0.0)
                H0_guess = (w0 * state.H0_old2 + w1 * state.H0_old + w2 * state.H0 if mode[0] == "load"
                            else H0)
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
        w_film, w_asp = self.system.load(result.P, result.evaluation.asperity)
        new = replace(state, time=state.time + dt, q_old=state.q, dt_old=dt, q=self._mass(result),
                      P_old=state.P, H0_old=state.H0, P_old2=state.P_old, H0_old2=state.H0_old,
                      dt_old2=state.dt_old, P=result.P.copy(), H0=float(result.H0),
                      H=result.evaluation.film.copy(), radius=radius, speed=speed, sliding=sliding,
                      steps=state.steps + 1, load=(w_film + w_asp) * sc.load, h0=float(result.H0) * sc.film)
        return new, result

