"""Analyses of speed sweeps: float onset, seating velocity, friction loss and minimum film vs engine speed.

Each case of a sweep is reduced on its worker to a few scalar metrics by
:func:`summarize_results` (stored in the case record and the sweep index);
everything here reads those summaries, never a live simulation.

* :func:`find_float_onset` -- the lowest engine speed at which the chain
  separates (valve jump / float): a coarse bracketing scan, then parallel
  k-section (with ``k`` workers a bracket shrinks by ``k + 1`` per round) until
  the bracket is narrower than the tolerance.  It assumes that separation, once
  it starts, persists at higher speeds; a no-separation window narrower than the
  coarse scan step above the onset can go unseen.
* :func:`speed_curves`, :func:`plot_sweep` -- seating velocity, friction energy
  per revolution and mean friction torque, minimum film thickness and
  separation angle against speed, one curve per design.

Metrics that a contact model cannot give (the film of ``contact="hertz"``, the
friction of a run without a friction force) are absent from the summary and
listed with the reason under ``"unavailable"``; no NaN is ever stored.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np

from contact import validation as check
from contact.errors import ParameterError, SimulationError

TWO_PI = 2.0 * math.pi
#: Event kinds (``vtmodel.results.EVENT_KINDS``) that mean the chain has lost control of the valve (jump / float).
FLOAT_KINDS = ("cam_tappet_jump", "valve_float")
#: Smallest gap [m] of a separation that counts as jump / float in the onset search.  Contact chatter at the
#: lash take-up and the seat, which the penalty contacts produce at every speed, opens gaps of the order of the
#: lash (tip bounces up to 0.25 mm and cam gaps up to 0.14 mm in the gx160_ohv chain up to 6000 rpm, 1 revolution);
#: a jump of the tappet off the cam opens millimetres (4 mm at 7000 rpm).  0.5 mm, about 8 % of the gx160_ohv lift,
#: separates the two.
FLOAT_MIN_GAP = 0.5e-3
REQUIRED_ARRAYS = ("time", "cam_angle", "valve_lift", "valve_velocity", "seat_force", "cam_contact_force")


# --- one case -> scalar metrics ------------------------------------------------------------------------------


def _array(results, name: str, required: bool):
    value = getattr(results, name, None)
    if value is None:
        if required:
            raise SimulationError(f"results have no array {name!r}; a sweep needs {', '.join(REQUIRED_ARRAYS)}")
        return None
    array = np.asarray(value, dtype=float)
    if array.ndim != 1:
        raise SimulationError(f"results.{name} has shape {array.shape}; expected a 1-D array")
    bad = ~np.isfinite(array)
    if bad.any():
        index = int(np.flatnonzero(bad)[0])
        raise SimulationError(f"results.{name} is not finite at sample {index} ({array[index]!r})")
    return array


def _event_dict(event) -> dict:
    get = event.get if isinstance(event, Mapping) else lambda name: getattr(event, name, None)
    out = {"kind": str(get("kind"))}
    for name in ("start_angle", "end_angle", "max_gap"):
        value = get(name)
        out[name] = float(value) if value is not None and math.isfinite(float(value)) else None
    return out


def summarize_results(results, *, params, engine_speed_rpm: float) -> dict:
    """Scalar metrics of one simulation (JSON-safe, SI units, no NaN).

    Parameters
    ----------
    results : Results
        Output of ``vtmodel.simulate``: 1-D arrays ``time`` [s], ``cam_angle`` [rad], ``valve_lift`` [m],
        ``valve_velocity`` [m/s], ``seat_force`` [N], ``cam_contact_force`` [N], optionally ``tappet_lift`` [m],
        ``friction_force`` or ``cam_friction_force`` [N], ``friction_power`` [W], ``film_thickness_min``,
        ``film_thickness_central`` [m], ``pressure_max`` [Pa], ``lambda_min`` [-],
        and the list ``events`` (``kind``, ``start_angle``, ``end_angle`` [rad], ``max_gap`` [m]).
    params : EngineParameters
        The parameters of the run (cam law and base radius give the sliding speed).
    engine_speed_rpm : float
        Crankshaft speed [rpm].

    Returns
    -------
    dict
        ``engine_speed_rpm`` [rpm], ``cam_speed`` [rad/s], ``revolutions_analysed`` [-] (the last camshaft
        revolution of the run, or the whole run if shorter), ``valve_lift_max``, ``tappet_lift_max`` [m],
        ``cam_contact_force_max``, ``seat_force_max`` [N]; ``seat_impacts`` [-] (landings: the valve lift crosses 0
        downward), ``seating_velocity`` (closing speed at the first landing of the window, interpolated, as
        ``Results.seating_velocities``) and ``seating_velocity_max`` [m/s]; ``events`` (kind, start/end angle
        [rad], max_gap [m]), ``event_counts``, ``separation_angle`` (total per kind [rad]) and
        ``separation_max_gap`` (per kind [m]).  With a non-zero friction force (``friction_force``, else
        ``cam_friction_force``): ``friction_energy`` [J] over the analysed window (the time integral of
        ``|friction_power|`` if the contact law gives it, else of ``|F_f u_s|`` with u_s = omega (rb + s) the
        sliding speed of a flat follower; ``friction_power_source`` says which), and if the window is a whole
        revolution ``friction_energy_per_revolution`` [J] and ``mean_friction_torque`` [N m] (that energy over
        2 pi, the mean friction part of the camshaft torque); ``friction_force_max`` [N], ``friction_channel``.
        With EHL: ``film_thickness_min`` [m] and its ``film_thickness_min_angle`` [rad],
        ``film_thickness_central_min`` [m] and ``lambda_min`` [-] (film over roughness), all over the samples
        where ``ehl_active`` is 1 if the results have that channel; ``pressure_max`` [Pa].
        ``unavailable`` maps each missing metric to the reason.

    Raises
    ------
    SimulationError
        A required array is missing or not finite.
    """
    from .cam import flat_follower_kinematics

    speed = check.in_range("engine_speed_rpm", engine_speed_rpm, "rpm", 0.0, 30000.0, low_inclusive=False)
    cam_speed = speed * math.pi / 60.0
    arrays = {name: _array(results, name, True) for name in REQUIRED_ARRAYS}
    for name in ("tappet_lift", "friction_force", "cam_friction_force", "friction_power", "film_thickness_min",
                 "film_thickness_central", "pressure_max", "lambda_min", "ehl_active"):
        arrays[name] = _array(results, name, False)
    time, angle = arrays["time"], arrays["cam_angle"]
    if time.size < 3 or any(a is not None and a.size != time.size for a in arrays.values()):
        raise SimulationError(f"results arrays must share one length >= 3 (time has {time.size})")
    span = float(angle[-1] - angle[0])
    if not span > 0.0:
        raise SimulationError(f"results.cam_angle does not advance (span {span!r} rad)")
    whole = span >= TWO_PI * (1.0 - 1e-9)  # at least one camshaft revolution (up to rounding of the last sample)
    exact = angle >= angle[-1] - TWO_PI * (1.0 + 1e-9) if whole else np.ones(angle.size, dtype=bool)
    window = exact.copy()
    window[max(int(np.flatnonzero(exact)[0]) - 1, 0)] = True  # the sample before, so transitions at the edge count
    revolutions = min(span, TWO_PI) / TWO_PI
    unavailable = {}
    summary = {"engine_speed_rpm": speed, "cam_speed": cam_speed, "revolutions_analysed": revolutions,
               "samples": int(time.size)}

    summary["valve_lift_max"] = float(arrays["valve_lift"][window].max())
    if arrays["tappet_lift"] is not None:
        summary["tappet_lift_max"] = float(arrays["tappet_lift"][window].max())
    summary["cam_contact_force_max"] = float(arrays["cam_contact_force"][window].max())

    lift, velocity = arrays["valve_lift"][window], arrays["valve_velocity"][window]
    summary["seat_force_max"] = float(arrays["seat_force"][window].max())
    landings = np.flatnonzero((lift[:-1] > 0.0) & (lift[1:] <= 0.0))
    summary["seat_impacts"] = int(landings.size)
    if landings.size:
        weight = lift[landings] / (lift[landings] - lift[landings + 1])
        speeds = np.abs(velocity[landings] + weight * (velocity[landings + 1] - velocity[landings]))
        summary["seating_velocity"] = float(speeds[0])
        summary["seating_velocity_max"] = float(speeds.max())
    else:
        reason = "the valve does not land on its seat in the analysed window"
        unavailable["seating_velocity"] = unavailable["seating_velocity_max"] = reason

    events = [_event_dict(e) for e in (getattr(results, "events", None) or [])]
    summary["events"] = events
    counts, separation, gaps = {}, {}, {}
    for event in events:
        counts[event["kind"]] = counts.get(event["kind"], 0) + 1
        if event["max_gap"] is not None:
            gaps[event["kind"]] = max(gaps.get(event["kind"], 0.0), event["max_gap"])
        if event["start_angle"] is not None and event["end_angle"] is not None:
            separation[event["kind"]] = separation.get(event["kind"], 0.0) + abs(event["end_angle"]
                                                                                 - event["start_angle"])
    summary["event_counts"] = counts
    summary["separation_angle"] = separation
    summary["separation_max_gap"] = gaps

    friction, friction_channel = arrays["friction_force"], "friction_force"
    if friction is None:
        friction, friction_channel = arrays["cam_friction_force"], "cam_friction_force"
    names = ("friction_energy", "friction_energy_per_revolution", "mean_friction_torque", "friction_force_max")
    if friction is None:
        for name in names:
            unavailable[name] = "results have no friction_force or cam_friction_force"
    elif not np.any(friction[window]):
        for name in names:
            unavailable[name] = f"{friction_channel} is zero throughout: the contact law is frictionless"
    else:
        summary["friction_channel"] = friction_channel
        if arrays["friction_power"] is not None:
            power = np.abs(arrays["friction_power"])
            summary["friction_power_source"] = "friction_power"
        else:
            sliding = flat_follower_kinematics(params.cam.law, angle, params.cam.base_radius, cam_speed,
                                               check_undercut=False).sliding_speed
            power = np.abs(friction * sliding)
            summary["friction_power_source"] = f"|{friction_channel}| x omega (rb + s)"
        t, p = time[exact], power[exact]
        energy = float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(t)))
        summary["friction_energy"] = energy
        if whole:
            summary["friction_energy_per_revolution"] = energy
            summary["mean_friction_torque"] = energy / TWO_PI
        else:
            reason = f"the run covers {revolutions:.3f} camshaft revolutions; per-revolution values need a whole one"
            unavailable["friction_energy_per_revolution"] = unavailable["mean_friction_torque"] = reason
        summary["friction_force_max"] = float(np.abs(friction[window]).max())

    film = arrays["film_thickness_min"]
    film_names = ("film_thickness_min", "film_thickness_min_angle", "film_thickness_central_min", "lambda_min")
    lubricated = window.copy()
    if arrays["ehl_active"] is not None:  # film channels mean nothing where the EHL solver is idle (0 there)
        lubricated &= arrays["ehl_active"] > 0.5
    if film is None:
        for name in film_names:
            unavailable[name] = "results have no film thickness (contact='hertz' is dry)"
    elif not lubricated.any():
        for name in film_names:
            unavailable[name] = "the EHL solver is never active in the analysed window (ehl_active = 0)"
    else:
        index = int(np.argmin(np.where(lubricated, film, np.inf)))
        summary["film_thickness_min"] = float(film[index])
        summary["film_thickness_min_angle"] = float(angle[index])
        for name, source in (("film_thickness_central_min", "film_thickness_central"), ("lambda_min", "lambda_min")):
            if arrays[source] is not None:
                summary[name] = float(arrays[source][lubricated].min())
            else:
                unavailable[name] = f"results have no {source}"
    if arrays["pressure_max"] is not None:
        summary["pressure_max"] = float(arrays["pressure_max"][window].max())
    else:
        unavailable["pressure_max"] = "results have no pressure_max"
    summary["unavailable"] = unavailable
    return summary


def separates(summary: Mapping, kinds: Sequence[str] = FLOAT_KINDS, min_gap: float = 0.0) -> bool:
    """True if the case has an event of one of ``kinds`` whose largest gap is at least ``min_gap`` [m].

    Parameters
    ----------
    summary : mapping
        A case summary (:func:`summarize_results`).
    kinds : sequence of str
        Event kinds that count (default :data:`FLOAT_KINDS`: valve jump or float).
    min_gap : float
        Smallest separation that counts [m], >= 0 (0: every event; events without a gap then count too).
    """
    min_gap = check.non_negative("min_gap", min_gap, "m")
    for event in summary.get("events") or ():
        if event["kind"] in kinds:
            gap = event.get("max_gap")
            if (gap is None and min_gap == 0.0) or (gap is not None and gap >= min_gap):
                return True
    return False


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
        Highest speed seen without and lowest speed seen with separation [rpm].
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

    def __str__(self) -> str:
        if self.status == "bracketed":
            return (f"float onset {self.speed_rpm:.1f} rpm (between {self.lower_rpm:.1f} and {self.upper_rpm:.1f} "
                    f"rpm; {', '.join(self.kinds)} with gaps >= {self.min_gap * 1e3:g} mm; "
                    f"{len(self.evaluations)} runs)")
        if self.status == "above_range":
            return f"no separation ({', '.join(self.kinds)}) up to {self.lower_rpm:.1f} rpm"
        return f"separation ({', '.join(self.kinds)}) already at {self.upper_rpm:.1f} rpm"


def find_float_onset(scenario: str, low_rpm: float, high_rpm: float, results_dir, *,
                     overrides: Mapping | None = None, contact: str = "hertz", settings: Mapping | None = None,
                     tolerance_rpm: float = 10.0, bracket_points: int | None = None,
                     kinds: Sequence[str] = FLOAT_KINDS, min_gap: float = FLOAT_MIN_GAP,
                     simulate: Callable | None = None, scheduler=None, n_workers: int | None = None,
                     progress: bool = False, shared_filesystem: bool = True) -> FloatOnset:
    """The valve jump / float onset speed by a bracketing scan and parallel bisection.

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
        Speeds of the first, evenly spaced scan, including both ends (default ``max(5, 2 workers + 1)``), >= 2.
    kinds : sequence of str
        Event kinds that count as separation (default :data:`FLOAT_KINDS`).
    min_gap : float
        Smallest gap that counts as separation [m] (default :data:`FLOAT_MIN_GAP`; 0 counts every event).
    simulate, scheduler, n_workers, progress, shared_filesystem
        As in :func:`vtmodel.sweep.run_sweep`; one cluster serves every round.

    Returns
    -------
    FloatOnset

    Raises
    ------
    SimulationError
        A run failed (its error is in its record), so the bracket cannot be trusted.
    """
    from . import sweep

    low = check.in_range("low_rpm", low_rpm, "rpm", 0.0, 30000.0, low_inclusive=False)
    high = check.in_range("high_rpm", high_rpm, "rpm", 0.0, 30000.0, low_inclusive=False)
    if not high > low:
        raise ParameterError("high_rpm", high_rpm, "rpm", f"> low_rpm = {low:g}")
    tolerance = check.in_range("tolerance_rpm", tolerance_rpm, "rpm", 0.01, high - low)  # speeds kept to 1e-6 rpm
    kinds = tuple(kinds)
    if not kinds:
        raise ParameterError("kinds", kinds, "", "at least one event kind")
    min_gap = check.non_negative("min_gap", min_gap, "m")
    sweep.make_cases(scenario, [low], [dict(overrides or {})], contact=contact, settings=settings)  # validate
    seen = {}

    def evaluate(speeds, client, label):
        speeds = [round(float(s), 6) for s in speeds if round(float(s), 6) not in seen]
        if not speeds:
            return
        cases = [sweep.Case(scenario, s, overrides=overrides or (), contact=contact, settings=settings)
                 for s in speeds]
        report = sweep.run_sweep(cases, results_dir, simulate=simulate, scheduler=client if client is not None
                                 else sweep.SYNCHRONOUS, progress=progress, shared_filesystem=shared_filesystem,
                                 metadata={"analysis": "float onset", "scenario": scenario}, progress_label=label)
        for case in cases:
            record = report.records[case.key]
            if record["status"] != sweep.STATUS_OK:
                error = record["error"] or {}
                raise SimulationError(f"float-onset run {case.label} failed: {error.get('type')}: "
                                      f"{error.get('message')} (record {sweep.record_path(results_dir, case.key)})")
            seen[case.engine_speed_rpm] = separates(record["summary"], kinds, min_gap)

    with sweep.open_client(scheduler, n_workers=n_workers) as client:
        workers = sweep.worker_count(client)
        points = bracket_points if bracket_points is not None else max(5, 2 * workers + 1)
        points = int(check.in_range("bracket_points", points, "-", 2, 10000))
        evaluate(np.linspace(low, high, points), client, "float onset: bracketing")
        rounds = 1
        grid = sorted(seen)
        flags = [seen[s] for s in grid]
        if not any(flags):
            return FloatOnset("above_range", high, None, None, tolerance, tuple((s, seen[s]) for s in grid), kinds,
                              min_gap, rounds)
        first = flags.index(True)
        if first == 0:
            return FloatOnset("below_range", None, low, None, tolerance, tuple((s, seen[s]) for s in grid), kinds,
                              min_gap, rounds)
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
    evaluations = tuple((s, seen[s]) for s in sorted(seen))
    return FloatOnset("bracketed", lower, upper, 0.5 * (lower + upper), tolerance, evaluations, kinds, min_gap,
                      rounds)


# --- speed curves --------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class SpeedCurve:
    """The successful cases of one design, sorted by engine speed.

    Attributes
    ----------
    design_key : str
    label : str
    speeds_rpm : numpy.ndarray
        Engine speeds [rpm].
    summaries : tuple of dict
        The summary of each case (see :func:`summarize_results`).
    """

    design_key: str
    label: str
    speeds_rpm: np.ndarray
    summaries: tuple

    def values(self, metric: str):
        """``(speeds_rpm, values)`` of the cases that have ``metric`` (a summary key) [rpm, SI]."""
        pairs = [(s, m[metric]) for s, m in zip(self.speeds_rpm, self.summaries, strict=True)
                 if m.get(metric) is not None]
        if not pairs:
            return np.empty(0), np.empty(0)
        speeds, values = zip(*pairs, strict=True)
        return np.asarray(speeds, dtype=float), np.asarray(values, dtype=float)

    def separation_angle(self, kinds: Sequence[str] = FLOAT_KINDS, min_gap: float = 0.0):
        """``(speeds_rpm, angle)``: cam angle covered by events of ``kinds`` whose gap reaches ``min_gap`` [m], per
        case [rpm, rad]; overlapping events (a jump and the float it causes) count once."""
        min_gap = check.non_negative("min_gap", min_gap, "m")
        angles = []
        for summary in self.summaries:
            intervals = sorted(
                (min(e["start_angle"], e["end_angle"]), max(e["start_angle"], e["end_angle"]))
                for e in summary.get("events") or ()
                if e["kind"] in kinds and e["start_angle"] is not None and e["end_angle"] is not None
                and (e.get("max_gap") is None and min_gap == 0.0
                     or e.get("max_gap") is not None and e["max_gap"] >= min_gap))
            total, reach = 0.0, -math.inf
            for start, end in intervals:  # length of the union of the intervals
                if end > reach:
                    total += end - max(start, reach)
                    reach = end
            angles.append(total)
        return np.asarray(self.speeds_rpm, dtype=float), np.asarray(angles, dtype=float)

    def max_gap(self, kinds: Sequence[str] = FLOAT_KINDS):
        """``(speeds_rpm, gap)``: largest separation gap of ``kinds`` per case, 0 without one [rpm, m]."""
        gaps = [max([(m.get("separation_max_gap") or {}).get(k, 0.0) for k in kinds] + [0.0])
                for m in self.summaries]
        return np.asarray(self.speeds_rpm, dtype=float), np.asarray(gaps, dtype=float)


def _records_of(source) -> list:
    from . import sweep

    if isinstance(source, sweep.SweepReport):
        return list(source.records.values())
    if isinstance(source, (str, Path)):
        path = Path(source)
        if (path / sweep.INDEX_NAME).is_file():
            return list(sweep.read_index(path)["cases"].values())
        raise ParameterError("results_dir", str(source), "", f"a sweep results folder with {sweep.INDEX_NAME}")
    if isinstance(source, Iterable):
        return list(source)
    raise ParameterError("source", source, "", "a results folder, a SweepReport or an iterable of records")


def speed_curves(source) -> list:
    """One :class:`SpeedCurve` per design from a results folder, a ``SweepReport`` or records (``ok`` only)."""
    from . import sweep

    groups = {}
    for record in _records_of(source):
        if record.get("status") != sweep.STATUS_OK:
            continue
        case = sweep.Case.from_dict(record["case"])
        groups.setdefault(case.design_key, (case.design_label, []))[1].append(record["summary"])
    curves = []
    for key, (label, summaries) in groups.items():
        summaries.sort(key=lambda m: m["engine_speed_rpm"])
        curves.append(SpeedCurve(key, label, np.array([m["engine_speed_rpm"] for m in summaries]),
                                 tuple(summaries)))
    curves.sort(key=lambda c: c.label)
    return curves


def summary_table(curves: Sequence[SpeedCurve], kinds: Sequence[str] = FLOAT_KINDS,
                  min_gap: float = FLOAT_MIN_GAP) -> str:
    """A plain-text table: speed, separation (``kinds`` with a gap >= ``min_gap`` [m]), seating velocity [m/s],
    friction energy per revolution [mJ] and mean torque [N m], minimum film [um]."""
    columns = (("rpm", None, 1.0, "{:8.0f}"), ("sep", None, 1.0, "{:>4s}"),
               ("v_seat[m/s]", "seating_velocity", 1.0, "{:12.3f}"),
               ("E_f/rev[mJ]", "friction_energy_per_revolution", 1e3, "{:12.2f}"),
               ("T_f[N m]", "mean_friction_torque", 1.0, "{:10.4f}"),
               ("h_min[um]", "film_thickness_min", 1e6, "{:10.3f}"))
    lines = []
    for curve in curves:
        lines.append(curve.label)
        lines.append(" ".join(f"{name:>{len(fmt.format(0.0) if 's' not in fmt else fmt.format('')) }}"
                              for name, _, _, fmt in columns))
        for speed, summary in zip(curve.speeds_rpm, curve.summaries, strict=True):
            cells = []
            for name, metric, scale, fmt in columns:
                if name == "rpm":
                    cells.append(fmt.format(speed))
                elif name == "sep":
                    cells.append(fmt.format("yes" if separates(summary, kinds, min_gap) else "no"))
                elif summary.get(metric) is None:
                    cells.append(f"{'-':>{len(fmt.format(0.0))}}")
                else:
                    cells.append(fmt.format(summary[metric] * scale))
            lines.append(" ".join(cells))
    return "\n".join(lines)


# --- plots (matplotlib Figure + Agg canvas: no pyplot state) -------------------------------------------------


def _figure(rows: int = 1):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(7.0, 3.2 * rows), layout="constrained")
    FigureCanvasAgg(figure)
    return figure, [figure.add_subplot(rows, 1, i + 1) for i in range(rows)]


def _plot_metric(ax, curves, metric, scale, ylabel) -> bool:
    drawn = False
    for curve in curves:
        speeds, values = curve.values(metric)
        if speeds.size:
            ax.plot(speeds, values * scale, marker="o", ms=3, label=curve.label)
            drawn = True
    ax.set_xlabel("engine speed [rpm]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    return drawn


def _mark_onset(ax, onset: FloatOnset | None):
    if onset is not None and onset.status == "bracketed":
        ax.axvspan(onset.lower_rpm, onset.upper_rpm, color="tab:red", alpha=0.25)
        ax.axvline(onset.speed_rpm, color="tab:red", lw=1, ls="--", label=f"float onset {onset.speed_rpm:.0f} rpm")


def plot_sweep(source, out_dir, *, onset: FloatOnset | None = None, kinds: Sequence[str] = FLOAT_KINDS,
               min_gap: float = FLOAT_MIN_GAP) -> list:
    """Write the sweep figures as PNG files; a figure whose metric no case has is skipped.

    Parameters
    ----------
    source : str, Path, SweepReport or records
        The sweep (see :func:`speed_curves`).
    out_dir : str or Path
        Folder for ``seating_velocity.png``, ``friction.png``, ``film_thickness.png``, ``separation.png``.
    onset : FloatOnset, optional
        Drawn as a band on the separation and seating plots.
    kinds : sequence of str
        Event kinds counted as separation.
    min_gap : float
        Smallest gap that counts as separation in the separation-angle plot [m].

    Returns
    -------
    list of Path
        The files written.
    """
    curves = speed_curves(source)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []

    def save(figure, name, ax):
        handles, _ = ax.get_legend_handles_labels()
        if handles:
            ax.legend(fontsize=7)
        path = out_dir / name
        figure.savefig(path, dpi=120)
        written.append(path)

    figure, (ax,) = _figure()
    if _plot_metric(ax, curves, "seating_velocity", 1.0, "seating velocity [m/s]"):
        _mark_onset(ax, onset)
        ax.set_title("Valve seating velocity vs engine speed")
        save(figure, "seating_velocity.png", ax)

    figure, (top, bottom) = _figure(2)
    if _plot_metric(top, curves, "friction_energy_per_revolution", 1e3, "friction energy / cam rev [mJ]"):
        _plot_metric(bottom, curves, "mean_friction_torque", 1.0, "mean friction torque [N m]")
        top.set_title("Cam-tappet friction loss vs engine speed")
        save(figure, "friction.png", top)

    figure, (ax,) = _figure()
    if _plot_metric(ax, curves, "film_thickness_min", 1e6, "minimum film thickness [um]"):
        ax.set_title("Minimum cam-tappet film thickness vs engine speed")
        save(figure, "film_thickness.png", ax)

    figure, (top, bottom) = _figure(2)
    if curves:
        for curve in curves:
            speeds, angles = curve.separation_angle(kinds, min_gap)
            top.plot(speeds, np.degrees(angles), marker="o", ms=3, label=curve.label)
            speeds, gaps = curve.max_gap(kinds)
            bottom.plot(speeds, gaps * 1e3, marker="o", ms=3, label=curve.label)
        bottom.axhline(min_gap * 1e3, color="0.4", lw=1, ls=":", label=f"float threshold {min_gap * 1e3:g} mm")
        for ax in (top, bottom):
            _mark_onset(ax, onset)
            ax.set_xlabel("engine speed [rpm]")
            ax.grid(True, alpha=0.3)
        top.set_ylabel("separation [cam deg]")
        bottom.set_ylabel("largest gap [mm]")
        top.set_title(f"Valve jump / float ({', '.join(kinds)}) vs engine speed")
        bottom.legend(fontsize=7)
        save(figure, "separation.png", top)
    return written
