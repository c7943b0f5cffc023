"""Cost of the valve spring as a chain of coil masses: one dry revolution of the default engine.

Prints, per row, the best wall and process (CPU) time of ``simulate`` over ``--repeat`` runs (the `hertz` law,
DOPRI5, the defaults), the accepted steps, the CPU-time ratio to the massless spring (elements = 0; on a shared
machine the CPU time is the steadier measure), the largest retainer and seat forces and the coil-clash events.
The target: N = 10 at 3600 rpm at most 1.5x the massless spring.  Rows run interleaved, repeat by repeat, so
that load on the machine hits them alike.

Rows: elements = 0 (massless, a third of the mass on the valve), 4, 10 and 20 coil masses with the coil-clash
contacts of the engine's geometry, and 10 without them (no free length: no clash contacts).

Timing never decides a test.

``--figure PATH`` also writes the end-force figure of N = 10 at ``--figure-rpm`` (default 6000 rpm, where the
default engine's seat force swings 30 N away from the retainer force; vtmodel.spring.surge_figure).

``--onset 0,4,10`` scans the engine speed (``--scan`` low:high:step, default 5000:7000:50 rpm, one revolution
each) for each element count and prints the first speed with loss of control (a follower jump or valve float of
at least ``SeparationThresholds.control_gap``), every speed that loses it, and the quick onset search
(``vtmodel.sweep_analysis.find_float_onset``, 10 rpm, synchronous, in a temporary folder) for comparison: with a
spring of masses loss of control is not monotonic in speed, and the quick search walks down its surge bands
(``FloatOnset.search``).

    python benchmarks/spring.py [--rpm 3600] [--engine gx160_ohv] [--repeat 3] [--figure surge.png]
                                [--onset 0,4,10] [--scan 5000:7000:50]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time

import vtmodel
from vtmodel import engines


def _rows(params):
    spring = params.spring
    return (
        ("elements 0", dataclasses.replace(spring, elements=0)),
        ("elements 4", dataclasses.replace(spring, elements=4)),
        ("elements 10", dataclasses.replace(spring, elements=10)),
        ("elements 10, no clash", dataclasses.replace(spring, elements=10, free_length=None)),
        ("elements 20", dataclasses.replace(spring, elements=20)),
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rpm", type=float, default=3600.0)
    parser.add_argument("--engine", default=engines.DEFAULT)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--figure", default=None, metavar="PNG")
    parser.add_argument("--figure-rpm", type=float, default=6000.0)
    parser.add_argument("--onset", default=None, metavar="N,N,...")
    parser.add_argument("--scan", default="5000:7000:50", metavar="LOW:HIGH:STEP")
    args = parser.parse_args(argv)
    if args.onset:
        return _onset(args)
    params = engines.get(args.engine)
    rows = _rows(params)
    vtmodel.simulate(params, engine_speed_rpm=args.rpm)  # warm-up (imports, caches)
    best, cpu, results = {}, {}, {}
    for _ in range(args.repeat):
        for name, spring in rows:
            start, start_cpu = time.perf_counter(), time.process_time()
            run = vtmodel.simulate(dataclasses.replace(params, spring=spring), engine_speed_rpm=args.rpm)
            wall, used = time.perf_counter() - start, time.process_time() - start_cpu
            best[name] = min(best.get(name, math.inf), wall)
            if used < cpu.get(name, math.inf):
                cpu[name], results[name] = used, run
    base = cpu["elements 0"]
    print(f"{args.engine} at {args.rpm:.0f} rpm, one revolution, hertz law, DOPRI5 (best of {args.repeat})")
    print(f"{'row':24s} {'wall [s]':>9s} {'cpu [s]':>8s} {'ratio':>6s} {'steps':>6s} {'F_ret max [N]':>13s} "
          f"{'F_seat max [N]':>14s} {'clash':>5s}")
    for name, _ in rows:
        run = results[name]
        clashes = sum(event.kind == "coil_clash" for event in run.events)
        steps = run.metadata["statistics"]["steps"]
        print(f"{name:24s} {best[name]:9.3f} {cpu[name]:8.3f} {cpu[name] / base:6.2f} {steps:6d} "
              f"{run.spring_force.max():13.2f} {run.spring_seat_force.max():14.2f} {clashes:5d}")
    if args.figure:
        from vtmodel.spring import surge_figure

        surging = dataclasses.replace(params, spring=dataclasses.replace(params.spring, elements=10))
        print("figure:", surge_figure(vtmodel.simulate(surging, engine_speed_rpm=args.figure_rpm), args.figure))
    return 0


def _onset(args) -> int:
    import tempfile

    import numpy as np

    from vtmodel.separations import DEFAULT_THRESHOLDS
    from vtmodel.sweep_analysis import find_float_onset

    params = engines.get(args.engine)
    low, high, step = (float(x) for x in args.scan.split(":"))
    speeds = np.arange(low, high + 0.5 * step, step)
    for elements in (int(x) for x in args.onset.split(",")):
        case = dataclasses.replace(params, spring=dataclasses.replace(params.spring, elements=elements))
        lost = [float(rpm) for rpm in speeds
                if DEFAULT_THRESHOLDS.loses_control(vtmodel.simulate(case, engine_speed_rpm=float(rpm)).events)]
        with tempfile.TemporaryDirectory() as folder:
            quick = find_float_onset(args.engine, low, high, folder, overrides={"spring.elements": elements},
                                     tolerance_rpm=10.0, scheduler="synchronous")
        first = f"{lost[0]:.0f}" if lost else "none"
        print(f"elements {elements:3d}: first loss of control {first} rpm; lost at {[int(x) for x in lost]}; "
              f"quick search {quick.speed_rpm} rpm ({quick.status})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
