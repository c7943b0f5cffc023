"""``valvetrain report``: figures and the summary from results files, without re-running anything.

    valvetrain report output/gx160_ohv/*.h5 [--out DIR]

Reads the HDF5 files written by :meth:`vtmodel.results.Results.save` (no Exudyn
system is built), prints each run's summary and writes the paper's figures:
tappet velocity at all the given speeds (Fig. 5), and for the last file the
valve motion, film and pressure, coefficient of friction (Fig. 9), squeeze cave
(Fig. 11), the pressure/film/shear sequence through the wind-up reversal
(Fig. 8) and the subsurface stress maps (Fig. 10) when EHL fields are stored.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from .scenario import wrapped_angle


def _wind_up_angle(results) -> float:
    """Angle [rad] of the first entrainment reversal in the stored run (sign change of u from + to -)."""
    u = np.asarray(results.entrainment_speed)
    angle = wrapped_angle(results.cam_angle)
    crossings = np.flatnonzero((u[:-1] > 0.0) & (u[1:] <= 0.0) & (np.abs(angle[:-1]) < math.pi / 2))
    if crossings.size == 0:
        return 0.0
    return float(angle[crossings[0]])


def make_report(paths, out_dir) -> list[Path]:
    """Write the figures for the results files ``paths`` into ``out_dir``; returns the written files."""
    from . import plots
    from .results import load_results
    from .scenario import summarise

    runs = [load_results(p) for p in paths]
    runs.sort(key=lambda r: r.metadata.get("engine_speed_rpm", 0.0))
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    files = [plots.tappet_velocity_figure(runs, out_dir / "tappet_velocity.png")]
    main = runs[-1]
    files.append(plots.valve_motion_figure(main, out_dir / "valve_motion.png"))
    coupled = "film_thickness_min" in main.channel_names
    for results in runs:
        if "film_thickness_min" in results.channel_names:
            print("\n".join(summarise(results).lines()))
    if coupled:
        wind_up = _wind_up_angle(main)
        files.append(plots.film_over_cycle_figure(main, out_dir / "film_and_pressure.png"))
        files.append(plots.friction_coefficient_figure(main, out_dir / "friction_coefficient.png"))
        files.append(plots.squeeze_cave_figure(main, out_dir / "squeeze_cave.png", wind_up))
        fields = getattr(main, "fields", None)
        if fields:
            files.append(plots.reversal_sequence_figure(main, out_dir / "reversal_sequence.png", wind_up))
            files.extend(_stress_maps(main, out_dir, wind_up))
    return files


def _stress_maps(results, out_dir, wind_up):
    """Fig. 10 style maps at the stored fields nearest to the wind-up reversal and the nose."""
    from .stress_plots import write_stress_maps

    fields = results.fields
    angles = wrapped_angle(fields["cam_angle"])
    picks = sorted({int(np.argmin(np.abs(angles - target))) for target in (wind_up + math.radians(1.0), 0.0)})
    tau = np.asarray(fields["tau_viscous"]) + np.asarray(fields["tau_boundary"])
    written = write_stress_maps(np.asarray(fields["x"]), np.asarray(fields["pressure"]), tau, angles, picks, out_dir)
    return [Path(p) for p in written]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="valvetrain report", description=__doc__.splitlines()[0])
    parser.add_argument("results", nargs="+", help="results files (.h5)")
    parser.add_argument("--out", default=None, help="output folder (default: beside the first file)")
    args = parser.parse_args(argv)
    out = args.out or str(Path(args.results[0]).parent / "report")
    files = make_report(args.results, out)
    print(f"{len(files)} figures in {out}")
    return 0
