"""Lubrication regimes along a cam event, and the shares of friction energy (physics.md section 9, "Regimes").

The regime of a sample follows Hamrock's film parameter Lambda = h_min / sigma (the ``lambda_min`` channel):

    full film   Lambda >= 3          (asperity contact negligible: F_5/2(3) / F_5/2(0) = 1.2e-4)
    mixed       1 <= Lambda < 3      (partial EHL: the film and the asperities share the load)
    boundary    Lambda < 1

(Hamrock, Schmid & Jacobson, *Fundamentals of Machine Elements*, ch. 8; Hamrock 1994, *Fundamentals of Fluid Film
Lubrication*, ch. 1). Lambda uses the minimum mean-plane separation (``separation_min``; Hamrock's h_min is the
nominal, smooth-surface film) and the composite rms roughness sigma = sqrt(sigma_1^2 + sigma_2^2)
(``Surfaces.roughness``). The ``lubrication_regime`` channel of a coupled EHL run holds the code 0, 1 or 2 of each
sample (:data:`REGIMES`).

Three measures, three questions. Lambda is geometry: how far apart the mean planes are in units of the roughness,
so whether asperities can touch (the paper's own criterion for boundary contributions is Lambda < 3). It does not
say what carries the load or makes the friction; :func:`regime_shares` gives those too:

* the asperity load share of the event (Greenwood-Tripp: p_a = K F_5/2(Lambda), K proportional to
  (zeta beta sigma)^2 sqrt(sigma / beta) E'), weighted by load and time;
* the boundary (asperity) and viscous shares of the friction energy.

They need not agree. With the default surfaces K F_5/2(0) = 15 MPa (E' = 202 GPa) against a mean Hertz pressure of
about 0.3 GPa at the nose, so at Lambda = 0.2 the asperities carry about 5 % of the load; the boundary shear
(tau_0 A_a / A + m p_a) makes a quarter of the friction there and a third of the event's friction energy, the film
at its limiting shear stress the rest (physics.md section 9, "Regimes").
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["REGIMES", "FULL_FILM_LAMBDA", "BOUNDARY_LAMBDA", "regime_code", "RegimeShares", "regime_shares"]

#: Regime names by code (the ``lubrication_regime`` channel).
REGIMES = ("full film", "mixed", "boundary")
#: Lambda = h_min / sigma at and above which a sample is full film [-].
FULL_FILM_LAMBDA = 3.0
#: Lambda below which a sample is boundary lubricated [-].
BOUNDARY_LAMBDA = 1.0


def regime_code(film_ratio):
    """Regime code [-] of ``film_ratio`` Lambda = h_min / sigma: 0 full film, 1 mixed, 2 boundary (float)."""
    lam = np.asarray(film_ratio, dtype=float)
    code = np.where(lam >= FULL_FILM_LAMBDA, 0.0, np.where(lam >= BOUNDARY_LAMBDA, 1.0, 2.0))
    return float(code) if code.ndim == 0 else code


@dataclass(frozen=True)
class RegimeShares:
    """Shares [-] of a run's loaded event (time-weighted) in each regime and of its friction energy by mechanism.

    ``time`` maps each name of :data:`REGIMES` to its share of the loaded EHL samples' time; ``boundary_energy`` and
    ``viscous_energy`` are the asperity (boundary) and lubricant (viscous) parts of the friction energy of the
    whole run (they add up to 1; NaN without friction); ``asperity_load`` is the share of the load the asperities
    carry over the loaded event, integral(W_asperity dt) / integral(W dt) (NaN for results without the
    ``asperity_load_share`` channel).
    """

    time: dict
    boundary_energy: float
    viscous_energy: float
    asperity_load: float = float("nan")

    def lines(self) -> list[str]:
        shares = ", ".join(f"{name} {100 * self.time[name]:.1f} %" for name in REGIMES)
        load = ([] if math.isnan(self.asperity_load) else
                [f"load carried by asperities  {100 * self.asperity_load:.1f} % of the loaded event's load "
                 f"(Greenwood-Tripp)"])
        return [f"lubrication regimes         {shares} of the loaded event (by Lambda = h_min / sigma: >= "
                f"{FULL_FILM_LAMBDA:g}, {BOUNDARY_LAMBDA:g}-{FULL_FILM_LAMBDA:g}, < {BOUNDARY_LAMBDA:g}; "
                f"geometry: where asperities can touch)", *load,
                f"friction energy by source   boundary (asperities) {100 * self.boundary_energy:.1f} %, "
                f"viscous (lubricant) {100 * self.viscous_energy:.1f} %"]


def regime_shares(results, load_fraction: float = 0.05) -> RegimeShares:
    """:class:`RegimeShares` of a coupled EHL run.

    The event is the samples of :meth:`vtmodel.results.Results.loaded_mask` (EHL active, cam force at least
    ``load_fraction`` of its peak), each weighted by its share of the time (half the spacing to each neighbour);
    the regime comes from ``lambda_min`` (so results files without the ``lubrication_regime`` channel work too).
    The energies are the time integrals (trapezoidal rule) of |F_boundary u_s| and |F_viscous u_s| over the run;
    the asperity load share weights ``asperity_load_share`` with ``ehl_load`` over the same event samples.
    """
    time = np.asarray(results.time, dtype=float)
    mask = np.asarray(results.loaded_mask(load_fraction), dtype=bool)
    weight = np.gradient(time) * mask
    codes = regime_code(np.asarray(results.lambda_min, dtype=float))
    total = float(weight.sum())
    shares = {name: (float(weight[codes == k].sum()) / total if total > 0 else float("nan"))
              for k, name in enumerate(REGIMES)}
    us = np.abs(np.asarray(results.sliding_speed, dtype=float))
    boundary = float(np.trapezoid(np.abs(np.asarray(results.boundary_friction, dtype=float)) * us, time))
    viscous = float(np.trapezoid(np.abs(np.asarray(results.viscous_friction, dtype=float)) * us, time))
    names = getattr(results, "channel_names", ())
    asperity = float("nan")
    if "asperity_load_share" in names and "ehl_load" in names:
        load = np.asarray(results.ehl_load, dtype=float) * weight
        carried = float(load.sum())
        if carried > 0.0:
            asperity = float(np.sum(load * np.asarray(results.asperity_load_share, dtype=float))) / carried
    energy = boundary + viscous
    if not energy > 0.0:
        return RegimeShares(shares, float("nan"), float("nan"), asperity)
    return RegimeShares(shares, boundary / energy, viscous / energy, asperity)
