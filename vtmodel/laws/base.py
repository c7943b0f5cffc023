"""The cam-tappet contact-law interface: the plug between the multibody chain and the contact model.

The chain (:mod:`vtmodel.chain`) calls a :class:`CamContactLaw` from the Python
user function of its cam-tappet element, and once per accepted time step from
Exudyn's post-step user function.  A law sees only scalars, in SI units:

``time`` [s], ``cam_angle`` [rad from the nose, unwrapped], ``approach`` [m]
(cam lift minus cam-side clearance minus tappet lift; > 0 means the bodies
overlap), ``approach_rate`` [m/s], ``radius_of_curvature`` Rc [m],
``entrainment_speed`` u [m/s, signed], ``sliding_speed`` us [m/s] and ``width``
B [m] (physics.md section 3).  It returns ``(normal_force, friction_force)`` [N, N];
the normal force must be >= 0 unless the law sets ``allows_tension`` (the chain
checks it), the friction force acts
on the tappet face along the entrainment direction and enters the tappet-bore
friction and the camshaft torque.

Life cycle of one run, in the order the chain calls it:

1. ``setup(context)`` once, before the first step (``context`` is a
   :class:`ContactContext`).
2. ``evaluate(...)`` at every integrator stage (trial states; must not commit
   anything).
3. ``accept_step(...)`` once per *accepted* step, at the accepted end-of-step
   state, called from Exudyn's ``PostStepUserFunction`` (Exudyn 1.13 calls it
   after each completed step, after the discontinuous iterations and before
   sensors and the solution file are written; rejected adaptive steps do not
   reach it).  A transient EHL law commits its film history here and returns
   the committed forces.  Called only if ``needs_step_hook`` is True; otherwise
   the chain evaluates the law at the sample states itself.
4. ``sample()`` right after ``accept_step`` (or the chain's own evaluation) at
   every output sample: returns one float per name of ``result_channels()``;
   these become extra arrays of :class:`vtmodel.results.Results`.
5. ``finish()`` once after the run (also after a failed run).
6. On success, ``stored_fields()`` once, after ``finish``: the distributions the law kept (the EHL law's
   fields and stress summary) as ``({name: array}, {name: unit})``, attached to the results (default: none).
   On failure (the integrator aborted, a check after the run failed, an interrupt) ``abort()`` instead, also
   after ``finish``: it ends whatever the law started for the run; default: nothing.  ``abort`` may be called
   more than once and must not raise.

Stored steps and their stress.  A law that stores steps whose subsurface stress is to be mapped (the EHL law)
offers them through :meth:`CamContactLaw.stress_source` (a :class:`vtmodel.laws.stress_stream.StoredSteps`,
asked right after ``setup``; default None: nothing to map) and stores them in ``accept_step``, so it sets
``needs_step_hook``.  The run then owns a :class:`vtmodel.laws.stress_stream.StressObserver`: it sets it as
``law.stress_observer``, calls its ``step()`` after every ``accept_step``, its ``finish()`` after the law's
``finish``, and on failure its ``abort()`` beside the law's (the worker process or thread ends).  The law reads
the observer's summary in ``stored_fields`` and never starts, feeds or ends it.

New laws register a factory under a name with :func:`vtmodel.laws.register_contact_law`, so
``simulate(params, contact="mylaw")`` works without editing the simulation.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CamContactLaw", "ContactContext"]


@dataclass(frozen=True)
class ContactContext:
    """What a contact law may need to know about the run, given once in ``setup``.

    Parameters
    ----------
    params : EngineParameters
        The full parameter set of the run.
    cam_speed : float
        Camshaft speed omega [rad/s].
    start_time, end_time : float
        Simulated interval [s].
    start_angle : float
        Cam angle at ``start_time`` [rad from the nose].
    time_step : float
        Nominal (or maximum, for adaptive integrators) time step [s].
    """

    params: object
    cam_speed: float
    start_time: float
    end_time: float
    start_angle: float
    time_step: float


class CamContactLaw:
    """Base class of the cam-tappet normal contact laws (see the module docstring).

    Subclasses override :meth:`evaluate`; laws with history (transient EHL)
    set ``needs_step_hook = True`` and override :meth:`accept_step`.
    """

    name = "base"
    needs_step_hook = False
    default_step_angle = None
    """Largest chain step in cam angle the law asks for [rad] (None: the chain's own bound)."""
    allows_tension = False
    """Whether the normal force may be negative (an oil film holding an opening gap, bounded by cavitation)."""
    stress_observer = None
    """The run's :class:`vtmodel.laws.stress_stream.StressObserver` of the law's stored steps, set by the run
    after ``setup`` when :meth:`stress_source` offers some (None otherwise); the run owns its life cycle."""

    def setup(self, context: ContactContext) -> None:
        """Called once before the first step; default: nothing."""

    def evaluate(self, time, cam_angle, approach, approach_rate, radius_of_curvature,
                 entrainment_speed, sliding_speed, width):
        """Contact forces at a trial state.

        Parameters
        ----------
        time : float  [s]
        cam_angle : float  [rad]
        approach : float  Overlap of cam and tappet, > 0 when pressed together [m].
        approach_rate : float  d(approach)/dt [m/s].
        radius_of_curvature : float  Rc [m].
        entrainment_speed : float  u [m/s] (signed).
        sliding_speed : float  us [m/s].
        width : float  B [m].

        Returns
        -------
        tuple of float
            ``(normal_force, friction_force)`` [N, N]; normal force >= 0.
        """
        raise NotImplementedError

    def accept_step(self, time, cam_angle, approach, approach_rate, radius_of_curvature,
                    entrainment_speed, sliding_speed, width):
        """Commit an accepted step; returns the committed ``(normal_force, friction_force)`` [N, N].

        The default has no history and returns :meth:`evaluate` at that state.
        """
        return self.evaluate(time, cam_angle, approach, approach_rate, radius_of_curvature,
                             entrainment_speed, sliding_speed, width)

    def result_channels(self) -> dict:
        """Extra output channels of this law: ``{name: unit}`` (default none)."""
        return {}

    def sample(self) -> tuple:
        """Values of ``result_channels()`` (same order) at the last accepted state."""
        return ()

    def finish(self) -> None:
        """Called once after the run (also after a failure); default: nothing."""

    def stored_fields(self) -> tuple:
        """Distributions the law kept during the run: ``({name: array}, {name: unit})`` (default: none, ``({}, {})``).

        Called once after a successful run; the arrays become :attr:`vtmodel.results.Results.fields`.
        """
        return {}, {}

    def abort(self) -> None:
        """End what the law started for a run that failed (no :meth:`stored_fields` follows); default: nothing."""

    def stress_source(self):
        """The stored steps the law offers the run's stress observer, after ``setup``: a
        :class:`vtmodel.laws.stress_stream.StoredSteps` (the storage grid, the surface tractions of the stored
        steps, the exits from the law's window, the planned map), or None (default: nothing to map)."""
        return None

    def stiffness_bound(self) -> float:
        """An upper bound of d(normal force)/d(approach) [N/m], used to choose the time step."""
        raise NotImplementedError

    def has_symbolic_forces(self) -> bool:
        """Whether :meth:`symbolic_forces` is implemented for this law's :meth:`evaluate`.

        True only if the class that defines ``symbolic_forces`` is the class that defines
        ``evaluate`` or a subclass of it: a subclass that overrides ``evaluate`` alone would
        otherwise run its parent's law in C++ (it falls back to the Python user function).
        """
        def owner(name):
            return next(cls for cls in type(self).__mro__ if name in vars(cls))

        symbolic = owner("symbolic_forces")
        return symbolic is not CamContactLaw and issubclass(symbolic, owner("evaluate"))

    def symbolic_forces(self, esym, approach, approach_rate, kinematics=None):
        """The forces of :meth:`evaluate` as Exudyn symbolic expressions (optional).

        Parameters
        ----------
        esym : module
            ``exudyn.symbolic``.
        approach, approach_rate : exudyn.symbolic.Real
            Symbolic approach [m] and its rate [m/s] (cheap to reference repeatedly).
        kinematics : tuple, optional
            ``(radius_of_curvature, entrainment_speed, speed_bound)`` for a law with ``has_film``: Rc [m]
            and u [m/s] as expressions of time or floats, and a bound of |u| [m/s] over the run (the
            chain passes it only to such laws).

        Returns
        -------
        tuple
            ``(normal_force, friction_coefficient)``: the normal force [N] (>= 0) and the
            coefficient of friction [-] as an expression or named symbolic variable, or None for a
            frictionless law (the friction force is coefficient x normal force).  The law must
            give the same values as :meth:`evaluate` would; time-dependent state (a friction
            coefficient committed in :meth:`accept_step`) goes through named variables set with
            ``SetValue``.
        """
        raise NotImplementedError

    def describe(self) -> dict:
        """Plain-data description for the provenance of a results file."""
        return {"name": self.name, "type": type(self).__name__}
