"""Speed-up of a Dask sweep on N local workers over the same sweep run serially in one process.

Runs the same real Hertz cases (default: gx160_ohv, 3000-8500 rpm in 500 rpm steps, one camshaft revolution each)
twice into fresh results folders: once with ``scheduler="synchronous"`` and once on a ``LocalCluster`` with
``--workers`` processes of one thread.  Exudyn is imported in this process and on every worker before the clocks
start, and the cluster start-up is timed separately, so the figures compare the sweeps themselves.  Prints
figures only; nothing here passes or fails.

    python benchmarks/sweep.py [--workers 2] [--speeds 3000:8500:500] [--step-angle-deg 0.02] [--repeat 2]
    python benchmarks/sweep.py --onset-only      # only the float-onset search figures
    python benchmarks/sweep.py --onset-only --onset-springs 0    # ... of the massless spring only

It also prints the cost of the float-onset search of the scenario from 4000 to 10000 rpm to +-20 rpm
(tolerance 40 rpm), synchronously in this process, quick and full, for the massless spring and for a spring of
coil masses (``--onset-springs``, ``spring.elements``; default 0 and 10): the runs, the camshaft revolutions they
simulate (``FloatOnset.revolutions``: a quick run is cut 25 deg after the valve closes) and the wall time in units
of one dry revolution of the same engine at its quasi-static onset estimate (the best of ``--repeat`` searches;
target of the quick search with the massless spring: <= 15).  With coil masses both searches look for surge bands
of loss of control (``FloatOnset.search``); the full one scans the whole range at the surge steps (about 150 runs).
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import time

from vtmodel import sweep
from vtmodel.sweep import cli as sweep_cli


def _cpu_jiffies():
    """(busy, total) jiffies of the whole machine from /proc/stat (None where it does not exist)."""
    try:
        with open("/proc/stat") as handle:
            values = [int(v) for v in handle.readline().split()[1:9]]
    except OSError:
        return None
    idle = values[3] + values[4]
    return sum(values) - idle, sum(values)


def _busy_fraction(before, after) -> float:
    if before is None or after is None or after[1] == before[1]:
        return float("nan")
    return (after[0] - before[0]) / (after[1] - before[1])


def _wait_for_idle(limit_s: float) -> float:
    """Wait (at most ``limit_s``) until the machine was >= 90 % idle over 2 s; returns the last busy fraction."""
    deadline = time.monotonic() + limit_s
    while True:
        before = _cpu_jiffies()
        time.sleep(2.0)
        busy = _busy_fraction(before, _cpu_jiffies())
        if not busy > 0.1 or time.monotonic() > deadline:
            return busy


def onset_cost(scenario: str, repeat: int, springs=(0, 10)) -> None:
    """Print the float-onset search cost (quick and full) per spring: runs, simulated revolutions, dry revolutions."""
    from vtmodel import simulate, sweep_analysis
    from vtmodel.separations import quasi_static_jump_onset

    for elements in springs:
        overrides = {"spring.elements": elements} if elements else {}
        params = sweep.Case(scenario, 4000.0, overrides).parameters()
        estimate = quasi_static_jump_onset(params)
        revolution = min(_timed(lambda p=params, e=estimate: simulate(p, engine_speed_rpm=e))
                         for _ in range(max(repeat, 3)))
        print(f"spring elements {elements}: one dry revolution at {estimate:.0f} rpm (quasi-static onset estimate): "
              f"{revolution * 1e3:.1f} ms")
        for strategy in ("quick", "full"):
            best, found = math.inf, None
            for _ in range(repeat):
                with tempfile.TemporaryDirectory(prefix="onset_bench_") as folder:
                    start = time.perf_counter()
                    found = sweep_analysis.find_float_onset(scenario, 4000.0, 10000.0, folder, overrides=overrides,
                                                            tolerance_rpm=40.0, scheduler=sweep.SYNCHRONOUS,
                                                            strategy=strategy)
                    best = min(best, time.perf_counter() - start)
            target = "  (target <= 15)" if strategy == "quick" and not elements else ""
            print(f"  float onset {strategy:5s}: {best:6.2f} s = {best / revolution:5.1f} dry revolutions of wall "
                  f"time; {len(found.evaluations)} runs simulating {found.revolutions:.1f} revolutions "
                  f"({found.search}): {found}{target}")


def _timed(function) -> float:
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="gx160_ohv")
    parser.add_argument("--speeds", default="3000:8500:500", help="engine speeds [rpm]")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--revolutions", type=float, default=1.0)
    parser.add_argument("--step-angle-deg", type=float, default=0.02, help="cam angle per time step [deg]")
    parser.add_argument("--repeat", type=int, default=2, help="repetitions; the best pair is reported")
    parser.add_argument("--onset-only", action="store_true", help="only the float-onset search figures")
    parser.add_argument("--onset-springs", default="0,10", metavar="N,N",
                        help="spring.elements of the float-onset searches (0: massless spring)")
    parser.add_argument("--wait-idle", type=float, default=0.0, metavar="SECONDS",
                        help="before each run wait up to this long for the machine to be idle")
    args = parser.parse_args(argv)
    onset_cost(args.scenario, args.repeat, [int(n) for n in args.onset_springs.split(",") if n.strip()])
    if args.onset_only:
        return 0

    settings = {"revolutions": args.revolutions, "step_angle": math.radians(args.step_angle_deg)}
    cases = sweep.make_cases(args.scenario, sweep_cli.parse_speeds(args.speeds), settings=settings)
    print(f"{len(cases)} cases of {args.scenario}, {args.revolutions:g} cam revolution(s), step "
          f"{args.step_angle_deg:g} deg; {os.cpu_count()} cores")
    sweep.run.warm_worker()  # import Exudyn here too, as on the workers

    cores = os.cpu_count() or 1
    runs = []
    for repeat in range(args.repeat):
        idle_wait = _wait_for_idle(args.wait_idle) if args.wait_idle > 0 else float("nan")
        with tempfile.TemporaryDirectory(prefix="sweep_bench_") as folder:
            before = _cpu_jiffies()
            start = time.perf_counter()
            serial = sweep.run_sweep(cases, os.path.join(folder, "serial"), scheduler=sweep.SYNCHRONOUS,
                                     progress=False)
            serial_time = time.perf_counter() - start
            serial_busy = _busy_fraction(before, _cpu_jiffies())
            serial_cpu = sum(r.get("cpu_s") or 0.0 for r in serial.records.values())

            start = time.perf_counter()
            with sweep.open_client(None, n_workers=args.workers) as client:
                client.run(sweep.run.warm_worker)
                startup = time.perf_counter() - start
                before = _cpu_jiffies()
                start = time.perf_counter()
                parallel = sweep.run_sweep(cases, os.path.join(folder, "parallel"), scheduler=client,
                                           progress=False)
                parallel_time = time.perf_counter() - start
                parallel_busy = _busy_fraction(before, _cpu_jiffies())
            parallel_cpu = sum(r.get("cpu_s") or 0.0 for r in parallel.records.values())
        # CPU of other processes = machine busy time - the cases' own CPU time (a rough figure)
        others_serial = serial_busy - serial_cpu / (serial_time * cores)
        others_parallel = parallel_busy - parallel_cpu / (parallel_time * cores)
        failed = len(serial.failed) + len(parallel.failed)
        runs.append((serial_time, parallel_time, startup, others_serial, others_parallel, serial_cpu, parallel_cpu))
        print(f"run {repeat + 1}: serial {serial_time:6.2f} s (case CPU {serial_cpu:6.2f} s), {args.workers} workers "
              f"{parallel_time:6.2f} s (case CPU {parallel_cpu:6.2f} s): {serial_time / parallel_time:.2f} x; "
              f"other processes used ~{max(others_serial, 0.0):.0%} / ~{max(others_parallel, 0.0):.0%} of the "
              f"machine" + (f" (busy {idle_wait:.0%} before)" if idle_wait == idle_wait else "")
              + (f"; {failed} case(s) FAILED" if failed else ""))

    # the run least disturbed by other processes
    serial_time, parallel_time, startup, others_serial, others_parallel, serial_cpu, parallel_cpu = min(
        runs, key=lambda r: max(r[3], r[4]))
    print(f"least disturbed run (others ~{max(others_serial, 0.0):.0%} / ~{max(others_parallel, 0.0):.0%}):")
    print(f"serial      : {serial_time:7.2f} s  ({serial_time / len(cases):.2f} s per case)")
    print(f"{args.workers} workers   : {parallel_time:7.2f} s  (+ {startup:.2f} s cluster start-up and worker imports)")
    print(f"speed-up    : {serial_time / parallel_time:7.2f} x  (sweep only; target >= 1.8 x on 2 cores)")
    print(f"speed-up    : {serial_time / (parallel_time + startup):7.2f} x  (including cluster start-up)")
    print(f"efficiency  : {serial_time / parallel_time / args.workers:7.1%}")
    # what the cases' own CPU times allow when every worker has a core to itself (no other load): an estimate
    bound = min(args.workers, cores) * serial_cpu / parallel_cpu
    print(f"CPU bound   : {bound:7.2f} x  (workers x serial / parallel case CPU time: the speed-up without other "
          "load, an estimate)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
