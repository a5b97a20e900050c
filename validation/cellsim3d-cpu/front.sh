#!/usr/bin/env bash
# The front stage of the comparison with CellSim3D (docs/fidelity/cellsim3d-reference.md): the
# reduced linear preset (linear-weak-low-reduced) to time T, RUNS replicates by CellSim3D (built
# by build.sh; two at a time, each pinned to one core) and CELLSIM_RUNS by cellsim from the same
# exported configuration read back; both analysed by `cellsim analyze` from cell centres.
#
#   validation/cellsim3d-cpu/front.sh SCRATCH WORK T RUNS [CELLSIM_RUNS]
#
# WORK gets cellsim3d/run-K (each with cells.txt, the probe, and time.txt, its CPU time),
# cellsim/ (the ensemble), and for both the tables PREFIX-replicates.csv, PREFIX-cells.csv and
# analysis/exponents.json.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
[ $# -ge 4 ] || { sed -n '2,12p' "$0"; exit 2; }
scratch="$(cd "$1" && pwd)"
work="$2"
t="$3"
runs="$4"
cellsim_runs="${5:-$runs}"
mkdir -p "$work"
work="$(cd "$work" && pwd)"
target="${CARGO_TARGET_DIR:-$root/target}/release"
cargo build --release --locked -q -p cellsim-benches --bin cellsim3d_side_by_side \
    --manifest-path "$root/Cargo.toml"
cargo build --release --locked -q -p cellsim-cli --manifest-path "$root/Cargo.toml"

"$target/cellsim3d_side_by_side" front-prepare "$scratch/mesh" "$work" "$t" "$runs"
cells="$(cat "$work/cells.txt")"
# Two at a time, each pinned to one core (taskset), so that a run's CPU time is one core's.
one() {
    local dir="$1" core="$2"
    [ -s "$dir/done" ] && return 0
    /usr/bin/time -f "wall %e user %U sys %S" -o "$dir/time.txt" \
        taskset -c "$core" env CELLSIM3D_CELLS="$dir/cells.txt" CELLSIM3D_CELLS_EVERY=1000 \
        "$here/run.sh" "$scratch" "$dir" "$cells" && date > "$dir/done" && echo "CellSim3D finished $dir"
}
k=0
for dir in "$work"/cellsim3d/run-*; do
    one "$dir" $((k % 2)) &
    k=$((k + 1))
    if [ $((k % 2)) -eq 0 ]; then wait; fi
done
wait
python3 "$here/cells.py" 1e-4 "$work/cellsim3d/cs3d" --swap-xy "$work"/cellsim3d/run-*/cells.txt

"$target/cellsim" ensemble "$work/imported.toml" --runs "$cellsim_runs" --out "$work/cellsim" -q
# The imported configuration is transposed as CellSim3D's is: its front moves along x.
awk -F, 'BEGIN { OFS = "," } NR == 1 { print; next } { print $1, $2, $4, $3 }' \
    "$work/cellsim/centres.csv" > "$work/cellsim/centres-xy.csv"
python3 "$here/cells.py" --cellsim "$work/cellsim" "$work/cellsim/cellsim"

for side in cellsim3d/cs3d-centres.csv cellsim/centres-xy.csv; do
    d="$(dirname "$work/$side")"
    "$target/cellsim" analyze "$work/$side" --geometry linear --layout points --dx 2.5 \
        --x-range 0:50 --no-plots --out "$d/analysis" > "$d/analysis.txt" 2>&1 || true
done
echo "done: $work"
