"""Subsurface stress in a coated tappet by the harmonic method (physics.md sections 6 and 9).

The loads are expanded exactly as in :mod:`contact.subsurface` (same interval
2L, same Fourier coefficients of the piecewise-linear interpolants).  Each
harmonic is solved in the layer and in the substrate with continuity of
traction and displacement at the interface (:func:`contact.layered.harmonic_functions`),
and the field is written as

    layered = homogeneous half-plane (contact.subsurface, with all its error control)
              + sum_k (layered_k - homogeneous_k) + mean term,

so a coating of the substrate's material adds exactly nothing.  The change of a
harmonic, layered minus homogeneous, decays with alpha as exp(-alpha d) times a
quadratic in alpha, with d = 2 t - y in the coating (the wave reflected at the
interface) and d = y in the substrate; it is summed up to alpha d = 16
(``CORRECTION_DECAY``; the neglected harmonics carry ~ (alpha d)^2 e^-alpha d ~ 3e-5 of a
coefficient each, and their coefficients fall with k: on the maps of a coupled revolution with a
soft 5 um coating the stresses move by 4.8e-7 p_max against alpha d = 20, which moved them by
1e-8 p_max against alpha d = 40), at most over the harmonics the homogeneous series may use.
The mean (k = 0) of the expansion, carried by a uniform strip of width 2L in
the homogeneous part, changes only sigma_x in the coating: the layer follows the
substrate's strain under that wide, slowly varying load
(:func:`contact.layered.long_wave_sigma_x`, exact in the limit t / L -> 0 and
exact at the interface, where it keeps eps_x continuous).

Error control.  Besides the homogeneous budget, the change field has periodic
images: at long wavelength a harmonic's change tends to a constant (a local
term, no images, for the pressure; a Hilbert-transform term for the shear,
whose images grow as W_tau |x - x_c| / L^2) plus a term linear in alpha t
(a t W / x^2 field, images ~ 0.26 slope t W / L^2).  Both are added to the image
weight from which L is chosen, with the slope and constant measured for the
coating at hand.  When the coating is thinner than ~L / (20 k_cap) the change
spectrum is cut at the homogeneous cap (4 L / dx harmonics); its remaining error
is that of the sampled load near the surface, as for the homogeneous series.

Points at the depth of the interface belong to the coating side unless asked
otherwise (sigma_x jumps there; sigma_y and tau_xy are continuous).

Many steps at once (:func:`layered_fields_on_grid`, the stored steps of a coupled run):
steps whose own periods lie within a factor ``PERIOD_SPREAD`` share the largest, so the
harmonic constants of the change and the trigonometric tables are built once per group;
each step keeps its error budgets.  The homogeneous series (its harmonics per depth row from
:class:`contact.stress.steps.StepPlan`, exactly as :func:`~contact.stress.steps.stress_fields_on_grid`
sums them) and the change are summed in the same matrix products: where a harmonic is in both,
its factor is that of the layered functions themselves.  The factors per harmonic, depth and step
are one compiled loop (:func:`_series_factors`) over :func:`contact.layered.unit_load_functions`.

References
----------
King, R.B., O'Sullivan, T.C. (1987) Sliding contact stresses in a two-dimensional layered elastic half-space.
    Int. J. Solids Struct. 23, 581-597.
Gupta, P.K., Walowit, J.A. (1974) J. Lubr. Technol. 96, 250-257.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..elasticity import Coating
from ..errors import ParameterError
from ..jit import jit
from ..layered import (
    harmonic_constants,
    harmonic_functions,
    homogeneous_functions,
    long_wave_sigma_x,
    unit_load_functions,
)
from ..threads import limits_blas_threads
from ..validation import finite_array, in_range
from .halfplane import field_points, uniform_strip_stress
from .harmonic import (
    IMAGE_ERROR_CONSTANT,
    PERIOD_EXTENT_FACTOR,
    TrigTable,
    choose_half_period,
    cos_sin_table,
    harmonic_setup,
    homogeneous_stresses,
    summed_counts,
)
from .maps import (
    StressMaps,
    StressSummary,
    default_map_region,
    principal_shear,
    summarize_maps,
    von_mises_plane_strain,
)
from .steps import StepPlan, period_classes, stress_fields_on_grid

__all__ = ["CoatedStressSummary", "InterfaceStress", "change_image_weight", "coated_stress_summary",
           "interface_stress", "layered_fields_on_grid", "layered_stress_field"]

#: a harmonic's layered change is summed while alpha d < this (d = 2t - y in the coating, y in the substrate)
CORRECTION_DECAY = 16.0
#: harmonics per block of the change sums
_CHUNK = 256
#: scattered points per block of the change sums
_POINT_BLOCK = 2048
#: in the period choice a layer counts at most this many field extents thick
THICK_LAYER_EXTENT = 1000.0
#: alpha t of the long-wave probes that measure the change's constant and slope
_LONG_WAVE_STEP = 1e-4
#: steps of a block share one half-period L when their own L differ by at most this factor (the group's largest)
PERIOD_SPREAD = 1.25


def _check_coating(coating):
    if not isinstance(coating, Coating):
        raise ParameterError("coating", coating, "", "a contact.elasticity.Coating")
    return coating


def _check_side(side):
    if side not in ("coating", "substrate"):
        raise ParameterError("interface_side", side, "", "'coating' or 'substrate'")
    return side


def _long_wave(coating, depths):
    """(largest |d change / d(alpha t)|, largest |shear sigma_x change|) at alpha -> 0 over the depths [-]."""
    t = coating.thickness
    probe = np.unique(np.concatenate([depths, [0.0, t]]))
    alpha = np.array([1.0, 2.0]) * _LONG_WAVE_STEP / t
    slope, shear = 0.0, 0.0
    for side in ("coating", "substrate"):
        H = harmonic_functions(alpha, probe, coating, interface_side=side, relative_to_homogeneous=True)
        slope = max(slope, float(np.abs(H[:, :, 1] - H[:, :, 0]).max()) / _LONG_WAVE_STEP)
        shear = max(shear, float(np.abs(H[1, 2, 0]).max()))
    return slope, shear


def change_image_weight(coating, depths):
    """Image weight [N/m m] of the coating's change field, as a function of the loads and the field extent.

    Returns a function (W_p, W_tau, reach_x, depth_max) -> weight, added by
    :func:`contact.subsurface.harmonic_plan` and the layered field to the homogeneous
    image weight before the period is chosen (module docstring).

    Parameters
    ----------
    coating : contact.elasticity.Coating
    depths : ndarray
        Depths of the field points [m] (the long-wave constants are taken over them).
    """
    slope, shear = _long_wave(coating, depths)
    t = coating.thickness

    def weight(load_p, load_tau, reach_x, depth_max):
        # 0.26 = pi / 12 (sum of the images of a t W / (pi x^2) field); 0.5 scales the homogeneous
        # Hilbert-term constant (whose long-wave amplitude is 2) to the change's amplitude.  A layer
        # thicker than THICK_LAYER_EXTENT field extents counts as that thick: the period stays
        # finite, and the mean term's residual error, ~ W / (2L) for t > L, shrinks as L grows.
        t_weight = min(t, THICK_LAYER_EXTENT * max(reach_x, depth_max))
        return 0.26 * slope * t_weight * (load_p + load_tau) + IMAGE_ERROR_CONSTANT * 0.5 * shear * load_tau * (
            reach_x + depth_max)

    return weight


def _in_coating(depths, thickness, side):
    return depths < thickness if side == "substrate" else depths <= thickness


@jit
def _series_factors(alpha, depth, tau, in_coating, small, layer, substrate, change_counts, series_counts, first,
                    coefficients, rhs_cos, rhs_sin):
    """Right-hand factors of the coated sums (compiled): harmonics first+1..first+m (alpha (m,)) at the depths
    (r,), for the steps' coefficients (m, S, 4) = (a, b, c, d) of the pressure cos, sin and shear cos, sin.

    A harmonic carries the change made by the coating where it is within the depth's ``change_counts`` and
    the homogeneous half-plane's functions where it is within its ``series_counts`` (zero: the homogeneous
    part is evaluated elsewhere); where both, the layered functions themselves.  Writes rhs_cos, rhs_sin
    (m, S, 3, r): the cos and sin parts of sigma_x, sigma_y, tau_xy.  With P, Q those g, g', g'' of the unit
    loads (:func:`contact.layered.unit_load_functions`, :func:`contact.layered.homogeneous_functions`):

        sigma_x = cos (a P'' + d Q'') + sin (b P'' - c Q'')
        sigma_y = cos (-a P - d Q)    + sin (-b P + c Q)
        tau_xy  = cos (-b P' + c Q')  + sin (a P' + d Q')
    """
    values = np.zeros((depth.size, 6))
    for k in range(alpha.size):
        for r in range(depth.size):          # the unit-load functions of this harmonic at every depth
            change = first + k < change_counts[r]
            series = first + k < series_counts[r]
            p0 = p1 = p2 = q0 = q1 = q2 = 0.0
            s = alpha[k] * depth[r]
            if change:
                p0, p1, p2, q0, q1, q2 = unit_load_functions(s, tau[k], in_coating[r], small[k], layer[k],
                                                             substrate[k], True)
            if series:
                hp0, hp1, hp2, hq0, hq1, hq2 = homogeneous_functions(s)
                p0, p1, p2, q0, q1, q2 = p0 + hp0, p1 + hp1, p2 + hp2, q0 + hq0, q1 + hq1, q2 + hq2
            values[r, 0], values[r, 1], values[r, 2] = p0, p1, p2
            values[r, 3], values[r, 4], values[r, 5] = q0, q1, q2
        for step in range(coefficients.shape[1]):   # then each step's factors, contiguous along the depths
            a, b = coefficients[k, step, 0], coefficients[k, step, 1]
            c, d = coefficients[k, step, 2], coefficients[k, step, 3]
            for r in range(depth.size):
                p0, p1, p2 = values[r, 0], values[r, 1], values[r, 2]
                q0, q1, q2 = values[r, 3], values[r, 4], values[r, 5]
                rhs_cos[k, step, 0, r] = a * p2 + d * q2
                rhs_cos[k, step, 1, r] = -a * p0 - d * q0
                rhs_cos[k, step, 2, r] = -b * p1 + c * q1
                rhs_sin[k, step, 0, r] = b * p2 - c * q2
                rhs_sin[k, step, 1, r] = -b * p0 + c * q0
                rhs_sin[k, step, 2, r] = a * p1 + d * q1


def _factors(coefficients, k0, k1, L, coating, depths, in_coating, counts, constants, series_counts=None):
    """rhs_cos, rhs_sin (m, S, 3, r) of the harmonics k0+1..k1 (``constants`` from harmonic_constants for
    k = 1..k1 or more) for coefficients (S, 4, K) at the depths with their change counts (and homogeneous
    series counts; None: the change alone)."""
    small, layer, substrate = constants
    alpha = np.arange(k0 + 1, k1 + 1) * (np.pi / L)
    by_harmonic = np.ascontiguousarray(np.moveaxis(coefficients[:, :, k0:k1], 2, 0))     # (m, S, 4)
    shape = (k1 - k0, coefficients.shape[0], 3, depths.size)
    rhs_cos, rhs_sin = np.empty(shape), np.empty(shape)
    series = np.zeros_like(counts) if series_counts is None else series_counts
    _series_factors(alpha, depths, alpha * coating.thickness, in_coating, small[k0:k1], layer[k0:k1],
                    substrate[k0:k1], counts, series, k0, by_harmonic, rhs_cos, rhs_sin)
    return rhs_cos, rhs_sin


def _change_counts(L, k_cap, coating, depths, side):
    """Harmonics of the change summed at each depth: alpha d < CORRECTION_DECAY, at most ``k_cap``."""
    t = coating.thickness
    reach = np.where(_in_coating(depths, t, side), 2.0 * t - depths, depths)
    with np.errstate(divide="ignore"):
        counts = np.where(reach > 0.0, np.ceil(CORRECTION_DECAY * L / (np.pi * np.maximum(reach, 1e-300))), k_cap)
    return np.minimum(counts, k_cap).astype(int)


def _change_on_grid(coefficients, L, coating, xi, depths, side, series_counts=None):
    """Change of the stresses made by the coating for steps that share the half-period L, on the tensor grid xi
    (Nx) x depths (R): array (steps, 3, Nx, R). ``coefficients`` (steps, 4, K) of the loads at L; the harmonic
    constants and the trigonometric tables are built once for all the steps.  With ``series_counts`` (R,) the
    homogeneous series too (the first series_counts[r] harmonics at depth r, summed with the change in the
    same products: the layered series itself where both are summed)."""
    steps, _, k_cap = coefficients.shape
    counts = _change_counts(L, k_cap, coating, depths, side)
    every = counts if series_counts is None else np.maximum(counts, series_counts)
    out = np.zeros((xi.size, steps, 3, depths.size))
    top = int(every.max()) if every.size else 0
    constants = _padded(harmonic_constants(np.arange(1, int(counts.max(initial=0)) + 1) * (np.pi / L), coating), top)
    in_coating = _in_coating(depths, coating.thickness, side)
    for k0 in range(0, top, _CHUNK):
        k1 = min(k0 + _CHUNK, top)
        # the depths that still need harmonics form one run in a map (counts fall with the depth below the
        # interface and in the homogeneous series); a slice then updates ``out`` in place, not through a copy
        rows = np.flatnonzero(every > k0)
        if rows[-1] - rows[0] + 1 == rows.size:
            rows = slice(int(rows[0]), int(rows[-1]) + 1)
        rhs_cos, rhs_sin = _factors(coefficients, k0, k1, L, coating, depths[rows], in_coating[rows], counts[rows],
                                    constants, None if series_counts is None else series_counts[rows])
        m, r = rhs_cos.shape[0], rhs_cos.shape[-1]
        # summed against the cos and sin tables (on a mirrored map over one half of it: TrigTable)
        block = TrigTable(xi, np.pi / L, k0 + 1, m).sums(rhs_cos.reshape(m, -1), rhs_sin.reshape(m, -1))
        out[..., rows] += block.reshape(xi.size, steps, 3, r)
    return np.moveaxis(out, 0, 2)


def _padded(constants, size):
    """harmonic_constants padded (unused zeros) to ``size`` harmonics: beyond the change counts only the
    homogeneous series is summed."""
    small, layer, substrate = constants
    if small.size >= size:
        return constants
    extra = size - small.size
    return (np.concatenate([small, np.zeros(extra, dtype=bool)]), np.concatenate([layer, np.zeros((extra, 2, 4))]),
            np.concatenate([substrate, np.zeros((extra, 2, 2))]))


def _change(setup, coating, xi, depths, side, point_depth=None):
    """Change of the stresses made by the coating.

    With ``point_depth`` None: on the tensor grid xi (Nx) x depths (R), array (3, Nx, R).
    Otherwise at scattered points xi[i] at depth index ``point_depth[i]``, array (3, Nx).
    """
    L = setup.plan.half_period
    if point_depth is None:
        return _change_on_grid(setup.coefficients[None], L, coating, xi, depths, side)[0]
    counts = _change_counts(L, setup.coefficients.shape[1], coating, depths, side)
    out = np.zeros((3, xi.size))
    constants = harmonic_constants(np.arange(1, int(counts.max(initial=0)) + 1) * (np.pi / L), coating)
    in_coating = _in_coating(depths, coating.thickness, side)
    for k0 in range(0, int(counts.max()) if counts.size else 0, _CHUNK):
        k1 = min(k0 + _CHUNK, int(counts.max()))
        rows = np.flatnonzero(counts > k0)
        factors = _factors(setup.coefficients[None], k0, k1, L, coating, depths[rows], in_coating[rows],
                           counts[rows], constants)
        rhs_cos, rhs_sin = (np.moveaxis(f[:, 0], 1, 0) for f in factors)              # (3, m, r)
        cos, sin = cos_sin_table(xi, np.pi / L, k0 + 1, k1 - k0)
        index = np.full(depths.size, -1)
        index[rows] = np.arange(rows.size)
        for first in range(0, xi.size, _POINT_BLOCK):   # bounds the (3, m, points) gathers
            part = np.arange(first, min(first + _POINT_BLOCK, xi.size))
            live = part[index[point_depth[part]] >= 0]
            j = index[point_depth[live]]
            out[:, live] += (np.einsum("im,cmi->ci", cos[live], rhs_cos[:, :, j])
                             + np.einsum("im,cmi->ci", sin[live], rhs_sin[:, :, j]))
    return out


def layered_stress_field(x, p, tau, X, Y, coating, *, half_period=None, harmonics=None, tolerance=1e-3,
                         interface_side="coating"):
    """Plane-strain stresses in a coated tappet from sampled surface pressure and shear.

    Same loads, field points and options as :func:`contact.subsurface.stress_field`
    (which calls this for ``coating=``); see the module docstring for the method.

    Parameters
    ----------
    x, p, tau, X, Y, half_period, harmonics, tolerance :
        As in :func:`contact.subsurface.stress_field` ([m], [Pa], [Pa], [m], [m], [m], [-], [-]).
    coating : contact.elasticity.Coating
        The layer (thickness t [m]) and the substrate.
    interface_side : {"coating", "substrate"}
        Side of the interface that points at depth exactly t belong to.

    Returns
    -------
    sigma_x, sigma_y, tau_xy : ndarray
        Stresses [Pa], compressive negative, in the broadcast shape of X and Y.

    Raises
    ------
    ParameterError
        As :func:`contact.subsurface.stress_field`, or a coating that is not a Coating.
    """
    coating = _check_coating(coating)
    side = _check_side(interface_side)
    X, Y = field_points(X, Y)
    Xf, Yf = X.ravel(), Y.ravel()
    uy, iy = np.unique(Yf, return_inverse=True)
    setup, budget, fixed = harmonic_setup(x, p, tau, X, Y, half_period, harmonics, tolerance,
                                  extra_image_weight=change_image_weight(coating, uy))
    result = homogeneous_stresses(setup, budget, fixed, Xf, Yf)
    if setup.plan.reference_stress == 0.0 or Xf.size == 0:
        return result[0].reshape(X.shape), result[1].reshape(X.shape), result[2].reshape(X.shape)
    centre = setup.plan.centre
    ux, ix = np.unique(Xf, return_inverse=True)
    if ux.size * uy.size <= 4 * Xf.size + 1024:
        result += _change(setup, coating, ux - centre, uy, side)[:, ix, iy]
    else:
        result += _change(setup, coating, Xf - centre, uy, side, point_depth=iy)
    in_coating = _in_coating(Yf, coating.thickness, side)
    if in_coating.any():
        L = setup.plan.half_period
        sx, sy, _ = uniform_strip_stress(Xf[in_coating], Yf[in_coating], centre - L, centre + L, setup.mean_p,
                                         setup.mean_tau)
        result[0, in_coating] += long_wave_sigma_x(sx, sy, coating) - sx
    return result[0].reshape(X.shape), result[1].reshape(X.shape), result[2].reshape(X.shape)


def _own_periods(x, p, tau, x_map, depths, tolerance, weight):
    """Per step: the half-period the per-step evaluation wants (before rounding to whole cells), as
    contact.stress.harmonic.harmonic_setup computes it with the coating's change image weight."""
    centre = 0.5 * (x[0] + x[-1])
    span = 0.5 * (x[-1] - x[0])
    reach_x = float(np.max(np.abs(x_map - centre)))
    depth_max = float(depths.max())
    wanted = np.empty(p.shape[0])
    for i in range(p.shape[0]):
        p_ref = float(max(np.abs(p[i]).max(), np.abs(tau[i]).max()))
        load_p, load_tau = float(np.trapezoid(np.abs(p[i]), x)), float(np.trapezoid(np.abs(tau[i]), x))
        image_weight = IMAGE_ERROR_CONSTANT * (load_p * depth_max + load_tau * (reach_x + depth_max))
        image_weight += weight(load_p, load_tau, reach_x, depth_max)
        wanted[i] = max(PERIOD_EXTENT_FACTOR * max(span, reach_x, depth_max),
                        np.sqrt(image_weight / (0.5 * tolerance * p_ref)))
    return wanted, reach_x


@limits_blas_threads
def layered_fields_on_grid(x, p, tau, x_map, depths, coating, *, half_period=None, harmonics=None, tolerance=1e-3,
                           interface_side="coating", spread=PERIOD_SPREAD):
    """sigma_x, sigma_y, tau_xy in a coated tappet for many load steps on one tensor grid.

    The layered counterpart of :func:`contact.stress.steps.stress_fields_on_grid`: the steps are grouped
    by the half-period L each would choose (with the coating's change images, :func:`change_image_weight`);
    a group shares the largest L of its members (at most ``spread`` times the smallest), so its homogeneous
    part is one :func:`~contact.stress.steps.stress_fields_on_grid` call and its change one set of harmonic
    functions and trigonometric tables for all its steps (the expensive part of a coated map). A longer
    period only lowers a step's image error and more harmonics its truncation error, so every step keeps the
    error budget of the per-step evaluation (:func:`layered_stress_field`); given the same L and harmonics
    the two agree to round-off (tested).

    Parameters
    ----------
    x : array_like
        Sample positions [m] shared by the steps, 1-D, increasing.
    p, tau : array_like
        Pressure and shear of each step [Pa], shape (steps, x.size); tau may be None.
    x_map, depths : array_like
        Map abscissae and depths [m], 1-D, increasing; depths >= 0.
    coating : contact.elasticity.Coating
    half_period, harmonics, tolerance, interface_side :
        As in :func:`layered_stress_field` (an explicit L or harmonic count applies to every step).
    spread : float
        Largest ratio of the wanted periods within a group [-], >= 1 (1: only equal periods share).

    Returns
    -------
    sigma_x, sigma_y, tau_xy : ndarray
        [Pa], shape (steps, depths.size, x_map.size); an unloaded step gives exact zeros.
    """
    coating = _check_coating(coating)
    side = _check_side(interface_side)
    x = finite_array("x", x, "m", ndim=1, min_size=2)
    p = finite_array("p", p, "Pa", ndim=2)
    tau = np.zeros_like(p) if tau is None else finite_array("tau", tau, "Pa", ndim=2)
    x_map = finite_array("x_map", x_map, "m", ndim=1)
    depths = finite_array("depths", depths, "m", ndim=1)
    spread = in_range("spread", spread, "-", 1.0, 1e3)
    tolerance = in_range("tolerance", tolerance, "-", 1e-12, 0.5, low_inclusive=True)
    for name, values in (("p", p), ("tau", tau)):
        if values.shape != (p.shape[0], x.size):
            raise ParameterError(name, f"array of shape {values.shape}", "Pa", f"({p.shape[0]}, {x.size})")
    if (depths < 0.0).any():
        raise ParameterError("depths", float(depths.min()), "m", ">= 0 (depth into the tappet)")
    if harmonics is not None and (isinstance(harmonics, bool) or int(harmonics) != harmonics or harmonics < 1):
        raise ParameterError("harmonics", harmonics, "-", "an integer >= 1")
    # x increasing, an explicit L long enough, surface points off the shear's ends: stress_fields_on_grid checks
    result = np.zeros((3, p.shape[0], depths.size, x_map.size))
    loaded = np.flatnonzero(np.maximum(np.abs(p).max(axis=1), np.abs(tau).max(axis=1)) > 0.0)
    if loaded.size == 0 or x_map.size == 0 or depths.size == 0:
        return result[0], result[1], result[2]
    weight = change_image_weight(coating, np.unique(depths))
    wanted, reach_x = _own_periods(x, p[loaded], tau[loaded], x_map, depths, tolerance, weight)
    groups = [loaded] if half_period is not None else [loaded[g] for g in period_classes(wanted, spread)]
    centre = 0.5 * (x[0] + x[-1])
    in_coating = _in_coating(depths, coating.thickness, side)
    surface = depths == 0.0
    for group in groups:
        own = wanted[np.searchsorted(loaded, group)]
        L = choose_half_period(x, float(own.max()), half_period, reach_x)[0]
        # the homogeneous plan (period, coefficients, harmonics per depth row) of the steps at L; its series is
        # summed with the change (_change_on_grid), the surface row is the exact homogeneous one
        plan = StepPlan(x, p[group], tau[group], x_map, depths, L, harmonics, tolerance)
        series_counts = np.zeros(depths.size, dtype=int)
        series_counts[~surface] = summed_counts(plan.counts)   # as stress_fields_on_grid sums them
        series = _change_on_grid(plan.coefficients, L, coating, x_map - centre, depths, side, series_counts)
        fields = np.moveaxis(np.swapaxes(series, 2, 3), 1, 0)                          # (3, S, ny, nx)
        if surface.any():
            exact = stress_fields_on_grid(x, p[group], tau[group], x_map, depths[surface], half_period=L,
                                          harmonics=harmonics, tolerance=tolerance)
            fields[:, :, surface] += np.stack(exact)
        if (~surface).any():  # the mean of the expansion: a uniform strip of width 2L
            X, Y = np.meshgrid(x_map, depths[~surface])
            for mean, unit in ((plan.mean_p, (1.0, 0.0)), (plan.mean_tau, (0.0, 1.0))):
                strip = np.stack(uniform_strip_stress(X, Y, centre - L, centre + L, *unit))  # (3, ny, nx)
                fields[:, :, ~surface] += mean[None, :, None, None] * strip[:, None]
        if in_coating.any():  # the mean term in the coating: the long-wave rule (per unit mean load)
            X, Y = np.meshgrid(x_map, depths[in_coating])
            for mean, unit in ((plan.mean_p, (1.0, 0.0)), (plan.mean_tau, (0.0, 1.0))):
                ux, uy, _ = uniform_strip_stress(X, Y, centre - L, centre + L, *unit)
                fields[0][:, in_coating] += mean[:, None, None] * (long_wave_sigma_x(ux, uy, coating) - ux)[None]
        result[:, group] = fields
    return result[0], result[1], result[2]


# --------------------------------------------------------------------------- interface and summaries


@dataclass(frozen=True)
class InterfaceStress:
    """Stresses along the coating-substrate interface (depth t).

    Attributes
    ----------
    x : ndarray
        Positions along the interface [m].
    normal : ndarray
        sigma_y at the interface [Pa] (continuous; tensile positive: the delamination driver).
    shear : ndarray
        tau_xy at the interface [Pa] (continuous).
    sigma_x_coating, sigma_x_substrate : ndarray
        sigma_x just above and just below the interface [Pa] (it jumps).
    """

    x: np.ndarray
    normal: np.ndarray
    shear: np.ndarray
    sigma_x_coating: np.ndarray
    sigma_x_substrate: np.ndarray

    @property
    def shear_max(self) -> float:
        """Largest |tau_xy| along the interface [Pa]."""
        return float(np.abs(self.shear).max())

    @property
    def shear_max_x(self) -> float:
        """Where the largest |tau_xy| sits [m]."""
        return float(self.x[int(np.argmax(np.abs(self.shear)))])

    @property
    def normal_max(self) -> float:
        """Most tensile (largest) sigma_y along the interface [Pa]."""
        return float(self.normal.max())

    @property
    def normal_min(self) -> float:
        """Most compressive (smallest) sigma_y along the interface [Pa]."""
        return float(self.normal.min())


def interface_stress(x, p, tau, coating, x_line, *, half_period=None, harmonics=None, tolerance=1e-3):
    """Normal and shear stress along the interface, and sigma_x on both of its sides.

    Parameters
    ----------
    x, p, tau :
        Loads as in :func:`contact.subsurface.stress_field` ([m], [Pa], [Pa] or None).
    coating : contact.elasticity.Coating
    x_line : array_like
        Positions along the interface [m].
    half_period, harmonics, tolerance :
        As in :func:`contact.subsurface.stress_field`.

    Returns
    -------
    InterfaceStress
    """
    coating = _check_coating(coating)
    x_line = np.asarray(x_line, dtype=float)
    depth = np.full_like(x_line, coating.thickness)
    options = dict(half_period=half_period, harmonics=harmonics, tolerance=tolerance)
    above = layered_stress_field(x, p, tau, x_line, depth, coating, interface_side="coating", **options)
    below = layered_stress_field(x, p, tau, x_line, depth, coating, interface_side="substrate", **options)
    return InterfaceStress(x=x_line, normal=0.5 * (above[1] + below[1]), shear=0.5 * (above[2] + below[2]),
                           sigma_x_coating=above[0], sigma_x_substrate=below[0])


@dataclass(frozen=True)
class CoatedStressSummary:
    """Stress maxima of a coated tappet, in the coating and in the substrate separately, and at the interface.

    Attributes
    ----------
    coating : StressSummary
        tau1, von Mises (nu of the coating) and tau_xy extrema over 0 <= y <= t.
    substrate : StressSummary
        The same over y >= t (nu of the substrate), sigma_x from below the interface.
    interface : InterfaceStress
        Stresses along the interface.
    coating_maps, substrate_maps : StressMaps
        The maps the maxima come from (depth rows of each material).
    """

    coating: StressSummary
    substrate: StressSummary
    interface: InterfaceStress
    coating_maps: StressMaps
    substrate_maps: StressMaps


def _maps(x, p, tau, coating, x_map, depths, side, poisson_ratio, options):
    Xm, Ym = np.meshgrid(x_map, depths)
    sx, sy, txy = layered_stress_field(x, p, tau, Xm, Ym, coating, interface_side=side, **options)
    return StressMaps(x=x_map, depth=depths, sigma_x=sx, sigma_y=sy, tau_xy=txy, tau1=principal_shear(sx, sy, txy),
                      von_mises=von_mises_plane_strain(sx, sy, txy, poisson_ratio))


def coated_stress_summary(x, p, tau, coating, *, x_map=None, depth_points=60, map_points=200, half_period=None,
                          harmonics=None, tolerance=1e-3):
    """Maxima of tau1, von Mises and tau_xy in the coating and in the substrate, and the interface stresses.

    Parameters
    ----------
    x, p, tau :
        Loads as in :func:`contact.subsurface.stress_field`.
    coating : contact.elasticity.Coating
    x_map : array_like, optional
        Map abscissae [m]; default that of :func:`contact.stress.maps.default_map_region`
        (the loaded zone widened by its Hertz-equivalent semi-width b_eq).
    depth_points : int
        Depth rows in each material [-], >= 3: the coating from 0 to t (to 3 b_eq and t
        for a thicker coating), the substrate from t to t + 3 b_eq.
    map_points : int
        Default number of map abscissae [-].
    half_period, harmonics, tolerance :
        As in :func:`contact.subsurface.stress_field`.

    Returns
    -------
    CoatedStressSummary
    """
    coating = _check_coating(coating)
    n = depth_points
    if isinstance(n, bool) or int(n) != n or n < 3:
        raise ParameterError("depth_points", depth_points, "-", "an integer >= 3")
    x_default, depths_default = default_map_region([np.asarray(x, dtype=float)], [np.asarray(p, dtype=float)],
                                                   (map_points, 3))
    x_map = x_default if x_map is None else np.asarray(x_map, dtype=float)
    span = float(depths_default[-1])   # 3 b_eq
    t = coating.thickness
    coating_depths = np.linspace(0.0, min(t, span), int(n))
    if t > span:
        coating_depths = np.append(coating_depths, t)
    substrate_depths = np.linspace(t, t + span, int(n))
    options = dict(half_period=half_period, harmonics=harmonics, tolerance=tolerance)
    top = _maps(x, p, tau, coating, x_map, coating_depths, "coating", coating.poisson_ratio, options)
    bottom = _maps(x, p, tau, coating, x_map, substrate_depths, "substrate", coating.substrate_poisson, options)
    interface = interface_stress(x, p, tau, coating, x_map, **options)
    return CoatedStressSummary(coating=summarize_maps(top), substrate=summarize_maps(bottom), interface=interface,
                               coating_maps=top, substrate_maps=bottom)
