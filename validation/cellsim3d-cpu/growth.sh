#!/usr/bin/env bash
# The growth stage of the comparison with CellSim3D (docs/fidelity/cellsim3d-reference.md): one
# cell at the centre of the reduced radial box grown to its first division, without noise and
# with the preset's noise for SEEDS seeds, by CellSim3D (built by build.sh) and by cellsim from
# the same exported configuration.
#
#   validation/cellsim3d-cpu/growth.sh SCRATCH WORK [SEEDS]
#
# WORK gets the run folders and growth.csv.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
[ $# -ge 2 ] || { sed -n '2,10p' "$0"; exit 2; }
scratch="$(cd "$1" && pwd)"
work="$2"
seeds="${3:-8}"
mkdir -p "$work"
work="$(cd "$work" && pwd)"

cargo build --release --locked -q -p cellsim-benches --bin cellsim3d_side_by_side \
    --manifest-path "$root/Cargo.toml"
bin="${CARGO_TARGET_DIR:-$root/target}/release/cellsim3d_side_by_side"

"$bin" growth-prepare "$scratch/mesh" "$work" "$seeds"
while read -r run cells; do
    CELLSIM3D_CELLS="$work/$run/cs3d-cells.txt" CELLSIM3D_CELLS_EVERY=1 \
        "$here/run.sh" "$scratch" "$work/$run" "$cells"
    "$bin" growth "$work/$run/config.toml" "$work/$run/cellsim-cells.txt"
    echo "both ran $run"
done < "$work/runs.txt"
"$bin" growth-report "$work" | tee "$work/growth.csv"
