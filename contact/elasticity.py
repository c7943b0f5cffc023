"""Plane-strain elastic deflection of a line contact (SPEC section 4).

The combined normal surface displacement of the two bodies under a pressure
p(x) per unit length of contact is, for an infinite line contact,

    delta(x) = -(4 / (pi E')) * integral p(s) ln|(x - s) / l_d| ds

with E' = 2 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2) (note the 2: E' = 2 E*) and
l_d a datum length.  In two dimensions the displacement is only defined up to
an additive constant (it depends on the size of the bodies); the datum l_d
fixes that constant and is absorbed in the rigid separation h0 of the film
shape.  A positive delta opens the gap.

Discretisation: the pressure is piecewise constant on elements of width dx
centred on uniform nodes.  The influence of element j on node i is then exact,

    integral_{x_j - dx/2}^{x_j + dx/2} ln|x_i - s| ds = F(d + dx/2) - F(d - dx/2),
    F(t) = t ln|t| - t,  d = x_i - x_j,

so the influence matrix is symmetric Toeplitz; products with it are evaluated
by FFT (circulant embedding with zero padding) when that is cheaper than the
dense product.

References
----------
Johnson, K.L. (1985) Contact Mechanics. Cambridge University Press, ch. 2 (eq. 2.25b) and ch. 4.
Venner, C.H., Lubrecht, A.A. (2000) Multilevel Methods in Lubrication. Elsevier, ch. 7.
"""

from __future__ import annotations

import numpy as np
from scipy import fft as sp_fft
from scipy.linalg import toeplitz

from . import validation as check
from .errors import ParameterError

#: Node count from which products with the influence matrix use the FFT.
FFT_THRESHOLD = 384


def reduced_modulus(young1: float, poisson1: float, young2: float, poisson2: float) -> float:
    """Reduced modulus E' = 2 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2) [Pa].

    Parameters
    ----------
    young1, young2 : float
        Young's moduli of the two bodies [Pa].
    poisson1, poisson2 : float
        Poisson's ratios [-], in [0, 0.5).
    """
    e1 = check.positive("young1", young1, "Pa")
    e2 = check.positive("young2", young2, "Pa")
    n1 = check.in_range("poisson1", poisson1, "-", 0.0, 0.5, high_inclusive=False)
    n2 = check.in_range("poisson2", poisson2, "-", 0.0, 0.5, high_inclusive=False)
    return 2.0 / ((1.0 - n1**2) / e1 + (1.0 - n2**2) / e2)


def hertz_half_width(load_per_length: float, radius: float, reduced_modulus: float) -> float:
    """Hertz semi-width b = sqrt(8 w R / (pi E')) of a line contact [m].

    Parameters
    ----------
    load_per_length : float
        w [N/m].
    radius : float
        Reduced radius of curvature R [m].
    reduced_modulus : float
        E' [Pa].
    """
    return float(np.sqrt(8.0 * load_per_length * radius / (np.pi * reduced_modulus)))


def hertz_max_pressure(load_per_length: float, radius: float, reduced_modulus: float) -> float:
    """Hertz maximum pressure p_H = 2 w / (pi b) = E' b / (4 R) [Pa]."""
    b = hertz_half_width(load_per_length, radius, reduced_modulus)
    return 2.0 * load_per_length / (np.pi * b)


def hertz_pressure(x, load_per_length: float, radius: float, reduced_modulus: float):
    """Hertz semi-elliptic pressure p_H sqrt(1 - (x/b)^2) [Pa] at positions ``x`` [m]."""
    b = hertz_half_width(load_per_length, radius, reduced_modulus)
    p_h = hertz_max_pressure(load_per_length, radius, reduced_modulus)
    ratio = np.asarray(x, dtype=float) / b
    return p_h * np.sqrt(np.clip(1.0 - ratio**2, 0.0, None))


def _log_primitive(t):
    """F(t) = t ln|t| - t, with F(0) = 0."""
    t = np.asarray(t, dtype=float)
    out = -t.copy()
    nonzero = t != 0.0
    out[nonzero] += t[nonzero] * np.log(np.abs(t[nonzero]))
    return out


def log_kernel_column(nodes: int, spacing: float) -> np.ndarray:
    """First column of the Toeplitz matrix of integral ln|x_i - s| ds over element j.

    Parameters
    ----------
    nodes : int
        Number of uniform nodes N.
    spacing : float
        Node spacing, in the length unit in which the logarithm is taken
        (a dimensionless spacing dx / l_d gives the datum l_d).

    Returns
    -------
    ndarray
        k[m] = F(m dx + dx/2) - F(m dx - dx/2), m = 0..N-1 [same length unit].
    """
    distance = np.arange(nodes, dtype=float) * spacing
    return _log_primitive(distance + 0.5 * spacing) - _log_primitive(distance - 0.5 * spacing)


class InfluenceMatrix:
    """Symmetric Toeplitz influence matrix of the deflection, with fast products.

    ``apply(p)`` returns ``coefficient * sum_j k[|i-j|] p_j``; the FFT is used
    for ``nodes >= FFT_THRESHOLD`` (or when ``use_fft`` forces it).

    Parameters
    ----------
    nodes : int
        Number of uniform nodes N.
    spacing : float
        Node spacing in datum units [-].
    coefficient : float
        Factor multiplying the log integrals (for dimensional use
        -4 l_d / (pi E') with the spacing in units of l_d).
    use_fft : bool or None
        Force (True) or forbid (False) the FFT; None chooses by size.
    """

    def __init__(self, nodes: int, spacing: float, coefficient: float, use_fft: bool | None = None):
        self.nodes = int(nodes)
        self.column = coefficient * log_kernel_column(self.nodes, spacing)
        self.use_fft = self.nodes >= FFT_THRESHOLD if use_fft is None else bool(use_fft)
        size = 2 * self.nodes
        self._fft_size = sp_fft.next_fast_len(size, real=True)
        embedded = np.zeros(self._fft_size)
        embedded[: self.nodes] = self.column
        embedded[self._fft_size - self.nodes + 1:] = self.column[:0:-1]
        self._kernel_hat = sp_fft.rfft(embedded)
        self._dense = None

    @property
    def dense(self) -> np.ndarray:
        """The full N x N matrix (built once, on demand)."""
        if self._dense is None:
            self._dense = toeplitz(self.column)
        return self._dense

    def apply(self, values) -> np.ndarray:
        """Matrix-vector (or matrix-matrix, along axis 0) product."""
        values = np.asarray(values, dtype=float)
        if not self.use_fft:
            return self.dense @ values
        spectrum = sp_fft.rfft(values, n=self._fft_size, axis=0)
        if values.ndim == 2:
            spectrum *= self._kernel_hat[:, None]
        else:
            spectrum *= self._kernel_hat
        return sp_fft.irfft(spectrum, n=self._fft_size, axis=0)[: self.nodes]


def deflection(x, pressure, reduced_modulus: float, datum: float | None = None) -> np.ndarray:
    """Combined plane-strain deflection delta(x_i) [m] of a piecewise-constant pressure.

    Parameters
    ----------
    x : array_like
        Uniform node positions [m] (element j spans x_j +- dx/2).
    pressure : array_like
        Element pressures [Pa].
    reduced_modulus : float
        E' [Pa].
    datum : float, optional
        Datum length l_d of the logarithm [m]; default the domain length
        x[-1] - x[0].

    Returns
    -------
    ndarray
        delta [m]; positive values open the gap.
    """
    x = check.finite_array("x", x, "m", min_size=2)
    pressure = check.finite_array("pressure", pressure, "Pa", min_size=x.size)
    e_red = check.positive("reduced_modulus", reduced_modulus, "Pa")
    spacing = (x[-1] - x[0]) / (x.size - 1)
    if not np.allclose(np.diff(x), spacing, rtol=1e-9, atol=0.0):
        raise ParameterError("x", "non-uniform array", "m", "uniformly spaced nodes")
    datum = float(x[-1] - x[0]) if datum is None else check.positive("datum", datum, "m")
    matrix = InfluenceMatrix(x.size, spacing / datum, -4.0 * datum / (np.pi * e_red))
    return matrix.apply(pressure)
