"""Wall time of one camshaft revolution of the default engine at 3600 engine rpm with the `hertz` contact.

Prints the wall time, the number of accepted steps, the real-time factor (simulated time / wall
time; > 1 is faster than real time; one revolution at 3600 engine rpm lasts 33.3 ms) and where the
time goes: the number of calls of each Python user function, its measured cost per call, and the
remainder spent in Exudyn's C++ solver.  Timing never decides a test.

    python benchmarks/chain_cycle.py [--rpm 3600] [--integrator dopri5] [--step-angle-deg 0.02]
"""

from __future__ import annotations

import argparse
import math
import time

import vtmodel
from vtmodel import chain as chain_module
from vtmodel import engines


def _cost_per_call(function, arguments, repeat=20000):
    start = time.perf_counter()
    for _ in range(repeat):
        function(*arguments)
    return (time.perf_counter() - start) / repeat


def _trivial_callback_cost(steps=20000):
    """Seconds per call of a trivial Python spring-force user function called from Exudyn's RK44."""
    import exudyn as exu
    import exudyn.itemInterface as items

    def run(with_function):
        system_container = exu.SystemContainer()
        mbs = system_container.AddSystem()
        ground = mbs.AddNode(items.NodePointGround())
        marker_ground = mbs.AddMarker(items.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
        node = mbs.AddNode(items.Node1D(referenceCoordinates=[0.0], initialCoordinates=[1e-3],
                                        initialVelocities=[0.0]))
        mbs.AddObject(items.ObjectMass1D(nodeNumber=node, mass=1.0))
        marker = mbs.AddMarker(items.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        function = (lambda mbs_, t, i, d, v, k, c, o: 100.0 * d) if with_function else 0
        mbs.AddObject(items.CoordinateSpringDamper(markerNumbers=[marker_ground, marker], stiffness=100.0,
                                                   springForceUserFunction=function))
        mbs.Assemble()
        settings = exu.SimulationSettings()
        settings.timeIntegration.numberOfSteps = steps
        settings.timeIntegration.endTime = 1.0
        settings.timeIntegration.verboseMode = 0
        settings.solution.file.write = False
        start = time.perf_counter()
        mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.RK44)
        return time.perf_counter() - start

    return max(run(True) - run(False), 0.0) / (5 * steps)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rpm", type=float, default=3600.0, help="engine speed [rpm]")
    parser.add_argument("--integrator", default="dopri5")
    parser.add_argument("--step-angle-deg", type=float, default=None, help="largest step in cam degrees")
    args = parser.parse_args(argv)
    params = engines.get()
    options = {"engine_speed_rpm": args.rpm, "revolutions": 1, "integrator": args.integrator}
    if args.step_angle_deg is not None:
        options["step_angle"] = math.radians(args.step_angle_deg)
    vtmodel.simulate(params, **options)  # warm-up (imports, caches)

    # count the calls of every Python user function (wrapping the factories of vtmodel.chain)
    counts = {"cam": 0, "unilateral": 0}
    samples = {}
    original_cam, original_unilateral = chain_module._cam_user_function, chain_module._unilateral_user_function

    def counting_cam(*factory_args):
        function = original_cam(*factory_args)

        def wrapped(*call):
            counts["cam"] += 1
            value = function(*call)
            if value > 0.0 or "cam" not in samples:  # keep a call in contact, as during the event
                samples["cam"] = (function, call)
            return value

        return wrapped

    def counting_unilateral(*factory_args):
        function = original_unilateral(*factory_args)

        def wrapped(*call):
            counts["unilateral"] += 1
            if counts["unilateral"] == 140000 or "unilateral" not in samples:
                samples["unilateral"] = (function, call)
            return function(*call)

        return wrapped

    chain_module._cam_user_function, chain_module._unilateral_user_function = counting_cam, counting_unilateral
    try:
        vtmodel.simulate(params, **options)
    finally:
        chain_module._cam_user_function, chain_module._unilateral_user_function = original_cam, original_unilateral

    best = None
    for _ in range(3):
        start = time.perf_counter()
        results = vtmodel.simulate(params, **options)
        wall = time.perf_counter() - start
        if best is None or wall < best[0]:
            best = (wall, results)
    wall, results = best
    statistics = results.metadata["statistics"]
    simulated = statistics["end_time"]
    steps = statistics["steps"]
    solve = statistics["wall_time"]
    print(f"engine {params.name}, {args.rpm:.0f} engine rpm, contact 'hertz', integrator {args.integrator}")
    print(f"simulated time     {simulated * 1e3:8.2f} ms (one camshaft revolution)")
    print(f"wall time          {wall * 1e3:8.1f} ms (simulate total), {solve * 1e3:.1f} ms in Exudyn's solve")
    print(f"accepted steps     {steps:8d} (largest step {statistics['time_step'] * 1e6:.2f} us)")
    print(f"real-time factor   {simulated / wall:8.3f} (simulated / wall; > 1 = faster than real time)")
    cam_function, cam_call = samples["cam"]
    cam_cost = _cost_per_call(cam_function, cam_call)
    if "unilateral" in samples:
        unilateral_function, unilateral_call = samples["unilateral"]
        unilateral_cost = _cost_per_call(unilateral_function, unilateral_call)
    else:  # symbolic (C++) tip and seat contacts: no Python calls
        unilateral_cost = 0.0
    cam_time = counts["cam"] * cam_cost
    unilateral_time = counts["unilateral"] * unilateral_cost
    print("where the time goes (calls x measured cost per call):")
    print(f"  cam-tappet Python user function  {counts['cam']:8d} calls x {cam_cost * 1e6:5.2f} us = "
          f"{cam_time * 1e3:7.1f} ms ({counts['cam'] / steps:.1f} per step)")
    print(f"  tip + seat Python user functions {counts['unilateral']:8d} calls x {unilateral_cost * 1e6:5.2f} us = "
          f"{unilateral_time * 1e3:7.1f} ms (0 calls: symbolic user functions, evaluated in C++)")
    trivial = _trivial_callback_cost()
    print(f"  Python callback overhead: Exudyn -> Python -> Exudyn round trip {trivial * 1e6:.2f} us per call "
          f"(x {counts['cam'] + steps} cam + post-step calls = {(counts['cam'] + steps) * trivial * 1e3:.1f} ms)")
    rest = solve - cam_time - unilateral_time
    print(f"  Exudyn C++ (integrator, C++ springs, post-step hook, call overhead) ~ {rest * 1e3:7.1f} ms "
          f"({rest / steps * 1e6:.2f} us per step)")
    print(f"  post-processing (forces, events, Results) {(wall - solve) * 1e3:7.1f} ms")


if __name__ == "__main__":
    main()
