#!/usr/bin/env bash
# Runs the CPU build of CellSim3D in a run directory.
#
#   validation/cellsim3d-cpu/run.sh SCRATCH DIR N_CELLS
#
# DIR holds inp.json (from `cellsim export-cellsim3d`) and, for a restart, Restart.xyz and
# inpPin.xyz. The mesh files are linked into DIR, the one MPI rank is told its local rank (the
# program reads OMPI_COMM_WORLD_LOCAL_RANK), and CellDiv runs as `CellDiv N inp.json 1 1 1`
# with its output in DIR/stdout.txt. The probes of include/cellsim_hooks.h are steered by the
# environment (CELLSIM3D_DUMP, CELLSIM3D_CELLS, ...).
set -euo pipefail
[ $# -eq 3 ] || { sed -n '2,10p' "$0"; exit 2; }
scratch="$(cd "$1" && pwd)"
dir="$2"
n="$3"
for f in C180 C180NN C180C C180_pentahexa; do ln -sf "$scratch/mesh/$f" "$dir/$f"; done
cd "$dir"
# MPICH's UCX layer may report a failed request while finalizing the single rank, after the run
# has finished and written everything: a run counts as done when CellSim3D says so.
status=0
OMPI_COMM_WORLD_LOCAL_RANK=0 "$scratch/bin/CellDiv" "$n" inp.json 1 1 1 > stdout.txt 2> stderr.txt || status=$?
if [ "$status" -ne 0 ] && ! grep -q "Simulation done!" stdout.txt; then
    echo "run.sh: CellDiv failed in $dir (status $status); see $dir/stdout.txt and stderr.txt" >&2
    exit "$status"
fi
