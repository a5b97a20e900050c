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
#   PIP_LAMMPS    0 to leave out the second LAMMPS build (default 1)
#   LAMMPS_VENV   where the pip build of LAMMPS is installed (default: target/lammps-venv)
#
# Two LAMMPS builds run beside cellsim: Debian's package (MPI ranks under Open MPI) and the
# newest that installs here, the `lammps` Python package (2025.7.22 update 4, GCC 14, with the
# OPENMP and OPT packages), run both as one process with NP OpenMP threads (`-sf omp -pk omp NP`)
# and as NP MPI ranks (MPICH). The fastest LAMMPS run counts. The pip build links MPICH under
# its ABI name `libmpi.so.12`; Debian's libmpich12 provides it as `libmpich.so.12`, so a link of
# that name in the venv makes it load.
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
# Open MPI's launcher for Debian's build (Debian's MPICH, if installed, may own `mpirun`).
mpirun="$(command -v mpirun.openmpi || command -v mpirun)"
mpi=("$mpirun" -np "$np")
[ "$(id -u)" -ne 0 ] || mpi+=(--allow-run-as-root)
# shellcheck disable=SC2206
mpi+=(${MPIRUN_FLAGS:-})
export OMP_NUM_THREADS=1

# The pip build: installed once into its own virtual environment, with MPICH from Debian.
pip_lmp=""
if [ "${PIP_LAMMPS:-1}" = 1 ]; then
    venv="${LAMMPS_VENV:-${CARGO_TARGET_DIR:-$root/target}/lammps-venv}"
    if ! command -v mpiexec.mpich >/dev/null || [ ! -e /usr/lib/x86_64-linux-gnu/libmpich.so.12 ]; then
        echo "installing MPICH for the pip build of LAMMPS: apt-get install mpich libmpich12" >&2
        sudo=""
        [ "$(id -u)" -eq 0 ] || sudo="sudo"
        $sudo apt-get update -qq >&2
        $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
            mpich libmpich12 >&2
    fi
    pkg="$venv/lib/python3*/site-packages/lammps"
    # shellcheck disable=SC2086
    if ! ls $pkg/lmp >/dev/null 2>&1; then
        echo "installing LAMMPS 2025.7.22 update 4 (pip) into $venv" >&2
        python3 -m venv "$venv"
        "$venv/bin/pip" install --quiet lammps==2025.7.22.4.0 >&2
    fi
    # shellcheck disable=SC2086
    pip_lmp="$(ls $pkg/lmp)"
    mkdir -p "$venv/mpi-abi"
    ln -sf /usr/lib/x86_64-linux-gnu/libmpich.so.12 "$venv/mpi-abi/libmpi.so.12"
    pip_env=(env LD_LIBRARY_PATH="$venv/mpi-abi${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}")
    "${pip_env[@]}" "$pip_lmp" -h >/dev/null || {
        echo "the pip build of LAMMPS does not start (see above); PIP_LAMMPS=0 leaves it out" >&2
        exit 1
    }
fi

echo "building cellsim (release)" >&2
(cd "$root" && cargo build --release --quiet -p cellsim-benches --bin lammps_side_by_side)
bin="${CARGO_TARGET_DIR:-$root/target}/release/lammps_side_by_side"

"$bin" prepare "$out" >&2
cd "$out"

# The larger of two numbers.
best() { awk -v a="$1" -v b="$2" 'BEGIN { print (a > b ? a : b) }'; }

# Value of KEY in a line of key=value pairs.
kv() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<<"$2"; }

# LAMMPS build BUILD (debian, pip-omp or pip-mpi) on the inputs in $out; stops the script
# with the log's end on failure.
lammps() {
    local build="$1" log="$2"
    shift 2
    local cmd
    case "$build" in
    debian) cmd=("${mpi[@]}" "$lmp") ;;
    pip-omp) cmd=("${pip_env[@]}" OMP_NUM_THREADS="$np" "$pip_lmp" -sf omp -pk omp "$np") ;;
    pip-mpi) cmd=(mpiexec.mpich -np "$np" "${pip_env[@]}" OMP_NUM_THREADS=1 "$pip_lmp") ;;
    esac
    if ! "${cmd[@]}" -screen none -log "$log" "$@"; then
        tail -n 20 "$log" >&2
        exit 1
    fi
}

# Node-steps per second of the timed run in LOG, checked against what was asked.
lammps_rate() {
    local log="$1" nodes="$2" steps="$3" secs procs lsteps atoms tasks threads
    # Loop time of X on P procs for N steps with M atoms
    read -r secs procs lsteps atoms < <(sed -n \
        's/^Loop time of \([^ ]*\) on \([0-9]*\) procs for \([0-9]*\) steps with \([0-9]*\) atoms.*/\1 \2 \3 \4/p' \
        "$log")
    # ... CPU use with P MPI tasks x T OpenMP threads (the loop time counts P x T procs)
    read -r tasks threads < <(sed -n \
        's/.*CPU use with \([0-9]*\) MPI tasks x \([0-9]*\) OpenMP threads.*/\1 \2/p' "$log" |
        head -n 1)
    grep -E "^Loop time|CPU use|^Neighbor list builds" "$log" >&2
    [ "$atoms" -eq "$nodes" ] && [ "$lsteps" -eq "$steps" ] && [ "$procs" -eq "$np" ] &&
        [ "$((${tasks:-0} * ${threads:-0}))" -eq "$np" ] || {
        echo "$log: LAMMPS ran $atoms atoms, $lsteps steps on $procs procs ($tasks MPI tasks x $threads threads)" >&2
        exit 1
    }
    awk -v n="$nodes" -v s="$steps" -v t="$secs" 'BEGIN { printf "%.0f", n * s / t }'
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

    crate=0 lrate=0 prate=0
    for _ in $(seq "$repeat"); do
        cs="$(RAYON_NUM_THREADS="$np" "$bin" cellsim "$out" "$side" "$steps")"
        echo "$cs" >&2
        crate="$(best "$crate" "$(kv node_steps_per_s "$cs")")"
        lammps debian "bench_$rep.log" -in bench.in -var rep "$rep" -var steps "$steps"
        r="$(lammps_rate "bench_$rep.log" "$nodes" "$steps")"
        lrate="$(best "$lrate" "$r")"
        if [ -n "$pip_lmp" ]; then
            for build in pip-omp pip-mpi; do
                lammps "$build" "bench_${rep}_$build.log" -in bench.in -var rep "$rep" \
                    -var steps "$steps"
                r="$(lammps_rate "bench_${rep}_$build.log" "$nodes" "$steps")"
                prate="$(best "$prate" "$r")"
            done
        fi
    done
    jitter="-" rest="-"
    if [ "$check" = 1 ]; then
        lammps debian "check_$rep.log" -in check.in -var rep "$rep"
        ck="$("$bin" check "$out" "$side")"
        echo "$ck" >&2
        jitter="$(kv jitter_rel_diff "$ck")"
        rest="$(kv rest_max_diff "$ck")"
    fi
    rows+=("$(awk -v c=$((side * side)) -v n="$nodes" -v s="$steps" -v a="$crate" -v b="$lrate" \
        -v p="$prate" -v j="$jitter" -v r="$rest" 'BEGIN {
        f = (p > b ? p : b)
        printf "| %d | %d | %d | %.2f M | %.2f M | %s | %.2f | %s | %s |",
        c, n, s, a / 1e6, b / 1e6, (p > 0 ? sprintf("%.2f M", p / 1e6) : "-"), a / f, j, r }')")
done

pip_version="-"
[ -z "$pip_lmp" ] || pip_version="$("${pip_env[@]}" "$pip_lmp" -h 2>/dev/null |
    sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p' || true)"
echo
echo "cellsim vs LAMMPS, $np cores: cellsim threads; Debian's LAMMPS ($version) as MPI ranks;"
echo "pip's LAMMPS ($pip_version) as one process with OpenMP threads and as MPI ranks, the faster;"
echo "fastest of $repeat runs each; cellsim/LAMMPS is the ratio to the faster LAMMPS; output in $out"
echo
echo "| cells | nodes | steps | cellsim node-steps/s | Debian LAMMPS node-steps/s | pip LAMMPS node-steps/s | cellsim/LAMMPS | max dF / max F, jittered | max dF, at rest |"
echo "|---|---|---|---|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"
