"""Second variant: an automotive OHC engine with direct-acting bucket tappets.

Run ``python scenarios/ohc_bucket.py`` (no arguments needed); ``--quick`` runs a
short version, ``--out DIR`` chooses the output folder (default ``output/ohc_bucket``).
"""

from __future__ import annotations

import sys

from vtmodel.scenario import scenario_main

ENGINE = "ohc_bucket"
SPEEDS_RPM = (2000.0, 4000.0, 6000.0)


def main(argv=None) -> int:
    return scenario_main(ENGINE, SPEEDS_RPM, argv)


if __name__ == "__main__":
    sys.exit(main())
