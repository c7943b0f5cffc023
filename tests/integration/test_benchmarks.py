"""Each benchmark script runs in its smallest mode and prints its figures (benchmarks never rot).

Timings are printed, never checked (STYLE.md rule 9).  What is checked is that the script runs to the end in a
fresh process and prints the lines it promises; where a benchmark prints a physical value with a closed form, that
value is checked too (the harmonic stress of a Hertz pressure: tau1 max = 0.300 p_H, Johnson 1985 section 4.2).

``benchmarks/coating.py`` runs its coupled part in its quick settings (128 nodes, 1 deg EHL step, one repeat).
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def run_benchmark(*argv, timeout=600) -> str:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, *argv], cwd=ROOT, capture_output=True, text=True, timeout=timeout,
                          env=env)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-4000:]
    return done.stdout


def test_thermal_benchmark_quick():
    out = run_benchmark("benchmarks/thermal.py", "--quick", "--repeat", "1")
    assert "flash_temperature" in out and "thermal state, 256 nodes" in out


def test_ehl_benchmark_quick_and_its_moes_film():
    """About 1 s: N = 256, one steady solve and 20 transient steps.  The steady central film at M = 14.7,
    L = 5.9 is within 5 % of Moes' formula (the tolerance of tests/validation/test_ehl_moes.py in this range)."""
    out = run_benchmark("benchmarks/ehl.py", "--quick")
    assert "Quick mode: N = 256, 20 steps" in out
    row = re.search(r"^\s+256\s+([0-9.]+)\s+(\d+)\s+([0-9.e+-]+)\s+([+-][0-9.]+)\s+([0-9.]+)", out, flags=re.M)
    assert row is not None, out
    residual, moes_error, step_ms = float(row.group(3)), float(row.group(4)), float(row.group(5))
    assert residual < 1e-6 and abs(moes_error) < 0.05 and step_ms > 0.0


@pytest.mark.slow
def test_stress_benchmark_one_repeat_and_its_hertz_value():
    """About 7 s: one 200 x 100 map and the 143-step cycle."""
    out = run_benchmark("benchmarks/stress.py", "--repeat", "1")
    tau1 = float(re.search(r"tau1 max ([0-9.]+) p_H", out).group(1))
    assert tau1 == pytest.approx(0.300, abs=0.003)
    assert "step by step" in out and "all at once" in out


@pytest.mark.slow
def test_chain_cycle_benchmark_one_repeat():
    """About 12 s: one revolution per integrator setting."""
    out = run_benchmark("benchmarks/chain_cycle.py", "--repeat", "1")
    assert "cost of the oil film in the open gap" in out and "DOPRI5 stability bound" in out


@pytest.mark.slow
def test_sweep_benchmark_smallest():
    """About 20 s: one speed on one worker (a local cluster on loopback, ports chosen by the system) and the
    float-onset search, whose onset is checked."""
    out = run_benchmark("benchmarks/sweep.py", "--workers", "1", "--speeds", "3000", "--revolutions", "0.3",
                        "--repeat", "1", "--onset-springs", "0")
    assert "speed-up" in out
    # the quick onset search (40 rpm tolerance) finds the dynamic onset of the default engine, 6730 +- 20 rpm
    # (README, Separations; tests/integration/test_separation_runs.py)
    onset = float(re.search(r"float onset quick:.*?float onset ([0-9.]+) rpm", out).group(1))
    assert onset == pytest.approx(6730.0, abs=40.0)


@pytest.mark.slow
def test_coupled_cycle_benchmark_quick():
    """About 30 s: the default and the fixed-grid coupled revolution, with and without heat."""
    out = run_benchmark("benchmarks/coupled_cycle.py", "--quick", "--repeat", "1")
    assert "cost ratio default / fixed grid" in out
    films = [float(v) for v in re.findall(r"h_min ([0-9.]+) nm", out)]
    assert len(films) == 2 and films[0] == pytest.approx(films[1], rel=0.05)  # the two grids agree on h_min


@pytest.mark.slow
def test_coating_benchmark_coupled_quick():
    """The coupled lines of the coating benchmark (uncoated, soft and hard 5 um, with and without the stress maps)
    at 128 nodes and a 1 deg EHL step, one run each (about 20 s)."""
    out = run_benchmark("benchmarks/coating.py", "--coupled-only", "--coupled-quick", "--repeat", "1")
    for case in ("uncoated", "soft 5 um", "hard 5 um"):
        assert re.search(rf"^\s+{case}.*with stress maps.*EHL alone", out, flags=re.M), out
    assert "stress maps of the stored steps" in out

