"""Compiled kernels: the one place that decides how the project's hot loops are compiled.

The EHL, thermal and stress solvers spend much of a small problem's time in numpy's call overhead (tens of
small array operations per Newton pass). The loops that matter are written once, as plain Python over numpy
arrays, and compiled with Numba through :func:`jit`. Nothing else in the project imports Numba.

Choices, with their reasons:

- ``cache=True``: the machine code is stored beside the module (``__pycache__``), so the compile cost (about
  0.1-1 s a kernel) is paid once per installation, not per process.
- ``nogil=True``: a kernel releases the GIL, so threads in the stress worker or a sweep do not serialise on it.
- ``fastmath=False`` and ``error_model="numpy"``: IEEE arithmetic, the same rounding as the numpy code the
  kernels replace, and division by zero gives inf or nan as numpy does instead of raising; the solvers check
  their results for finiteness themselves.
- no ``parallel``: the kernels are small; threads would cost more than they save on these sizes (the same
  reason the BLAS threads are limited, see :mod:`contact.threads`).

Setting the environment variable ``NUMBA_DISABLE_JIT=1`` before the first import runs every kernel as plain
Python: the answers are the same and it is very slow; it is meant for debugging a kernel with pdb.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import numba

__all__ = ["jit"]

F = TypeVar("F", bound=Callable)


def jit(function: F) -> F:
    """Compile ``function`` (plain Python over numpy arrays and scalars) with the project's Numba options.

    Returns the compiled dispatcher; it is called exactly like ``function``. Types are inferred at the first call
    with each new set of argument types (float64 arrays and floats in the project's kernels).
    """
    return numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")(function)
