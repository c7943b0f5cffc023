"""Benchmark: flash temperature (contact.thermal) on 256-1024-node grids, and the two-body heat partition.

Prints the minimum over ``--repeat`` runs of: building the influence coefficients, applying them (FFT convolution),
the whole ``flash_temperature`` call, and the Blok partition of :func:`contact.heat_partition.partition_heat`
(two kernels and one dense solve); never asserts a timing.

    python benchmarks/thermal.py [--repeat N] [--quick]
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
    parser.add_argument("--threads", type=int, default=1, help="BLAS threads (set before numpy loads)")
    args = parser.parse_args(argv)
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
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


if __name__ == "__main__":
    main()
