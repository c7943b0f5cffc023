"""Wall time of one camshaft revolution of the default engine at 3600 engine rpm with the `hertz` contact.

Prints, for the default run and for the alternatives, the wall time (Exudyn's solve and the whole
`simulate` call), the accepted steps, the cost per step, the real-time factor (simulated time /
wall time; > 1 is faster than real time; one revolution at 3600 engine rpm lasts 33.3 ms), and the
accuracy against a reference run (DOPRI5 at 0.005 deg and tolerance 1e-10): peak valve velocity,
peak cam-tappet force and the rms valve-lift difference, relative to their peaks.

Rows:
  default            symbolic (C++) cam contact with the driven cam coordinate, DOPRI5, step bound 2/omega_max
  python cam         the same with the cam contact as a Python user function (the law's evaluate)
  0.02 deg           the default with the step bound of the first version (0.02 deg of cam)
  rk44 fast          explicit RK4, fixed step 2.5/omega_max (4 stages a step, no error control)
  galpha fast        implicit generalized-alpha, fixed step 2/omega_max (cheaper per step, less accurate)

Timing never decides a test.

    python benchmarks/chain_cycle.py [--rpm 3600] [--engine gx160_ohv] [--repeat 3]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

import vtmodel
from vtmodel import engines

ROWS = (
    ("default", {}),
    ("python cam", {"symbolic_cam": False}),
    ("0.02 deg", {"step_angle": math.radians(0.02)}),
    ("rk44 fast", {"integrator": "rk44", "step_fraction": 2.5}),
    ("galpha fast", {"integrator": "generalized_alpha", "step_fraction": 2.0}),
)


def _best(params, options, repeat):
    best = None
    for _ in range(repeat):
        start = time.perf_counter()
        results = vtmodel.simulate(params, **options)
        wall = time.perf_counter() - start
        if best is None or wall < best[0]:
            best = (wall, results)
    return best


def _errors(results, reference):
    peak_velocity = reference.valve_velocity.max()
    peak_force = reference.cam_contact_force.max()
    lift = np.interp(reference.time, results.time, results.valve_lift)
    return (results.valve_velocity.max() / peak_velocity - 1.0, results.cam_contact_force.max() / peak_force - 1.0,
            float(np.sqrt(np.mean((lift - reference.valve_lift) ** 2)) / reference.valve_lift.max()))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rpm", type=float, default=3600.0, help="engine speed [rpm]")
    parser.add_argument("--engine", default="gx160_ohv")
    parser.add_argument("--repeat", type=int, default=3, help="runs per row (the fastest counts)")
    args = parser.parse_args(argv)
    params = engines.get(args.engine)
    base = {"engine_speed_rpm": args.rpm, "revolutions": 1, "output_angle": math.radians(0.05)}
    vtmodel.simulate(params, **base)  # warm-up (imports, caches)
    reference = vtmodel.simulate(params, **base, step_angle=math.radians(0.005), tolerance=1e-10)
    simulated = reference.metadata["statistics"]["end_time"]
    print(f"engine {params.name}, {args.rpm:.0f} engine rpm, contact 'hertz', one camshaft revolution = "
          f"{simulated * 1e3:.2f} ms simulated")
    print(f"reference: DOPRI5 0.005 deg, tolerance 1e-10: {reference.metadata['statistics']['steps']} steps")
    print(f"{'row':12s} {'solve':>9s} {'total':>9s} {'steps':>7s} {'us/step':>8s} {'RTF solve':>9s} "
          f"{'RTF total':>9s}   {'vmax err':>9s} {'Fmax err':>9s} {'lift rms':>9s}  cam contact")
    for label, options in ROWS:
        wall, results = _best(params, {**base, **options}, args.repeat)
        statistics = results.metadata["statistics"]
        solve, steps = statistics["wall_time"], statistics["steps"]
        velocity, force, lift = _errors(results, reference)
        print(f"{label:12s} {solve * 1e3:7.1f}ms {wall * 1e3:7.1f}ms {steps:7d} {solve / steps * 1e6:8.2f} "
              f"{simulated / solve:9.3f} {simulated / wall:9.3f}   {velocity:+9.1e} {force:+9.1e} {lift:9.1e}  "
              f"{statistics['cam_contact']}")
    print("RTF = simulated time / wall time (> 1: faster than real time); errors relative to the reference's peaks")


if __name__ == "__main__":
    main()
