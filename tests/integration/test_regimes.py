"""The lubrication-regime channel and the regime / friction-energy shares of a coupled run (vtmodel.regimes)."""

import numpy as np
import pytest

from vtmodel.regimes import BOUNDARY_LAMBDA, FULL_FILM_LAMBDA, REGIMES, regime_code, regime_shares
from vtmodel.scenario import build_parser, summarise, with_shear_law


def test_regime_code_thresholds():
    """Lambda >= 3 full film (0), 1 <= Lambda < 3 mixed (1), Lambda < 1 boundary (2)."""
    lam = np.array([-0.5, 0.0, 0.999, BOUNDARY_LAMBDA, 2.999, FULL_FILM_LAMBDA, 50.0])
    assert regime_code(lam).tolist() == [2, 2, 2, 1, 1, 0, 0]
    assert regime_code(3.0) == 0.0 and REGIMES[int(regime_code(0.5))] == "boundary"


def test_channel_shares_and_energy_split_of_a_coupled_run(quick_ehl_run):
    r = quick_ehl_run
    assert np.array_equal(r.lubrication_regime, regime_code(r.lambda_min))
    assert r.units["lubrication_regime"] == "1"
    shares = regime_shares(r)
    assert sum(shares.time.values()) == pytest.approx(1.0, abs=1e-12)
    # the shares are time shares of the loaded samples: recount them from the channel by hand
    mask = r.loaded_mask()
    dt = np.gradient(np.asarray(r.time))
    boundary_time = float(np.sum(dt[mask & (np.asarray(r.lambda_min) < 1.0)]) / np.sum(dt[mask]))
    assert shares.time["boundary"] == pytest.approx(boundary_time, rel=1e-12)
    # boundary + viscous energy is the friction energy of the run (friction_power = |F u_s|, both parts share a sign)
    total = np.trapezoid(np.asarray(r.friction_power), np.asarray(r.time))
    boundary = np.trapezoid(np.abs(r.boundary_friction * r.sliding_speed), np.asarray(r.time))
    assert shares.boundary_energy == pytest.approx(boundary / total, rel=1e-9)
    assert shares.boundary_energy + shares.viscous_energy == pytest.approx(1.0, abs=1e-12)
    # the asperity load share of the event: load- and time-weighted over the same samples
    load = np.asarray(r.ehl_load) * dt * mask
    assert shares.asperity_load == pytest.approx(np.sum(load * r.asperity_load_share) / load.sum(), rel=1e-12)
    assert 0.0 < shares.asperity_load < 0.5
    summary = summarise(r)
    assert summary.shear_law == "limiting" and summary.regimes == shares
    text = "\n".join(summary.lines())
    assert "lubrication regimes" in text and "boundary (asperities)" in text and "load carried by asperities" in text


def test_scenario_shear_law_option():
    from vtmodel import engines

    args = build_parser("gx160_ohv").parse_args(["--shear-law", "paper"])
    assert args.shear_law == "paper"
    with pytest.raises(SystemExit):
        build_parser("gx160_ohv").parse_args(["--shear-law", "plastic"])
    params = with_shear_law(engines.get("gx160_ohv"), "paper")
    assert params.lubricant.shear_law == "paper" and engines.get("gx160_ohv").lubricant.shear_law == "limiting"
    assert with_shear_law(params, None) is params
    from vtmodel import cli

    assert cli.build_parser().parse_args(["run", "--quick", "--shear-law", "paper"]).shear_law == "paper"


def test_lambda_load_share_and_friction_split_at_the_nose_are_different_measures():
    """The paper's engine at the nose of 1400 rpm (steady solve at its load, radius and speeds): boundary by
    Hamrock's Lambda = h_min / sigma < 1, yet the asperities carry ~5 % of the load and make a minority of the
    friction. Checked against the Greenwood-Tripp integrals themselves: at the centre the asperity pressure is
    K F_5/2(h_c / sigma) with F_5/2 by numerical quadrature of its definition (not contact.asperity's closed form),
    and the asperity load is that pressure integrated over the conjunction (trapezoidal rule on the nodes)."""
    from scipy import integrate

    from contact.asperity import asperity_pressure_coefficient
    from contact.ehl import solve_steady
    from vtmodel import engines

    params = engines.get()
    surfaces, sigma = params.surfaces, params.surfaces.roughness
    nose = solve_steady(116.0 / params.cam.width, 3.39e-3, params.reduced_modulus, -0.416, params.lubricant,
                        surfaces=surfaces, sliding_speed=1.329)

    def f52(lam):
        return integrate.quad(lambda s: (s - lam) ** 2.5 * np.exp(-0.5 * s * s), lam, np.inf,
                              epsabs=0.0, epsrel=1e-11)[0] / np.sqrt(2.0 * np.pi)

    k_gt = asperity_pressure_coefficient(surfaces, params.reduced_modulus)
    centre = int(np.argmin(np.abs(nose.x)))
    assert nose.p_asperity[centre] == pytest.approx(k_gt * f52(nose.h[centre] / sigma), rel=1e-7)
    pick = slice(None, None, 8)  # every 8th node: quadrature at ~130 points
    x, h = nose.x[pick], nose.h[pick]
    load = np.trapezoid([k_gt * f52(v / sigma) for v in h], x)
    assert load == pytest.approx(nose.asperity_load_per_length, rel=0.02)
    share = load / nose.load_per_length
    assert regime_code(nose.h_min / sigma) == 2.0  # boundary by Lambda (measured Lambda_min 0.20)
    assert 0.02 < share < 0.10  # measured 0.049: the film carries 95 % of the load
    assert 0.1 < nose.boundary_friction / nose.friction_force < 0.5  # measured 0.24
