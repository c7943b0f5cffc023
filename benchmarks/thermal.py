"""Benchmark: flash temperature (contact.thermal) on 256-1024-node grids, and the two-body heat partition.

Prints the minimum over ``--repeat`` runs of: building the influence coefficients, applying them (FFT convolution),
the whole ``flash_temperature`` call, the Blok partition of :func:`contact.heat_partition.partition_heat` (two
kernels and one Levinson solve) and the thermal state of a solved nose-like contact
(:func:`contact.thermal_contact.thermal_contact_state`, cold start and warm start) and its pieces per EHL step (the
partitioner's two kernels, one partition, one shear at film temperature); with ``--coupled`` also one
revolution of the coupled EHL run at 3000 rpm with and without ``contact_options={"thermal": True}`` and the time
spent in the thermal post-processing. Never asserts a timing.

    python benchmarks/thermal.py [--repeat N] [--quick] [--coupled]
"""

from __future__ import annotations

import argparse
import os
import time


def _best(repeat, function, *args):
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        function(*args)
        best = min(best, time.perf_counter() - start)
    return best


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20)
    parser.add_argument("--quick", action="store_true", help="one grid, few repeats")
    parser.add_argument("--coupled", action="store_true", help="also a coupled revolution with and without heat")
    parser.add_argument("--threads", type=int, default=None,
                        help="BLAS threads of the whole process, set in the environment (default: none set; the "
                             "library limits BLAS inside its solvers itself)")
    args = parser.parse_args(argv)
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        if args.threads is not None:
            os.environ.setdefault(name, str(args.threads))
    import numpy as np

    from contact import heat_partition
    from contact.thermal import STEEL_CONDUCTIVITY as K
    from contact.thermal import STEEL_DIFFUSIVITY as KAPPA
    from contact.thermal import flash_temperature, moving_source_kernel

    repeat = 2 if args.quick else args.repeat
    sizes = (256,) if args.quick else (256, 512, 1024)
    b = 1e-4
    print(f"{'nodes':>6} {'kernel [ms]':>12} {'apply [ms]':>11} {'flash_temperature [ms]':>23} {'partition [ms]':>15}")
    for n in sizes:
        x = np.linspace(-3 * b, 3 * b, n)
        q = 1e9 * np.sqrt(np.clip(1 - (x / b) ** 2, 0, None))
        h = x[1] - x[0]
        kern = moving_source_kernel(n, h, 3.0, K, KAPPA)
        t_kernel = _best(repeat, moving_source_kernel, n, h, 3.0, K, KAPPA)
        t_apply = _best(repeat, kern.apply, q)
        t_call = _best(repeat, flash_temperature, x, q, 3.0, K, KAPPA)
        t_part = _best(repeat, heat_partition.partition_heat, x, q, 3.1, 0.2)
        print(f"{n:6d} {1e3 * t_kernel:12.3f} {1e3 * t_apply:11.3f} {1e3 * t_call:23.3f} {1e3 * t_part:15.2f}")
    _contact_state(repeat)
    if args.coupled:
        _coupled()


def _contact_state(repeat):
    from contact import heat_partition
    from contact.asperity import Surfaces
    from contact.ehl import solve_steady
    from contact.friction import shear_at_film_temperature
    from contact.rheology import Lubricant
    from contact.thermal_contact import thermal_contact_state

    lub = Lubricant(eta0=0.0125, alpha=1.4e-8, rho0=850.0)
    solution = solve_steady(1.5e5, 6e-3, 2.26e11, 2.0, lub, nodes=256, sliding_speed=3.0, surfaces=Surfaces())
    state = thermal_contact_state(solution, lub, Surfaces(), 3.5, 0.5)
    cold = _best(repeat, thermal_contact_state, solution, lub, Surfaces(), 3.5, 0.5)
    start = time.perf_counter()
    warm_state = thermal_contact_state(solution, lub, Surfaces(), 3.5, 0.5,
                                       initial_temperature=state.partition.temperature)
    warm = time.perf_counter() - start
    print(f"thermal state, 256 nodes (w 150 kN/m, u 2 m/s, us 3 m/s): cold start {1e3 * cold:.1f} ms "
          f"({state.iterations} iterations), warm start {1e3 * warm:.1f} ms ({warm_state.iterations}); "
          f"flash {state.flash_temperature:.1f} K, viscous friction {state.viscous_friction:.0f} N/m "
          f"(isothermal {solution.viscous_friction:.0f})")
    # the pieces of one EHL step: the partitioner (two kernels) once, then per fixed-point evaluation one partition
    # (Levinson's recursion and the products) and one shear at film temperature (the Illinois iteration)
    repeat = max(repeat, 20)
    heating_time = 1e-4
    partitioner = heat_partition.HeatPartitioner(solution.x, 3.5, 0.5, heating_time=heating_time)
    flux = state.partition.heat_flux
    film = solution.extra.get("shear_film", solution.h)
    wall = state.partition.temperature
    t_build = _best(repeat, heat_partition.HeatPartitioner, solution.x, 3.5, 0.5, heat_partition.STEEL,
                    heat_partition.STEEL)
    t_slow = _best(repeat, lambda: heat_partition.HeatPartitioner(solution.x, 3.5, 0.05, heating_time=heating_time))
    t_partition = _best(repeat, partitioner.partition, flux)
    t_shear = _best(repeat, shear_at_film_temperature, solution.p, film, wall, solution.sliding_speed, lub)
    print(f"per step, 256 nodes: partitioner {1e3 * t_build:.3f} ms (both moving; one stationary "
          f"{1e3 * t_slow:.3f}); per evaluation: partition {1e3 * t_partition:.3f} ms, shear at film temperature "
          f"{1e3 * t_shear:.3f} ms")


def _coupled():
    import vtmodel
    from vtmodel import engines, thermal_channels

    spent, cpu, iterations = [], [], []
    update = thermal_channels.ThermalChannels.update
    state = thermal_channels.thermal_contact_state

    def timed(self, *args):
        start, start_cpu = time.perf_counter(), time.process_time()
        out = update(self, *args)
        spent.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
        return out

    def counted(*args, **kwargs):
        result = state(*args, **kwargs)
        iterations.append(result.iterations)
        return result

    thermal_channels.ThermalChannels.update = timed
    thermal_channels.thermal_contact_state = counted
    params = engines.get(engines.DEFAULT)
    for thermal in (False, True):
        spent.clear()
        cpu.clear()
        iterations.clear()
        start, start_cpu = time.perf_counter(), time.process_time()
        vtmodel.simulate(params, engine_speed_rpm=3000.0, contact="ehl", contact_options={"thermal": thermal})
        total, total_cpu = time.perf_counter() - start, time.process_time() - start_cpu
        per_step = f", {sum(iterations) / len(iterations):.2f} fixed-point evaluations a step" if iterations else ""
        if cpu:  # the first step of a process loads the compiled kernels (contact.jit, cached on disk)
            others = 1e3 * sum(cpu[1:]) / max(len(cpu) - 1, 1)
            per_step += f"; the first step {cpu[0]:.2f} s CPU, the others {others:.2f} ms CPU each"
        print(f"coupled revolution at 3000 rpm, thermal={thermal}: {total:.2f} s ({total_cpu:.2f} s CPU), thermal "
              f"post-processing {sum(spent):.2f} s ({sum(cpu):.2f} s CPU) over {len(spent)} EHL steps{per_step}")
    thermal_channels.ThermalChannels.update = update
    thermal_channels.thermal_contact_state = state


if __name__ == "__main__":
    main()
