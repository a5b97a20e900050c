#!/usr/bin/env python3
"""CellSim3D's cell probe files (include/cellsim_hooks.h, CELLSIM3D_CELLS) as cellsim's tables.

Usage: cells.py DT OUT_PREFIX [--swap-xy] RUN0_CELLS.txt [RUN1_CELLS.txt ...]
       cells.py --cellsim ENSEMBLE_DIR OUT_PREFIX

The second form writes the same replicate table for a `cellsim ensemble` folder (from each
replicate's divisions.csv and the combined centres.csv).

Writes, for the runs in order (run k is the k-th file):
- OUT_PREFIX-centres.csv: `run,t,x,y`, the cell centres at every regular record (what
  `cellsim analyze --layout points` reads; with --swap-xy CellSim3D's y is written as x and its
  x as y, undoing the export's transposition of a line along x);
- OUT_PREFIX-replicates.csv: `run,t_end,cells_end,divisions,mean_cycle,cycles,first_round_mean,
  first_round_sd,first_round_n`: the mean cell cycle is the mean time from a cell's birth (its
  mother's division) to its own division over the cells born and divided within the run, as
  `cellsim ensemble` computes it; the first round is the first division of each initial cell;
- OUT_PREFIX-cells.csv: `run,t,cells` at every regular record.
"""
import csv
import statistics
import sys



def replicate_row(run, t_end, cells_end, divisions, cycles, first_round):
    """One replicate's row of PREFIX-replicates.csv."""
    fr = sorted(first_round.values())
    return {
        "run": run,
        "t_end": t_end,
        "cells_end": cells_end,
        "divisions": divisions,
        "mean_cycle": statistics.fmean(cycles) if cycles else float("nan"),
        "cycles": len(cycles),
        "first_round_mean": statistics.fmean(fr) if fr else float("nan"),
        "first_round_sd": statistics.stdev(fr) if len(fr) > 1 else float("nan"),
        "first_round_n": len(fr),
    }


def write_replicates(prefix, reps):
    """PREFIX-replicates.csv, a row per replicate."""
    with open(prefix + "-replicates.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(reps[0].keys()))
        w.writeheader()
        for r in reps:
            w.writerow(r)

def read(path):
    """Yields (step, n, kind, id, x, y, z, volume, pressure)."""
    with open(path) as f:
        for line in f:
            p = line.split()
            if len(p) != 9:
                continue
            yield (int(p[0]), int(p[1]), p[2], int(p[3]), float(p[4]), float(p[5]),
                   float(p[6]), float(p[7]), float(p[8]))


def cellsim_main(folder, prefix):
    import os
    runs = sorted(d for d in os.listdir(folder) if d.startswith("run-"))
    counts = {}
    with open(os.path.join(folder, "centres.csv")) as f:
        for r in csv.DictReader(f):
            key = (int(r["run"]), float(r["t"]))
            counts[key] = counts.get(key, 0) + 1
    reps = []
    for k, d in enumerate(runs):
        born, cycles, first_round, divisions = {}, [], {}, 0
        with open(os.path.join(folder, d, "divisions.csv")) as f:
            for r in csv.DictReader(f):
                t, m = float(r["t"]), int(r["mother"])
                divisions += 1
                if m in born:
                    cycles.append(t - born.pop(m))
                elif m not in first_round:
                    first_round[m] = t
                born[int(r["daughter1"])] = t
                born[int(r["daughter2"])] = t
        times = sorted(t for (run, t) in counts if run == k)
        reps.append(replicate_row(k, times[-1] if times else float("nan"),
                                  counts[(k, times[-1])] if times else 0,
                                  divisions, cycles, first_round))
    write_replicates(prefix, reps)
    with open(prefix + "-cells.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["run", "t", "cells"])
        for (run, t) in sorted(counts):
            w.writerow([run, f"{t:.6g}", counts[(run, t)]])


def main():
    args = sys.argv[1:]
    if args and args[0] == "--cellsim":
        return cellsim_main(args[1], args[2])
    if len(args) < 3:
        sys.exit(__doc__)
    dt = float(args[0])
    prefix = args[1]
    swap = "--swap-xy" in args
    files = [a for a in args[2:] if a != "--swap-xy"]
    centres = open(prefix + "-centres.csv", "w", newline="")
    cw = csv.writer(centres)
    cw.writerow(["run", "t", "x", "y"])
    counts = open(prefix + "-cells.csv", "w", newline="")
    nw = csv.writer(counts)
    nw.writerow(["run", "t", "cells"])
    reps = []
    for run, path in enumerate(files):
        born, cycles, first_round = {}, [], {}
        last_step, last_n, divisions, counted = 0, 0, 0, set()
        for step, n, kind, cid, x, y, z, vol, p in read(path):
            t = step * dt
            if kind == "c":
                cw.writerow([run, f"{t:.6g}", f"{y if swap else x:.6f}", f"{x if swap else y:.6f}"])
                if (run, step) not in counted:
                    nw.writerow([run, f"{t:.6g}", n])
                    counted.add((run, step))
                last_step, last_n = step, n
            elif kind == "d":
                divisions += 1
                if cid in born:
                    cycles.append(t - born[cid])
                elif cid not in first_round:
                    first_round[cid] = t
                born[cid] = t
            elif kind == "b":
                born[cid] = t
            last_step = max(last_step, step)
            last_n = n
        reps.append(replicate_row(run, last_step * dt, last_n, divisions, cycles,
                                  first_round))
    write_replicates(prefix, reps)
    centres.close()
    counts.close()


if __name__ == "__main__":
    main()
