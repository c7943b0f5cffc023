"""Surface temperature of a half-space moving past a heat source (physics.md section 9, Jaeger's moving line source).

A half-space of conductivity K [W/m/K] and diffusivity kappa [m^2/s] whose surface moves at V [m/s] along +x
past a steady heat flux q(x') [W/m^2] on its surface y = 0 has the steady surface temperature rise (Jaeger 1942;
Carslaw & Jaeger 1959, section 10.7)

    T(x) = 1 / (pi K) * integral q(x') exp(V (x - x') / (2 kappa)) K_0(|V| |x - x'| / (2 kappa)) dx'.

The heat is carried downstream (towards +x for V > 0, towards -x for V < 0). The Peclet number of a source of
half-width b is Pe = |V| b / (2 kappa).

Discretisation (exact for the interpolated flux). The flux is interpolated between the nodes of a uniform grid,
piecewise linearly (``interpolation="linear"``, the default: the hat functions of the nodes, zero beyond the end
nodes) or piecewise constantly (``"constant"``: node j carries q_j over [x_j - dx/2, x_j + dx/2]). The integral of
the kernel against each hat or cell is done in closed form: with s = a (x - x'), a = |V| / (2 kappa), and
g(s) = exp(s) K_0(|s|),

    int_0^s g   = s (K_0(s) + K_1(s)) exp(s) - 1                       (s > 0)
                = -(u (K_0(u) - K_1(u)) exp(-u) + 1),  u = -s         (s < 0)
    int_0^s t g = s/3 (s K_0(s) + (s - 1) K_1(s)) exp(s) + 1/3        (s > 0)
                = u/3 (u K_0(u) - (u + 1) K_1(u)) exp(-u) + 1/3       (s < 0)

(differentiate to check; K_0' = -K_1, K_1' = -K_0 - K_1/s), evaluated with the exponentially scaled Bessel functions
and, for |s| < 0.05, by their power series, so the log singularity of K_0 at s = 0 is integrated exactly and no
quadrature error enters. The influence coefficients depend only on the offset of two nodes (a Toeplitz matrix):
they are built once per (grid, speed) in O(n) and applied as an FFT convolution.

Stationary limit. On an infinite half-plane a steady 2-D line source has no steady state (its temperature grows
as ln t without bound), and the steady moving solution grows as ln(1 / |V|) when V -> 0. So ``speed = 0`` needs
the time t [s] the source has been on, ``heating_time``: the surface temperature of the half-space heated by the
stationary flux from t = 0 on (Carslaw & Jaeger 10.3, continuous line source, doubled for the insulated surface),

    T(x, t) = 1 / (2 pi K) * integral q(x') E_1((x - x')^2 / (4 kappa t)) dx',

also integrated in closed form per cell (int_0^r E_1(s^2/c) ds = r E_1(r^2/c) + sqrt(pi c) erf(r / sqrt(c)), and
int_0^r s E_1(s^2/c) ds = c/2 (z E_1(z) - exp(-z) + 1), z = r^2/c). It is positive, symmetric and decays beyond
sqrt(4 kappa t). Near the source both it and the moving solution at Pe -> 0 are the log profile
-1/(pi K) int q ln(|x - x'| / L): L = 2 exp(-gamma/2) sqrt(kappa t) and L = 4 exp(-gamma) kappa / |V|, which agree
when t = 4 exp(-gamma) kappa / V^2 (about 2.2 kappa / V^2, the time the moving source needs to reach its steady
state); :func:`crossover_speed` gives that speed for a heating time.

References
----------
Jaeger, J.C. (1942) Moving sources of heat and the temperature at sliding contacts. Proc. R. Soc. N.S.W. 76, 203-224.
Carslaw, H.S., Jaeger, J.C. (1959) Conduction of Heat in Solids, 2nd ed. Oxford, sections 10.3 and 10.7.
Blok, H. (1937) Theoretical study of temperature rise at surfaces of actual contact under oiliness lubricating
    conditions. Proc. General Discussion on Lubrication, IMechE 2, 222-235.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import fft, special

from . import validation as check
from .errors import ParameterError
from .jit import jit

__all__ = ["INTERPOLATIONS", "STEEL_CONDUCTIVITY", "STEEL_DIFFUSIVITY", "MovingSourceKernel", "blok_band_maximum",
           "build_kernel", "crossover_speed", "exponential_integral", "flash_temperature", "kernel_antiderivatives",
           "moving_source_kernel", "uniform_spacing"]

#: Thermal properties of bearing / case-hardening steel used as defaults of the project (AISI 52100 class):
#: conductivity 46.7 W/m/K, diffusivity 1.2e-5 m^2/s (Incropera & DeWitt, Fundamentals of Heat and Mass
#: Transfer, table A.1, plain carbon / low-alloy steels: 42-52 W/m/K, 1.2-1.5e-5 m^2/s).
STEEL_CONDUCTIVITY = 46.7  # [W/m/K]
STEEL_DIFFUSIVITY = 1.2e-5  # [m^2/s]

INTERPOLATIONS = ("linear", "constant")

_EULER_GAMMA = 0.5772156649015329
_SERIES_LIMIT = 0.05  # |s| below which the antiderivatives use their power series
_SERIES_TERMS = 14


def _series_coefficients(terms: int):
    """Coefficients of exp(t) K_0(t) = -ln(t/2) A(t) + B(t), A = sum a_m t^m, B = sum b_m t^m (t > 0)."""
    exp_c = np.array([1.0 / math.factorial(m) for m in range(terms)])
    i0_c = np.zeros(terms)
    k0_rest = np.zeros(terms)  # K_0 + ln(t/2) I_0 = -gamma I_0 + sum_k H_k (t^2/4)^k / (k!)^2
    harmonic = 0.0
    for k in range(terms // 2 + 1):
        if 2 * k >= terms:
            break
        if k > 0:
            harmonic += 1.0 / k
        term = 1.0 / (4.0**k * math.factorial(k) ** 2)
        i0_c[2 * k] = term
        k0_rest[2 * k] = term * (harmonic - _EULER_GAMMA)
    a = np.convolve(exp_c, i0_c)[:terms]
    b = np.convolve(exp_c, k0_rest)[:terms]
    return a, b


_SERIES_A, _SERIES_B = _series_coefficients(_SERIES_TERMS)


def _series_matrix():
    """Columns: the polynomials P_A, P_B (zeroth moment) and Q_A, Q_B (first moment) of the small-|s| series.

    With L = ln(|s|/2): int_0^s g = s (-L P_A(s) + P_B(s)) and int_0^s t g = s^2 (-L Q_A(s) + Q_B(s)),
    P_A = sum a_m s^m/(m+1), P_B = sum (a_m/(m+1) + b_m) s^m/(m+1), Q_A, Q_B the same with m+2 (term-by-term
    integration of the expansion of exp(t) K_0(|t|)).
    """
    m = np.arange(_SERIES_TERMS, dtype=float)
    return np.column_stack([_SERIES_A / (m + 1.0), (_SERIES_A / (m + 1.0) + _SERIES_B) / (m + 1.0),
                            _SERIES_A / (m + 2.0), (_SERIES_A / (m + 2.0) + _SERIES_B) / (m + 2.0)])


_SERIES_MATRIX = _series_matrix()


def kernel_antiderivatives(s):
    """Closed-form int_0^s g(t) dt and int_0^s t g(t) dt of g(t) = exp(t) K_0(|t|) [-].

    Exact to round-off for any real ``s`` (array); 0 at s = 0.
    """
    s = np.asarray(s, dtype=float)
    m0_pos, m1_pos, m0_neg, m1_neg = _antiderivatives_both_signs(np.abs(s).ravel(), True)
    positive = s.ravel() > 0.0
    return (np.where(positive, m0_pos, m0_neg).reshape(s.shape),
            np.where(positive, m1_pos, m1_neg).reshape(s.shape))


def _antiderivatives_both_signs(t, first_moment):
    """The antiderivatives at s = +t and s = -t (t >= 0, 1-D) from one Bessel pass: (m0(t), m1(t), m0(-t), m1(-t));
    the first moments are None unless ``first_moment``."""
    t = np.ascontiguousarray(t, dtype=float)
    u = np.where(t >= _SERIES_LIMIT, t, 1.0)  # the Bessel functions only where the closed forms use them
    out = np.empty((4 if first_moment else 2, t.size))
    _antiderivative_kernel(t, special.k0e(u), special.k1e(u), _SERIES_MATRIX, _SERIES_LIMIT, out)
    if first_moment:
        return out[0], out[2], out[1], out[3]
    return out[0], None, out[1], None


@jit
def _antiderivative_kernel(t, k0e, k1e, series, limit, out):
    """Rows of ``out``: int_0^s g at s = t and s = -t, and (if ``out`` has four rows) int_0^s t g at s = t, -t.

    ``k0e``, ``k1e``: exp(u) K_0(u), exp(u) K_1(u) at u = t where t >= ``limit`` (the closed forms of the module
    notes); below it the power series with the coefficient columns ``series`` (:func:`_series_matrix`) in
    L = ln(|s|/2), Horner's scheme; 0 at t = 0.
    """
    moments = out.shape[0] == 4
    terms = series.shape[0]
    for i in range(t.size):
        u = t[i]
        if u == 0.0:
            for row in range(out.shape[0]):
                out[row, i] = 0.0
        elif u < limit:
            log_half = np.log(u / 2.0)
            for sign in range(2):
                s = u if sign == 0 else -u
                pa = pb = qa = qb = 0.0
                for m in range(terms - 1, -1, -1):
                    pa = pa * s + series[m, 0]
                    pb = pb * s + series[m, 1]
                    qa = qa * s + series[m, 2]
                    qb = qb * s + series[m, 3]
                out[sign, i] = s * (pb - log_half * pa)
                if moments:
                    out[2 + sign, i] = s * s * (qb - log_half * qa)
        else:
            k0 = k0e[i]
            k1 = k1e[i]
            decay = np.exp(-2.0 * u)
            out[0, i] = u * (k0 + k1) - 1.0
            out[1, i] = -(u * decay * (k0 - k1) + 1.0)
            if moments:
                out[2, i] = u / 3.0 * (u * k0 + (u - 1.0) * k1) + 1.0 / 3.0
                out[3, i] = u / 3.0 * decay * (u * k0 - (u + 1.0) * k1) + 1.0 / 3.0


def crossover_speed(diffusivity: float, heating_time: float) -> float:
    """Speed [m/s] below which a source heated for ``heating_time`` t [s] is closer to stationary than steady-moving.

    V* = 2 exp(-gamma/2) sqrt(kappa / t): the steady moving solution at |V| = V* and the stationary source heated for
    t share their near-field log profile (module notes).
    """
    kappa = check.positive("diffusivity", diffusivity, "m^2/s")
    t = check.positive("heating_time", heating_time, "s")
    return 2.0 * math.exp(-0.5 * _EULER_GAMMA) * math.sqrt(kappa / t)


def _stationary_antiderivatives(u, c, first_moment=True):
    """int_0^u E_1(s^2/c) ds and (if ``first_moment``, else None) int_0^u s E_1(s^2/c) ds [m, m^2] for u >= 0 (the
    first is odd in u, the second even)."""
    u = np.ascontiguousarray(u, dtype=float)
    out = np.empty((2 if first_moment else 1, u.size))
    _stationary_kernel(u, float(c), out)
    return out[0], (out[1] if first_moment else None)


@jit
def _stationary_kernel(u, c, out):
    """Row 0 of ``out``: u E_1(z) + sqrt(pi c) erf(u / sqrt(c)); row 1 (if present): c/2 (z E_1(z) - expm1(-z)),
    z = u^2 / c (the closed forms of the module notes; the E_1 terms are 0 at u = 0)."""
    root = np.sqrt(c)
    spread = np.sqrt(np.pi * c)
    for i in range(u.size):
        z = u[i] * u[i] / c
        e1 = exponential_integral(z) if z > 0.0 else 0.0
        out[0, i] = (u[i] * e1 if z > 0.0 else 0.0) + spread * math.erf(u[i] / root)
        if out.shape[0] == 2:
            out[1, i] = 0.5 * c * ((z * e1 if z > 0.0 else 0.0) - math.expm1(-z))


@jit
def exponential_integral(z):
    """E_1(z) = int_z^oo exp(-t) / t dt [-] for z > 0 (relative accuracy ~1e-15; tested against scipy.special.exp1).

    z <= 1: the series E_1 = -gamma - ln z - sum_k (-z)^k / (k k!) (Abramowitz & Stegun 5.1.11); z > 1: the continued
    fraction E_1 = exp(-z) / (z + 1 - 1 / (z + 3 - 4 / (z + 5 - 9 / ...))) (A&S 5.1.22, its even form), evaluated
    forwards by the modified Lentz method. 0 for z beyond ~745 (exp(-z) underflows), inf at z = 0.
    """
    if z <= 1.0:
        total = 0.0
        term = 1.0
        for k in range(1, 40):
            term *= -z / k
            total += term / k
            if abs(term) < 1e-17 * k:
                break
        return -_EULER_GAMMA - np.log(z) - total
    if z > 745.0:
        return 0.0
    tiny = 1e-300
    b = z + 1.0
    ratio = 1.0 / b  # the modified Lentz recursion: value = prod of the ratios
    lead = 1.0 / tiny
    value = ratio
    for k in range(1, 200):
        a = -float(k * k)
        b += 2.0
        ratio = a * ratio + b
        ratio = 1.0 / (ratio if ratio != 0.0 else tiny)
        lead = b + a / lead
        if lead == 0.0:
            lead = tiny
        step = lead * ratio
        value *= step
        if abs(step - 1.0) < 1e-16:
            break
    return value * np.exp(-z)


@dataclass(frozen=True)
class MovingSourceKernel:
    """Influence coefficients of the moving line source on a uniform grid of ``size`` nodes.

    ``coefficients[d + size - 1]`` [K m^2/W] is the surface temperature at node i per unit flux at node j,
    d = i - j, for a positive speed (a negative speed mirrors the grid); ``first_node`` and ``last_node``
    replace it for the end nodes, whose hats (``"linear"``) reach only inwards.
    Build with :func:`moving_source_kernel`.
    """

    size: int
    spacing: float
    speed: float
    conductivity: float
    diffusivity: float
    interpolation: str
    heating_time: float | None
    coefficients: np.ndarray
    first_node: np.ndarray
    last_node: np.ndarray
    spectrum: np.ndarray | None = None  # rfft of the coefficients on fft_size points (set by moving_source_kernel)
    fft_size: int = 0  # the FFT length for size >= 64 (0 below: direct convolution)

    def apply(self, heat_flux) -> np.ndarray:
        """Surface temperature rise [K] at the nodes for the nodal heat flux ``heat_flux`` [W/m^2]."""
        q = np.asarray(heat_flux, dtype=float)
        if q.shape != (self.size,):
            raise ParameterError("heat_flux", f"array with shape {q.shape}", "W/m^2", f"shape ({self.size},)")
        if self.speed < 0.0:
            q = q[::-1]
        n = self.size
        if self.spectrum is not None:
            full = fft.irfft(fft.rfft(q, self.fft_size) * self.spectrum, self.fft_size)  # scipy.fft: plans cached
        else:
            full = np.convolve(q, self.coefficients)
        temperature = full[n - 1:2 * n - 1]
        if self.interpolation == "linear":
            # end nodes: their hats are halves; replace the full-hat column by the half-hat one
            d = np.arange(n)
            temperature = temperature + q[0] * (self.first_node[d + n - 1] - self.coefficients[d + n - 1])
            temperature = temperature + q[-1] * (self.last_node[d] - self.coefficients[d])
        return temperature[::-1].copy() if self.speed < 0.0 else temperature

    def offset_coefficients(self) -> np.ndarray:
        """Coefficients by offset d = i - j, index d + size - 1, for the sign of the speed [K m^2/W].

        The whole matrix is Toeplitz with them for ``"constant"``; for ``"linear"`` the end columns differ.
        """
        return self.coefficients[::-1].copy() if self.speed < 0.0 else self.coefficients.copy()

    def matrix(self) -> np.ndarray:
        """Dense influence matrix A [K m^2/W], T = A q (n x n)."""
        n = self.size
        index = np.arange(n)[:, None] - np.arange(n)[None, :] + n - 1
        a = self.coefficients[index]
        if self.interpolation == "linear":
            a[:, 0] = self.first_node[index[:, 0]]
            a[:, -1] = self.last_node[index[:, -1]]
        return a[::-1, ::-1].copy() if self.speed < 0.0 else a


def moving_source_kernel(size: int, spacing: float, speed: float, conductivity: float, diffusivity: float, *,
                         interpolation: str = "linear", heating_time: float | None = None,
                         spectrum: bool = True) -> MovingSourceKernel:
    """Build the influence coefficients of :func:`flash_temperature` for a uniform grid (O(size) Bessel calls).

    Parameters are those of :func:`flash_temperature`, with the grid given by its ``size`` and ``spacing`` [m].
    ``spectrum=False`` leaves out the FFT of the coefficients (a caller that transforms them itself, e.g. the heat
    partition; :meth:`MovingSourceKernel.apply` then convolves directly).
    """
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 2:
        raise ParameterError("size", size, "", "an integer >= 2")
    n = int(size)
    h = check.positive("spacing", spacing, "m")
    v = check.finite("speed", speed, "m/s")
    k = check.positive("conductivity", conductivity, "W/m/K")
    kappa = check.positive("diffusivity", diffusivity, "m^2/s")
    check.choice("interpolation", interpolation, INTERPOLATIONS)
    if heating_time is not None:
        heating_time = check.positive("heating_time", heating_time, "s")
    elif v == 0.0:
        raise ParameterError("heating_time", None, "s", "> 0, required at speed = 0",
                             "a steady stationary 2-D source has no finite temperature")
    return build_kernel(n, h, v, k, kappa, interpolation, heating_time, spectrum)


def build_kernel(n: int, h: float, v: float, k: float, kappa: float, interpolation: str, heating_time, spectrum: bool):
    """:func:`moving_source_kernel` for arguments already checked (positional, floats; a caller that validated
    them itself, e.g. :class:`contact.heat_partition.HeatPartitioner` once per body)."""
    linear = interpolation == "linear"  # the first moments are needed only for the hats
    offsets = np.arange(-n, n + 1, dtype=float)  # interval edges k, k = -n..n (in units of the spacing)
    if interpolation == "constant":
        edges = offsets - 0.5
        half = offsets[n:] + 0.5  # |edges| = 0.5 .. n + 0.5: the negative edges reversed, then the positive ones
    else:
        edges = offsets
        half = offsets[n:]  # 0 .. n
    # the antiderivatives at the edges from one evaluation at |edge| (symmetric edges; n + 1 values, not 2n + 1)
    tail = slice(1, n + 1) if linear else slice(0, n)
    if v == 0.0:
        q0, q1 = _stationary_antiderivatives(half * h, 4.0 * kappa * heating_time, linear)
        p0 = np.concatenate([-q0[::-1], q0[tail]])
        scale = 1.0 / (2.0 * math.pi * k)
        j0 = np.diff(p0)
        j1 = np.diff(np.concatenate([q1[::-1], q1[tail]])) / h - edges[:-1] * j0 if linear else None
    else:
        a = abs(v) / (2.0 * kappa)
        beta = a * h
        m0_pos, m1_pos, m0_neg, m1_neg = _antiderivatives_both_signs(half * beta, linear)
        scale = 1.0 / (math.pi * k * a)
        j0 = np.diff(np.concatenate([m0_neg[::-1], m0_pos[tail]]))
        if linear:
            j1 = (np.diff(np.concatenate([m1_neg[::-1], m1_pos[tail]])) - edges[:-1] * beta * j0) / beta
        else:
            j1 = None
    j0 = j0 * scale
    j1 = j1 * scale if linear else None
    # interval k (index k + n) spans [k, k + 1] (linear) or [k - 1/2, k + 1/2] (constant); offset d = i - j,
    # d = -(n - 1) .. n - 1: interval d is index d + n (the slice 1 .. 2n - 1), interval d - 1 the slice 0 .. 2n - 2
    if interpolation == "constant":
        coefficients = j0[1:]
        first = last = coefficients
    else:
        left = j1[:-1]                     # rising half of the hat of node j: interval d - 1
        right = j0[1:] - j1[1:]            # falling half: interval d
        coefficients = left + right
        first = left                        # node 0: only [x_0, x_0 + dx], i.e. s in interval d - 1
        last = right                        # node n - 1: only [x_n-1 - dx, x_n-1]
    transform, fft_size = None, 0
    if n >= 64:  # FFT convolution of the 2n-1 coefficients with n fluxes: no wrap-around on 3n-2 points
        fft_size = int(fft.next_fast_len(3 * n - 2, real=True))
        transform = fft.rfft(coefficients, fft_size) if spectrum else None
    return MovingSourceKernel(size=n, spacing=h, speed=v, conductivity=k, diffusivity=kappa,
                              interpolation=interpolation, heating_time=heating_time,
                              coefficients=coefficients, first_node=first, last_node=last, spectrum=transform,
                              fft_size=fft_size)


def uniform_spacing(x) -> float:
    """Spacing [m] of the uniform, increasing grid ``x``; ParameterError if it is not uniform (1e-6 relative)."""
    x = check.finite_array("x", x, "m", min_size=2)
    steps = np.diff(x)
    h = float((x[-1] - x[0]) / (x.size - 1))
    if not h > 0.0 or np.max(np.abs(steps - h)) > 1e-6 * h:
        raise ParameterError("x", f"grid from {x[0]:g} to {x[-1]:g} with steps {steps.min():g}..{steps.max():g}",
                             "m", "a uniform, strictly increasing grid (steps equal to 1e-6)")
    return h


def flash_temperature(x, heat_flux, speed, conductivity, diffusivity, *, interpolation="linear",
                      heating_time=None):
    """Surface temperature rise [K] of a half-space moving at ``speed`` past the heat flux ``heat_flux``.

    Jaeger's moving line source (module notes), integrated exactly over the interpolated flux, for any Peclet
    number and either sign of the speed.

    Parameters
    ----------
    x : array_like
        Uniform, increasing grid [m] (at least 2 nodes).
    heat_flux : array_like or callable
        Heat flux into the body at the nodes [W/m^2] (or a function of x returning it).
    speed : float
        Surface speed of the body relative to the source [m/s]: > 0 carries the heat towards +x, < 0 towards -x,
        0 the stationary source heated for ``heating_time``.
    conductivity : float
        K [W/m/K].
    diffusivity : float
        kappa [m^2/s].
    interpolation : str
        ``"linear"`` (default; hats, zero flux beyond the end nodes) or ``"constant"`` (cells of width dx centred
        on the nodes).
    heating_time : float, optional
        t [s] the source has been on: used, and required, only at speed 0 (module notes).

    Returns
    -------
    ndarray
        Temperature rise at the nodes [K]. Exact for the interpolated flux (round-off ~1e-16 n^2); for a smooth
        flux the interpolation error is O(dx^2) (linear); for a flux with a square-root edge (Hertzian) O(dx^1.5).

    Cost: 0.2-0.45 ms for 256-1024 nodes, coefficients and FFT convolution (benchmarks/thermal.py).
    """
    h = uniform_spacing(x)
    x = np.asarray(x, dtype=float)
    if callable(heat_flux):
        heat_flux = heat_flux(x)
    q = check.finite_array("heat_flux", heat_flux, "W/m^2")
    if q.shape != x.shape:
        raise ParameterError("heat_flux", f"array with shape {q.shape}", "W/m^2", f"the shape of x, {x.shape}")
    kernel = moving_source_kernel(x.size, h, speed, conductivity, diffusivity, interpolation=interpolation,
                                  heating_time=heating_time)
    return kernel.apply(q)


def blok_band_maximum(heat_flux: float, half_width: float, speed: float, conductivity: float,
                      diffusivity: float) -> float:
    """Blok's high-Peclet maximum temperature rise [K] of a uniform band source.

    T_max = (2 q / K) sqrt(2 kappa b / (pi |V|)): the one-dimensional transient conduction into a surface point
    heated for the transit time 2 b / |V| (Blok 1937; Jaeger 1942). Asymptotic as Pe = |V| b / (2 kappa) -> oo.
    """
    q = check.finite("heat_flux", heat_flux, "W/m^2")
    b = check.positive("half_width", half_width, "m")
    v = check.finite("speed", speed, "m/s")
    if v == 0.0:
        raise ParameterError("speed", speed, "m/s", "!= 0 (the closed form is the high-Peclet limit)")
    k = check.positive("conductivity", conductivity, "W/m/K")
    kappa = check.positive("diffusivity", diffusivity, "m^2/s")
    return 2.0 * q / k * math.sqrt(2.0 * kappa * b / (math.pi * abs(v)))
