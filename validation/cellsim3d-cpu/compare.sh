#!/usr/bin/env bash
# The force and step stages of the comparison with CellSim3D (docs/fidelity/cellsim3d-reference.md):
# cellsim prepares five states and one run folder per state and term, CellSim3D (built by
# build.sh) starts from each state and records its forces (and, with every term on, its state
# after 1 and 100 steps), and cellsim compares.
#
#   validation/cellsim3d-cpu/compare.sh SCRATCH WORK
#
# SCRATCH is build.sh's folder (bin/CellDiv, mesh/); WORK gets the run folders and the two
# tables forces.csv and steps.csv.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
[ $# -eq 2 ] || { sed -n '2,10p' "$0"; exit 2; }
scratch="$(cd "$1" && pwd)"
work="$2"
mkdir -p "$work"
work="$(cd "$work" && pwd)"

cargo build --release --locked -q -p cellsim-benches --bin cellsim3d_side_by_side \
    --manifest-path "$root/Cargo.toml"
bin="${CARGO_TARGET_DIR:-$root/target}/release/cellsim3d_side_by_side"

"$bin" prepare "$scratch/mesh" "$work"
while read -r run cells; do
    if [[ "$run" == *-all ]]; then
        CELLSIM3D_DUMP="$work/$run/dump.bin" CELLSIM3D_DUMP_STEPS=all \
            "$here/run.sh" "$scratch" "$work/$run" "$cells"
    else
        CELLSIM3D_DUMP="$work/$run/dump.bin" CELLSIM3D_DUMP_STEPS=0 CELLSIM3D_STOP_AFTER=0 \
            "$here/run.sh" "$scratch" "$work/$run" "$cells"
    fi
    echo "CellSim3D ran $run"
done < "$work/runs.txt"
"$bin" forces "$scratch/mesh" "$work" | tee "$work/forces.csv"
"$bin" steps "$scratch/mesh" "$work" | tee "$work/steps.csv"
