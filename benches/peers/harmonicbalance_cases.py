"""harmonicbalance (PyPI `harmonicbalance`) on the Duffing curve and Van der Pol.

Usage: python harmonicbalance_cases.py H; prints one JSON object per line.

Duffing: its `PredictorCorrectorSolver` (secant predictor, hypersphere corrector in all
coefficients and the frequency, scipy's `hybr`, finite-difference Jacobians inside MINPACK)
from Omega = 0.5 until the frequency leaves [0.5, 2.5]; the step `ALPHA_STEP` is chosen to
give about as many points as hb's branch. Van der Pol: `fouriersolve_autonomous` (the
frequency is an unknown, no phase condition) from x = 2 cos(t). The package prints a line per
solver call; that output is swallowed. harmonicbalance computes no stability.
"""

import contextlib
import io
import json
import sys
import time

from cases import DUFFING, OMEGA_FROM, OMEGA_TO, REPEATS, VDP_MU, VDP_PERIOD, best_of

ALPHA_STEP = 0.12


def run_duffing(hb, np, harmonics):
    """One timed run of the curve: (seconds, summary)."""
    d = DUFFING
    forcing = hb.Fourier(omega=OMEGA_FROM, n=harmonics)
    forcing[1] = 1.0

    def residual(x):
        return d["m"] * x.dt().dt() + d["c"] * x.dt() + d["k"] * x + d["alpha"] * x**3 - d["F"] * forcing

    start = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        solver = hb.PredictorCorrectorSolver(residual, forcing.copy(), alpha_start=OMEGA_FROM,
                                             alpha_end=OMEGA_TO, alpha_step=ALPHA_STEP,
                                             method="hybr")
        solutions = solver.solve()
    seconds = time.perf_counter() - start
    amplitude = [float(np.hypot(s.coeffs_cos[0], s.coeffs_sin[0])) for s in solutions]
    peak = int(np.argmax(amplitude))
    return seconds, {
        "points": len(solutions),
        "peak_amplitude": amplitude[peak],
        "peak_omega": float(solutions[peak].omega),
        "end_omega": float(solutions[-1].omega),
    }


def run_van_der_pol(hb, np, harmonics):
    """One timed solve of the limit cycle: (seconds, summary)."""
    guess = hb.Fourier(omega=1.0, n=harmonics)
    guess[1] = 2.0

    def residual(x):
        return x.dt().dt() - VDP_MU * (1 - x**2) * x.dt() + x

    start = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        orbit, result = hb.fouriersolve_autonomous(residual, guess, method="hybr")
    seconds = time.perf_counter() - start
    period = 2 * np.pi / orbit.omega
    return seconds, {
        "period": float(period),
        "period_error": float(abs(period - VDP_PERIOD)),
        "converged": bool(result.success),
        "residual_calls": int(result.nfev),
    }


def main():
    harmonics = int(sys.argv[1])
    try:
        import numpy as np
        from types import SimpleNamespace
        from harmonicbalance.fourier import Fourier
        from harmonicbalance.predictorcorrector import PredictorCorrectorSolver
        from harmonicbalance.solvers import fouriersolve_autonomous
    except Exception as error:  # noqa: BLE001 - report any import failure and go on
        for case in ("duffing", "van_der_pol"):
            print(json.dumps({"peer": "harmonicbalance", "case": case, "H": harmonics,
                              "error": f"harmonicbalance does not import: {error}"}))
        return
    hb = SimpleNamespace(Fourier=Fourier, PredictorCorrectorSolver=PredictorCorrectorSolver,
                         fouriersolve_autonomous=fouriersolve_autonomous)
    for case, run in (("duffing", run_duffing), ("van_der_pol", run_van_der_pol)):
        try:
            run(hb, np, harmonics)  # warm-up (imports, caches)
            seconds, summary = best_of([run(hb, np, harmonics) for _ in range(REPEATS)])
            print(json.dumps({"peer": "harmonicbalance", "case": case, "H": harmonics,
                              "seconds": seconds, **summary}))
        except Exception as error:  # noqa: BLE001
            print(json.dumps({"peer": "harmonicbalance", "case": case, "H": harmonics,
                              "error": f"harmonicbalance failed: {error!r}"}))


if __name__ == "__main__":
    main()
