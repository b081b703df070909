"""Side by side: hb, pyHarm and harmonicbalance on the same Duffing curve and Van der Pol.

Usage: python peers.py HB_BINARY REPO_ROOT [--out results.json]
(run.sh makes the virtual environment, installs the peers and builds hb first).

hb is timed as what a user runs, the whole `hb continue` / `hb solve` process (start-up, spec
parsing, the table on stdout sent to /dev/null), best of `HB_REPEATS` runs; the peers in their
own Python processes (pyharm_cases.py, harmonicbalance_cases.py), best of `REPEATS` runs after
one warm-up, without the interpreter's start-up and imports. Ratios are peer / hb, for the
whole run and per branch point (the branches have different point counts: each code's own
step control).
"""

import json
import os
import subprocess
import sys
import tempfile
import time

from cases import HARMONICS, OMEGA_FROM, OMEGA_TO, VDP_PERIOD

HB_REPEATS = 10
HERE = os.path.dirname(os.path.abspath(__file__))


def time_process(argv, repeats):
    """Best wall time (seconds) of `repeats` runs of `argv` with stdout to /dev/null."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        best = min(best, time.perf_counter() - start)
    return best


def hb_json(argv):
    """The JSON that `argv --json` prints."""
    done = subprocess.run(argv + ["--json"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                          text=True, check=True)
    return json.loads(done.stdout)


def hb_duffing(binary, spec, harmonics, label):
    """hb's Duffing curve: time and summary."""
    argv = [binary, "continue", spec, "--harmonics", str(harmonics)]
    branch = hb_json(argv)
    amplitude = [p["states"]["x"]["amplitude"] for p in branch["points"]]
    peak = max(range(len(amplitude)), key=amplitude.__getitem__)
    return {
        "peer": label, "case": "duffing", "H": harmonics,
        "seconds": time_process(argv, HB_REPEATS),
        "points": len(branch["points"]),
        "folds": sum(1 for e in branch["events"] if e["kind"] == "fold"),
        "peak_amplitude": amplitude[peak],
        "peak_omega": branch["points"][peak]["parameter"],
        "end_omega": branch["end"]["parameter"],
    }


def hb_van_der_pol(binary, spec, harmonics):
    """hb's Van der Pol limit cycle (one solve, warm start from time integration)."""
    argv = [binary, "solve", spec, "--harmonics", str(harmonics)]
    solution = hb_json(argv)
    period = 2 * 3.141592653589793 / solution["frequency"]
    return {
        "peer": "hb", "case": "van_der_pol", "H": harmonics,
        "seconds": time_process(argv, HB_REPEATS),
        "period": period, "period_error": abs(period - VDP_PERIOD), "converged": True,
    }


def no_stability_spec(root, directory):
    """examples/duffing.toml with `[continuation] stability = false`, written to `directory`."""
    with open(os.path.join(root, "examples", "duffing.toml"), encoding="utf-8") as f:
        text = f.read()
    text = text.replace("[continuation]\n", "[continuation]\nstability = false\n", 1)
    path = os.path.join(directory, "duffing-no-stability.toml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path


def peer_rows(script, harmonics):
    """The JSON lines a peer script prints for `harmonics`."""
    done = subprocess.run([sys.executable, os.path.join(HERE, script), str(harmonics)],
                          capture_output=True, text=True, cwd=HERE)
    rows = [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]
    if not rows:
        rows = [{"peer": script, "case": "duffing", "H": harmonics,
                 "error": f"exited {done.returncode}: {done.stderr.strip()[-300:]}"}]
    return rows


def fmt_seconds(s):
    return f"{s * 1e3:9.1f} ms" if s < 10 else f"{s:9.2f} s "


def report(rows):
    """Print the tables and ratios."""
    for case in ("duffing", "van_der_pol"):
        print(f"\n== {case} ==")
        for harmonics in HARMONICS:
            here = [r for r in rows if r["case"] == case and r["H"] == harmonics]
            bases = [r for r in here if r["peer"].startswith("hb") and "seconds" in r]
            print(f"-- H = {harmonics}")
            for r in here:
                if "error" in r:
                    print(f"  {r['peer']:<22} {r['error']}")
                    continue
                line = f"  {r['peer']:<22} {fmt_seconds(r['seconds'])}"
                if case == "duffing":
                    per = r["seconds"] / r["points"]
                    line += (f"  {r['points']:4d} points  {per * 1e6:9.1f} us/point"
                             f"  peak |x|_1 {r['peak_amplitude']:.6f} at {r['peak_omega']:.4f}")
                    if not r["peer"].startswith("hb"):
                        for base in bases:
                            line += (f"\n      vs {base['peer']}: whole run"
                                     f" {r['seconds'] / base['seconds']:.1f}x, per point"
                                     f" {per / (base['seconds'] / base['points']):.1f}x")
                else:
                    line += f"  period {r['period']:.10f} (error {r['period_error']:.1e})"
                    if not r.get("converged", True):
                        line += " [solver reported no convergence]"
                    if not r["peer"].startswith("hb"):
                        for base in bases:
                            line += f"  {r['seconds'] / base['seconds']:.1f}x {base['peer']}"
                print(line)


def main():
    binary, root = sys.argv[1], sys.argv[2]
    out = sys.argv[sys.argv.index("--out") + 1] if "--out" in sys.argv else None
    duffing = os.path.join(root, "examples", "duffing.toml")
    vdp = os.path.join(root, "examples", "van-der-pol.toml")
    rows = []
    with tempfile.TemporaryDirectory() as directory:
        plain = no_stability_spec(root, directory)
        for harmonics in HARMONICS:
            print(f"H = {harmonics}: hb ...", flush=True)
            rows.append(hb_duffing(binary, duffing, harmonics, "hb"))
            rows.append(hb_duffing(binary, plain, harmonics, "hb (no stability)"))
            rows.append(hb_van_der_pol(binary, vdp, harmonics))
            for script in ("pyharm_cases.py", "harmonicbalance_cases.py"):
                print(f"H = {harmonics}: {script} ...", flush=True)
                rows.extend(peer_rows(script, harmonics))
    print(f"\nDuffing Omega {OMEGA_FROM} -> {OMEGA_TO}; Van der Pol mu = 1 (period {VDP_PERIOD})")
    report(rows)
    if out:
        with open(out, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
