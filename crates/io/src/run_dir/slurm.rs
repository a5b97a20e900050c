//! The Slurm job-array script of an ensemble: `bash FILE` submits one array task per
//! replicate and a dependent analysis job; Slurm runs the same file with `task` or `analyse`.

use std::path::Path;

use cellsim_sim::Config;
use cellsim_sim::config::Boundary;
use cellsim_sim::presets::{self, Geometry};

use super::names::CENTRES;

fn shell_quote(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', "'\\''"))
}

/// The script that runs the `runs` replicates of `master` (its configuration file at
/// `master_path`) into `out` with the executable `exe`, then the analysis: `cellsim study`
/// when `study`, else `cellsim analyze` of the combined centres with the extraction `cellsim
/// study` uses. `file` is where the script is written (named in its comments). The time limit
/// of a task is the estimate of the replicate's cost on 4 cores with a margin of 3.
pub fn script(
    file: &Path,
    exe: &Path,
    master_path: &Path,
    out: &Path,
    runs: u64,
    master: &Config,
    study: bool,
) -> String {
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let est =
        presets::estimate_node_steps(master, 1.8) / presets::NODE_STEPS_PER_CORE_SECOND / 3600.0;
    // 4 cores per task; a 3x margin, since 4 threads on one replicate do less per core than the
    // one-thread replicates the speed was measured with.
    let hours = ((est / 4.0) * 3.0 + 1.0).ceil() as u64;
    let analysis = if study {
        format!(
            "\"$CELLSIM\" study \"$CONFIG\" --runs {runs} --out \"$OUT\" -j \"${{SLURM_CPUS_PER_TASK:-1}}\""
        )
    } else {
        // The extraction `cellsim study` uses: columns of the initial line's spacing over the
        // box for a linear colony (periodic or open as the box), angular bins of that arc
        // length for a radial one.
        let extraction = match Geometry::of(master) {
            Geometry::Linear => format!(
                " --dx {} --x-range {}:{}{}",
                master.layout.spacing.max(0.5),
                master.domain.x.lo,
                master.domain.x.hi,
                if master.domain.x.boundary == Boundary::Periodic {
                    ""
                } else {
                    " --open"
                }
            ),
            Geometry::Radial => {
                format!(" --arc-length {}", master.layout.spacing.max(0.5))
            }
        };
        format!(
            "\"$CELLSIM\" ensemble \"$CONFIG\" --runs {runs} --out \"$OUT\" -j \"${{SLURM_CPUS_PER_TASK:-1}}\" && \"$CELLSIM\" analyze \"$OUT/{CENTRES}\" --geometry {}{extraction} --out \"$OUT/analysis\"",
            Geometry::of(master).name()
        )
    };
    format!(
        r#"#!/bin/bash
# cellsim ensemble of {runs} replicates as a Slurm job array, then a dependent analysis job.
# Submit with:  bash {file}
# Slurm runs this same file as `{file} task` (one replicate per array task, replicate =
# SLURM_ARRAY_TASK_ID) and `{file} analyse` once every task has finished.
#SBATCH --job-name=cellsim
#SBATCH --cpus-per-task=4
#SBATCH --time={hours}:00:00
#SBATCH --output={out}/slurm-%x-%A_%a.out
set -euo pipefail
CELLSIM=${{CELLSIM:-{exe}}}
CONFIG={config}
OUT={outq}
case "${{1:-submit}}" in
  task)
    exec "$CELLSIM" ensemble "$CONFIG" --runs {runs} --out "$OUT" --only-run "${{SLURM_ARRAY_TASK_ID:?not inside a job array}}" -j "${{SLURM_CPUS_PER_TASK:-1}}"
    ;;
  analyse)
    {analysis}
    ;;
  submit)
    mkdir -p "$OUT"
    jid=$(sbatch --parsable --array=0-{last} "$0" task)
    sbatch --dependency=afterok:"${{jid%%;*}}" --job-name=cellsim-analysis "$0" analyse
    ;;
  *)
    echo "usage: $0 [submit|task|analyse]" >&2
    exit 2
    ;;
esac
"#,
        file = file.display(),
        out = abs(out).display(),
        exe = shell_quote(exe),
        config = shell_quote(&abs(master_path)),
        outq = shell_quote(&abs(out)),
        last = runs.saturating_sub(1),
    )
}
