"""Cam-tappet contact laws: the plug between the multibody chain and the contact model.

The chain (:mod:`vtmodel.chain`) calls a :class:`CamContactLaw` from the Python
user function of its cam-tappet element, and once per accepted time step from
Exudyn's post-step user function.  A law sees only scalars, in SI units:

``time`` [s], ``cam_angle`` [rad from the nose, unwrapped], ``approach`` [m]
(cam lift minus cam-side clearance minus tappet lift; > 0 means the bodies
overlap), ``approach_rate`` [m/s], ``radius_of_curvature`` Rc [m],
``entrainment_speed`` u [m/s, signed], ``sliding_speed`` us [m/s] and ``width``
B [m] (SPEC section 3).  It returns ``(normal_force, friction_force)`` [N, N];
the normal force must be >= 0 (the chain checks it), the friction force acts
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

New laws register a factory under a name with :func:`register_contact_law`, so
``simulate(params, contact="ehl")`` works without editing the simulation.

References
----------
Palmgren, A. (1959) Ball and Roller Bearing Engineering, 3rd ed., SKF/Burbank, p. 45.
Harris, T.A., Kotzalas, M.N. (2007) Rolling Bearing Analysis, 5th ed., Essential Concepts,
    CRC Press, sec. 6.5, eq. (6.44): line contact approach delta = 3.84e-5 Q^0.9 / l^0.8
    [mm, N, mm] for steel, i.e. delta = 1.36 (eta Q)^0.9 / l^0.8 with
    eta = (1 - nu1^2)/E1 + (1 - nu2^2)/E2 = 2 / E' (dimensionally homogeneous, SI).
Houpert, L. (2001) An engineering approach to Hertzian contact elasticity, part I,
    ASME J. Tribol. 123, 582-588 (the same 0.9 / 0.8 exponents from the elastic half-space).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from contact import validation as check
from contact.errors import ParameterError

__all__ = [
    "CamContactLaw",
    "ContactContext",
    "HertzContact",
    "available_contact_laws",
    "make_contact_law",
    "register_contact_law",
]

PALMGREN_COEFFICIENT = 1.36
"""Coefficient of the Palmgren line-contact approach delta = 1.36 (eta Q)^0.9 / B^0.8 [-]."""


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

    def symbolic_forces(self, esym, approach, approach_rate):
        """The forces of :meth:`evaluate` as Exudyn symbolic expressions (optional).

        Parameters
        ----------
        esym : module
            ``exudyn.symbolic``.
        approach, approach_rate : exudyn.symbolic.Real
            Symbolic approach [m] and its rate [m/s] (cheap to reference repeatedly).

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


class HertzContact(CamContactLaw):
    """Dry unilateral Hertzian line contact in series with a linear local stiffness, with damping.

    The total approach is the sum of the Hertzian line-contact approach
    (Palmgren form, Harris & Kotzalas 2007 eq. 6.44) and the local body
    compliance::

        delta(Q) = Q / k_local + 1.36 (2 Q / E')^0.9 / B^0.8

    The force is found from delta by Newton's method on the scalar (monotone,
    convex in y = Q^0.1, so Newton from the smaller of the two one-term
    solutions converges monotonically; 1e-12 relative).  The damping force c
    d(delta)/dt acts only while the bodies overlap, and the total force is
    clipped at zero: no tension (a separating contact carries no force).

    Parameters
    ----------
    reduced_modulus : float
        E' = 2 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2) [Pa].
    width : float
        Contact length B (cam width) [m].
    local_stiffness : float
        k_local [N/m] (in series with the Hertzian compliance).
    damping : float
        c [N s/m].
    """

    name = "hertz"
    needs_step_hook = False

    def __init__(self, reduced_modulus, width, local_stiffness, damping):
        self.reduced_modulus = check.in_range("HertzContact.reduced_modulus", reduced_modulus, "Pa", 1e8, 2.4e12)
        self.width = check.in_range("HertzContact.width", width, "m", 1e-4, 1.0)
        self.local_stiffness = check.in_range("HertzContact.local_stiffness", local_stiffness, "N/m", 1e4, 1e12)
        self.damping = check.in_range("HertzContact.damping", damping, "N s/m", 0.0, 1e6)
        eta = 2.0 / self.reduced_modulus
        # delta_hertz = c_h Q^0.9; with y = Q^0.1: delta = y^10 / k + c_h y^9
        self._hertz_coefficient = PALMGREN_COEFFICIENT * eta**0.9 / self.width**0.8

    @classmethod
    def from_parameters(cls, params, **options):
        """Build from an :class:`~vtmodel.parameters.EngineParameters` (options: none accepted)."""
        if options:
            name = sorted(options)[0]
            raise ParameterError(f"contact option {name!r}", options[name], "",
                                 "no options for the 'hertz' contact law")
        return cls(params.reduced_modulus, params.cam.width, params.cam_contact.local_stiffness,
                   params.cam_contact.damping)

    def elastic_force(self, approach):
        """Elastic force Q(delta) [N] for an approach delta [m] (0 for delta <= 0)."""
        if approach <= 0.0:
            return 0.0
        k = self.local_stiffness
        c = self._hertz_coefficient
        # one-term solutions: local only y_a = (k delta)^0.1, Hertz only y_b = (delta / c)^(1/9)
        y = min((k * approach) ** 0.1, (approach / c) ** (1.0 / 9.0))
        for _ in range(30):
            y9 = y**9
            residual = y9 * y / k + c * y9 - approach
            slope = 10.0 * y9 / k + 9.0 * c * y9 / y
            step = residual / slope
            y -= step
            if step < 1e-13 * y:
                break
        return y**10

    def approach(self, force):
        """Total approach delta(Q) [m] for a force Q >= 0 [N] (the inverse of :meth:`elastic_force`)."""
        force = max(float(force), 0.0)
        return force / self.local_stiffness + self._hertz_coefficient * force**0.9

    def tangent_stiffness(self, force):
        """dQ/d(delta) [N/m] at the force Q [N] (0 at Q = 0: Hertz line contact has no initial stiffness)."""
        if force <= 0.0:
            return 0.0
        return 1.0 / (1.0 / self.local_stiffness + 0.9 * self._hertz_coefficient * force**-0.1)

    def evaluate(self, time, cam_angle, approach, approach_rate, radius_of_curvature,
                 entrainment_speed, sliding_speed, width):
        if approach <= 0.0:
            return 0.0, 0.0
        force = self.elastic_force(approach) + self.damping * approach_rate
        return (force if force > 0.0 else 0.0), 0.0

    def stiffness_bound(self) -> float:
        return self.local_stiffness

    def symbolic_forces(self, esym, approach, approach_rate):
        from .symbolic_drive import symbolic_hertz_force

        return symbolic_hertz_force(esym, self, approach, approach_rate), None

    def describe(self) -> dict:
        return {"name": self.name, "type": type(self).__name__, "reduced_modulus": self.reduced_modulus,
                "width": self.width, "local_stiffness": self.local_stiffness, "damping": self.damping,
                "compliance": "delta = Q/k_local + 1.36 (2Q/E')^0.9 / B^0.8 (Palmgren; Harris & Kotzalas "
                              "2007 eq. 6.44)"}


_REGISTRY: dict[str, Callable] = {"hertz": HertzContact.from_parameters}

_PROVIDERS = {"ehl": "vtmodel.coupling"}


def register_contact_law(name: str, factory: Callable, *, replace: bool = False) -> None:
    """Register ``factory(params, **options) -> CamContactLaw`` under ``name``.

    Raises ParameterError if the name is taken and ``replace`` is False.
    """
    if not isinstance(name, str) or not name:
        raise ParameterError("contact law name", name, "", "a non-empty string")
    if not callable(factory):
        raise ParameterError("contact law factory", factory, "", "a callable factory(params, **options)")
    if name in _REGISTRY and not replace:
        raise ParameterError("contact law name", name, "", "a name not yet registered (or replace=True)")
    _REGISTRY[name] = factory


def _load_providers() -> None:
    """Import the modules that provide the built-in laws not registered yet (their import registers them)."""
    import importlib

    for name, module in _PROVIDERS.items():
        if name not in _REGISTRY:
            importlib.import_module(module)


def available_contact_laws() -> tuple:
    """Names of the registered contact laws, the built-in ones included in any process, sorted."""
    _load_providers()
    return tuple(sorted(_REGISTRY))


def _check_option_names(contact: str, factory: Callable, options: dict) -> None:
    """Unknown option names of a factory with an explicit signature raise ParameterError with close names."""
    import inspect

    try:
        parameters = list(inspect.signature(factory).parameters.values())
    except (TypeError, ValueError):
        return
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters):
        return  # the factory checks its options itself
    known = [p.name for p in parameters[1:] if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)]
    check.known_names(f"contact_options of the {contact!r} law", options, known)


def make_contact_law(contact, params, **options) -> CamContactLaw:
    """A contact-law instance from a registered name or a :class:`CamContactLaw` object.

    Parameters
    ----------
    contact : str or CamContactLaw
        ``"hertz"``, another registered name, or a ready law object (used as is;
        ``options`` must then be empty).
    params : EngineParameters
    **options
        Passed to the factory (e.g. ``nodes`` for an EHL law).
    """
    if isinstance(contact, CamContactLaw):
        if options:
            raise ParameterError("contact options", sorted(options), "",
                                 "none when a CamContactLaw object is given (configure the object itself)")
        return contact
    if isinstance(contact, str):
        if contact not in _REGISTRY and contact in _PROVIDERS:
            import importlib

            importlib.import_module(_PROVIDERS[contact])  # registers the law on import
        if contact in _REGISTRY:
            _check_option_names(contact, _REGISTRY[contact], options)
            law = _REGISTRY[contact](params, **options)
            if not isinstance(law, CamContactLaw):
                raise ParameterError("contact", contact, "", "a factory that returns a CamContactLaw")
            return law
        if contact in _PROVIDERS:
            raise ParameterError("contact", contact, "", "one of " + ", ".join(available_contact_laws()),
                                 f"contact {contact!r} is provided by {_PROVIDERS[contact]}; "
                                 f"import {_PROVIDERS[contact]} to register it")
        check.choice("contact", contact, available_contact_laws())
    raise ParameterError("contact", contact, "", "a registered name (" + ", ".join(available_contact_laws())
                         + ") or a CamContactLaw instance")

