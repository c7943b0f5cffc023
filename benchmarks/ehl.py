"""Benchmark of the EHL line-contact solvers (prints figures; never a test).

For N = 256, 512 and 1024 nodes it prints

* the steady solve: wall time, Newton iterations, final residual and the
  central film against Moes' formula (Barus, incompressible lubricant);
* the transient step: mean wall time per step (best of 3 passes) over a cam-like sequence (the
  entrainment speed swept through zero and back, the load and the radius of
  curvature varying), with the Newton, GMRES and LU counts;
* the growth exponent of the step cost with N (least-squares slope of
  log(time) against log(N)).

Targets (issue 3): steady at N = 512 under 0.25 s; a transient step at N = 256
under 2 ms; step cost growing no faster than N^1.3.  ``step/LU`` is the step time
over a dense LU factorisation of the same size measured in the same run (issue 20
target: at most 2.5 at N = 256).

Threads: the solvers limit BLAS to one thread themselves (:mod:`contact.threads`);
the last lines compare the same workload run as a plain script (no thread
variable in the environment) against ``OPENBLAS_NUM_THREADS=1`` set before numpy
loads, and against the limiter switched off, each in its own subprocess.

``--profile`` prints instead where the time of a transient step goes at each N (wall clock around the
solver's parts, measured on one pass of the sequence: residual and Jacobian bands, Newton-matrix set-up,
GMRES with its preconditioner, dense refreshes, the LU solves, the influence products, the load-stiffness
solve, the solution record and the per-step checks; a nested part is subtracted from its parent).

``--quick`` runs the smallest mode: N = 256 only, one steady solve, one pass of a 20-step sequence, no
growth exponent and no threading comparison (a few seconds; the tests run it).

Run: ``python benchmarks/ehl.py [--profile | --quick]``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from contact.ehl import TransientLineContact, moes_central_film, moes_parameters, solve_steady
from contact.rheology import Lubricant
from contact.threads import THREAD_ENVIRONMENT

REDUCED_MODULUS = 2.3e11  # [Pa] steel on steel
RADIUS = 0.01  # [m]
LOAD = 1.0e5  # [N/m]
SPEED = 1.0  # [m/s]
OIL = Lubricant(0.01, 1.5e-8, viscosity="barus", compressible=False)  # SAE 10W-30 near 90 C
CAM_OIL = Lubricant(0.01, 1.5e-8)  # Roelands + Dowson-Higginson for the transient sequence
NODES = (256, 512, 1024)
STEPS = 200
DT = 2.0e-5  # [s]
QUICK_NODES = (256,)
QUICK_STEPS = 20


def best_time(function, repeats=3):
    """Minimum wall time of ``repeats`` calls [s] and the last result."""
    best, result = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def steady_figures(nodes, repeats=3):
    elapsed, solution = best_time(lambda: solve_steady(LOAD, RADIUS, REDUCED_MODULUS, SPEED, OIL, nodes=nodes),
                                  repeats)
    moes = moes_central_film(LOAD, RADIUS, REDUCED_MODULUS, SPEED, OIL.eta0, OIL.alpha)
    return elapsed, solution, solution.h_central / moes - 1.0


def lu_time(nodes, repeats=20):
    """Best wall time of a dense LU factorisation (scipy.linalg.lu_factor) of an (N+1) x (N+1) matrix [s]."""
    from scipy.linalg import lu_factor

    from contact.threads import single_blas_thread

    matrix = np.random.default_rng(0).standard_normal((nodes + 1, nodes + 1))
    with single_blas_thread():  # as inside the solvers
        return best_time(lambda: lu_factor(matrix), repeats=repeats)[0]


def _sequence(nodes, steps=STEPS):
    """The initialised contact and the cam-like sequence: u from +1 to -0.5 m/s and back, load and R varying."""
    contact = TransientLineContact(REDUCED_MODULUS, CAM_OIL, nodes=nodes)
    contact.initialise(RADIUS, SPEED, load_per_length=LOAD)
    phase = np.linspace(0.0, 2.0 * np.pi, steps)
    speeds = 0.25 + 0.75 * np.cos(phase)
    loads = LOAD * (1.0 + 0.3 * np.sin(phase))
    radii = RADIUS * (1.0 + 0.2 * np.sin(0.5 * phase))
    return contact, zip(speeds, loads, radii, strict=True)


def transient_figures(nodes, steps=STEPS):
    """Mean step time over the cam-like sequence of :func:`_sequence`, with the Newton, GMRES and LU counts."""
    contact, sequence = _sequence(nodes, steps)
    start_counts = (contact.workspace.factorisations, contact.workspace.krylov_iterations)
    iterations = 0
    start = time.perf_counter()
    for u, w, r in sequence:
        solution = contact.step(DT, radius=r, entrainment_speed=u, load_per_length=w)
        iterations += solution.iterations
    elapsed = (time.perf_counter() - start) / steps
    factorisations = contact.workspace.factorisations - start_counts[0]
    krylov = contact.workspace.krylov_iterations - start_counts[1]
    return elapsed, iterations / steps, krylov / steps, factorisations, solution


#: (label, module, owner attribute, function name) timed by ``--profile``; nested parts are reported on their own
#: and subtracted from their parents' figures.
_PARTS = (
    ("dense refresh: matrix build", "contact.newton", "_NewtonMatrix", "dense"),
    ("residual + Jacobian bands", "contact.reynolds", "ReynoldsSystem", "evaluate"),
    ("Jacobian bands (added)", "contact.reynolds", "ReynoldsSystem", "complete"),
    ("Newton matrix set-up", "contact.newton", None, "_NewtonMatrix"),
    ("Newton scaling and merit", "contact.newton", None, "_scaling"),
    ("GMRES (preconditioner + products)", "contact.newton", None, "gmres"),
    ("dense refresh: LU", "contact.newton", "lapack", "dgetrf"),
    ("LU solves (preconditioner, refresh)", "contact.newton", "lapack", "dgetrs"),
    ("influence products K v", "contact.elasticity", "InfluenceMatrix", "apply"),
    ("Arnoldi step (compiled)", "contact.precondition", None, "arnoldi_step"),
    ("load stiffness solve", "contact.newton", None, "_stiffness"),
    ("solution record", "contact.ehl_transient", None, "build_solution"),
    ("finiteness check", "contact.ehl_transient", None, "ensure_finite"),
    ("step checks", "contact.ehl_transient", "TransientLineContact", "_check_step"),
)


def profile_step(nodes):
    """Share of the transient step's wall time per solver part at ``nodes`` (one timed pass after a warm-up)."""
    import importlib
    from collections import defaultdict

    totals, stack, originals = defaultdict(float), [], []

    def timed(label, function):
        def wrapper(*args, **kwargs):
            start = time.perf_counter()
            stack.append(0.0)
            try:
                return function(*args, **kwargs)
            finally:
                inner = stack.pop()
                elapsed = time.perf_counter() - start
                totals[label] += elapsed - inner
                if stack:
                    stack[-1] += elapsed
        return wrapper

    for label, module_name, owner_name, name in _PARTS:
        module = importlib.import_module(module_name)
        owner = module if owner_name is None else getattr(module, owner_name)
        originals.append((owner, name, getattr(owner, name)))
        setattr(owner, name, timed(label, getattr(owner, name)))
    try:
        transient_figures(nodes)  # warm-up
        contact, sequence = _sequence(nodes)
        totals.clear()
        start = time.perf_counter()
        for u, w, r in sequence:
            contact.step(DT, radius=r, entrainment_speed=u, load_per_length=w)
        total = time.perf_counter() - start
    finally:
        for owner, name, function in reversed(originals):
            setattr(owner, name, function)
    return total / STEPS, {label: value / STEPS for label, value in totals.items()}


def print_profile():
    print(f"Where a transient step's time goes (ms per step, share of the step; {STEPS} steps, one pass):")
    profiles = {nodes: profile_step(nodes) for nodes in NODES}
    print(f"{'part':36s}" + "".join(f" {f'N = {n}':>16s}" for n in NODES))
    for label, *_ in _PARTS:
        row = ""
        for nodes in NODES:
            step, parts = profiles[nodes]
            value = parts.get(label, 0.0)
            row += f" {1e3 * value:8.3f} {100 * value / step:5.1f} %"
        print(f"{label:36s}{row}")
    row = ""
    for nodes in NODES:
        step, parts = profiles[nodes]
        rest = step - sum(parts.values())
        row += f" {1e3 * rest:8.3f} {100 * rest / step:5.1f} %"
    print(f"{'rest (Newton loop, step driver)':36s}{row}")
    print(f"{'step':36s}" + "".join(f" {1e3 * profiles[n][0]:8.3f} 100.0 %" for n in NODES))


def main():
    if "--profile" in sys.argv[1:]:
        print_profile()
        return
    quick = "--quick" in sys.argv[1:]
    nodes_list, steps, passes = (QUICK_NODES, QUICK_STEPS, 1) if quick else (NODES, STEPS, 3)
    m_value, l_value = moes_parameters(LOAD, RADIUS, REDUCED_MODULUS, SPEED, OIL.eta0, OIL.alpha)
    print(f"Operating point: w = {LOAD:g} N/m, R = {RADIUS:g} m, E' = {REDUCED_MODULUS:g} Pa, u = {SPEED} m/s,"
          f" eta0 = {OIL.eta0} Pa s, alpha = {OIL.alpha} 1/Pa  (M = {m_value:.1f}, L = {l_value:.2f})")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"Machine: {os.cpu_count()} cores, 1-minute load average {load:.2f} (timings scale with it)")
    print()
    print(f"{'N':>6} {'steady [s]':>11} {'iters':>6} {'residual':>10} {'h_c/Moes-1':>11}"
          f" {'step [ms]':>10} {'step/LU':>8} {'newton/step':>12} {'gmres/step':>11} {'LUs':>5}")
    step_times = []
    for nodes in nodes_list:
        steady_time, steady, moes_error = steady_figures(nodes, passes)
        runs = [transient_figures(nodes, steps) for _ in range(passes)]  # best of 3 passes: the machine's load drifts
        step_time, newton, krylov, lus, last = min(runs, key=lambda run: run[0])
        step_times.append(step_time)
        ratio = step_time / lu_time(nodes, 20 if not quick else 5)
        print(f"{nodes:>6} {steady_time:>11.3f} {steady.iterations:>6d} {steady.residual:>10.2e}"
              f" {moes_error:>+11.4f} {1e3 * step_time:>10.2f} {ratio:>8.2f} {newton:>12.2f} {krylov:>11.1f}"
              f" {lus:>5d}")
    print()
    if quick:
        print(f"Quick mode: N = {nodes_list[0]}, {steps} steps of {DT:g} s, one pass (no growth exponent, no "
              "threading comparison).")
        return
    slope = np.polyfit(np.log(NODES), np.log(step_times), 1)[0]
    print(f"Transient step cost grows as N^{slope:.2f} over N = {NODES[0]}..{NODES[-1]}"
          f" ({STEPS} steps of {DT:g} s per N, the LU refreshes included).")
    print()
    threading_comparison()


#: Workload of the threading comparison: a steady solve at N = 512 and the cam-like sequence at N = 256.
_WORKLOAD = """
import sys, time
sys.path.insert(0, {root!r})
if {unlimited}:
    from contact.threads import set_solver_blas_threads
    set_solver_blas_threads(None)
import benchmarks.ehl as bench
best = float("inf")
for _ in range(3):
    start = time.perf_counter()
    bench.solve_steady(bench.LOAD, bench.RADIUS, bench.REDUCED_MODULUS, bench.SPEED, bench.OIL, nodes=512)
    bench.transient_figures(256)
    best = min(best, time.perf_counter() - start)
print(best)
"""


def _workload_time(env_threads, unlimited=False):
    env = {k: v for k, v in os.environ.items() if k not in THREAD_ENVIRONMENT}
    if env_threads is not None:
        env["OPENBLAS_NUM_THREADS"] = env["OMP_NUM_THREADS"] = env["MKL_NUM_THREADS"] = str(env_threads)
    code = _WORKLOAD.format(root=str(Path(__file__).resolve().parents[1]), unlimited=unlimited)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.split()[-1])


def threading_comparison():
    """Plain script against an environment-limited one (two subprocesses; best of 3 in each)."""
    plain = limited = unlimited = np.inf
    for _ in range(2):  # interleaved rounds: the machine's load drifts
        plain = min(plain, _workload_time(None))
        limited = min(limited, _workload_time(1))
        unlimited = min(unlimited, _workload_time(None, unlimited=True))
    print("BLAS threads (steady N = 512 + 200 transient steps at N = 256, best of 6, separate processes):")
    print(f"  plain script (library limits BLAS itself): {plain:.3f} s")
    print(f"  OPENBLAS_NUM_THREADS=1 in the environment: {limited:.3f} s  (plain / limited = {plain / limited:.2f})")
    print(f"  limiter switched off (default BLAS threads): {unlimited:.3f} s  (x{unlimited / limited:.2f})")


if __name__ == "__main__":
    main()
