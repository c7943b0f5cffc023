"""Second variant: an automotive OHC engine with direct-acting bucket tappets.

Run ``python scenarios/ohc_bucket.py`` (no arguments needed); ``--quick`` runs a
short version, ``--out DIR`` chooses the output folder (default ``output/ohc_bucket``).
"""

from __future__ import annotations

import os
import sys

# The EHL's matrices are small (N = 256): BLAS threads only compete for the cores (5 % slower, 1.6x the CPU
# measured on 2 cores). Set before numpy is imported; an explicit setting by the user wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from vtmodel.scenario import scenario_main  # noqa: E402 (after the thread setting)

ENGINE = "ohc_bucket"
SPEEDS_RPM = (2000.0, 4000.0, 6000.0)


def main(argv=None) -> int:
    return scenario_main(ENGINE, SPEEDS_RPM, argv)


if __name__ == "__main__":
    sys.exit(main())
