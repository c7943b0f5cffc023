"""The paper's coating what-if on its engine (Honda GX160 class OHV): soft and hard tappet coatings.

The default engine at its rated speed with a soft (phosphate/polymer, 40 GPa) and a hard (DLC, 250 GPa)
tappet coating of 1, 3 and 10 um against the uncoated tappet (the choice is explained in
:mod:`vtmodel.coating_study`): film and squeeze-cave depth at both entrainment reversals, friction energy
per revolution, the largest stresses in the coating, the substrate and at the interface, and one figure of
the trade-off (``coating_trade_off.png``).

Run ``python scenarios/gx160_coated.py`` (no arguments needed); ``--quick`` runs a short version (one
coating thickness, coarse EHL), ``--out DIR`` chooses the output folder (default ``output/gx160_coated``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from vtmodel import engines
from vtmodel.coating_study import run_coating_study, study_lines, trade_off_figure, write_study
from vtmodel.kinematics_report import kinematics_summary, plot_kinematics

ENGINE = "gx160_ohv"
#: The engine's rated speed (its default operating point).
SPEEDS_RPM = (3600.0,)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="scenarios/gx160_coated.py", description="Run the coating what-if.")
    parser.add_argument("--quick", action="store_true", help="short, coarse run (used by the tests)")
    parser.add_argument("--out", default=None, help="output folder (default output/gx160_coated)")
    args = parser.parse_args(argv)
    out_dir = Path(args.out or Path("output") / "gx160_coated")
    out_dir.mkdir(parents=True, exist_ok=True)
    params = engines.get(ENGINE)
    rpm = SPEEDS_RPM[-1]
    lines = kinematics_summary(params.with_engine_speed(rpm)).lines()
    files = [str(f) for f in plot_kinematics(params, out_dir, [rpm])]
    study = run_coating_study(params, rpm, quick=args.quick)
    lines += study_lines(study)
    files.append(str(write_study(study, out_dir / "coating_study.json")))
    files.append(str(trade_off_figure(study, out_dir / "coating_trade_off.png")))
    print("\n".join(lines))
    print(f"figures and results in {out_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
