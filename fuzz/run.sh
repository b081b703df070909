#!/usr/bin/env bash
# Runs every fuzz target for a bounded time each (default 600 s), one at a time in a single
# process: fuzz/run.sh [SECONDS]
# Targets: `equations` (the expression parser, `EquationSystem` build and evaluation) and `spec`
# (the whole spec loader, `hb_cli::load::load_str`, for every command, then the HB problem and
# one residual evaluation). Seeds come from seeds/<target>/, a dictionary from <target>.dict
# if there is one. Inputs are capped at 4096 bytes; a unit running over 10 s is saved as
# artifacts/<target>/slow-unit-* (a finding, not a crash), over 60 s it is a timeout (a crash).
# Loading a saved corpus comes first and is not bounded by SECONDS: the equations corpus,
# with its slow units, takes about 6 minutes under ASan.
# Needs cargo-fuzz (`cargo install cargo-fuzz`); on a stable toolchain RUSTC_BOOTSTRAP=1
# lets it use the nightly-only sanitizer flags. Crashes land in fuzz/artifacts/<target>/;
# minimise each (`cargo fuzz tmin <target> <file>`) and turn it into a regression test
# (crates/hb-cli/tests/fuzz_regressions.rs).
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:-600}
export RUSTC_BOOTSTRAP=1
for target in $(cargo fuzz list); do
    mkdir -p "corpus/$target"
    if [ -d "seeds/$target" ]; then cp -n seeds/"$target"/* "corpus/$target/" 2>/dev/null || true; fi
    dict=()
    if [ -f "$target.dict" ]; then dict=(-dict="$target.dict"); fi
    echo "== $target for ${secs}s"
    cargo fuzz run "$target" "corpus/$target" -- -max_total_time="$secs" -max_len=4096 \
        -timeout=60 -rss_limit_mb=4096 -print_final_stats=1 "${dict[@]}" 2>&1 | tail -n 20
done
