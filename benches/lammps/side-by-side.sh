#!/usr/bin/env bash
# cellsim and LAMMPS side by side: the same field, the same nodes, the same cores, one go.
#
# Usage: benches/lammps/side-by-side.sh [SIDE ...]
#   SIDE      cells per side of the periodic square (even; default: 10 32 100, i.e. 100, 1,024
#             and 10,000 cells)
# Environment:
#   OUT       output directory (default: a new temporary directory; nothing is written in the repo)
#   NP        cores: cellsim threads and LAMMPS MPI ranks (default 2)
#   STEPS     steps of every timed run (default: about 2e7 node-steps per size, at least 10)
#   REPEAT    timed runs of each side per size, the fastest counts (default 3)
#   CHECK     1 (default) to compare forces at step 0, 0 to skip
#   MPIRUN_FLAGS  extra mpirun options (--allow-run-as-root is added for root)
#
# What both sides compute and what differs: benches/lammps/README.md.
set -euo pipefail

root="$(cd "$(dirname "$0")/../.." && pwd)"
sides=("$@")
[ ${#sides[@]} -gt 0 ] || sides=(10 32 100)
np="${NP:-2}"
check="${CHECK:-1}"
repeat="${REPEAT:-3}"
out="${OUT:-$(mktemp -d "${TMPDIR:-/tmp}/cellsim-lammps.XXXXXX")}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"

# LAMMPS: Debian's package ships the MPI build as `lmp`.
find_lmp() { for b in lmp lmp_mpi; do command -v "$b" && return 0; done; return 1; }
if ! lmp="$(find_lmp)" || ! command -v mpirun >/dev/null; then
    echo "installing LAMMPS: apt-get install lammps openmpi-bin" >&2
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq >&2
    $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
        lammps openmpi-bin >&2
    lmp="$(find_lmp)"
fi
mpi=(mpirun -np "$np")
[ "$(id -u)" -ne 0 ] || mpi+=(--allow-run-as-root)
# shellcheck disable=SC2206
mpi+=(${MPIRUN_FLAGS:-})
export OMP_NUM_THREADS=1

echo "building cellsim (release)" >&2
(cd "$root" && cargo build --release --quiet -p cellsim-benches --bin lammps_side_by_side)
bin="${CARGO_TARGET_DIR:-$root/target}/release/lammps_side_by_side"

"$bin" prepare "$out" >&2
cd "$out"

# The larger of two numbers.
best() { awk -v a="$1" -v b="$2" 'BEGIN { print (a > b ? a : b) }'; }

# Value of KEY in a line of key=value pairs.
kv() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<<"$2"; }

# LAMMPS on the inputs in $out; stops the script with the log's end on failure.
lammps() {
    local log="$1"
    shift
    if ! "${mpi[@]}" "$lmp" -screen none -log "$log" "$@"; then
        tail -n 20 "$log" >&2
        exit 1
    fi
}

version="$("$lmp" -h 2>/dev/null |
    sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' || true)"
package="$(dpkg-query -W -f '${Version}' lammps 2>/dev/null || true)"
[ -z "$package" ] || version="$version, Debian $package"
rows=()
for side in "${sides[@]}"; do
    rep=$((side / 2)) # LAMMPS replicates the 2 x 2 block (lammps::BLOCK)
    nodes=$((side * side * 180))
    steps="${STEPS:-$(( (20000000 / nodes + 9) / 10 * 10 ))}"
    [ "$steps" -ge 10 ] || steps=10
    echo "== $((side * side)) cells, $nodes nodes, $steps steps" >&2

    crate=0 lrate=0
    for _ in $(seq "$repeat"); do
        cs="$(RAYON_NUM_THREADS="$np" "$bin" cellsim "$out" "$side" "$steps")"
        echo "$cs" >&2
        lammps "bench_$rep.log" -in bench.in -var rep "$rep" -var steps "$steps"
        # Loop time of X on P procs for N steps with M atoms
        read -r secs procs lsteps atoms < <(sed -n \
            's/^Loop time of \([^ ]*\) on \([0-9]*\) procs for \([0-9]*\) steps with \([0-9]*\) atoms.*/\1 \2 \3 \4/p' \
            "bench_$rep.log")
        grep -E "^Loop time|CPU use|^Neighbor list builds" "bench_$rep.log" >&2
        [ "$atoms" -eq "$nodes" ] && [ "$lsteps" -eq "$steps" ] && [ "$procs" -eq "$np" ] || {
            echo "LAMMPS ran $atoms atoms, $lsteps steps on $procs procs" >&2
            exit 1
        }
        crate="$(best "$crate" "$(kv node_steps_per_s "$cs")")"
        lrate="$(best "$lrate" "$(awk -v n="$nodes" -v s="$steps" -v t="$secs" \
            'BEGIN { printf "%.0f", n * s / t }')")"
    done

    jitter="-" rest="-"
    if [ "$check" = 1 ]; then
        lammps "check_$rep.log" -in check.in -var rep "$rep"
        ck="$("$bin" check "$out" "$side")"
        echo "$ck" >&2
        jitter="$(kv jitter_rel_diff "$ck")"
        rest="$(kv rest_max_diff "$ck")"
    fi
    rows+=("$(awk -v c=$((side * side)) -v n="$nodes" -v s="$steps" -v a="$crate" -v b="$lrate" \
        -v j="$jitter" -v r="$rest" 'BEGIN { printf "| %d | %d | %d | %.2f M | %.2f M | %.2f | %s | %s |",
        c, n, s, a / 1e6, b / 1e6, a / b, j, r }')")
done

echo
echo "cellsim vs LAMMPS ($version), $np cores: cellsim threads, LAMMPS MPI ranks;"
echo "fastest of $repeat runs each; output in $out"
echo
echo "| cells | nodes | steps | cellsim node-steps/s | LAMMPS node-steps/s | cellsim/LAMMPS | max dF / max F, jittered | max dF, at rest |"
echo "|---|---|---|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"
