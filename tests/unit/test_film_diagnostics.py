"""Squeeze-cave detection on synthetic film shapes whose answer is known by construction."""

import numpy as np
import pytest

from contact.errors import ParameterError
from contact.film_diagnostics import film_ratio_min, squeeze_cave

X = np.linspace(-1e-4, 1e-4, 401)
HERTZ = np.where(np.abs(X) < 5e-5, 1e9 * np.sqrt(np.clip(1 - (X / 5e-5) ** 2, 0, None)), 0.0)


def test_ordinary_ehl_film_has_no_cave():
    # flat centre, outlet constriction at +x, film rising into the inlet at -x
    h = 1e-7 + 4e-4 * np.clip(-X - 5e-5, 0, None) ** 1.5 - 1e-8 * np.exp(-(((X - 4.5e-5) / 3e-6) ** 2))
    depth, position = squeeze_cave(X, h, HERTZ)
    assert depth == 0.0
    assert position == pytest.approx(4.5e-5, abs=1e-6)


def test_gaussian_dimple_depth_and_position_recovered():
    depth_true, centre = 20e-9, -1.5e-5
    h = 1e-7 + depth_true * np.exp(-(((X - centre) / 5e-6) ** 2))
    depth, position = squeeze_cave(X, h, HERTZ)
    # the enclosing minima are the flat 100 nm film, so the depth is the dimple height to 1e-3 relative
    assert depth == pytest.approx(depth_true, rel=1e-3)
    assert position == pytest.approx(centre, abs=X[1] - X[0])


def test_cave_outside_loaded_zone_is_ignored():
    h = 1e-7 + 20e-9 * np.exp(-(((X - 8e-5) / 3e-6) ** 2))
    depth, _ = squeeze_cave(X, h, HERTZ)
    assert depth == 0.0


def test_film_ratio_and_bad_input():
    assert film_ratio_min(np.array([4e-7, 2e-7]), 0.2e-6) == pytest.approx(1.0)
    with pytest.raises(ParameterError, match="roughness"):
        film_ratio_min(np.array([1e-7]), -1.0)
    with pytest.raises(ParameterError, match=r"h\[1\]"):
        squeeze_cave(X[:3], np.array([1.0, np.nan, 1.0]), np.ones(3))
