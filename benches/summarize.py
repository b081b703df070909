#!/usr/bin/env python3
"""Tables and fitted exponents for docs/performance.md from criterion's saved estimates.

Run after `cargo bench`: `python3 benches/summarize.py [target/criterion]`. Reads every
`<group>/<function>/<parameter>/new/estimates.json` (criterion's point estimate: the slope of
the linear sampling when it has one, the mean otherwise), prints markdown tables, the
least-squares exponents of log time against log H (H >= 8) and log N (100 <= N <= 10000), and
the residual / bare-FFT ratios.
"""
import json
import math
import pathlib
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "target/criterion")


def load():
    out = {}
    for est in root.glob("**/new/estimates.json"):
        bench = json.loads((est.parent / "benchmark.json").read_text())
        e = json.loads(est.read_text())
        pt = (e.get("slope") or e["mean"])["point_estimate"]
        out[bench["full_id"]] = pt * 1e-9  # seconds
    return out


def fmt(s):
    if s is None:
        return "-"
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6), ("ns", 1e-9)):
        if s >= scale:
            return f"{s / scale:.3g} {unit}"
    return f"{s / 1e-9:.3g} ns"


def fit(points):
    pts = [(math.log(x), math.log(y)) for x, y in points if y]
    if len(pts) < 2:
        return float("nan")
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxy = sum((p[0] - mx) * (p[1] - my) for p in pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sxy / sxx


t = load()
hs = [1, 2, 4, 8, 16, 32, 64, 128, 256]
kinds = ["residual", "fft_floor", "jacobian", "newton_iteration", "solve", "solve_cold"]
for system in ["sleigh", "duffing", "van_der_pol"]:
    g = f"harmonics/{system}"
    if not any(k.startswith(g + "/") for k in t):
        continue
    present = [k for k in kinds if any(x.startswith(f"{g}/{k}/") for x in t)]
    print(f"\n### {system}\n")
    print("| H | " + " | ".join(present) + " | residual / fft_floor |")
    print("|---" * (len(present) + 2) + "|")
    for h in hs:
        row = [fmt(t.get(f"{g}/{k}/{h}")) for k in present]
        r, f = t.get(f"{g}/residual/{h}"), t.get(f"{g}/fft_floor/{h}")
        ratio = f"{r / f:.2f}" if r and f else "-"
        print(f"| {h} | " + " | ".join(row) + f" | {ratio} |")
    print("| exponent (H >= 8) | " + " | ".join(
        f"{fit([(h, t.get(f'{g}/{k}/{h}')) for h in hs if h >= 8]):.2f}" for k in present) + " | |")

ns = [10, 100, 1000, 10000]
kinds = ["newton_iteration_sparse", "newton_iteration_dense", "residual", "jacobian", "analysis_sparse"]
if any(k.startswith("scaling/") for k in t):
    print("\n### scaling (DuffingChain, H = 5)\n")
    print("| N | " + " | ".join(kinds) + " |")
    print("|---" * (len(kinds) + 1) + "|")
    for n in ns:
        print(f"| {n} | " + " | ".join(fmt(t.get(f"scaling/{k}/{n}")) for k in kinds) + " |")
    print("| exponent (100..10000) | " + " | ".join(
        f"{fit([(n, t.get(f'scaling/{k}/{n}')) for n in ns if 100 <= n]):.2f}"
        if t.get(f"scaling/{k}/10000") else "-" for k in kinds) + " |")

for prefix in ["continuation/", "versus_time/", "user_defined/"]:
    rows = sorted(k for k in t if k.startswith(prefix))
    if rows:
        print(f"\n### {prefix[:-1]}\n")
        print("| benchmark | time |")
        print("|---|---|")
        for k in rows:
            print(f"| {k} | {fmt(t[k])} |")
