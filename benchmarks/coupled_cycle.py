"""Benchmark: one camshaft revolution of the paper's engine at 3000 engine rpm, coupled with the transient EHL.

Prints, for N = 256 and 512 EHL nodes: wall time, chain steps, EHL solves (and per chain step), and the
minimum film against a run refined 2x in time (EHL step: 0.1 deg near the reversals and 0.25 deg elsewhere
instead of 0.2 and 0.5) and space (nodes).  Target (issue 5): under 3 s at
N = 256 on 2 cores, with h_min within 3 % of the refined run.  Timing decides nothing in the tests.

Run: python benchmarks/coupled_cycle.py [--quick]
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np

import vtmodel
from vtmodel import engines
from vtmodel.cam import reversal_angles
from vtmodel.coupling import DEFAULT_EHL_STEP_ANGLE, EhlContact
from vtmodel.scenario import wrapped_angle


class _TimedEhl(EhlContact):
    """The EHL law with wall clocks on its transient solves and on the stored-field (stress) post-processing."""

    def setup(self, context):
        super().setup(context)
        self.solve_time = 0.0
        step = self._solver.step

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return step(*args, **kwargs)
            finally:
                self.solve_time += time.perf_counter() - start

        self._solver.step = timed

    def stored_fields(self, **options):
        start = time.perf_counter()
        try:
            return super().stored_fields(**options)
        finally:
            self.fields_time = time.perf_counter() - start


def run(nodes, step_angle, rpm=3000.0):
    params = engines.get()
    law = _TimedEhl(params, nodes=nodes, ehl_step_angle=step_angle)
    start = time.perf_counter()
    results = vtmodel.simulate(params, engine_speed_rpm=rpm, contact=law, revolutions=1.0)
    wall = time.perf_counter() - start
    active = results.ehl_active > 0
    angle = wrapped_angle(results.cam_angle)
    nose = active & (np.abs(angle) < math.radians(2.0))
    reversal = reversal_angles(params.cam.law, params.cam.base_radius)[0]
    near = active & (np.abs(angle - reversal) < math.radians(5.0))
    return {
        "wall": wall, "steps": results.metadata["statistics"]["steps"], "solves": law.solves,
        "ehl_time": law.solve_time, "stress_time": getattr(law, "fields_time", 0.0),
        "h_min": float(results.film_thickness_min[active].min()),
        "h_nose": float(np.median(results.film_thickness_central[nose])),
        "h_reversal": float(results.film_thickness_min[near].min()),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N = 256 only, no refined reference")
    args = parser.parse_args(argv)
    load = os.getloadavg()[0]
    print(f"machine load average (1 min): {load:.2f} on {os.cpu_count()} cores")
    cases = [256] if args.quick else [256, 512]
    for nodes in cases:
        base = run(nodes, DEFAULT_EHL_STEP_ANGLE)
        print(f"N = {nodes}: wall {base['wall']:.2f} s, chain steps {base['steps']}, EHL solves {base['solves']} "
              f"({base['solves'] / base['steps']:.3f} per chain step, "
              f"{base['wall'] / max(base['solves'], 1) * 1e3:.1f} ms per solve incl. chain), "
              f"h_min {base['h_min'] * 1e9:.2f} nm, nose h_c {base['h_nose'] * 1e9:.2f} nm, "
              f"wind-up reversal h_min {base['h_reversal'] * 1e9:.2f} nm")
        other = base["wall"] - base["ehl_time"] - base["stress_time"]
        print(f"    where the time goes: transient EHL solves {base['ehl_time']:.2f} s "
              f"({base['ehl_time'] / max(base['solves'], 1) * 1e3:.1f} ms each), stored fields and the end of the "
              f"subsurface stress {base['stress_time']:.2f} s (maps made alongside the run, in a forked process on "
              f"Linux), "
              f"chain and the rest {other:.2f} s")
        if args.quick:
            continue
        fine = run(2 * nodes, 0.5 * DEFAULT_EHL_STEP_ANGLE)
        for key in ("h_min", "h_nose", "h_reversal"):
            print(f"    refined 2x (N = {2 * nodes}, {math.degrees(0.5 * DEFAULT_EHL_STEP_ANGLE):.2f} deg): "
                  f"{key} {fine[key] * 1e9:.2f} nm, difference {100 * (base[key] / fine[key] - 1):+.2f} %")
        print(f"    refined run wall {fine['wall']:.2f} s, {fine['solves']} solves")


if __name__ == "__main__":
    main()
