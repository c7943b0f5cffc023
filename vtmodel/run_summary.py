"""The summary metrics of a run over a stated window: film, pressure, friction energy and torque, seating.

One definition of each metric, used by the scenario summary (:func:`vtmodel.scenario.summarise`, window ``"run"``)
and by the sweep's case summaries (:func:`vtmodel.sweep.summary.summarize_results`, window ``"last_revolution"``).

Windows
-------
``"run"``
    Every output sample of the run.
``"last_revolution"``
    The samples of the last camshaft revolution (the whole run if it is shorter).  Integrals (friction energy)
    run over exactly these samples; extrema and landings also take the sample just before the window, so a
    transition at its edge counts.

Definitions
-----------
* ``friction_energy`` [J]: trapezoidal rule of ``|friction power|`` over the window's samples.
* ``friction_energy_per_revolution`` [J]: that energy over the camshaft revolutions the window covers.
* ``mean_friction_torque`` [N m]: the energy per revolution over 2 pi, the mean camshaft torque whose work per
  revolution is the friction energy (power balance T omega = P; for a flat follower, sliding speed
  omega (rb + s), it equals the time mean of F_f (rb + s) to round-off).
* ``film_thickness_min`` [m] and its cam angle [rad, unwrapped], ``film_thickness_central_min`` [m],
  ``lambda_min`` [-]: minima over the window's samples where the EHL solves the contact (``ehl_active`` = 1, or
  every sample of a run without that channel).  The films are the lubricant film (positive; the mean gap with the
  average flow model's contact factor), lambda the minimum mean-plane separation over sigma
  (:mod:`vtmodel.laws.ehl`, "Film and separation").
* ``pressure_max`` [Pa]: maximum over the window.
* ``seat_impacts`` [-], ``seating_velocity`` and ``seating_velocity_max`` [m/s]: the landings of the valve in the
  window (:func:`vtmodel.separations.landing_velocities`: negative, closing), the first and the hardest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from contact import validation as check
from contact.errors import SimulationError

from .separations import landing_velocities

__all__ = ["LAST_REVOLUTION", "METRIC_CHANNELS", "RUN", "WINDOWS", "SummaryWindow", "friction_energy",
           "metric_channels", "summary_window", "window_metrics"]

RUN = "run"
LAST_REVOLUTION = "last_revolution"
WINDOWS = (RUN, LAST_REVOLUTION)
TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class SummaryWindow:
    """The samples a summary covers.

    Attributes
    ----------
    name : str
        ``"run"`` or ``"last_revolution"``.
    samples : numpy.ndarray of bool
        The window's samples (integrals run over them).
    extrema : numpy.ndarray of bool
        ``samples`` and, for ``"last_revolution"``, the sample before them (extrema and landings).
    revolutions : float
        Camshaft revolutions the window covers [-] (``"last_revolution"`` of a run of one or more: exactly 1).
    whole : bool
        Whether the run covers at least one whole camshaft revolution (up to the rounding of its last sample).
    """

    name: str
    samples: np.ndarray
    extrema: np.ndarray
    revolutions: float
    whole: bool


def summary_window(cam_angle, window: str) -> SummaryWindow:
    """The window ``window`` (:data:`WINDOWS`) of a run with cam angles ``cam_angle`` [rad, unwrapped, increasing].

    Raises SimulationError if the cam angle does not advance or has fewer than two samples.
    """
    window = check.choice("window", window, WINDOWS)
    angle = np.asarray(cam_angle, dtype=float)
    span = float(angle[-1] - angle[0]) if angle.size >= 2 else 0.0
    if not span > 0.0:
        raise SimulationError(f"results.cam_angle does not advance (span {span!r} rad)")
    whole = span >= TWO_PI * (1.0 - 1e-9)
    if window == RUN:
        everything = np.ones(angle.size, dtype=bool)
        return SummaryWindow(RUN, everything, everything, span / TWO_PI, whole)
    samples = angle >= angle[-1] - TWO_PI * (1.0 + 1e-9) if whole else np.ones(angle.size, dtype=bool)
    extrema = samples.copy()
    extrema[max(int(np.flatnonzero(samples)[0]) - 1, 0)] = True
    return SummaryWindow(LAST_REVOLUTION, samples, extrema, 1.0 if whole else span / TWO_PI, whole)


def friction_energy(time, power, window: SummaryWindow) -> float:
    """Trapezoidal rule of ``|power|`` [W] over the window's samples at ``time`` [s]: the friction energy [J]."""
    t = np.asarray(time, dtype=float)[window.samples]
    p = np.abs(np.asarray(power, dtype=float))[window.samples]
    return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(t)))


#: the channels :func:`window_metrics` reads (those a run lacks are skipped)
METRIC_CHANNELS = ("time", "cam_angle", "valve_lift", "valve_velocity", "friction_power", "film_thickness_min",
                   "film_thickness_central", "lambda_min", "ehl_active", "pressure_max")


def metric_channels(results) -> dict:
    """``{name: array}`` of the :data:`METRIC_CHANNELS` a run (Results or any object with those attributes) has."""
    out = {}
    for name in METRIC_CHANNELS:
        value = getattr(results, name, None)
        if value is not None:
            out[name] = np.asarray(value, dtype=float)
    return out


def window_metrics(channels, window: SummaryWindow, *, friction_power=None) -> dict:
    """The metrics of the module docstring over ``window`` (SI units; a metric the run cannot give is absent).

    Parameters
    ----------
    channels : mapping
        ``{name: 1-D array}`` of a run (:func:`metric_channels`): ``time`` [s], ``cam_angle`` [rad],
        ``valve_lift`` [m], ``valve_velocity`` [m/s]; the film, pressure and friction metrics need
        ``film_thickness_min`` [m], ``pressure_max`` [Pa] and the friction power; a name absent or None is skipped.
    window : SummaryWindow
        From :func:`summary_window`.
    friction_power : array_like, optional
        The friction power [W] per sample (default: ``channels["friction_power"]``, if given).

    Returns
    -------
    dict
        ``seat_impacts``, ``seating_velocity``, ``seating_velocity_max`` (if the valve lands),
        ``friction_energy``, ``friction_energy_per_revolution``, ``mean_friction_torque`` (with a friction power),
        ``film_thickness_min``, ``film_thickness_min_angle``, ``film_index`` (the sample of the minimum),
        ``film_thickness_central_min``, ``lambda_min`` (with a film over EHL-active samples), ``pressure_max``.
    """
    def get(name):
        value = channels.get(name)
        return None if value is None else np.asarray(value, dtype=float)

    time, angle = get("time"), get("cam_angle")
    extrema = window.extrema
    out = {}
    landings = landing_velocities(time[extrema], get("valve_lift")[extrema], get("valve_velocity")[extrema])
    out["seat_impacts"] = int(landings.size)
    if landings.size:
        out["seating_velocity"] = float(landings[0])
        out["seating_velocity_max"] = float(landings.min())
    power = get("friction_power") if friction_power is None else np.asarray(friction_power, dtype=float)
    if power is not None:
        energy = friction_energy(time, power, window)
        out["friction_energy"] = energy
        out["friction_energy_per_revolution"] = energy / window.revolutions
        out["mean_friction_torque"] = out["friction_energy_per_revolution"] / TWO_PI
    film, active = get("film_thickness_min"), get("ehl_active")
    lubricated = extrema if active is None else extrema & (active > 0.5)
    if film is not None and lubricated.any():
        index = int(np.argmin(np.where(lubricated, film, np.inf)))
        out["film_index"] = index
        out["film_thickness_min"] = float(film[index])
        out["film_thickness_min_angle"] = float(angle[index])
        for name, source in (("film_thickness_central_min", "film_thickness_central"), ("lambda_min", "lambda_min")):
            values = get(source)
            if values is not None:
                out[name] = float(values[lubricated].min())
    pressure = get("pressure_max")
    if pressure is not None:
        out["pressure_max"] = float(pressure[extrema].max())
    return out
