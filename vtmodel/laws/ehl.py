"""Coupled tribo-dynamics: the transient mixed-EHL cam-tappet contact as a chain contact law.

``simulate(params, engine_speed_rpm=..., contact="ehl")`` uses :class:`EhlContact` (registered as "ehl" in
:mod:`vtmodel.laws`; the class is the factory, its signature names the options).  The chain's cam-tappet user
function calls :meth:`EhlContact.evaluate` at every integrator stage and :meth:`EhlContact.accept_step` once per
accepted step (see :mod:`vtmodel.laws.base`).

Scheme: load-driven transient EHL, one solve per EHL step, committed on accepted steps.
The chain resolves its stiffest mode with steps of about 1e-5 s; the film
varies on the scale of the contact transit and of the cam kinematics, 10-100x
slower.  So the transient EHL (:class:`contact.ehl.TransientLineContact`) is
advanced with its own step: ``ehl_step_angle`` of cam angle (default 0.2 deg) within ``reversal_step_window``
(6 deg) of the entrainment reversals, where the squeeze film changes fastest and the minimum films occur, and
``step_growth`` (2.5) times that elsewhere (3000 rpm: minimum, nose and wind-up films within 0.2 % of the uniform
0.2 deg step at 55 % of the solves), and earlier whenever the contact force has changed by more than
``max_force_change`` since the last solve (lash take-up, impacts).  It is called only from ``accept_step``:
trial evaluations at integrator stages never touch the film history.

The EHL is driven by the load: at each EHL step it receives the contact force
of the accepted chain state, F = B (W_film + W_asperity), and returns h0, the
film, the pressure and the friction, with the full film history (squeeze film
through the reversals, the migrating spike and the cave).  The chain's normal
force comes from the approach of cam and tappet through the dry line-contact
law (:class:`~vtmodel.laws.hertz.HertzContact`: Palmgren compliance in series
with the local body stiffness, with damping), so at every EHL solve the film
carries exactly the force the tappet feels.  The friction force fed back to
the chain (tappet bore, camshaft torque) is the EHL's coefficient of friction
at its last solve times the current normal force.

The load-driven scheme leaves out the film's own compliance and squeeze damping in the chain (the film
changes the approach by well under 1 um against tappet deflections of tens of um); the dry law's damping stands
in for them.  Why not a gap-driven scheme: docs/decisions.md.

EHL window.  On the base circle the cam-tappet load is a fraction of a newton and the film tens of
micrometres thick (the open gap's oil: :mod:`vtmodel.laws.base`), so the EHL runs over the loaded part of the
cam event, where a quasi-static estimate of the load (spring and inertia forces along the chain) exceeds
``window_load_fraction`` of its maximum.  Outside the window the film channels
report Moes' central film for the current load and kinematics (``ehl_active``
= 0 flags those samples) and no friction.  If the chain separates cam and
tappet inside the window (load below ``separation_load_fraction``, 1 %, of the estimated peak), the film is
dropped and started again from the steady film when they touch
(``ehl_active`` = 1, film channels then hold ``separation_gap``).

Film and separation.  ``separation_min`` and ``separation_central`` hold the mean-plane separation h of the
rough surfaces, negative where they interpenetrate; ``lambda_min`` = separation_min / sigma.  The film channels
``film_thickness_min`` and ``film_thickness_central`` hold the lubricant film
(:func:`contact.flow_factors.lubricant_film`): the mean gap with the average flow model's contact factor, the
separation itself for the smooth-surface equation; a film that is not positive raises ContactSolverError
(physics.md section 9, "Separation and film").  With the average flow model ``flow_factor_extrapolated`` is 1
where lambda_min lay below the flow factors' fit range (their extension decided the film there).

Grids: flooded through the whole event.  The inlet of a line contact needs about 10 sqrt(2 R h_c) where the
film is thick and 4.5 b at heavy load (physics.md section 9); on the flanks of the default engine that is 1-4 mm
(films of about a micrometre on radii of 20-43 mm), at the nose 0.26 mm.  The transient EHL therefore moves its
state to a new grid of ``nodes`` uniform nodes whenever the flooded inlet or outlet length of the current
conjunction exceeds the grid, or either side of the grid exceeds ``grid_slack`` (1.6) times it; a new grid spans
``grid_margin`` (1.2) times the flooded lengths (:mod:`vtmodel.laws.ehl_grid`;
:meth:`contact.ehl.TransientLineContact.regrid` carries pressure, rigid separation, film and the older BDF2
level over and conserves the film volume to 1e-4).  Within ``reversal_step_window`` of an entrainment reversal
both sides get the inlet length, so the grid does not change when the inlet swaps ends.  After every step the
criterion is checked with the solved film; a step that violated it is solved again, from the same history, on a
longer grid.
On the flanks the coupled central film follows a transient solve on a long fine grid to 3 % and the steady
flooded film to 0.94-1.01 on the closing flank (the opening flank: docs/decisions.md, tests of
tests/integration/test_coupled_ehl.py).  Stored fields are interpolated onto one storage grid, +-``domain_factor``
Hertz semi-widths of the largest estimated load, ``FIELD_NODES`` points (outside the solved grid: the rigid
gap, no pressure).

Subsurface stress of the stored steps.  The law only stores: :meth:`EhlContact.stress_source` offers the stored
steps (their surface tractions, the exits from the EHL window, the planned map :meth:`EhlContact.stress_map_grid`)
to the run's observer, :class:`vtmodel.laws.stress_stream.StressObserver`, which the run makes, feeds after every
accepted step, finishes and aborts; :meth:`EhlContact.stored_fields` returns its summary.
"""

from __future__ import annotations

import math

import numpy as np

from contact.ehl import moes_central_film
from contact.errors import ContactSolverError, ParameterError
from contact.film_diagnostics import squeeze_cave
from contact.flow_factors import lubricant_film, minimum_film_ratio

from ..cam import reversal_angles, wrap_angle
from ..regimes import regime_code
from ..separations import kinematic_valve_lift
from ..thermal_channels import ThermalChannels
from .base import CamContactLaw
from .ehl_grid import FloodedTransient, onto_storage_grid
from .ehl_options import DEFAULT_NODES, EhlOptions
from .hertz import HertzContact
from .stress_stream import STRESS_BLOCK, StoredSteps, StressObserver, planned_map

__all__ = ["CHANNELS", "DEFAULT_NODES", "FLOW_FACTOR_CHANNELS", "STRESS_BLOCK", "EhlContact", "EhlOptions"]

#: points of the storage grid of the stored fields (2.1 um apart over +-3 b_max for the default engine)
FIELD_NODES = 256
#: subsurface stress map of the stored steps: points along x and in depth
STRESS_MAP_SIZE = (120, 60)

CHANNELS = {
    "ehl_active": "1",
    "film_thickness_min": "m",
    "film_thickness_central": "m",
    "separation_min": "m",
    "separation_central": "m",
    "film_min_position": "m",
    "pressure_max": "Pa",
    "lambda_min": "1",
    "lubrication_regime": "1",
    "asperity_load_share": "1",
    "friction_force": "N",
    "viscous_friction": "N",
    "boundary_friction": "N",
    "friction_coefficient": "1",
    "friction_power": "W",
    "squeeze_velocity_central": "m/s",
    "cave_depth": "m",
    "cave_position": "m",
    "entrainment_speed": "m/s",
    "sliding_speed": "m/s",
    "radius_of_curvature": "m",
    "ehl_load": "N",
    "rigid_separation": "m",
}

#: Added with the average flow model: 1 where the minimum separation lay below the flow factors' fit range
#: (contact.flow_factors.minimum_film_ratio), so the factors there are their extension (physics.md section 9).
FLOW_FACTOR_CHANNELS = {"flow_factor_extrapolated": "1"}


class EhlContact(CamContactLaw):
    """Transient mixed-EHL cam-tappet contact with Greenwood-Tripp asperities and friction.

    Parameters
    ----------
    params : EngineParameters
        Lubricant, surfaces, materials, tappet coating, cam width and the dry contact data.
    options : EhlOptions, optional
        The law's options (:class:`vtmodel.laws.ehl_options.EhlOptions`: each with its unit, default, range and
        what the default was measured against), or the same as keywords (``contact_options`` of ``simulate``).
        They are also attributes of the law under their own names (``law.nodes``, ``law.ehl_step_angle``, ...).
    on_solve : callable, optional
        Observer of every committed EHL solve, called as ``on_solve(time, cam_angle, force, solution)``: chain
        time [s], cam angle [rad, unwrapped], the chain's cam-tappet normal force the solve balanced [N] and the
        :class:`contact.ehl.LineContactSolution`.  Also settable as the attribute ``law.on_solve``.  It must not
        change the solution; it is not pickled with the law (it belongs to the process that set it).

    Seams for inspection and tests: :attr:`on_solve`, :meth:`stress_map_grid` (the planned stress map, which a
    subclass may replace), :attr:`storage_domain`, :attr:`window_exits`, :meth:`stored_tractions`,
    :meth:`stress_source` (what the run's stress observer reads), :attr:`stress_observer` and
    :attr:`stress_stream` (the run's, read-only).
    """

    name = "ehl"
    option_names = EhlOptions.names
    needs_step_hook = True
    default_step_angle = math.radians(0.1)
    """Chain step bound for this law [rad]: half the EHL step, so EHL solves fall every second chain step
    (against a 0.02 deg bound at 3000 rpm: h_min +0.2 %, nose film 0.0 %, maximum coefficient of friction -2.4 %)."""

    def __init__(self, params, options: EhlOptions | None = None, *, on_solve=None, **keywords):
        if on_solve is not None and not callable(on_solve):
            raise ParameterError("on_solve", on_solve, "", "a callable (time, cam_angle, force, solution) or None")
        self.on_solve = on_solve
        if options is not None and keywords:
            raise ParameterError("EHL law options", sorted(keywords), "", "none beside an EhlOptions object")
        if options is not None and not isinstance(options, EhlOptions):
            raise ParameterError("options", options, "", "an EhlOptions (or the options as keywords)")
        self.options = EhlOptions.from_keywords(**keywords) if options is None else options
        for name in EhlOptions.names():  # the validated options, also as attributes of the same names
            setattr(self, name, getattr(self.options, name))
        self.params = params
        self.thermal = ThermalChannels.for_contact(params, self.options.thermal, self.options.thermal_film_correction)
        self._reversals = ()
        self._force_floor = 1.0
        self.dry = HertzContact.from_parameters(params, separated_film=self.options.separated_film)
        self.reduced_modulus = params.reduced_modulus  # of the uncoated pair, also with a coated tappet
        self.coating = params.tappet.coating
        self.width = params.cam.width
        self.local_stiffness = params.cam_contact.local_stiffness
        self.damping = params.cam_contact.damping
        self.lubricant = params.lubricant
        self.surfaces = params.surfaces
        self._flow_range = (minimum_film_ratio(self.surfaces.surface_pattern)
                            if self.surfaces.flow_factors == "patir-cheng" else None)
        self._flooded = None
        self._reset_run_state()

    # ---------------------------------------------------------------- life cycle
    def _reset_run_state(self):
        self.error = None
        self.solves = 0
        self.accepted_steps = 0
        self.fields = {"time": [], "cam_angle": [], "pressure": [], "film": [], "p_asperity": [],
                       "tau_viscous": [], "tau_boundary": []}
        self.field_x = None
        self._film = None  # "film" | "separated" | None (outside the window)
        self.friction_coefficient = 0.0
        self._last_solve = 0.0
        self._last_force = 0.0
        if self.thermal is not None:
            self.thermal.reset()
        # before the first accepted step (the first output sample) nothing is known of the load: the film
        # channels hold separation_gap, as for cam and tappet apart (never 0)
        gap = self.separation_gap
        self._last_sample = self._quiet_sample(gap, gap, self.params.cam.base_radius, 0.0, 0.0, 0.0)
        self._sampled = (None, ())
        self.stress_observer = None  # the run's StressObserver of the stored fields (set by the run after setup)
        self._window_exits = []      # stored fields at each exit from the EHL window (a stress block ends there)
        self._stress_result = None   # the CycleStress of the stored fields, once made (kept when pickled)
        self._ehl_steps = 0

    def setup(self, context):
        self._reset_run_state()
        self.cam_speed = context.cam_speed
        self._reversals = tuple(reversal_angles(context.params.cam.law, context.params.cam.base_radius))
        self._window, self._domain = self._plan_window(context.params, context.cam_speed)
        self.field_x = np.linspace(self._domain[0], self._domain[1], FIELD_NODES)
        self._flooded = FloodedTransient(
            self.reduced_modulus, self.lubricant, nodes=self.nodes, surfaces=self.surfaces, scheme=self.scheme,
            tolerance=self.newton_tolerance, length_factor=self.length_factor, margin=self.grid_margin,
            slack=self.grid_slack, coating=self.coating)

    def finish(self):
        """Raise the contact solver's error of a run that failed in :meth:`accept_step` (the run then aborts)."""
        if self.error is not None:
            raise self.error

    # ---------------------------------------------------------------- what the run's stress observer reads
    def stress_map_grid(self) -> tuple:
        """The stress map of the stored steps, fixed before the run: ``(x_map, depths)`` [m, m].

        Default :func:`vtmodel.laws.stress_stream.planned_map`: the storage domain widened by the largest estimated
        Hertz semi-width b, depths to 3 b, ``STRESS_MAP_SIZE`` points.  Called once per run, with the first stored
        field (after ``setup``: :attr:`storage_domain` is known); a subclass may return another map.  If a stored
        step's stress maximum falls on the map's sides or bottom, or the maps fail, :meth:`stored_fields` maps all
        steps again on a map fitted to the stored fields.
        """
        return planned_map(self._domain[1], self.domain_factor, STRESS_MAP_SIZE, self.coating)

    @property
    def storage_domain(self) -> tuple:
        """``(x_start, x_end)`` [m] of the storage grid of the stored fields (known after ``setup``)."""
        return tuple(getattr(self, "_domain", (None, None)))

    @property
    def stress_stream(self):
        """The :class:`vtmodel.laws.stress_stream.StressStream` of the run's stress observer, read-only (None
        before the first stored field or without an observer)."""
        return None if self.stress_observer is None else self.stress_observer.stream

    @property
    def window_exits(self) -> tuple:
        """The number of stored fields at each exit from the EHL window so far (ascending; the stored steps of one
        lift event end there)."""
        return tuple(self._window_exits)

    def stored_tractions(self, start: int = 0, stop: int | None = None) -> tuple:
        """Surface tractions of the stored fields ``start`` to ``stop - 1`` (default: all) on the storage grid:
        ``(p, tau, cam_angles)``, film + asperity pressure and viscous + boundary shear, (steps, nodes) [Pa],
        and the cam angles [rad] (what the subsurface stress maps take)."""
        fields = self.fields
        part = slice(start, len(fields["pressure"]) if stop is None else stop)
        return (np.array(fields["pressure"][part]) + np.array(fields["p_asperity"][part]),
                np.array(fields["tau_viscous"][part]) + np.array(fields["tau_boundary"][part]),
                np.array(fields["cam_angle"][part]))

    def stress_source(self):
        """The stored fields as the run's stress observer reads them (:class:`~vtmodel.laws.stress_stream.StoredSteps`:
        the storage grid, :meth:`stored_tractions`, :attr:`window_exits`, :meth:`stress_map_grid`, the tappet's
        Poisson ratio and coating, ``stress_workers``), or None before ``setup``."""
        if self.field_x is None:
            return None
        return StoredSteps(x=self.field_x, poisson_ratio=self.params.tappet.material.poisson_ratio,
                           coating=self.coating, workers=self.stress_workers, map_size=STRESS_MAP_SIZE,
                           count=lambda: len(self.fields["pressure"]), window_exits=lambda: self._window_exits,
                           tractions=self.stored_tractions, map_grid=self.stress_map_grid)

    def describe(self) -> dict:
        return {"name": self.name, "type": type(self).__name__, "nodes": self.nodes,
                "ehl_step_angle": self.ehl_step_angle, "step_growth": self.step_growth,
                "reversal_step_window": self.reversal_step_window, "field_every": self.field_every,
                "window_load_fraction": self.window_load_fraction, "domain_factor": self.domain_factor,
                "separation_gap": self.separation_gap, "separation_load_fraction": self.separation_load_fraction,
                "newton_tolerance": self.newton_tolerance, "stress_workers": self.stress_workers,
                "thermal": self.thermal is not None,
                "thermal_film_correction": getattr(self.thermal, "film_correction", False),
                "coating": None if self.coating is None else repr(self.coating),
                "stress_maps": None if self.stress_observer is None else self.stress_observer.mode,
                "dry_law": self.dry.describe(),
                "window": list(getattr(self, "_window", (None, None))),
                "domain": list(getattr(self, "_domain", (None, None))),  # the storage grid of the stored fields
                "length_factor": self.length_factor, "grid_margin": self.grid_margin, "grid_slack": self.grid_slack,
                "grids": len(self.grid_changes),
                "grid_repeats": 0 if self._flooded is None else self._flooded.repeats,
                "grid_refinements": 0 if self._flooded is None else self._flooded.refinements,
                "ehl_solves": self.solves, "accepted_steps": self.accepted_steps,
                "scheme": f"load-driven transient EHL ({self.scheme}), one solve per EHL step on accepted states"}

    def stiffness_bound(self) -> float:
        # the film is in series with the local body stiffness, so the total never exceeds it
        return max(self.local_stiffness, self.dry.stiffness_bound())

    # ---------------------------------------------------------------- window and grid
    def _plan_window(self, params, omega):
        """Cam-angle window [rad, rad] of the EHL and the fixed grid domain [m, m]."""
        theta = np.linspace(params.cam.law.theta_open, params.cam.law.theta_close, 2001)
        s, _, d2s = params.cam.law.derivatives(theta)
        r = params.rocker_ratio
        valve_lift = np.maximum(kinematic_valve_lift(s, r, params.valve.lash, params.lash_location), 0.0)
        spring = np.where(valve_lift > 0.0, params.spring.preload + params.spring.stiffness * valve_lift, 0.0)
        moving = params.tappet.mass + (params.pushrod.mass if params.pushrod is not None else 0.0)
        if params.rocker is not None:
            moving += params.rocker.equivalent_mass_pushrod_side
        valve_side = params.valve.mass + params.spring.mass / 3.0
        inertia = (moving + np.where(valve_lift > 0.0, r * r * valve_side, 0.0)) * omega**2 * d2s
        load = np.maximum(r * spring + inertia, 0.0)
        peak = float(load.max())
        if peak <= 0.0:
            raise ParameterError("EHL window", peak, "N", "> 0 (no load estimate over the cam event)")
        inside = np.flatnonzero(load >= self.window_load_fraction * peak)
        window = (float(theta[inside[0]]), float(theta[inside[-1]]))
        radius = params.cam.base_radius + s + d2s
        b = np.sqrt(8.0 * np.maximum(load, 1e-9) / self.width * np.maximum(radius, 1e-6)
                    / (math.pi * self.reduced_modulus))
        half = self.domain_factor * float(b[inside].max())
        self._force_floor = 0.05 * peak
        self._load_floor = self.separation_load_fraction * peak / self.width
        return window, (-half, half)

    def step_angle_at(self, cam_angle) -> float:
        """EHL step [rad] at a cam angle: fine near the entrainment reversals, ``step_growth`` x coarser elsewhere."""
        return self.ehl_step_angle if self.near_reversal(cam_angle) else self.ehl_step_angle * self.step_growth

    def _in_window(self, cam_angle):
        return self._window[0] <= wrap_angle(float(cam_angle)) <= self._window[1]

    # ---------------------------------------------------------------- forces
    def _dry_force(self, approach, rate, radius=0.0, u=0.0):
        return self.dry.evaluate(0.0, 0.0, approach, rate, radius, u, 0.0, self.width)[0]

    @property
    def has_film(self) -> bool:
        """Whether the open gap keeps its oil (the normal-force law's film, :class:`HertzContact`)."""
        return self.dry.has_film

    @property
    def allows_tension(self) -> bool:
        return self.dry.allows_tension

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_mu_symbol"] = None  # an Exudyn symbolic variable does not pickle; it is made again on use
        state["stress_observer"] = None  # it belongs to the run (its worker does not pickle); the summary stays
        state["on_solve"] = None  # the observer belongs to the process that set it
        return state

    @property
    def friction_coefficient(self) -> float:
        """Coefficient of friction of the last committed EHL solve [-] (the chain's friction uses it)."""
        return self._mu

    @friction_coefficient.setter
    def friction_coefficient(self, value):
        self._mu = float(value)
        if getattr(self, "_mu_symbol", None) is not None:
            self._mu_symbol.SetValue(self._mu)

    def symbolic_forces(self, esym, approach, approach_rate, kinematics=None):
        # the dry law in C++; the committed coefficient of friction enters through a named variable
        # that accept_step updates (a fresh name per law object: runs stay independent)
        if getattr(self, "_mu_symbol", None) is None:
            self._mu_symbol = esym.Real(f"ehl_friction_coefficient_{id(self):x}", self._mu)
        return self.dry.symbolic_forces(esym, approach, approach_rate, kinematics)[0], self._mu_symbol

    def evaluate(self, time, cam_angle, approach, approach_rate, radius_of_curvature,
                 entrainment_speed, sliding_speed, width):
        force = self._dry_force(approach, approach_rate, radius_of_curvature, entrainment_speed)
        return force, self._mu * force

    # ---------------------------------------------------------------- accepted steps
    def accept_step(self, time, cam_angle, approach, approach_rate, radius_of_curvature,
                    entrainment_speed, sliding_speed, width):
        self.accepted_steps += 1
        if self.error is not None:
            return math.nan, math.nan
        force = self._dry_force(approach, approach_rate, radius_of_curvature, entrainment_speed)
        try:
            self._advance(time, cam_angle, force, radius_of_curvature, entrainment_speed, sliding_speed)
        except ParameterError as error:  # a grid the contact solver refuses (contact.ehl_grid)
            self.error = error
            return math.nan, math.nan
        except ContactSolverError as error:
            error.inputs.setdefault("cam_angle", cam_angle)
            error.inputs.setdefault("chain_time", time)
            error.inputs.setdefault("normal_force", force)
            self.error = error
            return math.nan, math.nan
        return force, self._mu * force

    def _advance(self, time, theta, force, radius, u, us):
        if not self._in_window(theta):
            self._film = None
            stored = len(self.fields["pressure"])
            if stored > (self._window_exits[-1] if self._window_exits else 0):
                self._window_exits.append(stored)   # the lift event's stored fields end here
            self._quiet_update(force, radius, u, us)
            return
        load = force / self.width
        if load < self._load_floor:
            # the bodies separate (or nearly): no film load to balance; the film restarts on contact
            self._film = "separated" if self._film is not None else None
            self._quiet_update(force, radius, u, us, active=1.0)
            return
        if self._film != "film":
            solution = self._flooded.initialise(load, radius, u, us, symmetric=self.near_reversal(theta), tag=theta)
            self._film = "film"
            self._commit(time, theta, solution, us)
            if self.on_solve is not None:
                self.on_solve(time, theta, force, solution)
            return
        elapsed = time - self._last_solve
        due = elapsed >= self.step_angle_at(theta) / self.cam_speed * (1.0 - 1e-9)
        strays = abs(force - self._last_force) > self.max_force_change * max(self._last_force, self._force_floor)
        if not (due or strays):
            return
        solution = self._flooded.step(elapsed, load, radius, u, us, symmetric=self.near_reversal(theta), tag=theta)
        self._commit(time, theta, solution, us)
        if self.on_solve is not None:
            self.on_solve(time, theta, force, solution)

    def near_reversal(self, cam_angle) -> bool:
        """True within ``reversal_step_window`` of an entrainment reversal (fine EHL step, symmetric grid)."""
        return any(abs(wrap_angle(float(cam_angle - r))) <= self.reversal_step_window for r in self._reversals)

    @property
    def grid_changes(self) -> list:
        """(cam angle [rad], x_start [m], x_end [m]) of every EHL grid of the run."""
        return [] if self._flooded is None else self._flooded.changes

    def _commit(self, time, theta, solution, us):
        # h is the separation of the mean planes: below zero the rough surfaces interpenetrate and the asperities
        # carry load (contact.ehl allows it down to -4 sigma); beyond -3 sigma the Gaussian asperity statistics
        # no longer describe real surfaces and the result is an artefact of an under-resolved run. The film
        # channels hold the lubricant film (contact.flow_factors.lubricant_film), which must be a film.
        grid = (f"the grid ({self.nodes} nodes over {(solution.x[-1] - solution.x[0]) * 1e3:.3f} mm, "
                f"{solution.nodes_per_half_width:.1f} nodes per Hertz semi-width) or the EHL step "
                f"({math.degrees(self.step_angle_at(theta)):.2f} deg here)")
        inputs = {"time": time, "cam_angle": theta, "nodes": self.nodes, "ehl_step_angle": self.step_angle_at(theta)}
        state = {"h_min": solution.h_min, "h_central": solution.h_central, "p_max": solution.p_max,
                 "film_min": solution.film_min}
        if not solution.h_min > -3.0 * self.surfaces.roughness:
            raise ContactSolverError(
                f"EHL film thickness fell below -3 sigma (h_min = {solution.h_min:.3e} m at cam angle "
                f"{math.degrees(theta):.2f} deg): {grid} is too coarse; refine nodes or ehl_step_angle",
                inputs=inputs, state=state)
        if not (solution.film_min > 0.0 and solution.film_central > 0.0):
            raise ContactSolverError(
                f"EHL film is not positive (minimum {solution.film_min:.3e} m, central {solution.film_central:.3e} m "
                f"at cam angle {math.degrees(theta):.2f} deg): the mean planes of the rough surfaces interpenetrate "
                f"(separation h_min = {solution.h_min:.3e} m); the film of this model is the separation (the "
                f"smooth-surface Reynolds equation, or the average flow model without its contact factor), which is "
                f"no film there: use Surfaces(flow_factors='patir-cheng', contact_factor=True) (the mean gap), or "
                f"check {grid}", inputs=inputs, state=state)
        self.solves += 1
        self._ehl_steps += 1
        self._last_solve = time
        self._last_force = solution.load_per_length * self.width
        self.friction_coefficient = solution.friction_coefficient
        depth, position = squeeze_cave(solution.x, solution.h, solution.p)
        friction = solution.friction_force * self.width
        self._last_sample = {
            "ehl_active": 1.0,
            "film_thickness_min": solution.film_min,
            "film_thickness_central": solution.film_central,
            "separation_min": solution.h_min,
            "separation_central": solution.h_central,
            "film_min_position": solution.h_min_position,
            "pressure_max": solution.p_max,
            "lambda_min": (lam := solution.h_min / self.surfaces.roughness), "lubrication_regime": regime_code(lam),
            "asperity_load_share": solution.asperity_load_fraction,
            "friction_force": friction,
            "viscous_friction": solution.viscous_friction * self.width,
            "boundary_friction": solution.boundary_friction * self.width,
            "friction_coefficient": solution.friction_coefficient,
            "friction_power": abs(friction * us),
            "squeeze_velocity_central": solution.squeeze_velocity_central,
            "cave_depth": depth,
            "cave_position": position,
            "entrainment_speed": solution.entrainment_speed,
            "sliding_speed": us,
            "radius_of_curvature": solution.radius,
            "ehl_load": self._last_force,
            "rigid_separation": solution.h0,
        }
        if self.thermal is not None:  # flash temperatures, and the friction at temperature fed back to the chain
            self._last_sample.update(self.thermal.update(solution, time, us))
            self.friction_coefficient = self._last_sample["friction_coefficient"]
            lam = self._last_sample["lambda_min"]  # thermally corrected when the inlet film correction is on
            self._last_sample["lubrication_regime"] = regime_code(lam)
        if self._flow_range is not None:
            self._last_sample["flow_factor_extrapolated"] = float(lam < self._flow_range)
        near_reversal = any(abs(wrap_angle(float(theta - r))) <= self.field_reversal_window for r in self._reversals)
        near_nose = abs(wrap_angle(float(theta))) <= self.step_angle_at(theta)  # a field within 1/2 step of it
        if self.field_every and ((self._ehl_steps - 1) % self.field_every == 0 or near_reversal or near_nose):
            pressure, film, p_asperity, tau_viscous, tau_boundary = onto_storage_grid(self.field_x, solution)
            film = lubricant_film(film, self.surfaces)  # the lubricant film, as in the film channels
            self.fields["time"].append(time)
            self.fields["cam_angle"].append(theta)
            self.fields["pressure"].append(pressure)
            self.fields["film"].append(film)
            self.fields["p_asperity"].append(p_asperity)
            self.fields["tau_viscous"].append(tau_viscous)
            self.fields["tau_boundary"].append(tau_boundary)

    # ---------------------------------------------------------------- outside the window
    def _quiet_sample(self, h_min, h_central, radius, u, us, force, active=0.0):
        thermal = {} if self.thermal is None else self.thermal.quiet()
        return {**thermal, "ehl_active": active, "film_thickness_min": h_min, "film_thickness_central": h_central,
                "separation_min": h_min, "separation_central": h_central, "film_min_position": 0.0,
                "pressure_max": 0.0, "lambda_min": (lam := h_min / self.surfaces.roughness),
                "lubrication_regime": regime_code(lam), "asperity_load_share": 0.0, "friction_force": 0.0,
                "viscous_friction": 0.0, "boundary_friction": 0.0, "friction_coefficient": 0.0, "friction_power": 0.0,
                "squeeze_velocity_central": 0.0, "cave_depth": 0.0, "cave_position": 0.0,
                "entrainment_speed": u, "sliding_speed": us, "radius_of_curvature": radius,
                "ehl_load": force, "rigid_separation": 0.0,
                **({} if self._flow_range is None else {"flow_factor_extrapolated": 0.0})}

    def _quiet_update(self, force, radius, u, us, active=0.0):
        load = force / self.width
        if load > 0.0 and u != 0.0:
            lub = self.lubricant
            h = moes_central_film(load, radius, self.reduced_modulus, abs(u), lub.eta0, lub.alpha)
        else:
            h = self.separation_gap
        self.friction_coefficient = 0.0
        self._last_sample = self._quiet_sample(h, h, radius, u, us, force, active=active)

    # ---------------------------------------------------------------- outputs
    def result_channels(self) -> dict:
        channels = dict(CHANNELS) if self.thermal is None else {**CHANNELS, **self.thermal.channels()}
        if self._flow_range is not None:
            channels.update(FLOW_FACTOR_CHANNELS)
        return channels

    def sample(self) -> tuple:
        last = self._last_sample
        if last is not self._sampled[0]:   # the tuple is rebuilt only when a new sample dict is made
            self._sampled = (last, tuple(float(last[name]) for name in self.result_channels()))
        return self._sampled[1]

    def _cycle_stress(self, steps):
        """The stress summary of the ``steps`` stored fields: the run's stress observer's, kept once made (also when
        pickled); for a law run without one, a serial observer maps them here (the same blocks)."""
        if self._stress_result is not None and self._stress_result.cam_angle.size == steps:
            return self._stress_result
        observer = self.stress_observer
        if observer is None:
            observer = StressObserver(self.stress_source(), mode="serial")
        self._stress_result = observer.summary()
        return self._stress_result

    def stored_fields(self, *, stress=True) -> tuple:
        """The stored EHL fields and their units: ``({name: array}, {name: unit})``.

        ``x`` [m]; per stored step ``time, cam_angle, pressure, film, p_asperity, tau_viscous, tau_boundary``;
        with ``stress`` the subsurface stress summary of every stored step in the tappet
        (:class:`contact.stress.cycle.CycleStressBuilder`, film + asperity pressure and total shear,
        tappet Poisson ratio) as ``stress_*`` (per-step maxima and their positions, per-depth cycle quantities
        ``stress_*_at_depth`` on ``stress_depth``, map abscissae ``stress_x``): the summary of the run's stress
        observer (:meth:`vtmodel.laws.stress_stream.StressObserver.summary`, which mapped the stored steps in
        blocks while the run went on), kept with the law (also when pickled); a law run without an observer maps
        them here, serially, in the same blocks.  The map is the one planned
        before the run (:meth:`stress_map_grid`: the EHL domain widened by the largest estimated Hertz
        semi-width b, depths to 3 b, 120 x 60); if any step's maximum sits on its sides or bottom, all
        steps are mapped again on a map fitted to the stored fields
        (:func:`contact.stress.cycle.cycle_stress` with ``default_map_region``).  Positions of a step
        without load are stored as 0.  A coated tappet (``params.tappet.coating``, also solved in the film)
        adds the maxima by material, ``stress_coating_*``, ``stress_substrate_*``, ``stress_interface_*``
        (:class:`contact.stress.coated_cycle.CoatedCycleStress`).
        """
        if self.field_x is None or not self.fields["time"]:
            return {}, {}
        out = {"x": np.asarray(self.field_x)}
        units = {"x": "m", "time": "s", "cam_angle": "rad", "pressure": "Pa", "film": "m", "p_asperity": "Pa",
                 "tau_viscous": "Pa", "tau_boundary": "Pa"}
        for key, values in self.fields.items():
            out[key] = np.asarray(values)
        if stress and out["time"].size:
            summary = self._cycle_stress(out["time"].size)
            for name, values in summary.as_dict().items():
                if name == "cam_angle":
                    continue
                values = np.asarray(values, dtype=float)
                if name.endswith(("_x", "_depth")) and not name.endswith("_at_depth"):
                    values = np.where(np.isfinite(values), values, 0.0)
                key = "stress_" + name
                out[key] = values
                is_length = name in ("x", "depth") or (name.endswith(("_x", "_depth"))
                                                       and not name.endswith("_at_depth"))
                units[key] = "m" if is_length else ("N/m" if name == "load" else "Pa")
        return out, units
