"""Small checks used by every parameter dataclass and public function.

Each check raises :class:`~contact.errors.ParameterError` naming the field, the
value, the unit and the allowed range.  NaN and infinity are rejected
everywhere.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ParameterError


def _as_float(field: str, value, unit: str) -> float:
    if isinstance(value, (bool, str, bytes)):
        raise ParameterError(field, value, unit, "a finite real number")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ParameterError(field, value, unit, "a finite real number") from None
    if not math.isfinite(number):
        raise ParameterError(field, value, unit, "a finite real number")
    return number


def finite(field: str, value, unit: str = "") -> float:
    """Return ``value`` as float; reject NaN, inf and non-numbers."""
    return _as_float(field, value, unit)


def positive(field: str, value, unit: str = "") -> float:
    """Return ``value`` as float; it must be finite and > 0."""
    number = _as_float(field, value, unit)
    if not number > 0.0:
        raise ParameterError(field, value, unit, "> 0")
    return number


def non_negative(field: str, value, unit: str = "") -> float:
    """Return ``value`` as float; it must be finite and >= 0."""
    number = _as_float(field, value, unit)
    if not number >= 0.0:
        raise ParameterError(field, value, unit, ">= 0")
    return number


def in_range(field: str, value, unit: str, low: float, high: float, *,
             low_inclusive: bool = True, high_inclusive: bool = True) -> float:
    """Return ``value`` as float; it must lie in the interval [low, high] (or open ends)."""
    number = _as_float(field, value, unit)
    ok_low = number >= low if low_inclusive else number > low
    ok_high = number <= high if high_inclusive else number < high
    if not (ok_low and ok_high):
        left = "[" if low_inclusive else "("
        right = "]" if high_inclusive else ")"
        raise ParameterError(field, value, unit, f"{left}{low:g}, {high:g}{right}")
    return number


def choice(field: str, value, allowed) -> str:
    """Return ``value`` if it is one of ``allowed``; else suggest the closest names."""
    allowed = tuple(allowed)
    if value in allowed:
        return value
    import difflib

    close = difflib.get_close_matches(str(value), [str(a) for a in allowed], n=3)
    hint = f"best matches: {', '.join(close)}" if close else ""
    raise ParameterError(field, value, "", "one of " + ", ".join(map(str, allowed)), hint)


def finite_array(field: str, values, unit: str = "", *, ndim: int | None = 1,
                 min_size: int = 1) -> np.ndarray:
    """Return ``values`` as a float array; every entry must be finite."""
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(field, values, unit, "an array of finite real numbers") from None
    if ndim is not None and array.ndim != ndim:
        raise ParameterError(field, f"array with shape {array.shape}", unit, f"a {ndim}-D array")
    if array.size < min_size:
        raise ParameterError(field, f"array of size {array.size}", unit, f"at least {min_size} entries")
    bad = ~np.isfinite(array)
    if bad.any():
        index = int(np.flatnonzero(bad.ravel())[0])
        raise ParameterError(f"{field}[{index}]", float(array.ravel()[index]), unit, "finite values")
    return array
