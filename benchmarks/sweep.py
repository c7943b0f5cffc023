"""Speed-up of a Dask sweep on N local workers over the same sweep run serially in one process.

Runs the same real Hertz cases (default: gx160_ohv, 3000-8500 rpm in 500 rpm steps, one camshaft revolution each)
twice into fresh results folders: once with ``scheduler="synchronous"`` and once on a ``LocalCluster`` with
``--workers`` processes of one thread.  Exudyn is imported in this process and on every worker before the clocks
start, and the cluster start-up is timed separately, so the figures compare the sweeps themselves.  Prints
figures only; nothing here passes or fails.

    python benchmarks/sweep.py [--workers 2] [--speeds 3000:8500:500] [--step-angle-deg 0.02] [--repeat 2]
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import time

from vtmodel import sweep


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="gx160_ohv")
    parser.add_argument("--speeds", default="3000:8500:500", help="engine speeds [rpm]")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--revolutions", type=float, default=1.0)
    parser.add_argument("--step-angle-deg", type=float, default=0.02, help="cam angle per time step [deg]")
    parser.add_argument("--repeat", type=int, default=2, help="repetitions; the best times are reported")
    args = parser.parse_args(argv)

    settings = {"revolutions": args.revolutions, "step_angle": math.radians(args.step_angle_deg)}
    cases = sweep.make_cases(args.scenario, sweep.parse_speeds(args.speeds), settings=settings)
    print(f"{len(cases)} cases of {args.scenario}, {args.revolutions:g} cam revolution(s), step "
          f"{args.step_angle_deg:g} deg; {os.cpu_count()} cores")
    sweep._warm_worker()  # import Exudyn here too, as on the workers

    serial_times, parallel_times, startups, cpu = [], [], [], []
    for repeat in range(args.repeat):
        with tempfile.TemporaryDirectory(prefix="sweep_bench_") as folder:
            load_before = os.getloadavg()[0]
            start = time.perf_counter()
            serial = sweep.run_sweep(cases, os.path.join(folder, "serial"), scheduler=sweep.SYNCHRONOUS,
                                     progress=False)
            serial_times.append(time.perf_counter() - start)
            cpu.append(sum(r.get("cpu_s") or 0.0 for r in serial.records.values()))

            start = time.perf_counter()
            with sweep.open_client(None, n_workers=args.workers) as client:
                client.run(sweep._warm_worker)
                startups.append(time.perf_counter() - start)
                start = time.perf_counter()
                parallel = sweep.run_sweep(cases, os.path.join(folder, "parallel"), scheduler=client,
                                           progress=False)
                parallel_times.append(time.perf_counter() - start)
            workers_cpu = sum(r.get("cpu_s") or 0.0 for r in parallel.records.values())
        failed = len(serial.failed) + len(parallel.failed)
        print(f"run {repeat + 1}: serial {serial_times[-1]:6.2f} s (case CPU {cpu[-1]:6.2f} s), {args.workers} workers "
              f"{parallel_times[-1]:6.2f} s (case CPU {workers_cpu:6.2f} s), speed-up "
              f"{serial_times[-1] / parallel_times[-1]:.2f} x; 1-min load before {load_before:.2f}"
              + (f"; {failed} case(s) FAILED" if failed else ""))

    best_serial, best_parallel = min(serial_times), min(parallel_times)
    print(f"serial      : {best_serial:7.2f} s  best of {args.repeat} ({best_serial / len(cases):.2f} s per case)")
    print(f"{args.workers} workers   : {best_parallel:7.2f} s  best of {args.repeat} "
          f"(+ {min(startups):.2f} s cluster start-up and worker imports)")
    print(f"speed-up    : {best_serial / best_parallel:7.2f} x  (sweep only; target >= 1.8 x on 2 cores)")
    print(f"speed-up    : {best_serial / (best_parallel + min(startups)):7.2f} x  (including cluster start-up)")
    print(f"efficiency  : {best_serial / best_parallel / args.workers:7.1%}")
    print("note: other processes on the machine (1-min load above ~0.3 before a run) lower the parallel figure")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
