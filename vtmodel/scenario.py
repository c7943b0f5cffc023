"""The scenario runner behind ``scenarios/<engine>.py`` and ``valvetrain run``.

A scenario is an engine variant and a set of engine speeds.  Running it writes
the figures and results into an output folder and prints a short summary.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from . import engines
from .kinematics_report import kinematics_summary, plot_kinematics


def scenario_speeds(engine: str) -> tuple:
    """The engine speeds [rpm] of the scenario script ``scenarios/<engine>.py``."""
    import runpy

    script = Path(__file__).resolve().parents[1] / "scenarios" / f"{engine}.py"
    if script.exists():
        return tuple(runpy.run_path(str(script))["SPEEDS_RPM"])
    rpm = engines.get(engine).operating_point.engine_speed_rpm
    return (rpm,)


def build_parser(engine: str) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=f"scenarios/{engine}.py", description=f"Run the {engine} scenario.")
    parser.add_argument("--quick", action="store_true", help="short run (used by the tests)")
    parser.add_argument("--out", default=None, help=f"output folder (default output/{engine})")
    return parser


def run_scenario(engine: str, speeds_rpm, *, quick: bool = False, out_dir=None) -> dict:
    """Run the scenario; returns a dict with the summary lines and written files."""
    params = engines.get(engine)
    out_dir = Path(out_dir or Path("output") / engine)
    out_dir.mkdir(parents=True, exist_ok=True)
    lines = []
    for rpm in speeds_rpm:
        summary = kinematics_summary(params.with_engine_speed(rpm))
        lines.extend(summary.lines() if rpm == speeds_rpm[-1] else [])
    files = plot_kinematics(params, out_dir, list(speeds_rpm))
    return {"lines": lines, "files": [str(f) for f in files], "out_dir": str(out_dir)}


def scenario_main(engine: str, speeds_rpm, argv=None) -> int:
    args = build_parser(engine).parse_args(argv)
    speeds = tuple(speeds_rpm)
    if args.quick:
        speeds = speeds[-1:]
    result = run_scenario(engine, speeds, quick=args.quick, out_dir=args.out)
    print("\n".join(result["lines"]))
    print(f"figures and results in {result['out_dir']}")
    return 0
