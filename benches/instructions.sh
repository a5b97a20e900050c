#!/usr/bin/env bash
# Instructions per node-step of the full model on the confluent monolayer, one thread:
# cachegrind's counts of `counted_steps SIDE SETTLE 0` and `counted_steps SIDE SETTLE STEPS`,
# their difference divided by the node-steps. Exact and repeatable, unlike timings on a shared
# machine (an instruction is not a cycle: divisions and square roots cost more than their share).
#
#   benches/instructions.sh [SIDE] [SETTLE] [STEPS]     (default 10 50 30: 100 cells)
#
# Needs valgrind (apt-get install valgrind). With CELLSIM_BASELINE_KERNELS set, counts the
# baseline build of the kernels.
set -euo pipefail
side=${1:-10}
settle=${2:-50}
steps=${3:-30}
cd "$(dirname "$0")/.."
cargo build --release --locked -q -p cellsim-benches --bin counted_steps
bin=${CARGO_TARGET_DIR:-target}/release/counted_steps
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
count() {
    valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file="$tmp/out.$1" \
        "$bin" "$side" "$settle" "$1" > /dev/null 2> "$tmp/log.$1"
    awk '/^summary:/ {print $2}' "$tmp/out.$1"
}
before=$(count 0)
after=$(count "$steps")
nodes=$((side * side * 180))
awk -v a="$after" -v b="$before" -v n="$nodes" -v s="$steps" -v side="$side" 'BEGIN {
    printf "%d cells, %d steps: %.0f instructions per node-step\n", side * side, s, (a - b) / (n * s)
}'
