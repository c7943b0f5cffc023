"""Results of a valve-train run: plain arrays with units, events and provenance; HDF5 files.

A :class:`Results` holds 1-D SI arrays (one value per output sample) by channel
name, a unit per channel, the list of separation events and a metadata dict
(every parameter, the integrator settings, package versions, git revision).
It never refers to a live Exudyn system; :func:`load_results` reads a file
written by :meth:`Results.save` without importing Exudyn.  Files are written
atomically with checksums, and every reason a file cannot be read raises
:class:`ResultsFileError` naming the file and the problem (:mod:`vtmodel.results_file`).
A results object never holds a non-finite channel value, a film channel (:data:`FILM_CHANNELS`) that is not
positive, or a time that does not increase.

Channels every run has (SI): ``time`` [s], ``cam_angle`` [rad, from the nose,
unwrapped], ``cam_lift`` [m], ``tappet_lift``, ``tappet_velocity``,
``tappet_acceleration``, ``valve_lift``, ``valve_velocity``, ``valve_acceleration``
[m, m/s, m/s^2], the same for ``pushrod_*`` and ``rocker_*`` (pushrod layout; the
rocker moves as its pushrod cup), ``cam_contact_force``, ``cam_friction_force``,
``tip_contact_force``, ``seat_force``, ``spring_force`` (at the retainer), ``spring_seat_force`` (on the head;
the same as ``spring_force`` for the massless spring) [N], the states
``cam_contact_closed``, ``tip_contact_closed``, ``valve_seated`` [0/1],
``camshaft_torque`` [N m] = F_n s' + F_f (r_b + s), its friction part
``camshaft_friction_torque`` [N m] = F_f (r_b + s) (docs/physics.md section 3),
``kinematic_valve_lift`` [m] (r s - lash with the lash at the valve tip,
r (s - lash) at the cam: :func:`vtmodel.separations.kinematic_valve_lift`), ``cam_rest_gap`` [m] (the
gap of the oil film the follower rides on at rest, the zero of the cam-tappet separations), plus any
channels the contact law adds (the EHL law: the film channels ``film_thickness_min`` and ``film_thickness_central``
[m], the lubricant film, always positive; ``separation_min`` and ``separation_central`` [m], the mean-plane
separation of the rough surfaces, negative where they interpenetrate; ``lambda_min`` [-] = separation_min / sigma,
``lubrication_regime`` [-] = 0 full film, 1 mixed, 2 boundary by lambda_min (:mod:`vtmodel.regimes`);
:mod:`vtmodel.laws.ehl`).

``fields`` (with ``field_units``) holds distributions the contact law stored at
some of its steps, for the EHL: ``x`` [m] and per stored step ``time``,
``cam_angle``, ``pressure``, ``film``, ``p_asperity``, ``tau_viscous``,
``tau_boundary`` (one row per step) and the subsurface stress summary
(``stress_*``); empty for the dry contact.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path

import numpy as np

from contact.errors import ParameterError, ResultsFileError, SimulationError

from .results_file import FORMAT, FORMAT_VERSION, read_results_file, write_results_file
from .separations import (  # noqa: F401 (public names)
    EVENT_KINDS,
    SeparationEvent,
    detect_events,
    kinematic_valve_lift,
    landing_velocities,
    rest_film_gap,
)
from .spring import spring_end_forces

__all__ = ["EVENT_KINDS", "FILM_CHANNELS", "FORMAT", "FORMAT_VERSION", "REQUIRED", "Results", "ResultsFileError",
           "SeparationEvent", "body_channels", "cam_channels", "camshaft_torques", "chain_channels", "detect_events",
           "load_results"]

REQUIRED = ("time", "cam_angle", "cam_lift", "tappet_lift", "tappet_velocity", "valve_lift", "valve_velocity",
            "cam_contact_force", "seat_force")



class Results:
    """Output of :func:`vtmodel.simulate` (see the module docstring for the channels).

    Parameters
    ----------
    channels : dict of str -> 1-D array
    units : dict of str -> str
    events : list of SeparationEvent
    metadata : dict  JSON-serialisable provenance and settings.

    Channels are attributes: ``results.valve_lift``.  ``source`` is the file the results
    were read from (None for results in memory).
    """

    def __init__(self, channels: dict, units: dict, events=(), metadata=None, fields=None, field_units=None):
        channels = {name: np.asarray(values) for name, values in channels.items()}
        missing = [name for name in REQUIRED if name not in channels]
        if missing:
            raise ParameterError("Results.channels", sorted(channels), "", "must include " + ", ".join(missing))
        for name in channels:
            if name not in units:
                raise ParameterError(f"Results.units[{name!r}]", None, "", "a unit string for every channel")
        _check_channels(channels)
        self._channels = channels
        self.units = {name: str(units[name]) for name in channels}
        self.events = list(events)
        _check_events(self.events)
        self.metadata = dict(metadata or {})
        self.fields, self.field_units = _check_fields(fields or {}, field_units or {})
        self.source = None
        """The file these results were read from (set by :func:`load_results`; None in memory)."""

    def attach_fields(self, fields: dict, units: dict) -> None:
        """Set the stored distributions (validated: finite, a unit each, one row per stored step)."""
        self.fields, self.field_units = _check_fields(fields, units)

    def __getattr__(self, name):
        channels = self.__dict__.get("_channels")
        if channels is not None and name in channels:
            return channels[name]
        raise AttributeError(f"Results has no channel or attribute {name!r}")

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self._channels))

    @property
    def channel_names(self) -> tuple:
        """Names of all channels, in storage order."""
        return tuple(self._channels)

    def channel(self, name: str) -> np.ndarray:
        """The array of channel ``name`` (ParameterError with close matches if unknown)."""
        if name not in self._channels:
            from contact import validation as check

            check.choice("channel", name, self.channel_names)
        return self._channels[name]

    def __len__(self):
        return int(self._channels["time"].size)

    def __eq__(self, other):
        if not isinstance(other, Results):
            return NotImplemented
        if self.channel_names != other.channel_names or self.units != other.units:
            return False
        if any(not np.array_equal(self._channels[n], other._channels[n]) for n in self.channel_names):
            return False
        if sorted(self.fields) != sorted(other.fields) or self.field_units != other.field_units:
            return False
        if any(not np.array_equal(self.fields[n], other.fields[n]) for n in self.fields):
            return False
        return self.events == other.events and _json_normal(self.metadata) == _json_normal(other.metadata)

    __hash__ = None

    # --- derived quantities ---------------------------------------------------

    def events_of(self, kind: str) -> list:
        """Events of one kind."""
        return [event for event in self.events if event.kind == kind]

    @property
    def seating_velocities(self) -> np.ndarray:
        """Valve velocity [m/s] at every landing on the seat, interpolated; negative (closing), the sign
        convention of every seating velocity in the project (:func:`vtmodel.separations.landing_velocities`)."""
        return landing_velocities(self.time, self.valve_lift, self.valve_velocity)

    @property
    def valve_seating_velocity(self) -> float:
        """Valve velocity [m/s] at the first landing after the main opening (negative: closing; NaN if none)."""
        values = self.seating_velocities
        return float(values[0]) if values.size else math.nan

    # --- the loaded, EHL-active view ----------------------------------------------

    def loaded_mask(self, load_fraction: float = 0.05) -> np.ndarray:
        """Samples where the EHL solves the contact and it carries load [bool array, one per sample].

        True where ``ehl_active`` > 0 (a run without that channel: everywhere) and the cam-tappet force is at
        least ``load_fraction`` [-] of its peak over the run (default 5 %, as :func:`vtmodel.scenario.summarise`
        takes the maximum coefficient of friction): outside the EHL window the film channels hold Moes'
        quasi-steady film of a contact carrying a fraction of a newton, and a coefficient of friction F/W of such
        a load says nothing about the conjunction.
        """
        from contact import validation as check

        fraction = check.in_range("load_fraction", load_fraction, "-", 0.0, 1.0)
        force = np.asarray(self._channels["cam_contact_force"], dtype=float)
        mask = force >= fraction * (float(force.max()) if force.size else 0.0)
        if "ehl_active" in self._channels:
            mask &= np.asarray(self._channels["ehl_active"]) > 0
        return mask

    def loaded(self, load_fraction: float = 0.05) -> Results:
        """The loaded, EHL-active samples (:meth:`loaded_mask`) as a Results of their own.

        Every channel is restricted to those samples; events, metadata and stored fields are those of the run.
        ``results.loaded().film_thickness_min.min()`` is the minimum film and
        ``results.loaded().friction_coefficient.max()`` the maximum coefficient of friction of the summary.
        """
        mask = self.loaded_mask(load_fraction)
        return Results({name: values[mask] for name, values in self._channels.items()}, self.units, self.events,
                       self.metadata, self.fields, self.field_units)

    # --- pandas and xarray (optional extra [interop]) ---------------------------

    def to_dataframe(self):
        """The channels as a :class:`pandas.DataFrame` indexed by ``time`` [s] (:mod:`vtmodel.interop`)."""
        from .interop import to_dataframe

        return to_dataframe(self)

    def to_xarray(self):
        """The channels as an :class:`xarray.Dataset` on ``time``, ``cam_angle`` a coordinate
        (:func:`vtmodel.interop.to_xarray`)."""
        from .interop import to_xarray

        return to_xarray(self)

    # --- files --------------------------------------------------------------------

    def save(self, path) -> None:
        """Write an HDF5 file atomically (see :mod:`vtmodel.results_file` for the layout and its checksums).

        The channels, fields and events are checked again first (they are mutable arrays):
        a non-finite value, a non-numeric channel or a time that does not increase raises
        SimulationError/ParameterError and nothing is written.  The file is written beside
        ``path`` under a temporary name, synced and moved onto ``path``: an interrupted save
        leaves the previous file (or none) in place, never a partial one.
        """
        target = Path(path)
        if target.is_dir():
            raise ParameterError("Results.save path", str(path), "", "a file name, not a folder")
        if not target.parent.is_dir():
            raise ParameterError("Results.save path", str(path), "", "a file in an existing folder")
        _check_channels(self._channels)
        _check_events(self.events)
        _check_fields(self.fields, self.field_units)
        try:
            metadata_json = json.dumps(_json_normal(self.metadata), sort_keys=True, allow_nan=False)
        except ValueError as error:
            raise ParameterError("Results.metadata", "a NaN or infinite number", "",
                                 "finite numbers (or None) only", str(error)) from error
        write_results_file(target, metadata_json=metadata_json, channels=self._channels, units=self.units,
                           fields=self.fields, field_units=self.field_units,
                           events=[_json_normal(asdict(event)) for event in self.events],
                           run_id=self.metadata.get("run_id"))


# ------------------------------------------------------------------------------- channels derived from states
# The recorder (:class:`vtmodel.recorder.Recorder`) stores the chain's referred coordinates, velocities and
# accelerations and the cam contact forces at each sample; the physical channels are derived from them here.


def cam_channels(cam_law, start_angle: float, cam_speed: float, time):
    """The cam angle theta = start_angle + omega t [rad, unwrapped] and the lift law at it.

    Returns ``(theta, s, ds, d2s)``: angle [rad], lift s [m] and its derivatives ds/dtheta [m/rad] (the contact
    offset of a flat follower, docs/physics.md section 3) and d2s/dtheta^2 [m/rad^2], one value per sample.
    """
    theta = start_angle + cam_speed * np.asarray(time)
    s, ds, d2s = cam_law.derivatives(theta)
    return theta, s, ds, d2s


def body_channels(model, q, v, a) -> tuple:
    """Lift (tappet, valve) or displacement [m], velocity [m/s] and acceleration [m/s^2] of every body.

    ``q``, ``v``, ``a``: referred coordinates, velocities and accelerations, one row per sample and one column
    per coordinate; each body's physical motion is its referred one times its ``scale`` (the lever ratio of the
    rocker train, :mod:`vtmodel.chain`).  Returns ``(channels, units)``, channels named ``<body>_lift`` or
    ``<body>_displacement``, ``<body>_velocity``, ``<body>_acceleration`` (the valve under ``valve_``).
    """
    scales = np.array([body.scale for body in model.bodies])
    z, zd, zdd = q * scales, v * scales, a * scales
    channels, units = {}, {}
    for index, body in enumerate(model.bodies):
        label = "valve" if index == model.valve else body.name
        for suffix, values, unit in (("lift" if label in ("tappet", "valve") else "displacement", z, "m"),
                                     ("velocity", zd, "m/s"), ("acceleration", zdd, "m/s^2")):
            channels[f"{label}_{suffix}"] = values[:, index]
            units[f"{label}_{suffix}"] = unit
    return channels, units


def camshaft_torques(normal, friction, offset, cam_lift, base_radius: float) -> tuple:
    """Camshaft torque of a flat follower and its friction part [N m] (docs/physics.md section 3).

    T = F_n s' + F_f (r_b + s): the normal force F_n [N] acts at the contact offset s' = ds/dtheta [m] from the
    cam axis, the friction force F_f [N] at the distance r_b + s [m] of the follower face.  Returns
    ``(T, F_f (r_b + s))``.
    """
    friction_torque = friction * (base_radius + cam_lift)
    return normal * offset + friction_torque, friction_torque


def chain_channels(params, model, law, cam_speed: float, s, ds, d2s, q, v, cam_forces) -> dict:
    """The force, torque, gap and contact-state channels derived from the recorded chain states.

    Parameters
    ----------
    params : EngineParameters
        The engine (lash and its location, for the kinematic valve lift).
    model : vtmodel.chain.ChainModel
        The chain (its contact and spring laws give the forces of the recorded states).
    law : CamContactLaw
        The cam contact law (its oil film sets the rest gap, :func:`vtmodel.separations.rest_film_gap`).
    cam_speed : float
        omega [rad/s].
    s, ds, d2s : ndarray
        Cam lift [m] and its first two derivatives in the cam angle [m/rad, m/rad^2], per sample.
    q, v : ndarray
        Referred coordinates and velocities, one row per sample.
    cam_forces : ndarray
        (normal, friction) cam contact forces [N], one row per sample.

    Returns
    -------
    dict
        name -> (values, unit): ``cam_contact_force``, ``cam_friction_force``, ``tip_contact_force``,
        ``seat_force``, ``spring_force``, ``spring_seat_force`` [N]; ``cam_contact_closed``,
        ``tip_contact_closed``, ``valve_seated`` [0/1] (force > 0); ``camshaft_torque``,
        ``camshaft_friction_torque`` [N m] (:func:`camshaft_torques`); ``cam_approach`` [m] (s - cam clearance
        - tappet lift); ``tip_gap`` [m]; ``kinematic_valve_lift`` [m]; ``cam_rest_gap`` [m]; ``contact_offset``
        [m] (= ds/dtheta).
    """
    normal, friction = cam_forces[:, 0], cam_forces[:, 1]
    tip, seat = model.contacts
    tip_force = model.contact_force(tip, q.T, v.T) / tip.scale
    seat_force = model.contact_force(seat, q.T, v.T) / seat.scale
    spring_force, spring_seat_force = spring_end_forces(model, q.T, v.T)
    approach = s - model.cam_clearance - q[:, model.tappet]
    tip_gap = -model.contact_closure(tip, q.T) * tip.scale
    kinematic = kinematic_valve_lift(s, model.ratio, params.valve.lash, params.lash_location)
    rest_gap = rest_film_gap(law, model, cam_speed, s, d2s, kinematic)
    torque, friction_torque = camshaft_torques(normal, friction, ds, s, model.base_radius)
    return {
        "cam_contact_force": (normal, "N"), "cam_friction_force": (friction, "N"),
        "tip_contact_force": (tip_force, "N"), "seat_force": (seat_force, "N"),
        "spring_force": (spring_force, "N"), "spring_seat_force": (spring_seat_force, "N"),
        "cam_contact_closed": ((normal > 0.0).astype(np.int8), "1"),
        "tip_contact_closed": ((tip_force > 0.0).astype(np.int8), "1"),
        "valve_seated": ((seat_force > 0.0).astype(np.int8), "1"),
        "camshaft_torque": (torque, "N m"),
        "camshaft_friction_torque": (friction_torque, "N m"),
        "cam_approach": (approach, "m"),
        "tip_gap": (tip_gap, "m"),
        "kinematic_valve_lift": (kinematic, "m"),
        "cam_rest_gap": (rest_gap, "m"),
        "contact_offset": (ds, "m"),
    }


def load_results(path) -> Results:
    """Read a file written by :meth:`Results.save` (no Exudyn needed).

    Raises
    ------
    ResultsFileError
        For every reason the file cannot be used (missing, empty, truncated, not HDF5,
        another program's file, a wrong schema, bad JSON, non-numeric, oversized or
        damaged datasets, non-finite values); the message names the file and the problem.
    """
    parts = read_results_file(path)
    try:
        events = [SeparationEvent(**item) for item in parts["events"]]
        results = Results(parts["channels"], parts["units"], events, parts["metadata"], parts["fields"],
                          parts["field_units"])
    except (ParameterError, SimulationError, TypeError) as error:
        raise ResultsFileError(path, f"its contents are not valid results ({error})") from error
    results.source = Path(path)
    return results


#: channels that hold a lubricant film thickness [m]: positive in every sample (a separation of rough surfaces that
#: may be negative has channels of its own, ``separation_min`` and ``separation_central``)
FILM_CHANNELS = ("film_thickness_min", "film_thickness_central")


def _check_channels(channels: dict) -> None:
    """Channels: numeric 1-D arrays of one length, finite, ``time`` strictly increasing, films positive."""
    size = channels["time"].shape
    for name, values in channels.items():
        if values.ndim != 1 or values.shape != size:
            raise ParameterError(f"Results.channels[{name!r}]", f"shape {values.shape}", "",
                                 f"a 1-D array of {size[0]} samples like 'time'")
        if values.dtype.kind not in "fiub":
            raise ParameterError(f"Results.channels[{name!r}]", f"dtype {values.dtype}", "",
                                 "real numbers (float, integer or boolean)")
        if values.dtype.kind == "f" and not np.all(np.isfinite(values)):
            bad = int(np.flatnonzero(~np.isfinite(values))[0])
            raise SimulationError(f"channel {name!r} has a non-finite value at sample {bad} "
                                  f"(t = {channels['time'][bad]!r} s)")
    for name in FILM_CHANNELS:
        values = channels.get(name)
        if values is not None and not np.all(values > 0):
            bad = int(np.flatnonzero(~(values > 0))[0])
            raise SimulationError(f"film channel {name!r} holds {values[bad]!r} m at sample {bad} "
                                  f"(t = {channels['time'][bad]!r} s): a film thickness must be positive")
    time = channels["time"]
    if time.size > 1 and not np.all(np.diff(time) > 0.0):
        bad = int(np.flatnonzero(~(np.diff(time) > 0.0))[0]) + 1
        raise SimulationError(f"channel 'time' does not increase at sample {bad} "
                              f"({time[bad - 1]!r} s then {time[bad]!r} s)")


def _check_events(events) -> None:
    for event in events:
        if not isinstance(event, SeparationEvent):
            raise ParameterError("Results.events", type(event).__name__, "", "SeparationEvent objects")
        if not isinstance(event.kind, str) or not event.kind:
            raise ParameterError("SeparationEvent.kind", event.kind, "", "a name such as " + ", ".join(EVENT_KINDS))
        if not isinstance(event.ended, (bool, np.bool_)):
            raise ParameterError("SeparationEvent.ended", event.ended, "", "True or False")
        numbers = (event.start_angle, event.end_angle, event.start_time, event.end_time, event.max_gap)
        if not all(isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool) and
                   math.isfinite(v) for v in numbers):
            raise SimulationError(f"separation event {event} has a non-finite or non-numeric value")


def _check_fields(fields: dict, units: dict):
    """Validate stored EHL fields: finite arrays with a unit each, rows matching ``time``."""
    out = {name: np.asarray(values) for name, values in fields.items()}
    if not out:
        return {}, {}
    rows = out["time"].shape[0] if "time" in out else None
    for name, values in out.items():
        if name not in units:
            raise ParameterError(f"Results.field_units[{name!r}]", None, "", "a unit string for every field")
        if values.dtype.kind not in "fiub" or values.ndim < 1:
            raise ParameterError(f"Results.fields[{name!r}]", f"dtype {values.dtype}, shape {values.shape}", "",
                                 "an array of real numbers")
        if values.dtype.kind == "f" and not np.all(np.isfinite(values)):
            raise SimulationError(f"field {name!r} has non-finite values")
        per_step = name not in ("x", "stress_x", "stress_depth") and not name.endswith("_at_depth")
        if per_step and rows is not None and values.shape[0] != rows:
            raise ParameterError(f"Results.fields[{name!r}]", f"shape {values.shape}", "",
                                 f"{rows} rows, one per stored step like 'time'")
    return out, {name: str(units[name]) for name in out}


def _json_normal(value):
    """Round-trip through JSON so that tuples/lists and numpy scalars compare equal."""
    return json.loads(json.dumps(value, default=_json_default, sort_keys=True))


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return repr(value)
