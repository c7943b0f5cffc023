"""Subsurface stress maps of many EHL steps at once, by the harmonic method of :mod:`contact.stress.harmonic`.

The per-step evaluation (:func:`contact.subsurface.stress_field`) chooses the
expansion half-period L and the harmonics per depth for each load.  When the
steps of a cycle share the sample grid (the EHL grid is fixed in metres over
the cam event) and are mapped on one grid, the steps can share much more:

* one L for all steps: the largest L any step needs for its image-error
  budget (a longer period only lowers every step's image error, see the
  error model in :mod:`contact.stress.harmonic`);
* one harmonic count per depth row: the largest any step needs for its
  truncation budget at that depth (more harmonics only lower the bound);
* so the trigonometric tables, the decay factors exp(-alpha y), the strip
  load standing in for the mean and the surface-row interpolation and
  Hilbert weights are built once, and the sums over the harmonics of a block
  of steps are a few large matrix products instead of many small ones.

Each step therefore meets the same error budget as in the per-step
evaluation, 0.5 ``tolerance`` max(|p|, |tau|) each for the images and the
truncation (the results differ from the per-step ones by less than the sum of
the two budgets; the tests check this).  The saving is in the overheads, on one
thread: for the 143 stored steps of a coupled revolution of the paper's engine
(256 nodes, 120 x 60 map) 7.1 ms a step step by step, 2.9 ms a step here; for
the synthetic cycle of ``benchmarks/stress.py`` (widths 0.3 b to 1.2 b, so more
groups) 8.6 and 4.4 ms.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..errors import ParameterError
from ..threads import limits_blas_threads
from ..validation import finite_array, in_range, positive
from .halfplane import uniform_strip_stress
from .harmonic import (
    HARMONICS_PER_CELL,
    IMAGE_ERROR_CONSTANT,
    PERIOD_EXTENT_FACTOR,
    checked_loads,
    choose_half_period,
    fourier_coefficients,
    grid_sums,
)

__all__ = ["PERIOD_SPREAD", "STEP_BLOCK", "StepPlan", "own_periods", "period_classes", "stress_fields_on_grid"]

#: steps share one half-period L when their own L differ by at most this factor (the shared L is the
#: group's largest; the harmonic counts grow with L)
PERIOD_SPREAD = 1.25
#: steps summed in one block of matrix products (bounds the memory of the right-hand factors)
STEP_BLOCK = 16


def _slope_jumps_rows(x, f):
    """Row-wise jumps of f' at the nodes of the piecewise-linear interpolants (see contact.stress.harmonic)."""
    slope = np.diff(f, axis=1) / np.diff(x)[None, :]
    d = np.empty_like(f)
    d[:, 0] = slope[:, 0]
    d[:, 1:-1] = np.diff(slope, axis=1)
    d[:, -1] = -slope[:, -1]
    return d


def own_periods(x, p, tau, x_map, depths, tolerance):
    """Per step (rows of p, tau [Pa] on the shared x [m]): the half-period L [m] the per-step evaluation would
    choose for the map (x_map, depths) [m] (before rounding to whole cells), the image-error weight [N/m m] and the
    budget of each error part [Pa] for ``tolerance`` [-] (as in contact.stress.harmonic.harmonic_setup)."""
    centre = 0.5 * (x[0] + x[-1])
    span = 0.5 * (x[-1] - x[0])
    reach_x = float(np.max(np.abs(x_map - centre)))
    depth_max = float(depths.max())
    p_ref = np.maximum(np.abs(p).max(axis=1), np.abs(tau).max(axis=1))
    load_p = np.trapezoid(np.abs(p), x, axis=1)
    load_tau = np.trapezoid(np.abs(tau), x, axis=1)
    image_weight = IMAGE_ERROR_CONSTANT * (load_p * depth_max + load_tau * (reach_x + depth_max))
    budget = 0.5 * tolerance * p_ref
    periods = np.maximum(PERIOD_EXTENT_FACTOR * max(span, reach_x, depth_max), np.sqrt(image_weight / budget))
    return periods, image_weight, budget


def period_classes(periods, spread):
    """Indices of the steps grouped so that within a group the largest own L is <= ``spread`` x the smallest."""
    order = np.argsort(periods, kind="stable")
    classes, start = [], 0
    while start < order.size:
        stop = start + 1
        while stop < order.size and periods[order[stop]] <= spread * periods[order[start]]:
            stop += 1
        classes.append(np.sort(order[start:stop]))
        start = stop
    return classes


class StepPlan:
    """Shared period and per-depth harmonic counts of a set of loaded steps, with their coefficients.

    Attributes: ``centre``, ``half_period`` L [m]; ``coefficients`` (steps, 4, K) of the pressure cos, sin and
    shear cos, sin [Pa]; ``mean_p``, ``mean_tau`` (steps,) the means over 2L [Pa]; ``counts`` the harmonics of
    each depth row > 0 [-]; ``budget`` (steps,) and ``image_error`` [Pa].  Arguments as in
    :func:`stress_fields_on_grid` (x, p, tau, x_map, depths, half_period, harmonics, tolerance).
    """

    def __init__(self, x, p, tau, x_map, depths, half_period, harmonics, tolerance):
        n_steps = p.shape[0]
        self.centre = centre = 0.5 * (x[0] + x[-1])
        own, image_weight, self.budget = own_periods(x, p, tau, x_map, depths, tolerance)
        L, uses_fft, spacing = choose_half_period(x, float(own.max()), half_period,
                                            float(np.max(np.abs(x_map - centre))))
        self.half_period = L
        self.image_error = image_weight / L ** 2
        k_cap = int(np.ceil(HARMONICS_PER_CELL * 2.0 * L / spacing)) if harmonics is None else int(harmonics)
        a, b = fourier_coefficients(x, np.concatenate([p, tau]), centre, L, uses_fft, k_cap)
        # (steps, 4, K): pressure cos, sin, shear cos, sin
        self.coefficients = np.stack([a[:n_steps], b[:n_steps], a[n_steps:], b[n_steps:]], axis=1)
        self.mean_p = np.trapezoid(p, x, axis=1) / (2.0 * L)
        self.mean_tau = np.trapezoid(tau, x, axis=1) / (2.0 * L)
        interior = depths[depths > 0.0]
        if harmonics is not None:
            self.counts = np.full(interior.shape, k_cap, dtype=int)
        else:
            self.counts = self._counts(x, p, tau, interior, k_cap)

    def _counts(self, x, p, tau, interior, k_cap):
        """Per depth row: the largest over the steps of the fewest harmonics within each step's budget."""
        L = self.half_period
        c = self.coefficients
        magnitude = np.abs(c[:, 0]) + np.abs(c[:, 1]) + 2.0 * (np.abs(c[:, 2]) + np.abs(c[:, 3]))
        envelope = np.maximum.accumulate(magnitude[:, ::-1], axis=1)[:, ::-1]
        alpha_cap = k_cap * np.pi / L
        tail = np.zeros(p.shape[0])
        ends = np.zeros(p.shape[0])
        slopes = np.zeros(p.shape[0])
        for weight, f in ((1.0, p), (2.0, tau)):
            J = np.abs(f[:, 0]) + np.abs(f[:, -1])
            S = np.abs(_slope_jumps_rows(x, f)).sum(axis=1)
            tail += weight * np.sqrt(2.0) * (J / alpha_cap + S / alpha_cap ** 2) / L
            ends += weight * J
            slopes += weight * S
        envelope = np.maximum(envelope, tail[:, None])
        beyond = np.where(ends > 0.0, np.inf, np.sqrt(2.0) * slopes * L / (np.pi ** 2 * k_cap))
        tail_sum = np.concatenate([np.cumsum(magnitude[:, ::-1], axis=1)[:, ::-1],
                                   np.zeros((p.shape[0], 1))], axis=1) + beyond[:, None]
        if interior.size == 0:
            return np.zeros(0, dtype=int)
        candidates = np.unique(np.geomspace(4, k_cap, 160).astype(int))
        candidates = np.append(candidates[candidates < k_cap], k_cap)
        # bound[s, row, j]: the neglected harmonics beyond candidates[j] (contact.stress.harmonic, the truncation bound)
        K = candidates[None, None, :]
        env = np.where(K < envelope.shape[1], envelope[:, np.minimum(candidates, envelope.shape[1] - 1)][:, None, :],
                       envelope[:, -1][:, None, None])
        s = K * np.pi / L * interior[None, :, None]
        decaying = env * (L / (np.pi * interior[None, :, None]) * (2.0 + s) * np.exp(-s) + (1.0 + s) * np.exp(-s))
        plain = tail_sum[:, np.minimum(candidates, tail_sum.shape[1] - 1)][:, None, :]
        ok = np.minimum(decaying, plain) <= self.budget[:, None, None]
        first = np.where(ok.any(axis=2), ok.argmax(axis=2), candidates.size - 1)
        return candidates[first].max(axis=0)


def _surface_weights(x, x_map):
    """Interpolation matrix (x_map.size, x.size) of the piecewise-linear loads (zero outside the samples)."""
    W = np.zeros((x_map.size, x.size))
    inside = (x_map >= x[0]) & (x_map <= x[-1])
    j = np.clip(np.searchsorted(x, x_map[inside], side="right") - 1, 0, x.size - 2)
    t = (x_map[inside] - x[j]) / (x[j + 1] - x[j])
    rows = np.flatnonzero(inside)
    W[rows, j] = 1.0 - t
    W[rows, j + 1] = t
    return W


def _surface_rows(x, p, tau, x_map):
    """Exact surface stresses (steps, 3, nx) of the piecewise-linear loads (as in contact.stress.harmonic)."""
    W = _surface_weights(x, x_map)
    p_s = p @ W.T
    tau_s = tau @ W.T
    sigma_x = -p_s
    has_tau = np.any(tau != 0.0, axis=1)
    if has_tau.any():
        for end in (0, -1):
            if np.any((tau[:, end] != 0.0) & has_tau) and np.any(x_map == x[end]):
                raise ParameterError("X", float(x[end]), "m",
                                     "surface points off an end of the samples where tau jumps "
                                     "(sigma_x is logarithmically singular there)")
        scale = x[-1] - x[0]
        u = (x_map[:, None] - x[None, :]) / scale
        absu = np.abs(u)
        with np.errstate(divide="ignore", invalid="ignore"):
            ulog = np.where(absu > 0.0, u * np.log(np.where(absu > 0.0, absu, 1.0)), 0.0)
            log_first = np.log(np.where(absu[:, 0] > 0.0, absu[:, 0], 1.0))
            log_last = np.log(np.where(absu[:, -1] > 0.0, absu[:, -1], 1.0))
        jumps = _slope_jumps_rows(x, tau)
        hilbert = (scale * (jumps @ ulog.T) + tau[:, :1] * log_first[None, :] - tau[:, -1:] * log_last[None, :]
                   - (tau[:, -1:] - tau[:, :1]))
        sigma_x = sigma_x - (2.0 / np.pi) * np.where(has_tau[:, None], hilbert, 0.0)
    return np.stack([sigma_x, -p_s, -tau_s], axis=1)


@limits_blas_threads
def stress_fields_on_grid(x, p, tau, x_map, depths, *, half_period=None, harmonics=None, tolerance=1e-3,
                          step_block=STEP_BLOCK, workers=1):
    """sigma_x, sigma_y, tau_xy of many load steps on one tensor grid, by the harmonic method.

    Parameters
    ----------
    x : array_like
        Sample positions [m] shared by every step, 1-D, strictly increasing.
    p, tau : array_like
        Pressure and surface shear of each step [Pa], shape (steps, x.size); tau may be None.
        Conventions as in :func:`contact.subsurface.stress_field`.
    x_map, depths : array_like
        Map abscissae and depths [m], 1-D, increasing; depths >= 0.
    half_period, harmonics, tolerance :
        As in :func:`contact.subsurface.stress_field`, applied to every step (an explicit L or
        harmonic count is shared by all steps; by default each step gets at least what it needs).
    step_block : int
        Steps per block of matrix products (memory ~ step_block x 3 x harmonics x depths).
    workers : int
        Threads, each taking whole groups of steps that share L (the result does not depend on it).

    Returns
    -------
    sigma_x, sigma_y, tau_xy : ndarray
        [Pa], shape (steps, depths.size, x_map.size) (the ``np.meshgrid(x_map, depths)`` layout
        of each step).  An unloaded step gives exact zeros.

    Raises
    ------
    ParameterError
        Non-finite or mis-shaped input, x not increasing, a negative depth, an explicit L too
        short, harmonics not a positive integer, or a surface point at an end of the samples
        where tau jumps.
    """
    x = finite_array("x", x, "m", ndim=1, min_size=2)
    p = finite_array("p", p, "Pa", ndim=2)
    tau = np.zeros_like(p) if tau is None else finite_array("tau", tau, "Pa", ndim=2)
    for name, values in (("p", p), ("tau", tau)):
        if values.shape[1:] != x.shape:
            raise ParameterError(name, f"array of shape {values.shape}", "Pa", f"(steps, {x.size})")
    if tau.shape != p.shape:
        raise ParameterError("tau", f"array of shape {tau.shape}", "Pa", f"the shape of p, {p.shape}")
    checked_loads(x, p[0], tau[0])  # x strictly increasing
    x_map = finite_array("x_map", x_map, "m", ndim=1)
    depths = finite_array("depths", depths, "m", ndim=1)
    if (depths < 0.0).any():
        raise ParameterError("depths", float(depths.min()), "m", ">= 0 (depth into the tappet)")
    tolerance = in_range("tolerance", tolerance, "-", 1e-12, 0.5, low_inclusive=True)
    if half_period is not None:
        half_period = positive("half_period", half_period, "m")
    if harmonics is not None and (isinstance(harmonics, bool) or int(harmonics) != harmonics or harmonics < 1):
        raise ParameterError("harmonics", harmonics, "-", "an integer >= 1")
    for name, value in (("workers", workers), ("step_block", step_block)):
        if isinstance(value, bool) or int(value) != value or value < 1:
            raise ParameterError(name, value, "-", "an integer >= 1")
    step_block = int(step_block)
    n_steps = p.shape[0]
    result = np.zeros((3, n_steps, depths.size, x_map.size))
    loaded = np.flatnonzero(np.maximum(np.abs(p).max(axis=1), np.abs(tau).max(axis=1)) > 0.0)
    if loaded.size == 0 or x_map.size == 0 or depths.size == 0:
        return result[0], result[1], result[2]
    if half_period is None:
        periods = own_periods(x, p[loaded], tau[loaded], x_map, depths, tolerance)[0]
        classes = [loaded[c] for c in period_classes(periods, PERIOD_SPREAD)]
    else:
        classes = [loaded]
    surface = depths == 0.0
    inside = ~surface
    if surface.any():
        rows = np.moveaxis(_surface_rows(x, p[loaded], tau[loaded], x_map), 1, 0)     # (3, S, nx)
        for j in np.flatnonzero(surface):
            result[:, loaded, j, :] = rows
    if inside.any():
        interior = depths[inside]
        rows_inside = np.flatnonzero(inside)
        X, Y = np.meshgrid(x_map, interior)

        def one_class(members):
            plan = StepPlan(x, p[members], tau[members], x_map, depths, half_period, harmonics, tolerance)
            L, centre = plan.half_period, plan.centre
            strip_p = np.stack(uniform_strip_stress(X, Y, centre - L, centre + L, 1.0, 0.0))   # (3, ny, nx)
            strip_t = np.stack(uniform_strip_stress(X, Y, centre - L, centre + L, 0.0, 1.0))
            for first in range(0, members.size, step_block):
                steps = np.arange(first, min(first + step_block, members.size))
                series = grid_sums(plan.coefficients[steps], L, x_map - centre, interior,
                                    plan.counts)                                             # (S, 3, nx, ny)
                fields = (np.swapaxes(series, 2, 3)
                          + plan.mean_p[steps, None, None, None] * strip_p[None]
                          + plan.mean_tau[steps, None, None, None] * strip_t[None])      # (S, 3, ny, nx)
                # each class writes its own steps: the threads never touch the same elements
                result[:, members[steps][:, None], rows_inside[None, :], :] = np.moveaxis(fields, 1, 0)

        threads = max(1, min(int(workers), len(classes)))
        if threads > 1:
            # matrix products and exponentials on large arrays: numpy releases the GIL there
            with ThreadPoolExecutor(max_workers=threads) as pool:
                list(pool.map(one_class, sorted(classes, key=len, reverse=True)))
        else:
            for members in classes:
                one_class(members)
    return result[0], result[1], result[2]
