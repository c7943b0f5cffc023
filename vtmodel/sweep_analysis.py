"""The sweep analyses under their established path (``vtmodel.sweep_analysis.find_float_onset`` and
``FloatOnset`` are an API): the names of :mod:`vtmodel.sweep.summary`, :mod:`vtmodel.sweep.onset`,
:mod:`vtmodel.sweep.curves` and :mod:`vtmodel.sweep.plots`."""

from .sweep.curves import SpeedCurve, speed_curves, summary_table
from .sweep.onset import QUICK_END_MARGIN, SURGE_SCAN_DIVISIONS, FloatOnset, find_float_onset, surge_scan_step
from .sweep.plots import plot_sweep
from .sweep.summary import FLOAT_KINDS, FLOAT_MIN_GAP, REQUIRED_ARRAYS, separates, summarize_results

__all__ = ["FLOAT_KINDS", "FLOAT_MIN_GAP", "QUICK_END_MARGIN", "REQUIRED_ARRAYS", "SURGE_SCAN_DIVISIONS",
           "FloatOnset", "SpeedCurve", "find_float_onset", "plot_sweep", "separates", "speed_curves",
           "summarize_results", "summary_table", "surge_scan_step"]
