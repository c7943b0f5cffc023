"""The follower jump / valve float onset speed of an engine, by bracketing and parallel k-section on speed.

:func:`find_float_onset` runs cases through :func:`vtmodel.sweep.run.run_sweep` and reads their summaries
(:func:`vtmodel.sweep.summary.summarize_results`): ``strategy="quick"`` brackets outwards from the quasi-static
jump onset estimate, ``"full"`` from a coarse scan; then parallel k-section (with ``k`` workers a bracket shrinks
by ``k + 1`` per round) until the bracket is narrower than the tolerance.

With the massless spring (``elements = 0``) loss of control is monotonic in speed: once it starts it persists at
higher speeds, and a bracket between a controlled and a lost speed holds the lowest onset.  A spring of coil masses
(``elements >= 2``, :mod:`vtmodel.spring`) surges: its retainer force swings with the cam harmonic that is nearest
a surge resonance, so control can be lost in a band of speed, held again above it and lost for good higher up
(physics.md section 9; the default engine with 10 coil masses loses it at 6525-6600 rpm, holds it at 6625-6700
and loses it from 6725 rpm).  Such bands are searched for on a grid fine enough to resolve them
(:func:`surge_scan_step`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from contact import validation as check
from contact.errors import ParameterError, SimulationError

from ..separations import quasi_static_jump_onset
from ..spring import surge_frequencies
from .cases import STATUS_OK, SYNCHRONOUS, Case, make_cases
from .run import open_client, record_path, run_sweep, worker_count
from .summary import FLOAT_KINDS, FLOAT_MIN_GAP, TWO_PI, separates

__all__ = ["QUICK_END_MARGIN", "SURGE_SCAN_DIVISIONS", "FloatOnset", "find_float_onset", "surge_scan_step"]

#: Cam angle past the nose [rad] up to which a quick onset run integrates: the valve has closed (+72 deg for
#: the default engine) and any jump or float, which starts while the cam lifts the valve, has reached its gap.
QUICK_END_MARGIN = math.radians(25.0)

#: Scan steps per speed interval between neighbouring cam harmonic orders that excite the first surge mode [-]
#: (:func:`surge_scan_step`).  The default engine's lowest loss-of-control bands with coil masses are 75-175 rpm
#: wide, a tenth to a quarter of that interval (N = 2, 4, 10, scanned every 25 rpm; docs/decisions.md), so steps of a
#: sixteenth (42-47 rpm there) put at least one speed in each.
SURGE_SCAN_DIVISIONS = 16

#: Consecutive speeds of the quick surge walk without any separation (an event of the searched kinds, of any gap)
#: that end it [-].
SURGE_QUIET_STEPS = 2


# --- float onset ---------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class FloatOnset:
    """The lowest engine speed with separation, bracketed.

    Attributes
    ----------
    status : str
        ``"bracketed"`` (the onset lies in ``[lower_rpm, upper_rpm]``), ``"above_range"`` (no separation up to
        the top of the range; ``lower_rpm`` = top) or ``"below_range"`` (separation already at the bottom;
        ``upper_rpm`` = bottom).
    lower_rpm, upper_rpm : float or None
        Lowest speed seen with separation [rpm] (``upper_rpm``) and the highest speed seen without it below that
        (``lower_rpm``); speeds above the bracket may be without separation again (a spring of coil masses).
    speed_rpm : float or None
        Midpoint of the final bracket [rpm]: within ``tolerance_rpm / 2`` of the onset when bracketed.
    tolerance_rpm : float
        Requested bracket width [rpm].
    evaluations : tuple of (float, bool)
        Every speed evaluated [rpm] and whether it separated, sorted by speed.
    kinds : tuple of str
        Event kinds that counted as separation.
    min_gap : float
        Smallest gap that counted [m].
    rounds : int
        Parallel rounds used (the coarse scan is round 1).
    search : str
        How the bracket was found: ``"monotonic"`` (bracketing that assumes loss of control persists above its
        onset: the massless spring, or ``bracket_points`` given), ``"surge walk"`` (quick search of a spring of
        coil masses: a walk down from a lost speed at :func:`surge_scan_step` steps) or ``"surge scan"`` (full
        search of a spring of coil masses: the whole range at those steps).
    revolutions : float
        Camshaft revolutions the evaluated runs simulate, summed (runs reused from the results folder included;
        as requested by the case settings).
    """

    status: str
    lower_rpm: float | None
    upper_rpm: float | None
    speed_rpm: float | None
    tolerance_rpm: float
    evaluations: tuple
    kinds: tuple
    min_gap: float
    rounds: int
    search: str = "monotonic"
    revolutions: float = 0.0

    def __str__(self) -> str:
        how = "" if self.search == "monotonic" else f"; {self.search} for surge bands"
        if self.status == "bracketed":
            return (f"float onset {self.speed_rpm:.1f} rpm (between {self.lower_rpm:.1f} and {self.upper_rpm:.1f} "
                    f"rpm; {', '.join(self.kinds)} with gaps >= {self.min_gap * 1e3:g} mm; "
                    f"{len(self.evaluations)} runs{how})")
        if self.status == "above_range":
            return f"no separation ({', '.join(self.kinds)}) up to {self.lower_rpm:.1f} rpm{how}"
        return f"separation ({', '.join(self.kinds)}) already at {self.upper_rpm:.1f} rpm{how}"


def find_float_onset(scenario: str, low_rpm: float, high_rpm: float, results_dir, *,
                     overrides: Mapping | None = None, contact: str = "hertz", settings: Mapping | None = None,
                     tolerance_rpm: float = 10.0, bracket_points: int | None = None,
                     kinds: Sequence[str] = FLOAT_KINDS, min_gap: float = FLOAT_MIN_GAP,
                     simulate: Callable | None = None, scheduler=None, n_workers: int | None = None,
                     progress: bool = False, shared_filesystem: bool = True, strategy: str = "quick") -> FloatOnset:
    """The lowest engine speed of loss of control (follower jump / valve float) in the range, bracketed.

    ``strategy="quick"`` (default) reuses what the physics already says: it brackets outwards from the
    quasi-static jump onset estimate (:func:`vtmodel.separations.quasi_static_jump_onset`; the dynamic
    onset of the default engine lies within 1 % of it), in steps that double from 4 tolerances, and it stops each run
    once separation is decided: a jump or float starts while the cam lifts the valve, so a run ends
    :data:`QUICK_END_MARGIN` after the valve event closes (0.78 of a revolution for the default engine,
    from the same settled start on the base circle as a whole revolution, so its decision is the whole
    revolution's).  ``strategy="full"`` scans ``bracket_points`` evenly spaced speeds over the range with
    whole runs first.  Both bisect the bracket to ``tolerance_rpm``; with the same runs they find the same
    bracket (tested).

    **Non-monotonic loss of control.**  A bisection between a controlled and a lost speed finds *an* edge of
    loss of control, the lowest one only if control, once lost, stays lost at higher speeds.  That holds for the
    massless spring (``spring.elements = 0``).  A spring of coil masses (``elements >= 2``) surges, and control
    can be lost in a band of speed and held again above it (the default engine, 10 coil masses: lost at
    6525-6600 rpm, held at 6625-6700, lost from 6725), so a bisection could return the upper edge (6709 rpm)
    instead of the lowest onset (6510 rpm).  For such a spring both strategies search on a grid of
    :func:`surge_scan_step` steps, fine enough to put a speed in each band of the default engine:

    * ``"quick"`` brackets a lost speed as above (or starts at ``high_rpm`` if none is found), then walks
      down from it at those steps, ``workers`` speeds a round, until :data:`SURGE_QUIET_STEPS` consecutive
      speeds show no event of ``kinds`` at all (of any gap: the contact never opened) or ``low_rpm`` is reached,
      and bisects between the lowest lost speed and the walk speed below it.  It assumes no band of loss of
      control lies below a stretch of speed where the contact never opens;
    * ``"full"`` (without ``bracket_points``) scans the whole range at those steps with whole runs and bisects
      the first bracket.

    The result's ``search`` says which was done.  Cost for the default engine with 10 coil masses, 4000-10000 rpm
    to +-20 rpm: quick 20 runs (15.8 simulated revolutions), full 153 whole runs, against 4 and 11 runs for the
    massless spring (docs/decisions.md).  A band narrower than the step can still go unseen (and a
    band of kept control narrower than the step above the onset does not matter: the lowest onset is below it).
    ``bracket_points`` given, the full strategy scans evenly spaced speeds whatever the spring.

    Parameters
    ----------
    scenario : str
        Engine variant (see :class:`vtmodel.sweep.Case`).
    low_rpm, high_rpm : float
        Search range of engine speed [rpm], 0 < low < high <= 30000.
    results_dir : str or Path
        Results folder; every run is an ordinary sweep case there, so a repeated search reuses its runs.
    overrides, contact, settings
        As in :func:`vtmodel.sweep.make_cases`.
    tolerance_rpm : float
        Stop when the bracket is at most this wide [rpm], in [0.01, high_rpm - low_rpm].
    bracket_points : int, optional
        Speeds of the first, evenly spaced scan of ``strategy="full"``, including both ends (default
        ``max(5, 2 workers + 1)``, or the surge grid for a spring of coil masses, see above), >= 2.
    kinds : sequence of str
        Event kinds that count as separation (default :data:`FLOAT_KINDS`).
    min_gap : float
        Smallest gap that counts as separation [m] (default :data:`FLOAT_MIN_GAP`; 0 counts every event).
    simulate, scheduler, n_workers, progress, shared_filesystem
        As in :func:`vtmodel.sweep.run_sweep`; one cluster serves every round.
    strategy : str
        ``"quick"`` (default) or ``"full"`` (see above; ``bracket_points`` applies to ``"full"``).

    Returns
    -------
    FloatOnset
        ``lower_rpm`` is the highest speed seen without loss of control below ``upper_rpm``, the lowest speed
        seen with it.

    Raises
    ------
    SimulationError
        A run failed (its error is in its record), so the bracket cannot be trusted.
    """
    low = check.in_range("low_rpm", low_rpm, "rpm", 0.0, 30000.0, low_inclusive=False)
    high = check.in_range("high_rpm", high_rpm, "rpm", 0.0, 30000.0, low_inclusive=False)
    if not high > low:
        raise ParameterError("high_rpm", high_rpm, "rpm", f"> low_rpm = {low:g}")
    tolerance = check.in_range("tolerance_rpm", tolerance_rpm, "rpm", 0.01, high - low)  # speeds kept to 1e-6 rpm
    kinds = tuple(kinds)
    if not kinds:
        raise ParameterError("kinds", kinds, "", "at least one event kind")
    min_gap = check.non_negative("min_gap", min_gap, "m")
    make_cases(scenario, [low], [dict(overrides or {})], contact=contact, settings=settings)  # validate
    strategy = check.choice("strategy", strategy, ("quick", "full"))
    params = Case(scenario, low, overrides=overrides or (), contact=contact, settings=settings).parameters()
    surging = int(params.spring.elements) >= 2
    if strategy == "quick":
        settings = _quick_settings(params, settings, simulate)
    seen = {}  # speed -> loses control
    opened = {}  # speed -> any jump / float at all (gap > 0)
    per_run = float((settings or {}).get("revolutions", 1.0))

    def evaluate(speeds, client, label):
        speeds = [round(float(s), 6) for s in speeds if round(float(s), 6) not in seen]
        if not speeds:
            return
        cases = [Case(scenario, s, overrides=overrides or (), contact=contact, settings=settings)
                 for s in speeds]
        report = run_sweep(cases, results_dir, simulate=simulate, scheduler=client if client is not None
                                 else SYNCHRONOUS, progress=progress, shared_filesystem=shared_filesystem,
                                 metadata={"analysis": "float onset", "scenario": scenario}, progress_label=label)
        for case in cases:
            record = report.records[case.key]
            if record["status"] != STATUS_OK:
                error = record["error"] or {}
                raise SimulationError(f"float-onset run {case.label} failed: {error.get('type')}: "
                                      f"{error.get('message')} (record {record_path(results_dir, case.key)})")
            seen[case.engine_speed_rpm] = separates(record["summary"], kinds, min_gap)
            opened[case.engine_speed_rpm] = separates(record["summary"], kinds, 0.0)

    def result(status, lower, upper, speed, rounds, search):
        return FloatOnset(status, lower, upper, speed, tolerance, tuple((s, seen[s]) for s in sorted(seen)), kinds,
                          min_gap, rounds, search, round(per_run * len(seen), 6))

    with open_client(scheduler, n_workers=n_workers) as client:
        workers = worker_count(client)
        if strategy == "quick":
            bracket = _bracket_from_estimate(scenario, low, high, tolerance, overrides, settings, seen, evaluate,
                                             client, workers)
            rounds = bracket[2]
            search = "monotonic"
            if surging and bracket[0] is not None:
                search = "surge walk"
                start = bracket[1] if bracket[1] is not None else round(high, 6)
                rounds += _surge_walk(params.spring, low, start, seen, opened, evaluate, client, workers)
                lost = [s for s in seen if seen[s]]
                first = min(lost) if lost else None
                below = [s for s in seen if first is None or s < first]
                bracket = (max(below) if below else None, first)
            if bracket[0] is None or bracket[1] is None:
                status = "below_range" if bracket[0] is None else "above_range"
                return result(status, bracket[0] if bracket[1] is not None else round(high, 6), bracket[1], None,
                              rounds, search)
            lower, upper = bracket[0], bracket[1]
        else:
            search = "monotonic"
            if bracket_points is None and surging:
                search = "surge scan"
                grid = _surge_grid(params.spring, low, high)
            else:
                points = bracket_points if bracket_points is not None else max(5, 2 * workers + 1)
                points = int(check.in_range("bracket_points", points, "-", 2, 10000))
                grid = np.linspace(low, high, points)
            evaluate(grid, client, "float onset: bracketing")
            rounds = 1
            grid = sorted(seen)
            flags = [seen[s] for s in grid]
            if not any(flags):
                return result("above_range", high, None, None, rounds, search)
            first = flags.index(True)
            if first == 0:
                return result("below_range", None, low, None, rounds, search)
            lower, upper = grid[first - 1], grid[first]
        while upper - lower > tolerance:
            interior = list(np.linspace(lower, upper, workers + 2)[1:-1])
            rounds += 1
            evaluate(interior, client, f"float onset: round {rounds}")
            inside = sorted(s for s in seen if lower <= s <= upper)
            for speed in inside:
                if seen[speed]:
                    upper = speed
                    break
                lower = speed
    return result("bracketed", lower, upper, 0.5 * (lower + upper), rounds, search)


def surge_scan_step(spring, speed_rpm: float) -> float:
    """Engine-speed step [rpm] that resolves the surge bands of loss of control of a spring of coil masses.

    The cam's harmonic h (h per camshaft revolution, the camshaft at half the engine speed n) meets the first
    surge mode f_1 (:func:`vtmodel.spring.surge_frequencies`) at n_h = 120 f_1 / h [rpm]; neighbouring orders
    lie n_h / (h + 1) apart, which at speed n is n^2 / (120 f_1 + n).  The step is that interval over
    :data:`SURGE_SCAN_DIVISIONS` (42 rpm at 6500 rpm for the default engine with 10 coil masses, f_1 = 470 Hz).

    Parameters
    ----------
    spring : ValveSpringParameters
        With ``elements >= 2``.
    speed_rpm : float
        Engine (crankshaft) speed [rpm], > 0.
    """
    speed = check.in_range("speed_rpm", speed_rpm, "rpm", 0.0, 30000.0, low_inclusive=False)
    first = float(surge_frequencies(spring, 1)[0])
    return speed * speed / (120.0 * first + speed) / SURGE_SCAN_DIVISIONS


def _surge_grid(spring, low, high):
    """Speeds from ``low`` to ``high`` [rpm], both included, at :func:`surge_scan_step` steps."""
    grid = [low]
    while grid[-1] < high:
        grid.append(min(grid[-1] + surge_scan_step(spring, grid[-1]), high))
    return grid


def _surge_walk(spring, low, start, seen, opened, evaluate, client, workers) -> int:
    """Walk down from ``start`` at :func:`surge_scan_step` steps, ``workers`` speeds a round, until
    :data:`SURGE_QUIET_STEPS` consecutive speeds never open the contact or ``low`` is reached; the rounds used."""
    speed, quiet, rounds = round(start, 6), 0, 0
    low = round(low, 6)
    while quiet < SURGE_QUIET_STEPS and speed > low:
        targets = []
        for _ in range(workers):
            speed = round(max(speed - surge_scan_step(spring, speed), low), 6)
            targets.append(speed)
            if speed <= low:
                break
        evaluate(targets, client, "float onset: surge walk")
        rounds += 1
        for target in targets:
            quiet = 0 if opened[target] else quiet + 1
    return rounds


def _quick_settings(params, settings, simulate):
    """The case settings of a quick onset run: the whole revolutions asked for, the last one cut
    :data:`QUICK_END_MARGIN` after the valve event closes (unless the settings start elsewhere or the
    simulate function takes no ``revolutions``)."""
    import inspect

    settings = dict(settings or {})
    if simulate is None:
        from ..simulation import simulate
    parameters = inspect.signature(simulate).parameters
    accepts = "revolutions" in parameters or any(p.kind is p.VAR_KEYWORD for p in parameters.values())
    if not accepts or "start_angle" in settings or "initial_coordinates" in settings:
        return settings
    revolutions = float(settings.get("revolutions", 1.0))
    whole = max(math.ceil(revolutions - 1e-9) - 1, 0)
    law = params.cam.law
    end = min(float(law.theta_close) + QUICK_END_MARGIN, math.pi)
    settings["revolutions"] = round(min(whole + (end + math.pi) / TWO_PI, revolutions), 6)
    return settings


def _bracket_from_estimate(scenario, low, high, tolerance, overrides, settings, seen, evaluate, client, workers):
    """(lower, upper, rounds): the onset bracketed outwards from the quasi-static estimate (None: off range)."""

    params = Case(scenario, low, overrides=overrides or (), settings=settings).parameters()
    estimate = quasi_static_jump_onset(params)
    start = min(max(estimate if math.isfinite(estimate) else high, low), high)
    step = 4.0 * tolerance
    rounds = 0
    evaluate([start], client, "float onset: at the quasi-static estimate")
    rounds += 1
    going_down = seen[round(float(start), 6)]
    edge = round(float(start), 6)
    while True:
        targets = [edge + (-1.0 if going_down else 1.0) * step * 2.0**k for k in range(workers)]
        targets = [min(max(t, low), high) for t in targets]
        evaluate(targets, client, f"float onset: bracketing {'down' if going_down else 'up'}")
        rounds += 1
        ordered = sorted({round(float(t), 6) for t in targets}, reverse=going_down)
        for speed in ordered:
            if seen[speed] != going_down:
                # the first speed on the other side closes the bracket with the nearest one before it
                near = [s for s in seen if (s > speed if going_down else s < speed) and seen[s] == going_down]
                other = min(near) if going_down else max(near)
                return (speed, other, rounds) if going_down else (other, speed, rounds)
        edge = ordered[-1]
        if edge in (round(low, 6), round(high, 6)):
            return (None, round(low, 6), rounds) if going_down else (round(high, 6), None, rounds)
        step *= 2.0**workers
