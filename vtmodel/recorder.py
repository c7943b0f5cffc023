"""The recorder of a run: output samples of the chain states and the cam forces, turned into :class:`Results`.

:class:`Recorder` stores what the run gives (referred coordinates, velocities, accelerations, the cam contact
forces, the law's sample channels); the physical channels are derived from these in :mod:`vtmodel.results`.
"""

from __future__ import annotations

import math

import numpy as np

from contact.errors import ParameterError, SimulationError

from .results import Results, body_channels, cam_channels, chain_channels
from .separations import SeparationThresholds, detect_events, with_clash_events

__all__ = ["Recorder"]


class Recorder:
    """The recorder of a run: stores the output samples and builds the :class:`Results` from them.

    Two ways to record: as Exudyn's Python post-step hook (:meth:`post_step`: calls the law's ``accept_step``
    at every accepted step and stores a sample every ``output_period`` [s]), or with Exudyn sensors storing
    every sample in C++ (:meth:`add_sensors`, :meth:`collect_sensors` after the run; the hook then only
    counts steps, :meth:`count_step`).  Reentrant, no globals.

    :attr:`observers` are called as ``observer.step()`` right after the law's ``accept_step`` of every accepted
    step (the run's stress observer, :class:`vtmodel.laws.stress_stream.StressObserver`, reads the law's stored
    steps there); the run adds and ends them.
    """

    def __init__(self, mbs, model, law, drive, chain, output_period):
        self.model = model
        self.law = law
        self.drive = drive
        self.chain = chain
        self.period = output_period
        self.next_time = 0.0
        self.steps = 0
        self.last_time = 0.0
        self.failure = ""
        self.times, self.q, self.v, self.a, self.cam, self.extra = [], [], [], [], [], []
        self.last_forces = (0.0, 0.0)
        self.mbs = mbs
        self.max_steps = None
        self.cam_lift = []
        self.observers = []

    def _state(self, accelerations=True):
        """Chain coordinates, velocities and (if asked, else None) accelerations: fresh arrays Exudyn returns."""
        data = self.mbs.systemData
        n = self.model.size
        q = data.GetODE2Coordinates()
        self._cam_coordinate = float(q[n]) if self.chain.cam_node is not None else math.nan
        return q[:n], data.GetODE2Coordinates_t()[:n], data.GetODE2Coordinates_tt()[:n] if accelerations else None

    def _contact_arguments(self, time, q, v):
        theta, s, ds, d2s, radius, u, us = self.drive.kinematics(time)
        approach = s - self.model.cam_clearance - q[self.model.tappet]
        rate = self.drive.cam_speed * ds - v[self.model.tappet]
        return (time, theta, approach, rate, radius, u, us, self.model.cam_width)

    def record_state(self, time, state=None):
        """Store a sample at ``time`` (``state``: the (q, v) just read by the post-step hook, if any)."""
        if isinstance(self.q, np.ndarray):  # sensor samples so far (a final sample is added after them)
            self.q, self.v, self.a = list(self.q), list(self.v), list(self.a)
        if state is None:
            q, v, a = self._state()
        else:
            q, v = state
            a = self.mbs.systemData.GetODE2Coordinates_tt()[: self.model.size]
        if not self.law.needs_step_hook or not self.times:
            self.last_forces = self.law.evaluate(*self._contact_arguments(time, q, v))
        self.times.append(time)
        self.q.append(q)
        self.v.append(v)
        self.a.append(a)
        self.cam_lift.append(self._cam_coordinate)
        self.cam.append(self.last_forces)
        self.extra.append(tuple(self.law.sample()))
        self.next_time = (math.floor(time / self.period + 1e-6) + 1) * self.period

    # --- the C++ path: sensors record the samples, the post-step hook only counts ------------------
    def add_sensors(self, exu, items):
        """Sensors storing every sample in C++ (used when the law needs no Python per step)."""
        nodes = list(dict.fromkeys(self.chain.nodes)) + [self.chain.cam_node]  # the spring's coils: one node
        kinds = (exu.OutputVariableType.Coordinates, exu.OutputVariableType.Coordinates_t,
                 exu.OutputVariableType.Coordinates_tt)
        self.sensors = [[self.mbs.AddSensor(items.SensorNode(nodeNumber=node, outputVariableType=kind,
                                                             storeInternal=True, writeToFile=False))
                         for node in nodes] for kind in kinds]
        self.force_sensor = self.mbs.AddSensor(items.SensorObject(
            objectNumber=self.chain.cam_connector, outputVariableType=exu.OutputVariableType.Force,
            storeInternal=True, writeToFile=False))

    def count_step(self, mbs, time):
        self.steps += 1
        self.last_time = time
        if self.max_steps is not None and self.steps > self.max_steps:
            self.failure = (f"max_steps = {self.max_steps} accepted steps reached at t = {time!r} s (cam angle "
                            f"{self.drive.angle(time):.5f} rad): the integrator is crawling")
            return False
        return True

    def read_solver(self, mbs):
        """Accepted steps and the time reached, from Exudyn's solver (when no post-step hook counted them)."""
        iteration = mbs.sys["dynamicSolver"].it
        self.steps = int(iteration.currentStepIndex)
        self.last_time = float(iteration.currentTime)

    def collect_sensors(self):
        """Move the sensors' samples into the recorder (after the run)."""
        n = self.model.size
        data = [[np.asarray(self.mbs.GetSensorStoredData(sensor)) for sensor in row] for row in self.sensors]
        time = data[0][0][:, 0]
        q, v, a = (np.column_stack([column[:, 1:] for column in row]) for row in data)
        force = np.asarray(self.mbs.GetSensorStoredData(self.force_sensor))[:, 1]
        if not (len(force) == len(time) and all(len(c) == len(time) for row in data for c in row)):
            raise SimulationError("the Exudyn sensors stored different numbers of samples")
        self.times = list(time)
        self.q, self.v, self.a = q[:, :n], v[:, :n], a[:, :n]  # 2-D arrays (results() takes both forms)
        self.cam_lift = list(q[:, n])
        self.cam = [(float(f), 0.0) for f in force]
        self.extra = [() for _ in self.times]
        bad = ~(np.isfinite(q).all(axis=1) & np.isfinite(v).all(axis=1) & np.isfinite(force))
        if np.any(bad):
            first = float(time[np.argmax(bad)])
            self.failure = f"non-finite chain state or cam force at t = {first!r} s"

    def post_step(self, mbs, time):
        self.steps += 1
        self.last_time = time
        if self.chain.failure:
            return False
        if self.max_steps is not None and self.steps > self.max_steps:
            self.failure = (f"max_steps = {self.max_steps} accepted steps reached at t = {time!r} s (cam angle "
                            f"{self.drive.angle(time):.5f} rad): the integrator is crawling")
            return False
        state = None
        if self.law.needs_step_hook:
            q, v, _ = state = self._state(accelerations=False)
            forces = self.law.accept_step(*self._contact_arguments(time, q, v))
            if not all(math.isfinite(f) for f in forces):
                self.failure = f"contact law accept_step returned {forces!r} at t = {time!r} s"
                return False
            self.last_forces = forces
            for observer in self.observers:
                try:
                    observer.step()
                except Exception as error:  # noqa: BLE001 -- reported by the run as its failure, not as Exudyn's
                    self.failure = f"{type(observer).__name__}.step failed at t = {time!r} s: {error!r}"
                    return False
        if time >= self.next_time * (1.0 - 1e-9) - 1e-15:
            self.record_state(time, None if state is None else state[:2])
            if not (np.isfinite(self.q[-1]).all() and np.isfinite(self.v[-1]).all()):
                self.failure = f"non-finite chain state at t = {time!r} s"
                return False
        return True

    def results(self, params, metadata, threshold, float_threshold) -> Results:
        """The :class:`Results` of the recorded samples: the cam and body channels, the channels derived from
        the chain states (:func:`vtmodel.results.chain_channels`), the law's own channels and the separation
        events (``threshold``, ``float_threshold`` [m]: :class:`vtmodel.separations.SeparationThresholds`)."""
        model = self.model
        time = np.asarray(self.times)
        q, v, a = (values if isinstance(values, np.ndarray) else np.vstack(values)
                   for values in (self.q, self.v, self.a))
        cam_forces = np.asarray(self.cam, dtype=float).reshape(-1, 2)
        theta, s, ds, d2s = cam_channels(params.cam.law, self.drive.start_angle, self.drive.cam_speed, time)
        channels = {"time": time, "cam_angle": theta, "cam_lift": s}
        units = {"time": "s", "cam_angle": "rad", "cam_lift": "m"}
        bodies, body_units = body_channels(model, q, v, a)
        channels.update(bodies)
        units.update(body_units)
        for name, (values, unit) in chain_channels(params, model, self.law, self.drive.cam_speed, s, ds, d2s, q, v,
                                                   cam_forces).items():
            channels[name] = values
            units[name] = unit
        approach, rest_gap, tip_gap = channels["cam_approach"], channels["cam_rest_gap"], channels["tip_gap"]
        kinematic = channels["kinematic_valve_lift"]
        extra_units = self.law.result_channels()
        if extra_units:
            extra = np.asarray(self.extra, dtype=float).reshape(len(self.extra), len(extra_units))
            for column, (name, unit) in enumerate(extra_units.items()):
                if name in channels:
                    raise ParameterError("contact law result channel", name, "", "a name not used by the chain")
                channels[name] = extra[:, column]
                units[name] = unit
        thresholds, at_cam = SeparationThresholds(gap=threshold, float_lead=float_threshold), model.cam_clearance > 0
        events = with_clash_events(model, time, theta, q.T, thresholds, detect_events(
            time, theta, -approach - rest_gap, tip_gap, channels["valve_lift"], kinematic, thresholds,
            cam_engaged=s > model.cam_clearance if at_cam else None, lash_at_cam=at_cam))
        metadata = dict(metadata)
        metadata["separation_thresholds"] = {"gap": thresholds.gap, "float_lead": thresholds.float_lead,
                                             "takeup_angle": thresholds.takeup_angle}
        metadata["events_note"] = (
            f"separations with gaps > {threshold:g} m (docs/separations.md, vtmodel.separations): follower_jump "
            "(cam and tappet apart beyond the rest film, valve off its seat), valve_float (valve ahead of its "
            f"kinematic lift by > {float_threshold:g} m), valve_bounce (off the seat again while the cam does not "
            f"lift it), lash_takeup_bounce (a separation starting within {math.degrees(thresholds.takeup_angle):g} "
            "deg after the lash closes), base_circle_hop (cam and tappet apart, valve seated), tip_separation "
            "(valve off its driver while off the seat otherwise); seating velocities are negative (closing)")
        return Results(channels, units, events, metadata)
