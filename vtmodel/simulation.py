"""The orchestrator: build the chain in Exudyn, drive the cam, integrate, collect :class:`Results`.

Integrators (``integrator=``)
-----------------------------
``"dopri5"`` (default)
    Exudyn's adaptive explicit Dormand-Prince 5(4) with relative tolerance
    ``tolerance`` (default 1e-7; absolute 1e-7 x peak lift).  The largest step is
    2 / omega_max of the stiffest closed-chain mode (inside DOPRI5's stability
    limit, 3.3 / omega_max), and at most ``step_angle`` / omega of cam angle: by
    default 1 deg for the dry ``hertz`` law (so the stability bound decides: 0.14
    deg at 3600 rpm for the default engine) and 0.1 deg, half its EHL step, for the
    transient EHL law, which advances its film on accepted steps.  The error control
    cuts the step around contact switches and impacts.  ``minimumStepSize = 1e-12``: with Exudyn's default 1e-8 the
    solver crawls on after "reached minStepSize" at seat impacts.  Explicit: no
    Newton iterations, no Jacobians and no discontinuous iterations at contact
    switches, so nothing can stall at a seat impact.  Exudyn's explicit solvers
    ignore constraints, which is why the lift enters through the cam contact (a
    driven cam coordinate, :mod:`vtmodel.symbolic_drive`, or the Python user function).
    Accuracy over one revolution at 3600 rpm against a 0.005 deg, tolerance 1e-10 run: peak valve velocity
    7e-5, peak cam force 1.5e-3 and valve lift 1.4e-6 of the peak (rms); against an independent DOP853
    solution (tests/validation) better than 1e-4 of the peak velocities.
``"rk44"``
    Exudyn's explicit classical Runge-Kutta with a fixed step h = min(step_angle / omega, 0.15 / omega_max);
    a fixed step cannot refine at the kinks of the contact laws (benchmarks/chain_cycle.py compares the cost
    and accuracy of the integrators).
``"generalized_alpha"``
    Exudyn's implicit Generalized-alpha (spectral radius 0.9), fixed step as rk44,
    with ``minimumStepSize = 1e-12`` and ``discontinuous.iterationTolerance = 100``
    (Exudyn's defaults, 1e-8 and 1, abort at the first seat impact), full Newton and a numerical
    Jacobian of the user-function connectors.

The cam angle is theta(t) = start_angle + omega t with start_angle = -pi (the base
circle half a revolution before the nose), unwrapped.

:func:`simulate` runs five stages in order: ``_validate`` (every argument checked, nothing built), ``_plan`` (the
contact law, the chain model, the cam drive and the time steps), ``_build`` (the Exudyn system, its recorder and
solver settings), ``_run`` (the law's set-up, the run's stress observer, the integration, the law's and the
observer's finish; a failure aborts both) and ``_collect`` (the end-of-run checks, the Results with their metadata
and the law's stored fields, the solution file).

The stress observer.  When the law offers stored steps (``law.stress_source()``, the EHL law), the run owns a
:class:`vtmodel.laws.stress_stream.StressObserver` of them: made after the law's set-up (``law.stress_observer``),
called after every accepted step (the recorder's post-step hook), finished after the integration (the last block
goes to its worker, which maps it while the results are assembled), asked for its summary when the law's stored
fields are collected, and aborted on any failure, a KeyboardInterrupt included (its worker process or thread ends;
no run leaves one behind).
"""

from __future__ import annotations

import math
import time as clock
from dataclasses import dataclass

import numpy as np

from contact import validation as check
from contact.errors import ParameterError, SimulationError
from contact.threads import limits_blas_threads

from . import simulate_checks as checks
from .chain import CamDrive, add_chain_to_exudyn, build_chain_model, cam_table
from .integrator_settings import (
    DEFAULT_OUTPUT_ANGLE,
    INTEGRATORS,
    IntegratorSettings,
    exudyn_simulation_settings,
    integrator_settings,
)
from .laws import ContactContext, make_contact_law
from .laws.stress_stream import StressObserver
from .recorder import Recorder
from .results import Results
from .run_metadata import chain_description, git_revision, max_lift, package_versions, replay_geometry
from .separations import (
    DEFAULT_THRESHOLDS,
    quasi_static_jump_onset,
)
from .solution_file import SolutionTarget, new_run_id

__all__ = ["DEFAULT_OUTPUT_ANGLE", "INTEGRATORS", "IntegratorSettings", "git_revision", "package_versions", "simulate"]

DEFAULT_STEP_ANGLE = math.radians(1.0)
"""Largest step in cam angle when neither the caller nor the contact law asks for less [rad]."""
STABILITY_FRACTION = 0.15
STABILITY_FRACTION_ADAPTIVE = 2.0
SEPARATION_THRESHOLD = DEFAULT_THRESHOLDS.gap
FLOAT_THRESHOLD = DEFAULT_THRESHOLDS.float_lead
CAM_DRIVE_TOLERANCE = 1.0e-8
"""Largest allowed deviation of the driven cam coordinate from the cam lift [m] (10 nm; 10x that for the
second-order fixed-step integrators)."""


@limits_blas_threads
def simulate(params, *, engine_speed_rpm, revolutions=1, contact="hertz", nodes=None, contact_options=None,
             integrator="dopri5", step_angle=None, output_angle=None, start_angle=-math.pi, tolerance=1e-7,
             solution_file=None, separation_threshold=SEPARATION_THRESHOLD, float_threshold=FLOAT_THRESHOLD,
             initial_coordinates=None,
             initial_velocities=None, gravity=9.81, bore_damping=None, exudyn_settings=None, max_steps=None,
             symbolic_cam=None, step_fraction=None, verbose=False) -> Results:
    """Simulate the valve train over whole or partial camshaft revolutions.

    Parameters
    ----------
    params : EngineParameters
        The parameter set; its operating point is replaced by ``engine_speed_rpm``.
    engine_speed_rpm : float
        Crankshaft speed [rpm]; the camshaft turns at half of it.  Range (0, 30000]; speeds so low
        that the run would plan more than 5e5 time steps (or ``max_steps``, if larger) raise ParameterError
        naming the lowest speed that fits (18.5 rpm per revolution for the default engine, dry
        law; :mod:`vtmodel.simulate_checks`).
    revolutions : float
        Camshaft revolutions to simulate (> 0, may be fractional) [-].
    contact : str or CamContactLaw
        ``"hertz"`` (dry Hertzian line contact), another registered name
        (:func:`vtmodel.contact_laws.register_contact_law`) or a law object.
    nodes : int, optional
        Grid size passed to the contact-law factory as ``nodes=`` (EHL laws).
    contact_options : dict, optional
        Further keyword options for the contact-law factory.
    integrator : str or IntegratorSettings
        ``"dopri5"`` (default), ``"rk44"`` or ``"generalized_alpha"`` (module docstring), or all the integration
        settings as one :class:`vtmodel.integrator_settings.IntegratorSettings` (then ``tolerance``,
        ``step_angle``, ``step_fraction``, ``output_angle``, ``max_steps`` and ``exudyn_settings`` stay at their
        defaults: they are its fields).
    step_angle : float, optional
        Cam angle per (largest) time step [rad].  Default: the contact law's
        ``default_step_angle`` (0.1 deg for the transient EHL law) or 1 deg; the step is
        also capped by the stiffest chain mode (module docstring), which decides for the
        ``hertz`` law.
    output_angle : float, optional
        Cam angle between output samples [rad] (default 0.1 deg).
    start_angle : float
        Cam angle at t = 0 [rad from the nose] (default -pi: on the base circle).
    tolerance : float
        Relative tolerance of ``"dopri5"`` [-] (default 1e-7).
    solution_file : str or Path, optional
        Write Exudyn's solution file there (for :mod:`vtmodel.replay`), atomically once the run has
        succeeded, with the run id in its header (:mod:`vtmodel.solution_file`).
    separation_threshold : float
        Gap that counts as a separation in the event detection [m] (default 1 um; kinds and
        definitions: :mod:`vtmodel.separations`).
    float_threshold : float
        Lead of the valve over its kinematic lift that counts as valve float [m] (default 0.15 mm,
        2.5 % of the default lift; :class:`vtmodel.separations.SeparationThresholds`, whose other
        fields keep their defaults).
    initial_coordinates, initial_velocities : array_like, optional
        Referred chain coordinates [m] / velocities [m/s] at t = 0 (default: at rest).
    gravity : float
        Gravitational acceleration [m/s^2] on the chain masses (orientation: see
        :func:`vtmodel.chain.build_chain_model`); 0 neglects the weights.
    bore_damping : float, optional
        Viscous coefficient of the oil in the tappet bore [N s/m] (default: Petroff's estimate,
        :func:`vtmodel.chain.build_chain_model`); 0 removes it.
    exudyn_settings : dict, optional
        Overrides of Exudyn's ``SimulationSettings.timeIntegration`` by dotted name, e.g.
        ``{"minimumStepSize": 1e-8, "discontinuous.iterationTolerance": 1.0}`` (to reproduce
        Exudyn's defaults); unknown names raise ParameterError.
    max_steps : int, optional
        Stop with SimulationError after this many accepted steps (a guard against an
        integrator crawling at its minimum step size; default: no limit on accepted steps).
        A run may plan at most max(5e5, max_steps) steps (see ``engine_speed_rpm``).
    symbolic_cam : bool, optional
        The cam-tappet element as an Exudyn symbolic (C++) user function with a driven cam
        coordinate (:mod:`vtmodel.symbolic_drive`).  None (default): whenever the law and the
        cam allow it; False: the Python user function calling the law's ``evaluate`` (4-5x
        slower for the dry law); True: demand it (ParameterError if impossible).
    step_fraction : float, optional
        The step bound as a fraction of 1 / omega_max of the stiffest chain mode [-]
        (default 2 for "dopri5", 0.15 for the fixed-step integrators).
    verbose : bool
        Let Exudyn print its progress.

    Returns
    -------
    Results
    """
    request = _validate(params, engine_speed_rpm=engine_speed_rpm, revolutions=revolutions, contact=contact,
                        nodes=nodes, contact_options=contact_options, integrator=integrator, step_angle=step_angle,
                        output_angle=output_angle, start_angle=start_angle, tolerance=tolerance,
                        solution_file=solution_file, separation_threshold=separation_threshold,
                        float_threshold=float_threshold, initial_coordinates=initial_coordinates,
                        initial_velocities=initial_velocities, gravity=gravity, bore_damping=bore_damping,
                        exudyn_settings=exudyn_settings, max_steps=max_steps, symbolic_cam=symbolic_cam,
                        step_fraction=step_fraction, verbose=verbose)
    plan = _plan(request)
    built = _build(request, plan)
    outcome = _run(request, plan, built)
    return _collect(request, plan, built, outcome)


@dataclass
class _Request:
    """The validated arguments of one ``simulate`` call (SI units)."""

    params: object
    engine_speed_rpm: float
    revolutions: float
    contact: object
    options: dict
    integration: IntegratorSettings
    start_angle: float
    solution_file: object
    separation_threshold: float
    float_threshold: float
    initial_coordinates: object
    initial_velocities: object
    gravity: float
    bore_damping: object
    symbolic_cam: bool | None
    verbose: bool


@dataclass
class _Plan:
    """What the run will be: the law, the chain model, the cam drive and the time steps [s]."""

    law: object
    model: object
    initial_coordinates: object
    initial_velocities: object
    table: object
    drive: object
    omega: float
    end_time: float
    omega_max: float
    step_angle: float
    fraction: float
    steps: int
    step: float
    output_period: float


@dataclass
class _Built:
    """The assembled Exudyn system of the run and what records it."""

    mbs: object
    chain: object
    recorder: object
    in_cpp: bool
    run_id: str
    solution: object
    settings: object
    solver_type: object


@dataclass
class _Outcome:
    """What the integration gave: whether it reached its end, its wall time [s], the run's stress observer."""

    success: bool
    wall: float
    stress: StressObserver | None


def _validate(params, *, engine_speed_rpm, revolutions, contact, nodes, contact_options, integrator, step_angle,
              output_angle, start_angle, tolerance, solution_file, separation_threshold, float_threshold,
              initial_coordinates, initial_velocities, gravity, bore_damping, exudyn_settings, max_steps,
              symbolic_cam, step_fraction, verbose) -> _Request:
    """Every argument checked (ParameterError naming the first bad one); nothing is built."""
    params = checks.check_params(params).with_engine_speed(engine_speed_rpm)
    revolutions = check.in_range("revolutions", revolutions, "-", 0.0, 1000.0, low_inclusive=False)
    integration = integrator_settings(integrator, tolerance=tolerance, step_angle=step_angle,
                                      step_fraction=step_fraction, output_angle=output_angle, max_steps=max_steps,
                                      exudyn_settings=exudyn_settings)
    start_angle = check.finite("start_angle", start_angle, "rad")
    separation_threshold = check.positive("separation_threshold", separation_threshold, "m")
    float_threshold = check.positive("float_threshold", float_threshold, "m")
    options = checks.check_options("contact_options", contact_options)
    if nodes is not None:
        options["nodes"] = check.integer("nodes", nodes, "-", 1, 10**6)
    solution_file = checks.check_solution_file(solution_file)
    verbose = check.boolean("verbose", verbose)
    if initial_coordinates is None:
        start_lift = float(params.cam.law.lift(np.array([start_angle]))[0])
        if start_lift > 1e-9:
            raise ParameterError("start_angle", start_angle, "rad",
                                 "on the base circle (cam lift 0), outside the event "
                                 f"[{params.cam.law.theta_open:.4f}, {params.cam.law.theta_close:.4f}] rad",
                                 f"the chain starts at rest; the lift there is {start_lift:.3g} m "
                                 "(or give initial_coordinates)")
    gravity = check.non_negative("gravity", gravity, "m/s^2")
    if symbolic_cam is not None and not isinstance(symbolic_cam, bool):
        raise ParameterError("symbolic_cam", symbolic_cam, "", "None, True or False")
    return _Request(params, float(engine_speed_rpm), revolutions, contact, options, integration, start_angle,
                    solution_file, separation_threshold, float_threshold, initial_coordinates, initial_velocities,
                    gravity, bore_damping, symbolic_cam, verbose)


def _plan(request: _Request) -> _Plan:
    """The contact law, the chain model and the cam drive, and the time steps: the step bound from the law's (or
    the caller's) cam angle and the stiffest chain mode, a whole number of steps over the run."""
    params, integration = request.params, request.integration
    law = make_contact_law(request.contact, params, **request.options)
    step_angle = integration.step_angle
    if step_angle is None:
        step_angle = law.default_step_angle if law.default_step_angle is not None else DEFAULT_STEP_ANGLE
    omega = params.operating_point.cam_speed
    model = build_chain_model(params, request.gravity, request.bore_damping)
    initial_coordinates = checks.check_chain_vector("initial_coordinates", request.initial_coordinates, model.size,
                                                    "m")
    initial_velocities = checks.check_chain_vector("initial_velocities", request.initial_velocities, model.size,
                                                   "m/s")
    table = cam_table(params.cam.law)
    drive = CamDrive(table, omega, request.start_angle, params.cam.base_radius, cam=params.cam.law)
    end_time = request.revolutions * 2.0 * math.pi / omega
    omega_max = model.highest_natural_frequency(law.stiffness_bound())
    fraction = integration.step_fraction
    if fraction is None:
        fraction = STABILITY_FRACTION_ADAPTIVE if integration.method == "dopri5" else STABILITY_FRACTION
    step = min(step_angle / omega, fraction / omega_max)
    steps = max(int(math.ceil(end_time / step - 1e-9)), 1)
    checks.check_step_guard(request.engine_speed_rpm, request.revolutions, steps, step_angle, omega_max, fraction,
                            integration.max_steps)
    step = end_time / steps
    output_period = max(integration.output_angle / omega, step)
    return _Plan(law, model, initial_coordinates, initial_velocities, table, drive, omega, end_time, omega_max,
                 step_angle, fraction, steps, step, output_period)


def _build(request: _Request, plan: _Plan) -> _Built:
    """The Exudyn system: the chain with the cam contact, the recorder (Python post-step hook, or sensors when
    nothing needs Python per step), the solver settings and the solution-file target."""
    import exudyn as exu

    integration, law = request.integration, plan.law
    mbs = exu.SystemContainer().AddSystem()
    chain = add_chain_to_exudyn(mbs, plan.model, law, plan.drive, plan.initial_coordinates, plan.initial_velocities,
                                symbolic_cam=request.symbolic_cam)
    recorder = Recorder(mbs, plan.model, law, plan.drive, chain, plan.output_period)
    recorder.max_steps = integration.max_steps
    # all in C++ when the cam contact is symbolic and the law needs no Python per step or per sample
    in_cpp = chain.cam_node is not None and chain.cam_frictionless and not law.needs_step_hook \
        and not law.result_channels()
    if in_cpp:
        import exudyn.itemInterface as items

        recorder.add_sensors(exu, items)
        if recorder.max_steps is not None:  # else the steps are read from the solver afterwards (no Python per step)
            mbs.SetPostStepUserFunction(recorder.count_step)
    else:
        mbs.SetPostStepUserFunction(recorder.post_step)
    mbs.Assemble()

    run_id = new_run_id()
    solution = SolutionTarget(request.solution_file, run_id) if request.solution_file is not None else None
    settings = exudyn_simulation_settings(exu, integration, plan.end_time, plan.steps, plan.output_period,
                                          solution, max_lift(request.params.cam.law), request.verbose)
    solver_type = {"rk44": exu.DynamicSolverType.RK44, "dopri5": exu.DynamicSolverType.DOPRI5,
                   "generalized_alpha": exu.DynamicSolverType.GeneralizedAlpha}[integration.method]
    return _Built(mbs, chain, recorder, in_cpp, run_id, solution, settings, solver_type)


def _run(request: _Request, plan: _Plan, built: _Built) -> _Outcome:
    """Set the law up and make the run's stress observer of its stored steps, integrate, and finish the law and the
    observer; any failure (KeyboardInterrupt included) aborts both and discards the solution file."""
    law, recorder, solution = plan.law, built.recorder, built.solution
    law.setup(ContactContext(params=request.params, cam_speed=plan.omega, start_time=0.0, end_time=plan.end_time,
                             start_angle=request.start_angle, time_step=plan.step))
    stress = StressObserver.for_law(law)   # None: the law stores no steps whose stress is mapped
    if stress is not None:
        law.stress_observer = stress
        recorder.observers.append(stress)
    wall = clock.perf_counter()
    try:
        if not built.in_cpp:
            recorder.record_state(0.0)
        success = built.mbs.SolveDynamic(built.settings, solverType=built.solver_type, storeSolver=True)
        if built.in_cpp:
            if recorder.max_steps is None:
                recorder.read_solver(built.mbs)
            recorder.collect_sensors()
    except SimulationError:
        _abort(law, stress, solution)
        raise
    except RuntimeError as error:  # Exudyn reports solver aborts as RuntimeError
        _abort(law, stress, solution)
        raise SimulationError(f"Exudyn {request.integration.method} aborted: {error}") from error
    except BaseException:  # KeyboardInterrupt and the like
        _abort(law, stress, solution)
        raise
    finally:
        _finish(law, stress, solution)
    return _Outcome(success, clock.perf_counter() - wall, stress)


def _finish(law, stress, solution):
    """After the integration (also a failed one): the law's ``finish``, then the observer's (the last block to its
    worker, the stream closed; nothing after an abort).  If the law's ``finish`` raises (the EHL law's solver
    error), both are aborted and the solution file is discarded."""
    try:
        law.finish()
    except BaseException:
        _abort(law, stress, solution)
        raise
    if stress is not None:
        stress.finish()


def _collect(request: _Request, plan: _Plan, built: _Built, outcome: _Outcome) -> Results:
    """Check the run reached its end, assemble the Results (channels, events, metadata, the law's stored fields
    with the stress observer's summary) and commit the solution file; a failure here aborts the law and the
    observer and discards the file."""
    params, law, chain, recorder, solution = request.params, plan.law, built.chain, built.recorder, built.solution
    success, wall, stress = outcome.success, outcome.wall, outcome.stress
    integration, integrator, end_time = request.integration, request.integration.method, plan.end_time
    try:
        if chain.failure:
            raise SimulationError(chain.failure[0])
        if recorder.failure:
            raise SimulationError(recorder.failure)
        if not success:
            raise SimulationError(f"Exudyn {integrator} did not reach the end time {end_time:g} s "
                                  f"(stopped at {recorder.last_time:g} s)")
        if recorder.last_time < end_time * (1.0 - 1e-9):
            raise SimulationError(f"simulation stopped at t = {recorder.last_time:g} s before {end_time:g} s")
        if recorder.times[-1] < recorder.last_time:
            recorder.record_state(recorder.last_time)
        settings = built.settings.timeIntegration
        statistics = {"wall_time": wall, "steps": int(recorder.steps), "time_step": plan.step,
                      "highest_natural_frequency": plan.omega_max, "end_time": end_time,
                      "cam_contact": "symbolic (C++)" if chain.cam_node is not None else "Python user function",
                      "recording": "Exudyn sensors" if built.in_cpp else "Python post-step hook",
                      "cam_drive_error": None}
        metadata = {
            "engine": params.name,
            "engine_speed_rpm": request.engine_speed_rpm,
            "cam_speed": plan.omega,
            "revolutions": request.revolutions,
            "start_angle": request.start_angle,
            "contact_law": law.describe(),
            "integrator": {"name": integrator, "exudyn_solver": str(built.solver_type), "time_step": plan.step,
                           "steps": plan.steps, "step_angle": plan.step_angle, "output_angle": integration.output_angle,
                           "tolerance": integration.tolerance if integrator == "dopri5" else None,
                           "step_fraction": plan.fraction, "minimum_step_size": settings.minimumStepSize,
                           "discontinuous_iteration_tolerance": settings.discontinuous.iterationTolerance},
            "statistics": statistics,
            "separation_threshold": request.separation_threshold,
            "float_threshold": request.float_threshold,
            "quasi_static_jump_onset_rpm": quasi_static_jump_onset(params, request.gravity),
            "parameters": params.to_dict(),
            "chain": {**chain_description(plan.model),
                      "cam_coordinate": plan.model.size if chain.cam_node is not None else None,
                      "cam_coordinate_note": "the driven cam coordinate (symbolic cam contact) follows the bodies' "
                                             "coordinates in Exudyn's solution file"},
            "geometry": replay_geometry(params, plan.table),
            "run_id": built.run_id,
            "solution_file": None,  # the file name and its SHA-256 once the complete file is in place
            "solution_sha256": None,
            "versions": package_versions(),
            "git_revision": git_revision(),
            "units_note": "SI: m, s, kg, N, rad",
        }
        results = recorder.results(params, metadata, request.separation_threshold, request.float_threshold)
        if chain.cam_node is not None:
            # the driven cam coordinate against the cam lift at every sample
            drive_error = float(np.max(np.abs(np.asarray(recorder.cam_lift) - results.cam_lift)))
            allowed = CAM_DRIVE_TOLERANCE * (1.0 if integrator == "dopri5" else 10.0)
            if not drive_error <= allowed:
                raise SimulationError(f"the driven cam coordinate left the cam lift by {drive_error:.3g} m (allowed "
                                      f"{allowed:g} m with {integrator}): tighten the tolerance or the step")
            results.metadata["statistics"]["cam_drive_error"] = drive_error
        if stress is not None:
            stress.summary()   # waits for the worker: the stress of the stored steps, which stored_fields gives
        results.attach_fields(*law.stored_fields())  # distributions the law kept (EHL fields, stress summary)
        if solution is not None:
            results.metadata.update(solution.commit())
        return results
    except BaseException:
        _abort(law, stress, solution)
        raise


def _abort(law, stress=None, solution=None):
    """A failed run: the temporary solution file goes, the stress observer ends its worker
    (:meth:`~vtmodel.laws.stress_stream.StressObserver.abort`) and the law what it started
    (:meth:`~vtmodel.laws.base.CamContactLaw.abort`).  Safe to call more than once."""
    if solution is not None:
        solution.discard()
    if stress is not None:
        stress.abort()
    law.abort()
