#!/usr/bin/env bash
# The long fuzz campaign: every target named (default: all) runs for SECONDS, all at once, under
# `nice -n 19` (the campaign takes only idle processor time), on the stable toolchain with
# `--sanitizer none`. Each target's corpus grows in fuzz/corpus/TARGET, seeded from
# fuzz/seeds/TARGET; crashes land in fuzz/artifacts/TARGET. The summary (executions, seconds,
# exec/s, crashes per target and in total) is printed at the end and kept in
# fuzz/logs/campaign-STAMP/summary.txt (with the commit, and whether crates/ had uncommitted
# changes; CAMPAIGN_SOURCE=TEXT names the tree instead, for an exported commit).
#
#   fuzz/campaign.sh SECONDS [TARGET...]
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:?usage: campaign.sh SECONDS [TARGET...]}
shift
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    mapfile -t targets < <(cargo fuzz list)
fi
nice -n 19 cargo fuzz build --sanitizer none
stamp=$(date -u +%Y%m%dT%H%M%SZ)
dir=logs/campaign-$stamp
mkdir -p "$dir/bin"
# Copies of the binaries, so that a rebuild during the campaign does not touch what runs.
for t in "${targets[@]}"; do
    cp "target/x86_64-unknown-linux-gnu/release/$t" "$dir/bin/$t"
    mkdir -p "corpus/$t" "artifacts/$t" "seeds/$t"
done
{
    echo "started $(date -u +%FT%TZ), $secs s per target"
    echo "processor: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'), $(nproc) cores"
    echo "rustc: $(rustc --version)"
    # CAMPAIGN_SOURCE names the tree when it is not a git work tree (e.g. an exported commit).
    if [ -n "${CAMPAIGN_SOURCE:-}" ]; then
        echo "source: $CAMPAIGN_SOURCE"
    else
        echo "commit: $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- ../crates || echo ' (with uncommitted changes in crates/)')"
    fi
} >"$dir/summary.txt"
pids=()
for t in "${targets[@]}"; do
    nice -n 19 "$dir/bin/$t" "corpus/$t" "seeds/$t" -max_total_time="$secs" -print_final_stats=1 \
        -artifact_prefix="artifacts/$t/" >"$dir/$t.log" 2>&1 &
    pids+=($!)
done
status=0
for p in "${pids[@]}"; do wait "$p" || status=1; done
total=0
crashes=0
for t in "${targets[@]}"; do
    # A crashed run prints its statistics but no "Done" line: its time is then unknown (0).
    n=$(grep -m1 'stat::number_of_executed_units' "$dir/$t.log" | awk '{print $2}' || true)
    s=$(grep -m1 '^Done' "$dir/$t.log" | awk '{print $5}' || true)
    c=$(grep -c -E '^==[0-9]+== ERROR|panicked at|deadly signal' "$dir/$t.log" || true)
    n=${n:-0}
    s=${s:-0}
    total=$((total + n))
    crashes=$((crashes + c))
    rate=$(awk -v n="$n" -v s="$s" 'BEGIN { if (s > 0) printf "%.0f", n / s; else print 0 }')
    printf '%-24s %12d executions %6d s %9d exec/s %d crashes\n' "$t" "$n" "$s" "$rate" "$c" >>"$dir/summary.txt"
done
{
    echo "total: $total executions, $crashes crashes"
    echo "finished $(date -u +%FT%TZ)"
} >>"$dir/summary.txt"
cat "$dir/summary.txt"
[ "$status" -eq 0 ] && [ "$crashes" -eq 0 ]
