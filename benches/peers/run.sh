#!/usr/bin/env bash
# Side-by-side run of hb, pyHarm and harmonicbalance (see README.md here). Not run by CI.
#
#   bash benches/peers/run.sh            # venv in benches/peers/.venv (or $PEERS_VENV)
#
# Makes a virtual environment with python3 (3.11 here), installs each peer from PyPI on its
# own (a peer that does not exist or does not install is reported and left out), builds the
# release hb binary and runs peers.py, which prints the times and the ratios and writes
# benches/peers/results.json.
set -u
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="${PEERS_VENV:-$here/.venv}"
python="${PYTHON:-python3}"

if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv" || { echo "error: cannot create a virtual environment with $python"; exit 1; }
fi
"$venv/bin/python" -m pip install -q --upgrade pip >/dev/null 2>&1 || true
# PyPI names: pyHarm is published as `pyharm-os` (`pyharm` is an unrelated spherical-harmonics
# package); harmonicbalance as `harmonicbalance`.
for package in pyharm-os harmonicbalance; do
    if "$venv/bin/python" -m pip install -q "$package"; then
        echo "installed $package $("$venv/bin/python" -m pip show "$package" 2>/dev/null | sed -n 's/^Version: //p')"
    else
        echo "warning: $package does not install on $("$venv/bin/python" --version); it is left out (its script reports the import error)"
    fi
done

(cd "$root" && cargo build --release -p hb-cli) || { echo "error: cargo build --release -p hb-cli failed"; exit 1; }
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load $(cut -d' ' -f1-3 /proc/loadavg)"
"$venv/bin/python" "$here/peers.py" "$root/target/release/hb" "$root" --out "$here/results.json"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
