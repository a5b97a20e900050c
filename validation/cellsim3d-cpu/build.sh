#!/usr/bin/env bash
# Builds CellSim3D (branch multigpu_y, the paper authors' code) for a CPU, as the reference
# cellsim is compared with (docs/fidelity/cellsim3d-reference.md). Not part of CI: it needs the
# fetched repositories and Debian packages.
#
#   validation/cellsim3d-cpu/build.sh CELLSIM3D_GIT HIPCPU_GIT [SCRATCH]
#
# CELLSIM3D_GIT  a clone or bare git directory of github.com/SoftSimu/CellSim3D
# HIPCPU_GIT     a clone or bare git directory of github.com/ROCm/HIP-CPU (header-only)
# SCRATCH        where to build, outside this repository (default ${TMPDIR:-/tmp}/cellsim3d-cpu)
#
# Needs g++ (C++17), python3 and the Debian packages libtbb-dev (the C++17 parallel algorithms
# HIP-CPU runs kernels with), libthrust-dev (thrust's CPU backend) and mpich with libmpich-dev
# (one MPI rank): apt-get install -y libtbb-dev libthrust-dev mpich libmpich-dev
#
# What it does: copies CellSim3D's sources (git archive of REV, default multigpu_y) into
# SCRATCH/src, edits that copy with prepare.py (kernel launches to hipLaunchKernelGGL, the PTX
# trap to an abort, three read-only probes), and compiles it against include/ (the CUDA names
# mapped to HIP-CPU, and the project's own curand-compatible layer, whose numbers are not
# cuRAND's) with thrust's CPP backend. Nothing of CellSim3D is written into this repository.
#
# Result: SCRATCH/bin/CellDiv, and SCRATCH/mesh/ with CellSim3D's mesh files C180, C180NN,
# C180C, C180_pentahexa (a run needs them in its working directory; run.sh links them).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo_root="$(cd "$here/../.." && pwd)"
[ $# -ge 2 ] || { sed -n '2,20p' "$0"; exit 2; }
cs3d_git="$1"
hip_git="$2"
scratch="${3:-${TMPDIR:-/tmp}/cellsim3d-cpu}"
rev="${REV:-multigpu_y}"
jobs="${JOBS:-$(nproc)}"

case "$(cd "$(dirname "$scratch")" 2>/dev/null && pwd)/" in
    "$repo_root"/*) echo "build.sh: SCRATCH must be outside the repository ($repo_root)" >&2; exit 2 ;;
esac

for cmd in g++ python3 git; do
    command -v "$cmd" >/dev/null || { echo "build.sh: $cmd is needed" >&2; exit 2; }
done
for f in /usr/include/tbb/tbb.h /usr/include/thrust/version.h; do
    [ -e "$f" ] || { echo "build.sh: $f missing: apt-get install -y libtbb-dev libthrust-dev mpich libmpich-dev" >&2; exit 2; }
done
mpi_inc="$(pkg-config --cflags-only-I mpich 2>/dev/null || echo -I/usr/include/x86_64-linux-gnu/mpich)"
mpi_lib="$(pkg-config --libs mpich 2>/dev/null || echo -lmpich)"

mkdir -p "$scratch"
rm -rf "$scratch/tree" "$scratch/src" "$scratch/obj" "$scratch/hip-cpu" "$scratch/mesh"
mkdir -p "$scratch/tree" "$scratch/obj" "$scratch/bin" "$scratch/hip-cpu" "$scratch/mesh"

echo "==> CellSim3D $rev ($(git -C "$cs3d_git" rev-parse "$rev")) into $scratch"
git -C "$cs3d_git" archive "$rev" src inc C180 C180_original C180NN C180C C180_pentahexa \
    | tar -x -C "$scratch/tree"
git -C "$hip_git" archive HEAD include src/include external | tar -x -C "$scratch/hip-cpu"
cp -L "$scratch/tree/C180" "$scratch/mesh/C180"
cp "$scratch/tree/C180NN" "$scratch/tree/C180C" "$scratch/tree/C180_pentahexa" "$scratch/mesh/"
git -C "$cs3d_git" rev-parse "$rev" > "$scratch/REVISION"
git -C "$hip_git" rev-parse HEAD > "$scratch/HIP_CPU_REVISION"

echo "==> edits in the scratch copy"
python3 "$here/prepare.py" "$scratch/tree" "$scratch/src"

# -ffp-contract=fast fuses multiply-adds as nvcc does by default (--fmad=true).
cxxflags=(-std=c++17 -O3 -march=native -ffp-contract=fast -w
    -include cuda.h -include cellsim_hooks.h
    -I"$here/include" -I"$scratch/hip-cpu/include" -I"$scratch/src" $mpi_inc
    -DTHRUST_DEVICE_SYSTEM=THRUST_DEVICE_SYSTEM_CPP)
units=(GPUbounce centermass postscriptinit PressureKernels propagatebound propagate volume BondKernels)

echo "==> compiling ${#units[@]} units and jsoncpp with $jobs jobs"
pids=()
for u in "${units[@]}"; do
    g++ "${cxxflags[@]}" -c "$scratch/src/$u.cpp" -o "$scratch/obj/$u.o" \
        2> "$scratch/obj/$u.log" &
    pids+=($!)
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 1; done
done
g++ -std=c++17 -O2 -I"$scratch/src" -c "$scratch/src/utils/jsoncpp.cpp" -o "$scratch/obj/jsoncpp.o"
g++ "${cxxflags[@]}" -c "$here/include/cellsim_hooks.cpp" -o "$scratch/obj/cellsim_hooks.o"
fail=0
for i in "${!pids[@]}"; do
    wait "${pids[$i]}" || { echo "build.sh: ${units[$i]} failed:" >&2; cat "$scratch/obj/${units[$i]}.log" >&2; fail=1; }
done
[ "$fail" = 0 ] || exit 1

echo "==> linking"
g++ "$scratch"/obj/*.o -o "$scratch/bin/CellDiv" $mpi_lib -ltbb -lpthread
echo "built $scratch/bin/CellDiv"
