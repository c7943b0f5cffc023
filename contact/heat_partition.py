"""Frictional heat of the conjunction divided between the two surfaces (Blok's postulate, physics.md section 9).

The heat generated per unit area, q(x) = |(tau_viscous + tau_boundary) u_s| [W/m^2] (the shear on the nominal area
times the sliding speed), enters the two bodies as f(x) (the cam) and q(x) - f(x) (the tappet). Each body is a
half-space moving past the conjunction at its own surface speed (cam u_c = omega (rb + s + s''), tappet
u_t = omega s'', physics.md section 3); its surface temperature rise is Jaeger's moving line source
(:func:`contact.thermal.flash_temperature`): T_c = A_c f, T_t = A_t (q - f). Blok's postulate, that the two
surface temperatures agree at every node, is the linear system

    (A_c + A_t) f = A_t q,

solved by Levinson's recursion (the matrix is Toeplitz on the uniform grid with piecewise-constant cells; a compiled
kernel with the products by A_c and A_t, O(n^2) operations), its residual checked, with a dense LU as the
fallback. f is not clipped: where a surface is hotter than the other could make it alone, heat crosses the (thin)
film from one body to the other and f leaves [0, q] locally; the two shares always add up to the heat generated
(the friction power), node by node.

Speeds. Either sign works (a negative speed carries the heat towards -x): at the entrainment reversals the surfaces
move in opposite directions at equal speed, which is simply two mirrored kernels. The tappet passes through
u_t = 0 on the flanks, where a steady moving-source temperature would grow as ln(1 / |u_t|) without bound; a body
slower than the crossover speed V* = 2 exp(-gamma/2) sqrt(kappa / t) of the ``heating_time`` t
(:func:`contact.thermal.crossover_speed`) is taken as the stationary source heated for t, which is bounded; the
moving and the stationary answers share their near-field log profile at V* (their maxima differ there by a few per
cent, tested).

References
----------
Blok, H. (1937) Proc. General Discussion on Lubrication, IMechE 2, 222-235 (equal flash temperatures).
Jaeger, J.C. (1942) Proc. R. Soc. N.S.W. 76, 203-224 (moving sources; partition at high Peclet number).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import linalg

from . import validation as check
from .errors import ContactSolverError, ParameterError
from .jit import jit
from .thermal import (
    STEEL_CONDUCTIVITY,
    STEEL_DIFFUSIVITY,
    build_kernel,
    crossover_speed,
    uniform_spacing,
)

__all__ = ["STEEL", "HeatPartition", "HeatPartitioner", "ThermalBody", "frictional_heat_flux", "partition_heat"]


@dataclass(frozen=True)
class ThermalBody:
    """Thermal properties of a solid body.

    Parameters
    ----------
    conductivity : float
        K [W/m/K].
    diffusivity : float
        kappa = K / (rho c) [m^2/s].
    name : str
        Free text.
    """

    conductivity: float = STEEL_CONDUCTIVITY
    diffusivity: float = STEEL_DIFFUSIVITY
    name: str = "steel"

    def __post_init__(self):
        check.in_range("ThermalBody.conductivity", self.conductivity, "W/m/K", 0.01, 1000.0)
        check.in_range("ThermalBody.diffusivity", self.diffusivity, "m^2/s", 1e-9, 1e-3)

    @property
    def effusivity(self) -> float:
        """Thermal effusivity K / sqrt(kappa) [W s^0.5/m^2/K]."""
        return self.conductivity / math.sqrt(self.diffusivity)


#: Steel (see :data:`contact.thermal.STEEL_CONDUCTIVITY`).
STEEL = ThermalBody()


@dataclass
class HeatPartition:
    """Heat flux into cam and tappet and their surface temperature rises (SI units).

    Attributes
    ----------
    x : ndarray
        Nodes [m].
    heat_flux : ndarray
        Heat generated per unit area q [W/m^2].
    cam_heat_flux, tappet_heat_flux : ndarray
        Shares into cam and tappet [W/m^2] (sum q).
    cam_temperature, tappet_temperature : ndarray
        Surface temperature rises [K] above the bulk.
    cam_speed, tappet_speed : float
        Surface speeds used [m/s] (0 where the stationary limit was taken).
    friction_power : float
        Heat generated per unit length, int q dx [W/m].
    cam_heat, tappet_heat : float
        Heat into each body per unit length [W/m].
    """

    x: np.ndarray
    heat_flux: np.ndarray
    cam_heat_flux: np.ndarray
    tappet_heat_flux: np.ndarray
    cam_temperature: np.ndarray
    tappet_temperature: np.ndarray
    cam_speed: float
    tappet_speed: float
    friction_power: float
    cam_heat: float
    tappet_heat: float

    @property
    def flash_temperature(self) -> float:
        """The larger surface temperature rise of the two bodies [K]."""
        return float(max(self.cam_temperature.max(), self.tappet_temperature.max()))

    @property
    def temperature(self) -> np.ndarray:
        """Common surface temperature rise [K] (mean of the two; equal where Blok's postulate holds)."""
        return 0.5 * (self.cam_temperature + self.tappet_temperature)


def _kernel(n, h, speed, body, heating_time):
    floor = 0.0 if heating_time is None else crossover_speed(body.diffusivity, heating_time)
    used = speed if abs(speed) >= floor else 0.0
    if used == 0.0 and heating_time is None:
        raise ParameterError("heating_time", None, "s", "> 0, required at speed = 0",
                             "a steady stationary 2-D source has no finite temperature")
    # the arguments were checked by the partitioner and ThermalBody; the partitioner transforms the coefficients
    kernel = build_kernel(n, h, used, body.conductivity, body.diffusivity, "constant", heating_time, False)
    return kernel, used


def _postulate(cam, tappet, total, q):
    """Blok's postulate for the oriented offset coefficients ``cam``, ``tappet`` of A_c, A_t and their sum ``total``:
    (f, A_c f, A_t (q - f)) by Levinson's recursion, its residual checked; the dense LU if the recursion breaks
    down or its residual exceeds 1e-9 of A_t q (:func:`_postulate_kernel`)."""
    n = q.size
    out = np.empty((4, n))  # f, A_c f, A_t f, A_t q
    work = np.empty((2, n))
    if _postulate_kernel(cam, tappet, total, q, out, work):
        return out[0], out[1], out[3] - out[2]
    f = _dense_postulate(cam, tappet, out[3])
    return f, _toeplitz_apply(cam, f), _toeplitz_apply(tappet, q - f)


def _toeplitz_apply(coefficients, vector):
    out = np.empty(vector.size)
    _toeplitz_product(coefficients, vector, out)
    return out


@jit
def _toeplitz_product(coefficients, vector, out):
    """out = T vector, T[i, j] = coefficients[i - j + n - 1] (O(n^2), the inner loop down a column)."""
    n = vector.size
    for i in range(n):
        out[i] = 0.0
    for j in range(n):
        value = vector[j]
        column = coefficients[n - 1 - j:2 * n - 1 - j]  # a slice: the loop below vectorises
        for i in range(n):
            out[i] += column[i] * value


@jit
def _postulate_kernel(cam, tappet, total, q, out, work):
    """Rows of ``out``: f, A_c f, A_t f and A_t q for (A_c + A_t) f = A_t q (Toeplitz, offset coefficients).

    Returns True when Levinson's recursion succeeded and |(A_c + A_t) f - A_t q| <= 1e-9 max |A_t q|, else False
    (the caller then solves the system densely from ``out[3]``).
    """
    _toeplitz_product(tappet, q, out[3])
    if not _levinson_kernel(total, out[3], out[0], work[0], work[1]):
        return False
    _toeplitz_product(cam, out[0], out[1])
    _toeplitz_product(tappet, out[0], out[2])
    scale = 0.0
    residual = 0.0
    for i in range(q.size):
        scale = max(scale, abs(out[3, i]))
        residual = max(residual, abs(out[1, i] + out[2, i] - out[3, i]))
    return residual <= 1e-9 * scale


@jit
def _levinson_kernel(coefficients, rhs, x, forward, backward):
    """Levinson's recursion for T x = rhs, T[i, j] = coefficients[i - j + n - 1] (any Toeplitz matrix whose leading
    sections are regular); O(n^2) operations, in place in ``x`` and the two work arrays. Returns False on a
    breakdown (a singular leading section or a non-finite value), True otherwise.

    With F_k, B_k the solutions of T_k F_k = e_1 and T_k B_k = e_k of the leading k x k section, the section k + 1
    gives T_(k+1) [F_k; 0] = e_1 + a e_(k+1) and T_(k+1) [0; B_k] = b e_1 + e_(k+1), a = sum_j t(k - j) F_k[j] and
    b = sum_j t(-j - 1) B_k[j], so that F_(k+1) = ([F_k; 0] - a [0; B_k]) / (1 - a b) and
    B_(k+1) = ([0; B_k] - b [F_k; 0]) / (1 - a b); the solution grows as x_(k+1) = [x_k; 0] + (rhs[k] - c) B_(k+1),
    c = sum_j t(k - j) x_k[j] (Levinson 1947; Trench 1964; Golub & Van Loan, Matrix Computations, section 4.7).
    """
    n = rhs.size
    m = n - 1
    diagonal = coefficients[m]
    if diagonal == 0.0 or not np.isfinite(diagonal):
        return False
    forward[0] = 1.0 / diagonal
    backward[0] = 1.0 / diagonal
    x[0] = rhs[0] / diagonal
    for k in range(1, n):
        a = 0.0
        b = 0.0
        c = 0.0
        for j in range(k):
            t = coefficients[k - j + m]
            a += t * forward[j]
            c += t * x[j]
            b += coefficients[m - j - 1] * backward[j]
        denominator = 1.0 - a * b
        if denominator == 0.0 or not np.isfinite(denominator):
            return False
        scale = 1.0 / denominator
        # downwards, so that each update reads the old F[j] and B[j - 1] (F[k] and B[-1] are zero)
        old_backward = backward[k - 1]
        forward[k] = -a * old_backward * scale
        backward[k] = old_backward * scale
        for j in range(k - 1, 0, -1):
            old_forward = forward[j]
            old_backward = backward[j - 1]
            forward[j] = (old_forward - a * old_backward) * scale
            backward[j] = (old_backward - b * old_forward) * scale
        old_forward = forward[0]
        forward[0] = old_forward * scale
        backward[0] = -b * old_forward * scale
        gain = rhs[k] - c
        for j in range(k):
            x[j] += gain * backward[j]
        x[k] = gain * backward[k]
    for j in range(n):
        if not np.isfinite(x[j]):
            return False
    return True


def _dense_postulate(cam, tappet, rhs):
    n = rhs.size
    index = np.arange(n)[:, None] - np.arange(n)[None, :] + n - 1
    try:
        return linalg.solve(cam[index] + tappet[index], rhs, check_finite=False)
    except linalg.LinAlgError as error:
        raise ContactSolverError(f"heat partition: singular system ({error})", inputs=dict(nodes=n)) from None


class HeatPartitioner:
    """Blok's partition on one grid for one pair of surface speeds: the kernels built once, applied to many fluxes.

    Parameters are those of :func:`partition_heat` without the flux; call it with the flux [W/m^2].

    One call is one compiled pass (:func:`_postulate_kernel`): A_t q, Levinson's recursion for f, A_c f and A_t f
    (the residual check of the solve and the cam's temperature); the tappet's temperature A_t (q - f) = A_t q - A_t f.
    The products are direct sums, O(n^2) like the recursion.
    """

    def __init__(self, x, cam_speed, tappet_speed, cam: ThermalBody = STEEL, tappet: ThermalBody = STEEL, *,
                 heating_time=None):
        self.spacing = uniform_spacing(x)
        self.x = np.asarray(x, dtype=float).copy()
        uc = check.finite("cam_speed", cam_speed, "m/s")
        ut = check.finite("tappet_speed", tappet_speed, "m/s")
        if heating_time is not None:
            heating_time = check.positive("heating_time", heating_time, "s")
        n = self.x.size
        self.cam_kernel, self.cam_speed = _kernel(n, self.spacing, uc, cam, heating_time)
        self.tappet_kernel, self.tappet_speed = _kernel(n, self.spacing, ut, tappet, heating_time)
        self._coefficients = None  # oriented offset coefficients of A_c, A_t and A_c + A_t (formed on the first solve)

    def _prepare(self):
        cam, tappet = self.cam_kernel.offset_coefficients(), self.tappet_kernel.offset_coefficients()
        self._coefficients = (cam, tappet, cam + tappet)

    def __call__(self, heat_flux) -> HeatPartition:
        x = self.x
        q = check.finite_array("heat_flux", heat_flux, "W/m^2")
        if q.shape != x.shape:
            raise ParameterError("heat_flux", f"array with shape {q.shape}", "W/m^2", f"the shape of x, {x.shape}")
        if np.any(q < 0.0):
            i = int(np.argmin(q))
            check.non_negative(f"heat_flux[{i}]", q[i], "W/m^2")
        return self.partition(q)

    def partition(self, q) -> HeatPartition:
        """:meth:`__call__` for a flux already known to be a non-negative float array of the grid's shape.

        A non-finite flux still raises ParameterError (its sum is checked).
        """
        x, h, n = self.x, self.spacing, self.x.size
        total = float(q.sum() * h)
        if not math.isfinite(total):
            check.finite_array("heat_flux", q, "W/m^2")  # names the first bad node
            raise ParameterError("heat_flux", total, "W/m", "a finite total heat (int q dx)")
        if total == 0.0:
            zero = np.zeros(n)
            return HeatPartition(x=x.copy(), heat_flux=q.copy(), cam_heat_flux=zero, tappet_heat_flux=zero.copy(),
                                 cam_temperature=zero.copy(), tappet_temperature=zero.copy(),
                                 cam_speed=self.cam_speed, tappet_speed=self.tappet_speed, friction_power=0.0,
                                 cam_heat=0.0, tappet_heat=0.0)
        if self._coefficients is None:
            self._prepare()
        f, cam_temperature, tappet_temperature = _postulate(*self._coefficients, q)
        if not np.all(np.isfinite(f)):
            raise ContactSolverError("heat partition: non-finite heat flux",
                                     inputs=dict(cam_speed=self.cam_speed, tappet_speed=self.tappet_speed))
        g = q - f
        return HeatPartition(x=x.copy(), heat_flux=q.copy(), cam_heat_flux=f, tappet_heat_flux=g,
                             cam_temperature=cam_temperature, tappet_temperature=tappet_temperature,
                             cam_speed=self.cam_speed, tappet_speed=self.tappet_speed, friction_power=total,
                             cam_heat=float(f.sum() * h), tappet_heat=float(g.sum() * h))


def partition_heat(x, heat_flux, cam_speed, tappet_speed, cam: ThermalBody = STEEL, tappet: ThermalBody = STEEL, *,
                   heating_time=None) -> HeatPartition:
    """Divide the frictional heat between cam and tappet so that their surface temperatures agree.

    Parameters
    ----------
    x : array_like
        Uniform grid [m] (the flux is taken piecewise constant on cells centred on the nodes).
    heat_flux : array_like
        Heat generated per unit area [W/m^2], >= 0.
    cam_speed, tappet_speed : float
        Surface speeds relative to the conjunction [m/s], signed (+x: along the grid).
    cam, tappet : ThermalBody
        Thermal properties (default steel).
    heating_time : float, optional
        Time [s] a slow surface has been heated: a body slower than the crossover speed is taken as stationary for
        that time (module notes). Without it a zero speed raises ParameterError.

    Returns
    -------
    HeatPartition
        Blok's postulate holds at every node to the round-off of the solve (checked to 1e-9 of the right-hand
        side); the shares add up to the heat generated to round-off.
    """
    return HeatPartitioner(x, cam_speed, tappet_speed, cam, tappet, heating_time=heating_time)(heat_flux)


def frictional_heat_flux(tau_viscous, tau_boundary, sliding_speed: float) -> np.ndarray:
    """Heat generated per unit area q = |(tau_viscous + tau_boundary) u_s| [W/m^2].

    ``tau_viscous`` and ``tau_boundary`` are the shear stresses on the nominal area [Pa] (physics.md section 5, both
    signed with u_s), ``sliding_speed`` u_s [m/s]: all the friction work becomes heat at the surfaces.
    """
    us = check.finite("sliding_speed", sliding_speed, "m/s")
    tau = np.asarray(tau_viscous, dtype=float) + np.asarray(tau_boundary, dtype=float)
    return np.abs(tau * us)
