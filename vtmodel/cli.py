"""The ``valvetrain`` console command.

    valvetrain run [ENGINE] [--quick] [--out DIR]     run a scenario (default: the paper's engine)
    valvetrain engines                                list the engine variants
    valvetrain kinematics [ENGINE] [--rpm RPM]        cam and follower kinematics report
    valvetrain report RESULTS.h5 [--out DIR]          figures from a results file, without re-running
    valvetrain replay RESULTS.h5 [--headless ...]     replay in Exudyn's viewer, or render frames headless
    valvetrain sweep ENGINE --speeds A:B:STEP ...     speed / design sweeps on Dask
"""

from __future__ import annotations

import argparse
import importlib
import sys


def _cmd_engines(args) -> int:
    from . import engines

    for name in engines.available():
        marker = " (default)" if name == engines.DEFAULT else ""
        print(f"{name}{marker}: {engines.get(name).description}")
    return 0


def _cmd_kinematics(args) -> int:
    from . import engines
    from .kinematics_report import kinematics_summary

    params = engines.get(args.engine)
    if args.rpm is not None:
        params = params.with_engine_speed(args.rpm)
    print("\n".join(kinematics_summary(params).lines()))
    return 0


def _cmd_run(args) -> int:
    from .scenario import scenario_main, scenario_speeds

    forwarded = (["--quick"] if args.quick else []) + (["--out", args.out] if args.out else [])
    return scenario_main(args.engine, scenario_speeds(args.engine), forwarded)


def _delegate(module: str, argv) -> int:
    return int(importlib.import_module(module).main(argv) or 0)


def build_parser() -> argparse.ArgumentParser:
    from . import engines

    parser = argparse.ArgumentParser(prog="valvetrain", description="Valve-train multi-physics on Exudyn.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run a scenario")
    p.add_argument("engine", nargs="?", default=engines.DEFAULT, choices=engines.available())
    p.add_argument("--quick", action="store_true")
    p.add_argument("--out", default=None)
    p.set_defaults(func=_cmd_run)
    p = sub.add_parser("engines", help="list engine variants")
    p.set_defaults(func=_cmd_engines)
    p = sub.add_parser("kinematics", help="cam kinematics report")
    p.add_argument("engine", nargs="?", default=engines.DEFAULT, choices=engines.available())
    p.add_argument("--rpm", type=float, default=None, help="engine speed [rpm]")
    p.set_defaults(func=_cmd_kinematics)
    for name in ("report", "replay", "sweep"):
        sub.add_parser(name, help=f"{name} (see 'valvetrain {name} --help')", add_help=False)
    return parser


#: Sub-commands whose arguments are parsed by their own module's main(argv).
_DELEGATED = {"report": "vtmodel.report", "replay": "vtmodel.replay", "sweep": "vtmodel.sweep_cli"}


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in _DELEGATED:
        return _delegate(_DELEGATED[argv[0]], argv[1:])
    args = build_parser().parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
