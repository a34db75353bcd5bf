#!/usr/bin/env bash
# A short run of every fuzz target (seconds each): the committed seeds (fuzz/seeds/TARGET) and
# then fresh mutations of them, on the stable toolchain with `--sanitizer none`, then the same
# on nightly with AddressSanitizer where a nightly toolchain is installed (skipped with a
# message otherwise). Fails on the first crash, leaving it in fuzz/artifacts/TARGET.
#
#   fuzz/smoke.sh [SECONDS_PER_TARGET] [TARGET...]
#       (default 5 s, every target; needs `cargo install cargo-fuzz --locked`)
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:-5}
shift || true
if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "smoke.sh: cargo-fuzz is not installed (cargo install cargo-fuzz --locked)" >&2
    exit 2
fi
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    mapfile -t targets < <(cargo fuzz list)
fi
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

run_all() {
    local label=$1
    shift
    for t in "${targets[@]}"; do
        mkdir -p "$scratch/$label/$t" "artifacts/$t" "seeds/$t"
        # The scratch corpus first: new inputs go there, the seeds stay as committed.
        if ! nice -n 19 cargo "$@" "$t" "$scratch/$label/$t" "seeds/$t" -- \
            -max_total_time="$secs" -print_final_stats=1 -artifact_prefix="artifacts/$t/" \
            >"$scratch/$t.$label.log" 2>&1; then
            echo "FAIL $label $t" >&2
            grep -E -A12 'panicked|ERROR' "$scratch/$t.$label.log" | head -40 >&2
            exit 1
        fi
        n=$(grep -m1 'stat::number_of_executed_units' "$scratch/$t.$label.log" | awk '{print $2}')
        printf 'ok   %-7s %-16s %10s executions\n' "$label" "$t" "$n"
    done
}

nice -n 19 cargo fuzz build --sanitizer none >/dev/null
run_all stable fuzz run --sanitizer none
if rustup toolchain list 2>/dev/null | grep -q '^nightly'; then
    nice -n 19 cargo +nightly fuzz build --target-dir target-asan >/dev/null
    run_all asan +nightly fuzz run --target-dir target-asan
else
    echo "smoke.sh: no nightly toolchain: the AddressSanitizer run is skipped"
fi
echo "smoke: every target ran without a crash"
