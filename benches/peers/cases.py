"""The two cases of the side-by-side run, shared by every peer script.

Duffing: x'' + c x' + k x + alpha x^3 = F cos(Omega t), the parameters of hb's
examples/duffing.toml (the builtin's defaults: 2 zeta = 0.1, k = 1, gamma = 0.1, F = 0.5),
the frequency-response curve in Omega from 0.5 to 2.5.

Van der Pol: x'' - mu (1 - x^2) x' + x = 0 at mu = 1, one solve for the limit cycle and its
period (literature: 6.6632868593).
"""

DUFFING = {"m": 1.0, "c": 0.1, "k": 1.0, "alpha": 0.1, "F": 0.5}
OMEGA_FROM = 0.5
OMEGA_TO = 2.5
HARMONICS = (7, 15)
VDP_MU = 1.0
VDP_PERIOD = 6.6632868593
# Repeats of each timed run; the best is reported (the machine is shared).
REPEATS = 3


def best_of(runs):
    """Best wall time (seconds) of a list of (seconds, result) pairs, with that run's result."""
    return min(runs, key=lambda r: r[0])
