"""The harmonic core of the subsurface stress: a half-plane under expanded surface loads (physics.md section 6).

The tappet is an elastic half-plane in plane strain, x along the surface, y >= 0
the depth into it.  The sampled pressure p(x) (pushing into the tappet) and
shear traction tau(x) (acting on the tappet in +x) are taken as their
piecewise-linear interpolants, zero outside ``[x[0], x[-1]]``, and expanded over
an interval of length 2L centred on the samples into a mean plus cosine and
sine harmonics with alpha_k = k pi / L.  The coefficients are the exact Fourier
coefficients of the interpolant, obtained by one FFT of the slope jumps.

Each harmonic has a closed-form half-plane solution that decays as
exp(-alpha y) (Airy function phi = (A + B alpha y) exp(-alpha y) trig(alpha x)
with sigma_y = -p, tau_xy = -tau on y = 0); with s = alpha y:

    load                sigma_x                      sigma_y                  tau_xy
    p = P cos(ax)      -P (1 - s) e^-s cos(ax)      -P (1 + s) e^-s cos(ax)  -P s e^-s sin(ax)
    p = P sin(ax)      -P (1 - s) e^-s sin(ax)      -P (1 + s) e^-s sin(ax)  +P s e^-s cos(ax)
    tau = Q cos(ax)    -Q (2 - s) e^-s sin(ax)      -Q s e^-s sin(ax)        -Q (1 - s) e^-s cos(ax)
    tau = Q sin(ax)    +Q (2 - s) e^-s cos(ax)      +Q s e^-s cos(ax)        -Q (1 - s) e^-s sin(ax)

(the paper's sech/tanh form is the same: (tanh u - 1)/sech u = -exp(-u)).  The
mean of the expansion is applied as a uniform strip load of width 2L
(:func:`contact.stress.halfplane.uniform_strip_stress`).  Points on the surface
(y = 0) are evaluated exactly for the interpolant: sigma_y = -p, tau_xy = -tau
and sigma_x = -p plus the Hilbert transform of tau.

This module holds the expansion, its error control and the homogeneous series; the
field of given loads is :func:`contact.stress.field.stress_field` (also
``contact.subsurface.stress_field``), derived quantities (tau1, von Mises, tau_xy)
and their extrema are in :mod:`contact.stress.maps`, the cam cycle in
:mod:`contact.stress.cycle`.

Accuracy.  Two errors are controlled, each to half of ``tolerance * p_ref``
(p_ref = max(|p|, |tau|)):

* the periodic images: the expansion represents copies of the load every 2L,
  and the strip stands in for the mean only on the central period.  The residual
  is of second order, c (W_p y + W_tau (|x - x_c| + y)) / L^2 with W the load
  integrals [N/m]; a moment expansion of the image sum gives c = 0.113 (the
  tests confirm it to 20 %), c = 0.15 is used, and L is chosen from it.
* truncation: each depth row gets the fewest harmonics K for which the
  neglected terms are bounded below the budget, by the smaller of
  env_K (L / (pi y)) (2 + alpha_K y) exp(-alpha_K y) (env_K the envelope of the
  coefficient magnitudes beyond K) and their plain sum.  At most 4L/dx
  harmonics are used (four times the Nyquist number of the input grid).

The series converges to the stress of the piecewise-linear load.  How well
that load represents the physical one near the surface is up to the samples:
for a Hertz profile sampled with 2048 nodes the square-root edges cost ~3e-4
p_H at y = 0.02 b.  Rows shallower than ~dx/10 (but > 0) need the cap and are
slow; evaluate the surface itself at y = 0, which is exact.

References
----------
Teodorescu, M. et al. (2007) Proc. IMechE K 221, eqs (18)-(20).
Johnson, K.L. (1985) *Contact Mechanics*, sections 2.2-2.7 (half-plane, Flamant, strip loads).
Timoshenko, S.P., Goodier, J.N. (1970) *Theory of Elasticity*, ch. 3 (Fourier-series solutions in 2-D).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft

from ..errors import ParameterError
from ..jit import jit
from ..validation import finite_array, in_range, positive
from .halfplane import uniform_strip_stress

__all__ = [
    "HARMONICS_PER_CELL",
    "IMAGE_ERROR_CONSTANT",
    "MIRROR_TOLERANCE",
    "PERIOD_EXTENT_FACTOR",
    "HarmonicPlan",
    "HarmonicSetup",
    "TrigTable",
    "checked_loads",
    "choose_half_period",
    "cos_sin_table",
    "fourier_coefficients",
    "grid_sums",
    "harmonic_setup",
    "harmonics_for_depths",
    "homogeneous_stresses",
    "summed_counts",
]

#: constant of the image-error model (moment expansion gives 0.113; margin included)
IMAGE_ERROR_CONSTANT = 0.15
#: the period is at least this many times the extent of the samples and field points
PERIOD_EXTENT_FACTOR = 4.0
#: harmonics are capped at this many per sample spacing of the period 2L
HARMONICS_PER_CELL = 2.0


@dataclass(frozen=True)
class HarmonicPlan:
    """How a harmonic stress evaluation is set up, and its error estimate.

    Attributes
    ----------
    centre : float
        Centre x_c of the expansion interval [m].
    half_period : float
        L [m]; the interval is [x_c - L, x_c + L].
    harmonics : int
        Largest number of harmonics used at any depth [-].
    uses_fft : bool
        True when the samples are uniform and 2L is a whole number of spacings
        (coefficients by one FFT); otherwise by direct summation.
    reference_stress : float
        p_ref = max(|p|, |tau|) [Pa].
    image_error : float
        Estimated error from the periodic images [Pa].
    truncation_error : float
        Bound on the neglected harmonics at the shallowest depth > 0 [Pa].
    """

    centre: float
    half_period: float
    harmonics: int
    uses_fft: bool
    reference_stress: float
    image_error: float
    truncation_error: float

    @property
    def error_estimate(self) -> float:
        """Total estimated error [Pa]."""
        return self.image_error + self.truncation_error


# --------------------------------------------------------------------------- input


def checked_loads(x, p, tau):
    """(x, p, tau) as float arrays [m], [Pa], [Pa] after the checks of :func:`contact.stress.field.stress_field`.

    x 1-D, strictly increasing, at least 2 samples; p and tau finite and of the shape of x; ``tau=None`` gives
    zeros.  Raises ParameterError naming the array, the value and the rule.
    """
    x = finite_array("x", x, "m", ndim=1, min_size=2)
    p = finite_array("p", p, "Pa", ndim=1, min_size=2)
    if p.shape != x.shape:
        raise ParameterError("p", f"array of shape {p.shape}", "Pa", f"the shape of x, {x.shape}")
    if tau is None:
        tau = np.zeros_like(p)
    else:
        tau = finite_array("tau", tau, "Pa", ndim=1, min_size=2)
        if tau.shape != x.shape:
            raise ParameterError("tau", f"array of shape {tau.shape}", "Pa", f"the shape of x, {x.shape}")
    dx = np.diff(x)
    if not (dx > 0.0).all():
        index = int(np.flatnonzero(dx <= 0.0)[0])
        raise ParameterError(f"x[{index + 1}]", float(x[index + 1]), "m",
                             f"strictly increasing (> x[{index}] = {x[index]:g})")
    return x, p, tau


def _slope_jumps(x, f):
    """Jumps of f' at the nodes of the piecewise-linear interpolant (f'' = sum d_j delta_j)."""
    slope = np.diff(f) / np.diff(x)
    d = np.empty_like(f)
    d[0] = slope[0]
    d[1:-1] = np.diff(slope)
    d[-1] = -slope[-1]
    return d


# --------------------------------------------------------------------------- plan


@dataclass(frozen=True)
class HarmonicSetup:
    """The checked loads, their expansion and the magnitudes that bound the truncation error.

    Made by :func:`harmonic_setup`; read by the series evaluations here and in :mod:`contact.stress.layered`.
    """

    plan: HarmonicPlan
    x: np.ndarray
    p: np.ndarray
    tau: np.ndarray
    mean_p: float
    mean_tau: float
    coefficients: np.ndarray  # (4, K_cap): a_k, b_k (pressure), c_k, d_k (shear), k = 1..K_cap
    envelope: np.ndarray      # (K_cap,): max over j >= k of |a|+|b|+2(|c|+|d|)
    tail_sum: np.ndarray      # (K_cap + 1,): sum over j > K of the same magnitudes (+ beyond K_cap)


def fourier_coefficients(x, f_stack, centre, L, uses_fft, k_count):
    """Exact cosine/sine coefficients (k = 1..k_count) of the piecewise-linear interpolants.

    With xi = x - centre, F(alpha) = int f exp(-i alpha xi) dxi
    = (f_0 e_0 - f_last e_last) / (i alpha) - (1/alpha^2) sum_j d_j e_j, e_j = exp(-i alpha xi_j);
    a_k = Re F / L, b_k = -Im F / L.
    """
    xi = x - centre
    k = np.arange(1, k_count + 1)
    alpha = k * (np.pi / L)
    jumps = np.stack([_slope_jumps(x, f) for f in f_stack])
    if uses_fft:
        M = int(round(2.0 * L / (xi[1] - xi[0])))
        padded = np.zeros((len(f_stack), M))
        padded[:, : xi.size] = jumps
        spectrum = scipy.fft.fft(padded, axis=1)
        shift = np.exp(-1j * alpha * xi[0])
        sum_jumps = spectrum[:, k % M] * shift
    else:
        # exp(-i (k0 + j) t xi) = exp(-i k0 t xi) exp(-i j t xi): one table of exponentials,
        # then a complex product per chunk of harmonics
        sum_jumps = np.empty((len(f_stack), k_count), dtype=complex)
        chunk = int(min(k_count, max(64, 2 ** 19 // xi.size)))
        step = np.pi / L
        table = np.exp(-1j * step * np.outer(np.arange(1, chunk + 1), xi))   # k = 1..chunk
        for start in range(0, k_count, chunk):
            count = min(chunk, k_count - start)
            phase = table[:count] * np.exp(-1j * step * start * xi)[None, :]
            sum_jumps[:, start:start + count] = jumps @ phase.T
    e_first = np.exp(-1j * alpha * xi[0])
    e_last = np.exp(-1j * alpha * xi[-1])
    ends = np.stack([f[0] * e_first - f[-1] * e_last for f in f_stack])
    F = ends / (1j * alpha) - sum_jumps / alpha ** 2
    return F.real / L, -F.imag / L


def choose_half_period(x, wanted, explicit, reach_x):
    """(L, whether the coefficients come from one FFT, the mean sample spacing).

    L is ``explicit`` if given, else ``wanted`` rounded up to a whole (FFT-friendly) number of sample cells
    on a uniform grid; it must exceed half the span of the samples and the reach ``reach_x`` of the field
    points about the middle of the samples.
    """
    centre = 0.5 * (x[0] + x[-1])
    span = 0.5 * (x[-1] - x[0])
    dx = np.diff(x)
    spacing = float(dx.mean())
    uniform = bool(np.all(np.abs(dx - spacing) <= 1e-9 * spacing))
    if explicit is None:
        L = wanted
        uses_fft = uniform
        if uniform:
            L = 0.5 * scipy.fft.next_fast_len(int(np.ceil(2.0 * L / spacing)), real=False) * spacing
    else:
        L = explicit
        cells = 2.0 * L / spacing
        uses_fft = uniform and abs(cells - round(cells)) <= 1e-9 * cells
    if not L > span:
        raise ParameterError("half_period", L, "m", f"> {span:g} (half the span of x)")
    if not L > reach_x:
        raise ParameterError("half_period", L, "m",
                             f"> {reach_x:g} (largest |X - x_c| of the field points, x_c = {centre:g})")
    return L, uses_fft, spacing


def harmonic_setup(x, p, tau, X, Y, half_period, harmonics, tolerance, extra_image_weight=None):
    """The expansion of the loads for field points (X, Y): ``(HarmonicSetup, budget [Pa], fixed)``.

    Half of ``tolerance * p_ref`` goes to the periodic images (it sets L), half to the truncation (``budget``,
    per depth row); ``fixed`` is True when ``harmonics`` was given.  ``extra_image_weight(load_p, load_tau,
    reach_x, depth_max)`` [N] adds the image weight of a coating's change field
    (:func:`contact.stress.layered.change_image_weight`).  Arguments as in
    :func:`contact.stress.field.stress_field`.
    """
    x, p, tau = checked_loads(x, p, tau)
    tol = in_range("tolerance", tolerance, "-", 1e-12, 0.5, low_inclusive=True)
    centre = 0.5 * (x[0] + x[-1])
    span = 0.5 * (x[-1] - x[0])
    reach_x = float(np.max(np.abs(X - centre))) if X.size else 0.0
    depth_max = float(Y.max()) if Y.size else 0.0
    p_ref = float(max(np.abs(p).max(), np.abs(tau).max()))
    load_p = float(np.trapezoid(np.abs(p), x))
    load_tau = float(np.trapezoid(np.abs(tau), x))
    image_weight = IMAGE_ERROR_CONSTANT * (load_p * depth_max + load_tau * (reach_x + depth_max))
    if extra_image_weight is not None:  # images of a coating's correction field (contact.stress.layered)
        image_weight += extra_image_weight(load_p, load_tau, reach_x, depth_max)
    budget = 0.5 * tol * p_ref

    wanted = PERIOD_EXTENT_FACTOR * max(span, reach_x, depth_max)
    if budget > 0.0:
        wanted = max(wanted, np.sqrt(image_weight / budget))
    explicit = None if half_period is None else positive("half_period", half_period, "m")
    L, uses_fft, spacing = choose_half_period(x, wanted, explicit, reach_x)
    image_error = image_weight / L ** 2

    k_cap = int(np.ceil(HARMONICS_PER_CELL * 2.0 * L / spacing))
    if harmonics is not None:
        if isinstance(harmonics, bool) or int(harmonics) != harmonics or harmonics < 1:
            raise ParameterError("harmonics", harmonics, "-", "an integer >= 1")
        k_cap = int(harmonics)
    a_p, b_p = fourier_coefficients(x, (p, tau), centre, L, uses_fft, k_cap)
    coefficients = np.stack([a_p[0], b_p[0], a_p[1], b_p[1]])
    magnitude = (np.abs(coefficients[0]) + np.abs(coefficients[1])
                 + 2.0 * (np.abs(coefficients[2]) + np.abs(coefficients[3])))
    envelope = np.maximum.accumulate(magnitude[::-1])[::-1]
    # beyond k_cap: |F| <= J/alpha + S/alpha^2 per load (J end values, S total slope jumps)
    alpha_cap = k_cap * np.pi / L
    tail, ends, slopes = 0.0, 0.0, 0.0
    for weight, f in ((1.0, p), (2.0, tau)):
        J = abs(f[0]) + abs(f[-1])
        S = float(np.abs(_slope_jumps(x, f)).sum())
        tail += weight * np.sqrt(2.0) * (J / alpha_cap + S / alpha_cap ** 2) / L
        ends += weight * J
        slopes += weight * S
    envelope = np.maximum(envelope, tail)
    # sum over k > K of the magnitudes (a bound at any depth, G <= 1); beyond k_cap the
    # S / alpha^2 terms sum to sqrt(2) S L / (pi^2 k_cap); end jumps (J / alpha) do not converge
    beyond = np.inf if ends > 0.0 else np.sqrt(2.0) * slopes * L / (np.pi ** 2 * k_cap)
    tail_sum = np.append(np.cumsum(magnitude[::-1])[::-1], 0.0) + beyond
    setup = HarmonicSetup(
        plan=HarmonicPlan(centre=float(centre), half_period=float(L), harmonics=k_cap,
                          uses_fft=uses_fft, reference_stress=p_ref, image_error=float(image_error),
                          truncation_error=0.0),
        x=x, p=p, tau=tau,
        mean_p=float(np.trapezoid(p, x) / (2.0 * L)),
        mean_tau=float(np.trapezoid(tau, x) / (2.0 * L)),
        coefficients=coefficients, envelope=envelope, tail_sum=tail_sum)
    return setup, budget, harmonics is not None


def _truncation_bound(setup, K, depth):
    """Bound [Pa] on the harmonics k > K at depth y > 0 (G(s) = (1+s) e^-s decreasing, <= 1).

    The smaller of env_K sum_{k>K} G(alpha_k y) <= env_K (L/(pi y)) (2 + s_K) e^-s_K + G(s_K)
    and the plain sum of the magnitudes beyond K.
    """
    L = setup.plan.half_period
    K = np.asarray(K)
    env = np.where(K < setup.envelope.size, setup.envelope[np.minimum(K, setup.envelope.size - 1)],
                   setup.envelope[-1])
    s = K * np.pi / L * depth
    decaying = env * (L / (np.pi * depth) * (2.0 + s) * np.exp(-s) + (1.0 + s) * np.exp(-s))
    plain = setup.tail_sum[np.minimum(K, setup.tail_sum.size - 1)]
    return np.minimum(decaying, plain)


def harmonics_for_depths(setup, depths, budget, fixed):
    """Number of harmonics for each depth (> 0) and the worst remaining bound [Pa]."""
    k_cap = setup.plan.harmonics
    if fixed or depths.size == 0:
        counts = np.full(depths.shape, k_cap, dtype=int)
    else:
        candidates = np.unique(np.geomspace(4, k_cap, 160).astype(int))
        candidates = np.append(candidates[candidates < k_cap], k_cap)
        bound = _truncation_bound(setup, candidates[None, :], depths[:, None])
        ok = bound <= budget
        first = np.where(ok.any(axis=1), ok.argmax(axis=1), candidates.size - 1)
        counts = candidates[first]
    worst = 0.0
    if depths.size:
        worst = float(np.max(_truncation_bound(setup, counts, depths))) if not fixed else float(
            _truncation_bound(setup, np.array([k_cap]), np.array([depths.min()]))[0])
    return counts, worst


# --------------------------------------------------------------------------- evaluation


#: smallest chunk of harmonics summed at once (chunks bound the memory of the trig tables)
_HARMONIC_CHUNK = 512


def cos_sin_table(xi, step, first, count):
    """cos and sin of (k step xi) for k = first..first+count-1, each of shape (xi.size, count).

    exp(i (k0 + j) t) = exp(i k0 t) exp(i j t): two short exponential tables and
    one broadcast product instead of 2 count xi.size trigonometric calls
    (relative error ~1e-15 per product).
    """
    block = 64
    n_blocks = -(-count // block)
    theta = xi * step
    inner = np.exp(1j * np.outer(theta, np.arange(block)))                       # j = 0..block-1
    outer = np.exp(1j * np.outer(theta, first + np.arange(n_blocks) * block))   # k0 = first + n block
    phase = (outer[:, :, None] * inner[:, None, :]).reshape(xi.size, n_blocks * block)[:, :count]
    return np.ascontiguousarray(phase.real), np.ascontiguousarray(phase.imag)


#: abscissae count as mirrored about their midpoint when xi_j + xi_{N-1-j} - 2 c is below this fraction of
#: their range (linspace grids: ~1e-16; at 1e4 harmonics the phase error k step (deviation) stays below 1e-10);
#: the mirrored sums are then evaluated at -xi_j + 2 c exactly
MIRROR_TOLERANCE = 1e-14


class TrigTable:
    """cos and sin of (k step xi) for k = first..first+count-1 and the sums of coefficient columns against them.

    When the abscissae are mirrored about their midpoint c (any linspace grid), the table holds only the
    points xi_j - c <= 0 of one half: with eta = xi - c,

        sum_k C_k cos(k step xi) + S_k sin(k step xi) = sum_k C'_k cos(k step eta) + S'_k sin(k step eta),
        C' = C cos(k step c) + S sin(k step c),   S' = S cos(k step c) - C sin(k step c),

    and at the mirror point -eta the cos part keeps its sign and the sin part changes it, so the two halves
    cost one half-size product each (half the multiply-adds of the full table).  Otherwise the full table
    (:func:`cos_sin_table`).
    """

    def __init__(self, xi, step, first, count):
        xi = np.asarray(xi, dtype=float)
        n = xi.size
        middle = 0.5 * (xi[0] + xi[-1]) if n else 0.0
        span = float(xi[-1] - xi[0]) if n else 0.0
        mirrored = n >= 2 and bool(np.all(np.abs(xi + xi[::-1] - 2.0 * middle) <= MIRROR_TOLERANCE * span))
        self.size, self.count = n, int(count)
        self.half = (n + 1) // 2 if mirrored else n
        self.mirrored = mirrored
        shift = middle if mirrored else 0.0
        self.cos, self.sin = cos_sin_table(xi[:self.half] - shift, step, first, count)
        if mirrored and shift != 0.0:
            turn = (first + np.arange(count)) * (step * shift)
            self.turn_cos, self.turn_sin = np.cos(turn)[:, None], np.sin(turn)[:, None]
        else:
            self.turn_cos = self.turn_sin = None

    def sums(self, rhs_cos, rhs_sin):
        """sum over the first m = rhs_cos.shape[0] harmonics of the table of rhs_cos cos + rhs_sin sin:
        array (xi.size, columns) from the factors (m, columns)."""
        m = rhs_cos.shape[0]
        if self.turn_cos is not None:
            c, s = self.turn_cos[:m], self.turn_sin[:m]
            rhs_cos, rhs_sin = rhs_cos * c + rhs_sin * s, rhs_sin * c - rhs_cos * s
        even = self.cos[:, :m] @ rhs_cos
        odd = self.sin[:, :m] @ rhs_sin
        if not self.mirrored:
            return even + odd
        out = np.empty((self.size,) + even.shape[1:])
        out[:self.half] = even + odd
        rest = self.size - self.half          # mirror of point j is size - 1 - j
        out[self.half:] = (even[:rest] - odd[:rest])[::-1]
        return out


def _harmonic_terms(coefficients, alpha, depth, active):
    """Right-hand factors (K, 3 n) of the separable sums for cos and for sin of alpha xi.

    With s = alpha y, e0 = exp(-s), e1 = s exp(-s) (zeroed where ``active`` is
    False) and the coefficients a, b (pressure cos, sin), c, d (shear cos, sin)
    of the table in the module docstring:

        sigma_x = cos [(2d - a) e0 + (a - d) e1] + sin [(-b - 2c) e0 + (b + c) e1]
        sigma_y = cos [-a e0 + (d - a) e1]       + sin [-b e0 - (b + c) e1]
        tau_xy  = cos [-c e0 + (b + c) e1]       + sin [-d e0 + (d - a) e1]
    """
    s = np.multiply.outer(alpha, depth)
    e0 = np.exp(-s)
    if active is not None:
        e0 = np.where(active, e0, 0.0)
    e1 = s * e0
    a, b, c, d = (v[:, None] for v in coefficients)
    rhs_cos = np.concatenate([(2 * d - a) * e0 + (a - d) * e1,
                              -a * e0 + (d - a) * e1,
                              -c * e0 + (b + c) * e1], axis=1)
    rhs_sin = np.concatenate([(-b - 2 * c) * e0 + (b + c) * e1,
                              -b * e0 - (b + c) * e1,
                              -d * e0 + (d - a) * e1], axis=1)
    return rhs_cos, rhs_sin


def _depth_blocks(counts):
    """Group depth rows (largest count first) so that a block's count is < 2x each row's count."""
    order = np.argsort(-counts, kind="stable")
    blocks, start = [], 0
    while start < order.size:
        K = int(counts[order[start]])
        stop = start + 1
        while stop < order.size and 2 * counts[order[stop]] > K:
            stop += 1
        blocks.append((order[start:stop], K))
        start = stop
    return blocks


@jit
def _series_factors(alpha, depth, coefficients, rhs_cos, rhs_sin):
    """Right-hand factors (m, S, 3, r) of the separable sums for cos and for sin of alpha xi (compiled): the
    forms of :func:`_harmonic_terms` for the harmonics alpha (m,) at the depths (r,) of S coefficient sets
    (m, S, 4) = (a, b, c, d)."""
    for k in range(alpha.size):
        for r in range(depth.size):
            s = alpha[k] * depth[r]
            e0 = np.exp(-s)
            e1 = s * e0
            for step in range(coefficients.shape[1]):
                a, b = coefficients[k, step, 0], coefficients[k, step, 1]
                c, d = coefficients[k, step, 2], coefficients[k, step, 3]
                rhs_cos[k, step, 0, r] = (2 * d - a) * e0 + (a - d) * e1
                rhs_cos[k, step, 1, r] = -a * e0 + (d - a) * e1
                rhs_cos[k, step, 2, r] = -c * e0 + (b + c) * e1
                rhs_sin[k, step, 0, r] = (-b - 2 * c) * e0 + (b + c) * e1
                rhs_sin[k, step, 1, r] = -b * e0 - (b + c) * e1
                rhs_sin[k, step, 2, r] = -d * e0 + (d - a) * e1


def summed_counts(counts):
    """Harmonics :func:`grid_sums` sums at each depth row [-]: the count of the row's block of depth rows
    (at least the row's own ``counts``, less than twice it)."""
    out = np.zeros_like(counts)
    for rows, K in _depth_blocks(counts):
        out[rows] = K
    return out


def grid_sums(coefficients, L, xi, depths, counts):
    """Harmonic sums of S coefficient sets (S, 4, K) on the tensor grid xi (Nx) x depths (Ny > 0):
    array (S, 3, Nx, Ny).

    Depth rows are grouped into blocks whose harmonic count is less than twice
    that of each row (deep rows need few harmonics); each block is two matrix
    products per chunk of harmonics (all sets at once), chunks bounding the memory
    of the trig tables.  The per-harmonic forms are those of :func:`_harmonic_terms`.
    """
    sets = coefficients.shape[0]
    out = np.zeros((sets, 3, xi.size, depths.size))
    if depths.size == 0 or xi.size == 0:
        return out
    k_max = int(counts.max())
    chunk = max(_HARMONIC_CHUNK, 2 ** 21 // max(xi.size, 1))
    for k0 in range(0, k_max, chunk):
        k1 = min(k0 + chunk, k_max)
        table = TrigTable(xi, np.pi / L, k0 + 1, k1 - k0)
        for rows, K in _depth_blocks(counts):
            if K <= k0:
                break
            kk = min(K, k1)
            m = kk - k0
            shape = (m, sets, 3, rows.size)
            rhs_cos, rhs_sin = np.empty(shape), np.empty(shape)
            _series_factors(np.arange(k0 + 1, kk + 1) * (np.pi / L), depths[rows],
                            np.ascontiguousarray(np.moveaxis(coefficients[:, :, k0:kk], 2, 0)), rhs_cos, rhs_sin)
            # (Nx, m) @ (m, S 3 r)
            block = table.sums(rhs_cos.reshape(m, -1), rhs_sin.reshape(m, -1))
            out[:, :, :, rows] += np.moveaxis(block.reshape(xi.size, sets, 3, rows.size), 0, 2)
    return out


def _series_on_grid(setup, xi, depths, counts):
    """Harmonic sums of one load on the tensor grid xi (Nx) x depths (Ny > 0): array (3, Nx, Ny)."""
    return grid_sums(setup.coefficients[None], setup.plan.half_period, xi, depths, counts)[0]


def _series_scattered(setup, xi, depth, counts):
    """Harmonic sums at scattered points (xi, depth > 0): array (3, N)."""
    L = setup.plan.half_period
    out = np.zeros((3, xi.size))
    points = 256
    for start in range(0, xi.size, points):
        idx = np.arange(start, min(start + points, xi.size))
        k_top = int(counts[idx].max())
        for k0 in range(0, k_top, _HARMONIC_CHUNK):
            k1 = min(k0 + _HARMONIC_CHUNK, k_top)
            live = idx[counts[idx] > k0]
            k = np.arange(k0 + 1, k1 + 1)
            alpha = k * (np.pi / L)
            active = k[:, None] <= counts[live][None, :]
            rhs_cos, rhs_sin = _harmonic_terms(setup.coefficients[:, k0:k1], alpha, depth[live], active)
            theta = np.outer(alpha, xi[live])
            cos, sin = np.cos(theta), np.sin(theta)
            n = live.size
            for component in range(3):
                out[component, live] += np.sum(cos * rhs_cos[:, component * n:(component + 1) * n]
                                               + sin * rhs_sin[:, component * n:(component + 1) * n], axis=0)
    return out


def _surface(setup, xs):
    """Exact surface stresses of the piecewise-linear loads at y = 0: array (3, N)."""
    x, p, tau = setup.x, setup.p, setup.tau
    p_s = np.interp(xs, x, p, left=0.0, right=0.0)
    tau_s = np.interp(xs, x, tau, left=0.0, right=0.0)
    sigma_x = -p_s
    if np.any(tau != 0.0):
        for end, value in ((0, tau[0]), (-1, tau[-1])):
            if value != 0.0 and np.any(xs == x[end]):
                raise ParameterError("X", float(x[end]), "m",
                                     "surface points off an end of the samples where tau jumps "
                                     "(sigma_x is logarithmically singular there)")
        # PV int tau(s)/(x - s) ds of the piecewise-linear tau, summed by nodes:
        # sum_j d_j u_j ln|u_j| + tau_0 ln|u_0| - tau_last ln|u_last| - (tau_last - tau_0), u_j = x - x_j.
        # The ln coefficients sum to zero, so lengths are scaled by the span (fewer cancelling digits).
        jumps = _slope_jumps(x, tau)
        scale = x[-1] - x[0]
        hilbert = np.empty_like(xs)
        rows = max(1, 2 ** 20 // x.size)
        with np.errstate(divide="ignore", invalid="ignore"):
            for start in range(0, xs.size, rows):
                part = xs[start:start + rows]
                u = (part[:, None] - x[None, :]) / scale
                absu = np.abs(u)
                ulog = np.where(absu > 0.0, u * np.log(np.where(absu > 0.0, absu, 1.0)), 0.0)
                log_first = np.log(np.abs(u[:, 0])) if tau[0] != 0.0 else 0.0
                log_last = np.log(np.abs(u[:, -1])) if tau[-1] != 0.0 else 0.0
                hilbert[start:start + rows] = (scale * (ulog @ jumps) + tau[0] * log_first
                                               - tau[-1] * log_last - (tau[-1] - tau[0]))
        sigma_x = sigma_x - (2.0 / np.pi) * hilbert
    return np.stack([sigma_x, -p_s, -tau_s])


def homogeneous_stresses(setup, budget, fixed, Xf, Yf):
    """Stresses (3, N) [Pa] of the set-up loads at the points (Xf, Yf) of the homogeneous half-plane.

    ``setup, budget, fixed`` from :func:`harmonic_setup`; the points are flat arrays [m] (Yf >= 0 the depth);
    rows sigma_x, sigma_y, tau_xy.
    """
    result = np.zeros((3, Xf.size))
    if setup.plan.reference_stress == 0.0 or Xf.size == 0:
        return result
    L, centre = setup.plan.half_period, setup.plan.centre

    on_surface = Yf == 0.0
    if on_surface.any():
        result[:, on_surface] = _surface(setup, Xf[on_surface])
    inside = ~on_surface
    if inside.any():
        xs, ys = Xf[inside], Yf[inside]
        ux, ix = np.unique(xs, return_inverse=True)
        uy, iy = np.unique(ys, return_inverse=True)
        counts, _ = harmonics_for_depths(setup, uy, budget, fixed)
        if ux.size * uy.size <= 4 * xs.size + 1024:
            grid = _series_on_grid(setup, ux - centre, uy, counts)
            series = grid[:, ix, iy]
        else:
            series = _series_scattered(setup, xs - centre, ys, counts[iy])
        strip = uniform_strip_stress(xs, ys, centre - L, centre + L, setup.mean_p, setup.mean_tau)
        result[:, inside] = series + np.stack(strip)
    return result
