"""Results.loaded_mask / Results.loaded: the loaded, EHL-active view the summaries use."""

import numpy as np
import pytest

from contact.errors import ParameterError
from vtmodel.results import REQUIRED, Results


def _results(with_ehl=True):
    time = np.linspace(0.0, 1.0, 11)
    channels = {name: np.zeros_like(time) for name in REQUIRED}
    channels["time"] = time
    channels["cam_contact_force"] = np.array([0.0, 0.5, 4.0, 6.0, 50.0, 100.0, 80.0, 5.0, 4.9, 0.1, 0.0])
    channels["film_thickness_min"] = np.array([5e-6, 5e-6, 3e-7, 2e-7, 9e-8, 8e-8, 7e-8, 1e-8, 2e-8, 5e-6, 5e-6])
    units = {name: "-" for name in channels}
    if with_ehl:
        channels["ehl_active"] = np.array([0, 0, 1, 1, 1, 1, 1, 1, 0, 0, 0], dtype=float)
        units["ehl_active"] = "1"
    return Results(channels, units, [], {"engine_speed_rpm": 3000.0})


def test_the_view_holds_the_ehl_active_samples_with_at_least_five_percent_of_the_peak_force():
    results = _results()
    expected = np.array([0, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0], dtype=bool)  # 4 N < 5 N; 4.9 N is outside the window
    assert np.array_equal(results.loaded_mask(), expected)
    view = results.loaded()
    assert len(view) == 5 and view.channel_names == results.channel_names
    assert view.film_thickness_min.min() == 1e-8
    assert view.metadata == results.metadata and view.units == results.units
    assert np.array_equal(results.loaded_mask(0.0), results.ehl_active > 0)
    assert len(results) == 11  # the run itself is untouched


def test_without_an_ehl_channel_only_the_force_counts_and_bad_fractions_are_refused():
    results = _results(with_ehl=False)
    assert np.array_equal(results.loaded_mask(), results.cam_contact_force >= 5.0)
    for bad in (-0.1, 1.5, float("nan"), "half"):
        with pytest.raises(ParameterError, match="load_fraction"):
            results.loaded_mask(bad)
