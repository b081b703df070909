"""pyHarm (PyPI `pyharm-os`) on the Duffing curve; prints one JSON object per line.

Usage: python pyharm_cases.py H

The oscillator is a one-dof `substructure` (M = 1, C = c, K = k) with a `CubicSpring`
connector to ground (alpha) and a `CosinusForcing` (F) on the first harmonic; the analysis is
pyHarm's `frf` (tangent predictor, arclength corrector, scipy root, its default stability-free
fold detection) from 0.5 to 2.5 rad/s. pyHarm has no analysis for self-excited limit cycles
(its studies are `frf`, `linear` and the phase-resonance backbone `nlm`), so Van der Pol is
reported as unsupported.

The first run of a session compiles pyHarm's numba kernels (over a minute, cached on disk
afterwards); it is run once untimed, then `REPEATS` fresh `Maestro` objects are timed.
"""

import json
import logging
import sys
import time
import warnings

from cases import DUFFING, OMEGA_FROM, OMEGA_TO, REPEATS, best_of


def duffing_input(harmonics, np):
    """pyHarm's input dictionary for the Duffing curve at `harmonics` harmonics."""
    d = DUFFING
    return {
        "system": {"type": "Base", "nh": harmonics, "nti": 64 if harmonics <= 15 else 256},
        "substructures": {
            "sub": {
                "type": "substructure",
                "ndofs": 1,
                "matrix": {
                    "M": np.array([[d["m"]]]),
                    "K": np.array([[d["k"]]]),
                    "C": np.array([[d["c"]]]),
                },
            },
        },
        "connectors": {
            "cubic": {"type": "CubicSpring", "connect": {"sub": [0]}, "dirs": [0], "k": d["alpha"]},
            "force": {"type": "CosinusForcing", "connect": {"sub": [0]}, "dirs": [0], "amp": d["F"]},
        },
        "analysis": {
            "frf": {
                "study": "frf",
                "puls_inf": OMEGA_FROM,
                "puls_sup": OMEGA_TO,
                "ds0": 0.05,
                "ds_max": 0.1,
                "ds_min": 1e-6,
                "verbose": False,
            }
        },
    }


def run_duffing(pyHarm, np, harmonics):
    """One timed run: (seconds, summary)."""
    start = time.perf_counter()
    maestro = pyHarm.Maestro(duffing_input(harmonics, np))
    maestro.operate()
    seconds = time.perf_counter() - start
    sols = maestro.nls["frf"].SolList
    accepted = [s for s in sols if s.flag_accepted]
    amplitude = [float(np.hypot(s.x[1], s.x[2])) for s in accepted]
    peak = int(np.argmax(amplitude))
    return seconds, {
        "points": len(accepted),
        "attempts": len(sols),
        "folds": sum(1 for s in accepted if s.flag_bifurcation),
        "peak_amplitude": amplitude[peak],
        "peak_omega": float(accepted[peak].x[-1]),
        "end_omega": float(accepted[-1].x[-1]),
    }


def main():
    harmonics = int(sys.argv[1])
    try:
        import numpy as np
        import pyHarm
    except Exception as error:  # noqa: BLE001 - report any import failure and go on
        print(json.dumps({"peer": "pyHarm", "case": "duffing", "H": harmonics,
                          "error": f"pyHarm does not import: {error}"}))
        return
    logging.disable(logging.CRITICAL)
    warnings.simplefilter("ignore")
    try:
        run_duffing(pyHarm, np, harmonics)  # numba compilation and caches
        seconds, summary = best_of([run_duffing(pyHarm, np, harmonics) for _ in range(REPEATS)])
        print(json.dumps({"peer": "pyHarm", "case": "duffing", "H": harmonics,
                          "seconds": seconds, **summary}))
    except Exception as error:  # noqa: BLE001
        print(json.dumps({"peer": "pyHarm", "case": "duffing", "H": harmonics,
                          "error": f"pyHarm failed: {error!r}"}))
    print(json.dumps({"peer": "pyHarm", "case": "van_der_pol", "H": harmonics,
                      "error": "not supported: pyHarm has no analysis for self-excited "
                               "(autonomous) limit cycles"}))


if __name__ == "__main__":
    main()
