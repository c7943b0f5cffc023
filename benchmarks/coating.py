"""Benchmark: what a coated tappet costs, against the homogeneous bodies.

Prints, never asserts a timing:

* the one-off build of the coated influence coefficients (cached per grid and coating) for grids of
  256 to 2048 nodes and t / dx from 0.01 to 100, against the homogeneous log column; products with the
  matrix cost the same in both cases (same FFT size);
* a steady EHL solve (512 nodes) uncoated and with a soft and a hard coating;
* a 120 x 60 subsurface stress map from a 512-node field, homogeneous and coated;
* a coupled revolution of the default engine (transient EHL + the stress maps of the stored steps,
  :func:`vtmodel.simulation.simulate`) uncoated and with a soft and a hard tappet coating: wall time with
  the stress maps (on their own process when two CPUs are free, as by default) and of the EHL run alone
  (no stored steps), and the coated / uncoated ratios (issue 18 asks for at most 1.5); the repeats are
  interleaved (each repeat runs every case) and the best of each case is printed, with the CPU time of the
  run and its stress worker (less noisy than the wall time on a shared machine).

    python benchmarks/coating.py [--repeat N] [--threads N] [--coupled-only] [--coupled-quick] [--rpm RPM]
"""

from __future__ import annotations

import argparse
import os
import time


def _best(function, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--threads", type=int, default=None,
                        help="BLAS threads of the whole process, set in the environment (default: none set; the "
                             "library limits BLAS inside its solvers itself)")
    parser.add_argument("--coupled-only", action="store_true", help="only the coupled revolutions")
    parser.add_argument("--coupled-quick", action="store_true", help="coupled runs at 128 nodes, 1 deg EHL step")
    parser.add_argument("--rpm", type=float, default=3600.0, help="engine speed of the coupled runs")
    args = parser.parse_args(argv)
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        if args.threads is not None:
            os.environ.setdefault(name, str(args.threads))

    if not args.coupled_only:
        _kernels_and_maps(args)
    _coupled(args)


def _coupled(args):
    import math

    from vtmodel import engines
    from vtmodel.coating_study import coated_engine
    from vtmodel.simulation import simulate

    params = engines.get("gx160_ohv")
    nodes, step = (128, math.radians(1.0)) if args.coupled_quick else (None, math.radians(0.2))
    print(f"coupled revolution, {params.name} at {args.rpm:.0f} rpm, nodes {nodes or 'default'}, EHL step "
          f"{math.degrees(step):.1f} deg (wall time, best of {args.repeat}, interleaved):")
    cases = [("uncoated", params), ("soft 5 um, 40 GPa", coated_engine(params, "soft", 5e-6)),
             ("hard 5 um, 250 GPa", coated_engine(params, "hard", 5e-6))]
    tags = (("with stress maps", {}), ("EHL alone", {"field_every": 0, "field_reversal_window": 0.0}))
    best, best_cpu = {}, {}
    stored = {}
    # interleaved: every repeat runs every case once, so a slow spell of a shared machine hits all cases alike
    for _ in range(args.repeat):
        for label, engine in cases:
            for tag, extra in tags:
                start, before = time.perf_counter(), os.times()
                results = simulate(engine, engine_speed_rpm=args.rpm, revolutions=1.0, contact="ehl", nodes=nodes,
                                   contact_options={"ehl_step_angle": step, **extra})
                seconds, after = time.perf_counter() - start, os.times()
                # CPU of this process and of the children it waited for (the stress worker)
                cpu = sum(getattr(after, f) - getattr(before, f)
                          for f in ("user", "system", "children_user", "children_system"))
                best[label, tag] = min(seconds, best.get((label, tag), float("inf")))
                best_cpu[label, tag] = min(cpu, best_cpu.get((label, tag), float("inf")))
                if tag == "with stress maps":
                    stored[label] = (results.fields, engine.tappet.coating)
    for label, _ in cases:
        row = [f"{tag} {best[label, tag]:6.1f} s ({best[label, tag] / best[cases[0][0], tag]:.2f} x; CPU "
               f"{best_cpu[label, tag]:.1f} s, {best_cpu[label, tag] / best_cpu[cases[0][0], tag]:.2f} x)"
               for tag, _ in tags]
        print(f"  {label:20s} " + ", ".join(row))
    _map_cost(stored)


def _map_cost(stored):
    """CPU time of the stress maps of each run's stored steps, mapped again in this process as during the run
    (blocks of STRESS_BLOCK steps on the planned map), against the uncoated run's (less noisy than wall times on a
    shared machine: the maps run beside the EHL on a second core by default)."""
    import numpy as np

    from contact.stress.cycle import CycleStressBuilder
    from vtmodel.laws.ehl import STRESS_BLOCK

    print("stress maps of the stored steps (CPU time in this process, one thread, after one untimed pass):")
    reference = None
    for label, (fields, coating) in stored.items():
        p = np.asarray(fields["pressure"]) + np.asarray(fields["p_asperity"])
        tau = np.asarray(fields["tau_viscous"]) + np.asarray(fields["tau_boundary"])
        depths = np.asarray(fields["stress_depth"])
        seconds = float("inf")
        for _ in range(2):  # the first pass loads the compiled kernels
            builder = CycleStressBuilder(np.asarray(fields["x"]), fields["stress_x"], depths, coating=coating)
            start = time.process_time()
            for first in range(0, p.shape[0], STRESS_BLOCK):
                part = slice(first, first + STRESS_BLOCK)
                builder.add(p[part], tau[part], np.asarray(fields["cam_angle"])[part])
            seconds = min(seconds, time.process_time() - start)
        reference = seconds if reference is None else reference
        print(f"  {label:20s} {seconds:6.2f} s for {p.shape[0]} steps ({1e3 * seconds / p.shape[0]:.1f} ms a step, "
              f"{seconds / reference:.1f} x)")


def _kernels_and_maps(args):
    import numpy as np

    from contact import elasticity
    from contact.ehl import solve_steady
    from contact.elasticity import Coating, hertz_half_width, influence_matrix, reduced_modulus
    from contact.rheology import Lubricant
    from contact.subsurface import stress_field

    e_pair = reduced_modulus(210e9, 0.3, 210e9, 0.3)
    steel = dict(substrate_modulus=210e9, substrate_poisson=0.3)
    print("coated influence coefficients: one-off build (best of "
          f"{args.repeat}, cache cleared) vs the homogeneous column")
    spacing = 1e-6
    for nodes in (256, 512, 2048):
        for ratio in (0.01, 0.1, 1.0, 10.0, 100.0):
            coating = Coating(ratio * spacing, 70e9, 0.22, **steel)

            def build(nodes=nodes, coating=coating):
                elasticity._layered_correction_column.cache_clear()
                influence_matrix(nodes, spacing / 1e-4, -1 / np.pi, coating=coating, reduced_modulus=e_pair,
                                 length=1e-4)

            coated = _best(build, args.repeat)
            plain = _best(lambda nodes=nodes: influence_matrix(nodes, spacing / 1e-4, -1 / np.pi), args.repeat)
            print(f"  N = {nodes:5d}, t/dx = {ratio:6.2f}: {coated * 1e3:8.2f} ms   (homogeneous {plain * 1e3:.2f} ms)")

    load, radius, speed = 2e5, 0.01, 2.0
    b = hertz_half_width(load, radius, e_pair)
    lubricant = Lubricant(0.01, 2e-8)
    domain = (-4.5 * b, 1.5 * b)
    print(f"steady EHL, w = {load:g} N/m, R = {radius} m, u = {speed} m/s, 512 nodes (b = {b * 1e6:.1f} um):")
    cases = [("uncoated", None), ("soft 0.3 b, 70 GPa", Coating(0.3 * b, 70e9, 0.22, **steel)),
             ("hard 0.3 b, 630 GPa", Coating(0.3 * b, 630e9, 0.22, **steel))]
    for label, coating in cases:
        elasticity._layered_correction_column.cache_clear()
        start = time.perf_counter()
        solution = solve_steady(load, radius, e_pair, speed, lubricant, nodes=512, domain=domain, coating=coating)
        first = time.perf_counter() - start
        again = _best(lambda coating=coating: solve_steady(load, radius, e_pair, speed, lubricant, nodes=512,
                                                           domain=domain, coating=coating), args.repeat)
        print(f"  {label:22s} first {first:.2f} s, cached kernel {again:.2f} s; h_c = {solution.h_central * 1e9:.1f}"
              f" nm, h_min = {solution.h_min * 1e9:.1f} nm, p_max = {solution.p_max / 1e6:.0f} MPa")

    x = np.linspace(-4 * b, 1.5 * b, 512)
    p = 0.8e9 * np.sqrt(np.clip(1 - (x / b) ** 2, 0, None))
    tau = 0.05 * p
    X, Y = np.meshgrid(np.linspace(-2 * b, 2 * b, 120), np.linspace(0.0, 3 * b, 60))
    plain = _best(lambda: stress_field(x, p, tau, X, Y), args.repeat)
    print("stress map 120 x 60 from a 512-node field:")
    print(f"  homogeneous {plain * 1e3:.0f} ms")
    for label, coating in cases[1:]:
        coated = _best(lambda coating=coating: stress_field(x, p, tau, X, Y, coating=coating), args.repeat)
        print(f"  {label:22s} {coated * 1e3:.0f} ms ({coated / plain:.1f} x)")


if __name__ == "__main__":
    main()
