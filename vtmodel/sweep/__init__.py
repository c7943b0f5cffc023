"""Sweeps of engine speed and design parameters on Dask: cases, the results folder, the run, the analyses.

Modules, each importing only those above it:

* :mod:`~vtmodel.sweep.cases` -- what one run of a sweep is (:class:`Case`), its stable key, design changes by
  dotted parameter path;
* :mod:`~vtmodel.sweep.store` -- the results folder: the lock, and finished cases verified on resume;
* :mod:`~vtmodel.sweep.summary` -- one run reduced to scalar metrics (seating, friction loss, film, separations);
* :mod:`~vtmodel.sweep.run` -- :func:`run_sweep` and :func:`run_case` on a local cluster, a scheduler or
  synchronously; the index and the records;
* :mod:`~vtmodel.sweep.onset` -- :func:`find_float_onset`, the jump / float onset speed;
* :mod:`~vtmodel.sweep.curves` -- speed curves per design and their table;
* :mod:`~vtmodel.sweep.plots` -- the figures (:func:`plot_sweep`; matplotlib imported when called);
* :mod:`~vtmodel.sweep.cli` -- ``valvetrain sweep``.

The names below are the package's public interface (``vtmodel.sweep.run_sweep``, ``vtmodel.sweep.Case``, ...);
``vtmodel.sweep_analysis`` gives the analysis names under their established path.

Examples
--------
>>> from vtmodel import sweep
>>> cases = sweep.make_cases("gx160_ohv", [2000.0, 3000.0], designs=sweep.design_grid({"spring.preload": [50, 60]}))
>>> len(cases)
4
>>> report = sweep.run_sweep(cases, "output/sweep_preload")          # doctest: +SKIP
"""

from .cases import (
    CASES_DIR,
    CONTACTS,
    INDEX_NAME,
    RESERVED_PATHS,
    SCHEMA_VERSION,
    STATUS_FAILED,
    STATUS_OK,
    STATUS_PENDING,
    SYNCHRONOUS,
    Case,
    apply_overrides,
    design_grid,
    load_scenario,
    make_cases,
    parameter_paths,
    parameter_unit,
)
from .curves import SpeedCurve, speed_curves, summary_table
from .onset import FloatOnset, find_float_onset, surge_scan_step
from .plots import plot_sweep
from .run import (
    CONNECT_TIMEOUT,
    LOCAL_CLUSTER_OPTIONS,
    SweepReport,
    open_client,
    read_index,
    read_records,
    record_path,
    results_path,
    run_case,
    run_sweep,
    worker_count,
)
from .store import LOCK_NAME, SweepLockedError, sweep_lock, verify_results_file
from .summary import FLOAT_KINDS, FLOAT_MIN_GAP, separates, summarize_results

__all__ = [
    "CASES_DIR",
    "CONNECT_TIMEOUT",
    "CONTACTS",
    "FLOAT_KINDS",
    "FLOAT_MIN_GAP",
    "INDEX_NAME",
    "LOCAL_CLUSTER_OPTIONS",
    "LOCK_NAME",
    "RESERVED_PATHS",
    "SCHEMA_VERSION",
    "STATUS_FAILED",
    "STATUS_OK",
    "STATUS_PENDING",
    "SYNCHRONOUS",
    "Case",
    "FloatOnset",
    "SpeedCurve",
    "SweepLockedError",
    "SweepReport",
    "apply_overrides",
    "design_grid",
    "find_float_onset",
    "load_scenario",
    "make_cases",
    "open_client",
    "parameter_paths",
    "parameter_unit",
    "plot_sweep",
    "read_index",
    "read_records",
    "record_path",
    "results_path",
    "run_case",
    "run_sweep",
    "separates",
    "speed_curves",
    "summarize_results",
    "summary_table",
    "surge_scan_step",
    "sweep_lock",
    "verify_results_file",
    "worker_count",
]
