#!/usr/bin/env bash
# One worker of the fidelity campaign: takes the first line of DIR/jobs.txt, runs that replicate,
# repeats until the queue is empty. Start one per core:
#
#   docs/fidelity/campaign/make-configs.py CELLSIM DIR/configs
#   printf 'v-drag02 0 4\nv-drag02 1 4\n@linear-strong-reduced 3 5\n' > DIR/jobs.txt
#   nohup setsid docs/fidelity/campaign/worker.sh CELLSIM DIR 1 >/dev/null 2>&1 &
#   nohup setsid docs/fidelity/campaign/worker.sh CELLSIM DIR 2 >/dev/null 2>&1 &
#
# A job line is `NAME K RUNS`: replicate K of an ensemble of RUNS replicates of DIR/configs/NAME.toml,
# or of the preset NAME when it is written @NAME; its output goes to DIR/runs/NAME. Replicates
# checkpoint about 20 times per run: after an interruption put the lines of the replicates that
# were running back at the top of jobs.txt and start the workers again; they continue from the
# newest checkpoint with bit-identical results. Each worker runs at the lowest priority (its
# process and its session's scheduling group), on one thread. Progress and failures go to
# DIR/log.txt. Analysis: `cellsim study` with the same CONFIG (or preset), --runs and --out on
# a copy of DIR/runs/NAME, then summarise.py.
set -uo pipefail
[ $# -eq 3 ] || { echo "usage: worker.sh CELLSIM DIR WORKER" >&2; exit 2; }
cellsim=$(realpath "$1") dir=$(realpath "$2") me=$3
cd "$dir" || exit 2
# `nice` alone does not yield to other sessions where the kernel groups tasks by session
# (autogroup, on by default): the worker's own group gets the lowest weight too.
echo 19 > /proc/self/autogroup 2>/dev/null || true
log() { printf '%s worker %s: %s\n' "$(date '+%F %T')" "$me" "$*" >>log.txt; }
while :; do
    job=$(flock jobs.txt.lock bash -c 'line=$(head -n 1 jobs.txt); [ -n "$line" ] && sed -i 1d jobs.txt; printf %s "$line"')
    [ -n "$job" ] || { log "queue empty, stopping"; exit 0; }
    read -r name k runs <<<"$job"
    if [ "${name#@}" != "$name" ]; then
        name=${name#@} source=(--preset "$name")
    else
        source=("configs/$name.toml")
    fi
    log "start $name replicate $k of $runs"
    start=$SECONDS
    if nice -n 19 "$cellsim" ensemble "${source[@]}" --runs "$runs" --out "runs/$name" \
        --only-run "$k" -j 1 --node-snapshots -q 2>>"log-$name-$k.err"; then
        log "done $name replicate $k in $((SECONDS - start)) s"
    else
        log "FAILED $name replicate $k (status $?), see log-$name-$k.err"
    fi
done
