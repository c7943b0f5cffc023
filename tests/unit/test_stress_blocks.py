"""vtmodel.laws.stress_stream: the block schedule of the stored steps (StressBlocks) and the run's stress observer
(StressObserver), through their public API.

The blocks decide which steps share a period (contact.stress.layered), so the stream during the run and a mapping
after it must cut the same ones; the run owns the observer's life cycle and no run leaves a worker behind."""

import dataclasses
import math
import sys

import numpy as np
import pytest

import vtmodel
from vtmodel import engines
from vtmodel.laws import HertzContact
from vtmodel.laws.ehl import STRESS_BLOCK as EHL_STRESS_BLOCK
from vtmodel.laws.stress_stream import STRESS_BLOCK, StoredSteps, StressBlocks, StressObserver, stream_mode

B = 1e-4        # Hertz semi-width of the made-up steps [m]
P_H = 1e9       # their peak pressure [Pa]
X = np.linspace(-3.0 * B, 1.6 * B, 64)
MAP = (np.linspace(-1.5 * B, 1.5 * B, 11), np.linspace(0.0, 2.0 * B, 5))
STREAM_MODES = ("thread", "process") if sys.platform.startswith("linux") else ("thread",)


def test_a_lift_event_ends_its_own_block_and_after_the_run_the_same_blocks_are_cut():
    assert STRESS_BLOCK == 32 and EHL_STRESS_BLOCK is STRESS_BLOCK    # the earlier import path keeps working
    during = StressBlocks()
    assert during.due(40) == [(0, 32)]                # during the run: full blocks only
    assert during.due(45, [45]) == [(32, 45)]         # the run leaves the window after 45 stored steps
    assert during.due(76, [45]) == []                 # 31 < a block: kept
    assert during.due(80, [45]) == [(45, 77)]
    assert during.due(80, [45], final=True) == [(77, 80)]
    assert during.sent == 80 and during.due(80, [45], final=True) == []

    after = StressBlocks()                            # mapped after the run: everything at once, the same exits
    assert after.due(80, [45], final=True) == [(0, 32), (32, 45), (45, 77), (77, 80)]
    assert StressBlocks(10).due(25, [5, 12], final=True) == [(0, 5), (5, 12), (12, 22), (22, 25)]
    for bad in (0, -3, 2.0, True, None):
        with pytest.raises(ValueError):
            StressBlocks(bad)


class Store:
    """Made-up stored steps (Hertz-like pressure with a shear) and the window exits, as a law keeps them."""

    def __init__(self):
        self.p, self.angles, self.exits, self.grids_asked = [], [], [], 0

    def store(self, count):
        for _ in range(count):
            w = 0.5 + 0.01 * len(self.p)
            self.p.append(P_H * w * np.sqrt(np.clip(1.0 - (X / (w * B)) ** 2, 0.0, None)))
            self.angles.append(0.01 * len(self.angles))

    def tractions(self, start, stop):
        p = np.array(self.p[start:stop])
        return p, 0.05 * p + 2e6, np.array(self.angles[start:stop])

    def map_grid(self):
        self.grids_asked += 1
        return MAP

    def source(self, workers=None):
        return StoredSteps(x=X, poisson_ratio=0.3, coating=None, workers=workers, map_size=(11, 5),
                           count=lambda: len(self.p), window_exits=lambda: self.exits, tractions=self.tractions,
                           map_grid=self.map_grid)


@pytest.mark.parametrize("mode", STREAM_MODES)
def test_the_observer_maps_during_the_run_what_a_serial_mapping_after_it_gives(mode):
    store = Store()
    observer = StressObserver(store.source(), mode=mode, block=8)
    observer.step()
    assert observer.stream is None and observer.summary() is None     # nothing stored: no worker started
    for stored in range(1, 21):
        store.store(1)
        if stored == 13:
            store.exits.append(13)                      # a lift event ends after 13 stored steps
        observer.step()
    assert observer.mode == mode and store.grids_asked == 1 and observer.blocks.sent == 13
    observer.finish()
    assert observer.blocks.sent == 20 and observer.stream.closed
    during = observer.summary().as_dict()
    assert not observer.stream.worker_alive(timeout=10.0)

    after = StressObserver(store.source(workers=1), block=8)   # stress_workers=1: mapped when asked for
    serial = after.summary().as_dict()
    assert after.mode == "serial" and after.blocks.sent == 20
    assert during["tau1_max"].shape == (20,) and np.all(during["tau1_max"] > 0.2 * 0.5 * P_H)
    for name, values in serial.items():
        np.testing.assert_array_equal(during[name], values, err_msg=name)


@pytest.mark.parametrize("mode", STREAM_MODES)
def test_an_aborted_observer_ends_its_worker_and_takes_no_more_steps(mode):
    store = Store()
    observer = StressObserver(store.source(), mode=mode, block=4)
    store.store(6)
    observer.step()
    stream = observer.stream
    observer.abort()
    observer.abort()                                    # more than once, without raising
    assert observer.aborted and stream.closed and not stream.worker_alive(timeout=10.0)
    store.store(6)
    observer.step()
    observer.finish()
    assert observer.blocks.sent == 4 and observer.stream is stream
    with pytest.raises(TypeError):
        StressObserver({"x": X})


class StoringHertz(HertzContact):
    """The dry law offering made-up stored steps (one per accepted step, up to 12, a window exit after 7): what
    the run does with a law's stress_source, without the cost of the EHL law."""

    needs_step_hook = True

    def setup(self, context):
        super().setup(context)
        self.store = Store()
        self.store.grids_asked = 0

    def accept_step(self, *args):
        if len(self.store.p) < 12:
            self.store.store(1)
            if len(self.store.p) == 7:
                self.store.exits.append(7)
        return super().accept_step(*args)

    def stress_source(self):
        return self.store.source()


class InterruptedHertz(StoringHertz):
    def finish(self):
        raise KeyboardInterrupt


def test_the_run_owns_the_observer_and_ends_its_worker_on_success_failure_and_interrupt():
    params = engines.get()
    run = dict(engine_speed_rpm=3600.0, revolutions=0.05, symbolic_cam=False)

    law = StoringHertz.from_parameters(params)
    assert HertzContact.from_parameters(params).stress_source() is None   # the default: nothing to observe
    vtmodel.simulate(params, contact=law, **run)
    observer = law.stress_observer
    assert isinstance(observer, StressObserver) and observer.blocks.sent == 12
    assert observer.mode == stream_mode(None)                               # alongside the run where it can
    assert observer.summary().as_dict()["tau1_max"].shape == (12,)         # made when the results were collected
    assert observer.stream.closed and not observer.stream.worker_alive(timeout=10.0)

    failing = StoringHertz.from_parameters(params)
    with pytest.raises(vtmodel.SimulationError, match="max_steps"):
        vtmodel.simulate(params, contact=failing, max_steps=30, **run)
    assert failing.stress_observer.aborted and not failing.stress_observer.stream.worker_alive(timeout=10.0)

    interrupted = InterruptedHertz.from_parameters(params)
    with pytest.raises(KeyboardInterrupt):
        vtmodel.simulate(params, contact=interrupted, **run)
    stream = interrupted.stress_observer.stream
    assert interrupted.stress_observer.aborted and stream.closed and not stream.worker_alive(timeout=10.0)
    assert math.isfinite(interrupted.store.p[0].max())


class BrokenTractionsHertz(StoringHertz):
    """A law whose stored tractions cannot be read: the observer's step raises inside Exudyn's post-step hook."""

    def stress_source(self):
        def tractions(start, stop):
            raise ValueError("stored tractions unreadable")
        return dataclasses.replace(self.store.source(), tractions=tractions)


def test_an_observer_that_fails_during_the_run_is_the_runs_named_failure():
    params = engines.get()
    broken = BrokenTractionsHertz.from_parameters(params)
    with pytest.raises(vtmodel.SimulationError, match="StressObserver.step failed.*stored tractions unreadable"):
        vtmodel.simulate(params, contact=broken, engine_speed_rpm=3600.0, revolutions=0.05, symbolic_cam=False)
    assert broken.stress_observer.aborted and not broken.stress_observer.stream.worker_alive(timeout=10.0)
