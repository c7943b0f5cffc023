"""Results of a valve-train run: plain arrays with units, events and provenance; HDF5 files.

A :class:`Results` holds 1-D SI arrays (one value per output sample) by channel
name, a unit per channel, the list of separation events and a metadata dict
(every parameter, the integrator settings, package versions, git revision).
It never refers to a live Exudyn system; :func:`load_results` reads a file
written by :meth:`Results.save` without importing Exudyn.

Channels every run has (SI): ``time`` [s], ``cam_angle`` [rad, from the nose,
unwrapped], ``cam_lift`` [m], ``tappet_lift``, ``tappet_velocity``,
``tappet_acceleration``, ``valve_lift``, ``valve_velocity``, ``valve_acceleration``
[m, m/s, m/s^2], the same for ``pushrod_*`` and ``rocker_*`` (pushrod layout; the
rocker moves as its pushrod cup), ``cam_contact_force``, ``cam_friction_force``,
``tip_contact_force``, ``seat_force``, ``spring_force`` [N], the states
``cam_contact_closed``, ``tip_contact_closed``, ``valve_seated`` [0/1],
``camshaft_torque`` [N m], ``kinematic_valve_lift`` [m] (r s - lash with the lash at the valve tip,
r (s - lash) at the cam: :func:`vtmodel.separations.kinematic_valve_lift`), ``cam_rest_gap`` [m] (the
gap of the oil film the follower rides on at rest, the zero of the cam-tappet separations), plus any
channels the contact law adds.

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

import numpy as np

from contact.errors import ParameterError, SimulationError

from .separations import EVENT_KINDS, SeparationEvent, detect_events, landing_velocities  # noqa: F401 (public names)

FORMAT = "valvetrain-results"
FORMAT_VERSION = 1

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

    Channels are attributes: ``results.valve_lift``.
    """

    def __init__(self, channels: dict, units: dict, events=(), metadata=None, fields=None, field_units=None):
        channels = {name: np.asarray(values) for name, values in channels.items()}
        missing = [name for name in REQUIRED if name not in channels]
        if missing:
            raise ParameterError("Results.channels", sorted(channels), "", "must include " + ", ".join(missing))
        size = channels["time"].shape
        for name, values in channels.items():
            if values.ndim != 1 or values.shape != size:
                raise ParameterError(f"Results.channels[{name!r}]", f"shape {values.shape}", "",
                                     f"a 1-D array of {size[0]} samples like 'time'")
            if values.dtype.kind == "f" and not np.all(np.isfinite(values)):
                bad = int(np.flatnonzero(~np.isfinite(values))[0])
                raise SimulationError(f"channel {name!r} has a non-finite value at sample {bad} "
                                      f"(t = {channels['time'][bad]!r} s)")
            if name not in units:
                raise ParameterError(f"Results.units[{name!r}]", None, "", "a unit string for every channel")
        self._channels = channels
        self.units = {name: str(units[name]) for name in channels}
        self.events = list(events)
        self.metadata = dict(metadata or {})
        self.fields, self.field_units = _check_fields(fields or {}, field_units or {})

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

    # --- files --------------------------------------------------------------------

    def save(self, path) -> None:
        """Write an HDF5 file: one dataset per channel (attribute ``unit``), events, provenance."""
        import h5py

        with h5py.File(path, "w") as handle:
            handle.attrs["format"] = FORMAT
            handle.attrs["format_version"] = FORMAT_VERSION
            handle.attrs["metadata_json"] = json.dumps(_json_normal(self.metadata), sort_keys=True)
            group = handle.create_group("channels")
            group.attrs["order"] = json.dumps(list(self.channel_names))
            for name, values in self._channels.items():
                dataset = group.create_dataset(name, data=values)
                dataset.attrs["unit"] = self.units[name]
            if self.fields:
                stored = handle.create_group("fields")
                stored.attrs["description"] = ("EHL fields at stored EHL steps: x [m] shared; per stored step "
                                               "time, cam_angle and one row per step of each distribution")
                for name, values in self.fields.items():
                    dataset = stored.create_dataset(name, data=values, compression="gzip" if values.ndim > 1 else None)
                    dataset.attrs["unit"] = self.field_units[name]
            events = handle.create_group("events")
            events.attrs["json"] = json.dumps([asdict(event) for event in self.events])
            events.attrs["description"] = ("separation events: kind, start/end cam angle [rad], start/end time [s], "
                                           "max_gap [m], ended")


def load_results(path) -> Results:
    """Read a file written by :meth:`Results.save` (no Exudyn needed)."""
    import h5py

    with h5py.File(path, "r") as handle:
        if handle.attrs.get("format") != FORMAT:
            raise ParameterError("results file format", handle.attrs.get("format"), "", f"{FORMAT!r}")
        version = int(handle.attrs["format_version"])
        if version > FORMAT_VERSION:
            raise ParameterError("results file format_version", version, "", f"<= {FORMAT_VERSION}")
        metadata = json.loads(handle.attrs["metadata_json"])
        group = handle["channels"]
        order = json.loads(group.attrs["order"])
        channels = {name: group[name][()] for name in order}
        units = {name: _text(group[name].attrs["unit"]) for name in order}
        events = [SeparationEvent(**item) for item in json.loads(handle["events"].attrs["json"])]
        fields, field_units = {}, {}
        if "fields" in handle:
            for name, dataset in handle["fields"].items():
                fields[name] = dataset[()]
                field_units[name] = _text(dataset.attrs["unit"])
    return Results(channels, units, events, metadata, fields, field_units)


def _check_fields(fields: dict, units: dict):
    """Validate stored EHL fields: finite arrays with a unit each, rows matching ``time``."""
    out = {name: np.asarray(values) for name, values in fields.items()}
    if not out:
        return {}, {}
    rows = out["time"].shape[0] if "time" in out else None
    for name, values in out.items():
        if name not in units:
            raise ParameterError(f"Results.field_units[{name!r}]", None, "", "a unit string for every field")
        if values.dtype.kind == "f" and not np.all(np.isfinite(values)):
            raise SimulationError(f"field {name!r} has non-finite values")
        per_step = name not in ("x", "stress_x", "stress_depth") and not name.endswith("_at_depth")
        if per_step and rows is not None and values.shape[0] != rows:
            raise ParameterError(f"Results.fields[{name!r}]", f"shape {values.shape}", "",
                                 f"{rows} rows, one per stored step like 'time'")
    return out, {name: str(units[name]) for name in out}


def _text(value) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def _json_normal(value):
    """Round-trip through JSON so that tuples/lists and numpy scalars compare equal."""
    return json.loads(json.dumps(value, default=_json_default, sort_keys=True))


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return repr(value)
