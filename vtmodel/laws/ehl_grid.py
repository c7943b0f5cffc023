"""Flooded grids of the coupled EHL: inlet and outlet lengths from the conjunction, re-gridded as it changes.

A line contact is fully flooded when the oil reaches further into the inlet than where the pressure builds
(physics.md section 9).  Through a cam event the pressure-building length changes by more than an order of
magnitude: on the flanks of the default engine the film is about a micrometre on radii of 20-43 mm and the
inlet needs millimetres (the rigid length a = sqrt(2 R h_c) is 0.1-0.4 mm), while at the nose b ~ 23 um and
a ~ 25 um.  No single uniform grid holds both, so the coupled EHL moves its history to a new grid
(:meth:`contact.ehl.TransientLineContact.regrid`) whenever the conjunction has outgrown the current one, or
left most of it unused.

Criterion (:func:`flooded_lengths`), with a = sqrt(2 R h_c) and b the Hertz semi-width of the load:

* inlet  >= max(INLET_HERTZ b, INLET_RIGID a) = max(4.5 b, 10 a)  (physics.md section 9),
* outlet >= max(OUTLET_HERTZ b, OUTLET_RIGID a) = max(1.5 b, 3 a)  (as :func:`contact.ehl.solve_steady`),
* within a window around each entrainment reversal, where the inlet swaps ends, both sides get the inlet
  length, so the grid does not change at the instant u changes sign.

Measured with steady solves at the flank states of the default engine (3000 rpm, 45-60 deg from the nose,
Moes M = 0.3-0.8, L ~ 5.5), against an inlet of 30 a: an inlet of 5 a leaves the central film 2.7-6.4 % thin,
10 a 0.6-1.5 %, 20 a 0.05-0.2 % (new grids get ``margin`` = 1.2 x the lengths, and the a of Moes' film is
5-10 % longer than the solved one).  At low M the pressure spreads over a, not b: 4 nodes per b (20 per a) are
within 0.2 % of 16 nodes per b there, while the nose (M ~ 3) needs about 18 nodes per b for 0.5 %.

The film thickness used for a is the larger of the last solved central film and Moes' central film of the new
state (Moes' formula is 10-20 % above the solved film at these states, which adds margin where the film
grows, and goes to zero at a reversal, where the film of the history counts).  After each step the criterion
is checked again with the solved film; a step that violated it is solved again on a longer grid.
"""

from __future__ import annotations

import math

import numpy as np

from contact.ehl import TransientLineContact, moes_central_film
from contact.ehl_grid import minimum_nodes, resolution_width
from contact.elasticity import hertz_half_width, sizing_modulus
from contact.errors import ContactSolverError, ParameterError

__all__ = ["INLET_HERTZ", "INLET_RIGID", "MAX_REPEATS", "NODE_MARGIN", "OUTLET_HERTZ", "OUTLET_RIGID",
           "FloodedTransient", "covers", "film_estimate", "flooded_lengths", "needs_regrid", "onto_storage_grid",
           "target_domain"]

#: Flooded inlet and outlet lengths in Hertz semi-widths b and in rigid lengths a = sqrt(2 R h_c).
INLET_HERTZ, INLET_RIGID = 4.5, 10.0
OUTLET_HERTZ, OUTLET_RIGID = 1.5, 3.0
#: A solve is repeated on a longer grid at most this many times before ContactSolverError.
MAX_REPEATS = 4
#: A grid gets at least this multiple of the solvers' resolution floor (contact.ehl_grid.minimum_nodes).
NODE_MARGIN = 1.25


def film_estimate(load, radius, reduced_modulus, speed, lubricant, last_film=0.0) -> float:
    """Central film [m] for the flooded lengths: max(last solved central film, Moes' central film now)."""
    moes = 0.0
    if speed != 0.0 and load > 0.0:
        moes = moes_central_film(load, radius, reduced_modulus, abs(speed), lubricant.eta0, lubricant.alpha)
    return max(float(last_film), float(moes))


def flooded_lengths(load, radius, reduced_modulus, film, speed, *, symmetric=False, factor=1.0):
    """The shortest flooded domain (x_start, x_end) [m] for a state.

    Parameters
    ----------
    load : float
        Load per unit length [N/m].
    radius : float
        Reduced radius of curvature [m].
    reduced_modulus : float
        E' [Pa].
    film : float
        Central film thickness [m] (for the rigid length a = sqrt(2 R h_c)).
    speed : float
        Entrainment speed [m/s]: its sign puts the inlet at x < 0 (u >= 0) or x > 0.
    symmetric : bool
        Both sides get the inlet length (through an entrainment reversal).
    factor : float
        Multiplies both lengths [-] (1: the criterion itself).
    """
    b = math.sqrt(8.0 * max(load, 0.0) * radius / (math.pi * reduced_modulus))
    a = math.sqrt(2.0 * radius * max(film, 0.0))
    inlet = factor * max(INLET_HERTZ * b, INLET_RIGID * a)
    outlet = factor * max(OUTLET_HERTZ * b, OUTLET_RIGID * a)
    if symmetric:
        return -inlet, inlet
    return (-inlet, outlet) if speed >= 0.0 else (-outlet, inlet)


def covers(domain, required) -> bool:
    """True if ``domain`` reaches at least as far as ``required`` on both sides."""
    return domain[0] <= required[0] * (1.0 - 1e-9) and domain[1] >= required[1] * (1.0 - 1e-9)


def needs_regrid(domain, required, slack) -> bool:
    """True if ``domain`` falls short of ``required`` on a side, or exceeds it by more than ``slack`` x."""
    if not covers(domain, required):
        return True
    return -domain[0] > slack * -required[0] or domain[1] > slack * required[1]


def target_domain(required, margin):
    """The grid chosen when re-gridding: each side ``margin`` x the required length [m]."""
    return margin * required[0], margin * required[1]


def onto_storage_grid(x_store, solution):
    """Fields of ``solution`` on the storage abscissae ``x_store`` [m]: (p, h, p_asperity, tau_v, tau_b).

    Inside the solution's grid the fields are interpolated linearly.  Outside it no pressure acts (the
    computational grid covers the pressure-building zone): the film continues the rigid gap from the grid's
    end, h = h_end + (x^2 - x_end^2) / (2 R), and the viscous shear of the unpressurised film scales as
    1 / h from its end value (Newtonian at ambient pressure).
    """
    x = solution.x
    p = np.interp(x_store, x, solution.p, left=0.0, right=0.0)
    pa = np.interp(x_store, x, solution.p_asperity, left=0.0, right=0.0)
    h = np.interp(x_store, x, solution.h)
    tau_v = np.interp(x_store, x, solution.tau_viscous)
    tau_b = np.interp(x_store, x, solution.tau_boundary, left=0.0, right=0.0)
    two_r = 2.0 * solution.radius
    for side, end in ((x_store < x[0], 0), (x_store > x[-1], -1)):
        if side.any():
            h_end = solution.h[end]
            h[side] = h_end + (x_store[side] ** 2 - x[end] ** 2) / two_r
            tau_v[side] = solution.tau_viscous[end] * h_end / h[side]
    return p, h, pa, tau_v, tau_b


class FloodedTransient:
    """A :class:`contact.ehl.TransientLineContact` kept on flooded grids of ``nodes`` nodes through an event.

    Before each step the flooded lengths of the new state (load, radius, speed, :func:`film_estimate`) are
    compared with the grid: if a side falls short, or exceeds ``slack`` x its length, the state moves to a grid
    of ``margin`` x the lengths (:meth:`~contact.ehl.TransientLineContact.regrid`).  After the step the lengths
    of the solved film are checked; if the grid falls short of them the step is solved again from the same
    history on a grid made for them.  ``changes`` lists (tag, x_start, x_end) of every grid.

    With a ``coating`` (:class:`contact.elasticity.Coating`, on the tappet) every contact is solved with it;
    the Hertz semi-width b of the lengths and of the node count takes the sizing modulus
    (:func:`contact.elasticity.sizing_modulus`, the wider of the uncoated and the coating half-space contacts).
    """

    def __init__(self, reduced_modulus, lubricant, *, nodes, surfaces, scheme, tolerance, length_factor=1.0,
                 margin=1.2, slack=1.6, coating=None):
        self.reduced_modulus, self.lubricant = reduced_modulus, lubricant
        self.sizing_modulus = sizing_modulus(reduced_modulus, coating)
        self.options = dict(nodes=nodes, surfaces=surfaces, scheme=scheme, tolerance=tolerance,
                            load_stiffness=False)  # the load-driven coupling never uses the load stiffness
        if coating is not None:
            self.options["coating"] = coating
        self.length_factor, self.margin, self.slack = length_factor, margin, slack
        self.solver = None
        self.changes = []
        self.repeats = 0  # solves repeated on a longer grid because the solved film outgrew the estimate
        self.refinements = 0  # grids given more than ``nodes`` nodes to meet the resolution floor

    def required(self, load, radius, speed, film, symmetric):
        """The shortest flooded domain of a state [m, m] (:func:`flooded_lengths`)."""
        return flooded_lengths(load, radius, self.sizing_modulus, film, speed, symmetric=symmetric,
                               factor=self.length_factor)

    def nodes_for(self, domain, load, radius, film) -> int:
        """Nodes of a grid over ``domain`` [m, m]: the chosen count, or more where the domain is long against
        the contact's resolution width max(b, sqrt(2 R h)) (:func:`contact.ehl_grid.minimum_nodes` times
        NODE_MARGIN), so that the solvers' resolution floor is met on every grid of the event."""
        b = hertz_half_width(load, radius, self.sizing_modulus) if load > 0.0 else 0.0
        width = resolution_width(b, film, radius, False)
        needed = int(math.ceil(NODE_MARGIN * minimum_nodes(domain[1] - domain[0], width))) if width > 0 else 0
        if needed > self.options["nodes"]:
            self.refinements += 1
            return needed
        return self.options["nodes"]

    def initialise(self, load, radius, speed, sliding, *, symmetric, tag=None):
        """A new contact on the flooded grid of this state, started from its steady film."""
        speed = speed if speed != 0.0 else 1e-9
        film = film_estimate(load, radius, self.reduced_modulus, speed, self.lubricant)
        for _ in range(MAX_REPEATS + 1):
            domain = target_domain(self.required(load, radius, speed, film, symmetric), self.margin)
            options = dict(self.options, nodes=self.nodes_for(domain, load, radius, film))
            self.solver = TransientLineContact(self.reduced_modulus, self.lubricant, domain=domain, **options)
            solution = self.solver.initialise(radius, speed, load_per_length=load, sliding_speed=sliding)
            if covers(domain, self.required(load, radius, speed, solution.h_central, symmetric)):
                self.changes.append((tag, domain[0], domain[1]))
                return solution
            film = max(film, solution.h_central)
            self.repeats += 1
        raise self._unflooded(domain, solution, tag)

    def step(self, dt, load, radius, speed, sliding, *, symmetric, tag=None):
        """One transient step on a grid that satisfies the flooded criterion before and after it."""
        solver = self.solver
        film = film_estimate(load, radius, self.reduced_modulus, speed, self.lubricant, solver.solution.h_central)
        domain = (float(solver.x[0]), float(solver.x[-1]))
        required = self.required(load, radius, speed, film, symmetric)
        thinnest = min(film, solver.solution.h_central)
        if needs_regrid(domain, required, self.slack) or solver.nodes < self.nodes_for(domain, load, radius,
                                                                                         thinnest):
            domain = self._regrid(required, tag, load, radius, thinnest)
        saved = solver.snapshot(shared=True)  # valid until the next regrid
        for _ in range(MAX_REPEATS + 1):
            try:
                solution = solver.step(dt, radius=radius, entrainment_speed=speed, sliding_speed=sliding,
                                       load_per_length=load)
            except ParameterError as error:
                if error.field != "nodes":
                    raise
                # the solved film came out thinner than the grid resolves: the step again on a finer grid
                solver.restore(saved)
                self.solver.regrid(domain=domain, nodes=int(math.ceil(1.5 * solver.nodes)))
                self.refinements += 1
                self.changes.append((tag, domain[0], domain[1]))
                saved = solver.snapshot(shared=True)  # valid until the next regrid
                self.repeats += 1
                continue
            required = self.required(load, radius, speed, solution.h_central, symmetric)
            if covers(domain, required):
                return solution
            solver.restore(saved)  # the film grew beyond the estimate: the step again on a longer grid
            domain = self._regrid(required, tag, load, radius, min(thinnest, solution.h_central))
            saved = solver.snapshot(shared=True)  # valid until the next regrid
            self.repeats += 1
        raise self._unflooded(domain, solution, tag)

    def _unflooded(self, domain, solution, tag):
        return ContactSolverError(
            f"no flooded EHL grid found in {MAX_REPEATS} attempts: the central film "
            f"{solution.h_central:.3e} m needs an inlet beyond the grid [{domain[0]:.3e}, {domain[1]:.3e}] m each "
            "time it is lengthened", inputs={"tag": tag, "domain": domain, "radius": solution.radius,
                                            "load_per_length": solution.load_per_length},
            state={"h_central": solution.h_central})

    def _regrid(self, required, tag, load, radius, film):
        domain = target_domain(required, self.margin)
        self.solver.regrid(domain=domain, nodes=self.nodes_for(domain, load, radius, film))
        self.changes.append((tag, domain[0], domain[1]))
        return domain
