#!/usr/bin/env python3
"""Collects the ensembles of the fidelity campaign into the tables of docs/fidelity.md.

Usage: summarise.py STUDY_DIR...   (each the --out folder of a finished `cellsim study`)

For each folder it copies replicates.csv and table.md into docs/fidelity/<name>/ and appends a
row to docs/fidelity/ensembles.csv: the front velocity with the jackknife error over replicates
that `cellsim study` reports, the replicates' mean cell cycle and cells at the end, and the
velocity in cell diameters per mean cell cycle. For the velocity-gap variants (v-*) the
difference from the reference ensemble v-base is given in units of the two errors combined,
sqrt(e1^2 + e2^2). For the paper's configurations it also copies the first replicate's colony
at the end and the overlaid fronts.
"""
import csv, json, math, os, shutil, statistics, sys

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = "v-base"


def mean_sem(xs):
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    if not xs:
        return float("nan"), float("nan")
    if len(xs) == 1:
        return xs[0], float("nan")
    return statistics.fmean(xs), statistics.stdev(xs) / math.sqrt(len(xs))


def num(s):
    try:
        return float(s)
    except ValueError:
        return None


def row(folder):
    name = os.path.basename(os.path.normpath(folder))
    table = json.load(open(os.path.join(folder, "table.json")))
    reps = list(csv.DictReader(open(os.path.join(folder, "replicates.csv"))))
    v = table["measured"]["velocity"]
    cyc = mean_sem([num(r["mean_cycle"]) for r in reps])
    vpc = mean_sem([num(r["velocity_per_cycle"]) for r in reps])
    cells = mean_sem([num(r["cells"]) for r in reps])
    out = os.path.join(HERE, name)
    os.makedirs(out, exist_ok=True)
    for f in ("replicates.csv", "table.md"):
        shutil.copy(os.path.join(folder, f), out)
    # The pictures of a paper configuration: the first replicate's colony at the end, with its
    # pins (Fig. 1a/2a-like), and every replicate's fronts overlaid (Fig. 1c/2c-like).
    if not name.startswith("v-"):
        last = sorted(f for f in os.listdir(folder) if f.startswith("colony-step"))[-1]
        shutil.copy(os.path.join(folder, last), os.path.join(out, "colony-end.png"))
        shutil.copy(os.path.join(folder, "fronts.png"), out)
    return {
        "ensemble": name,
        "replicates": len(reps),
        "t_end": reps[0]["time"],
        "velocity": v.get("value"),
        "velocity_err": v.get("error"),
        "error_method": v.get("error_method", ""),
        "cells_end": cells[0],
        "cells_end_err": cells[1],
        "mean_cycle": cyc[0],
        "mean_cycle_err": cyc[1],
        "velocity_per_cycle": vpc[0],
        "velocity_per_cycle_err": vpc[1],
    }


def main():
    rows = [row(f) for f in sys.argv[1:]]
    old = os.path.join(HERE, "ensembles.csv")
    keep = {}
    if os.path.exists(old):
        for r in csv.DictReader(open(old)):
            keep[r["ensemble"]] = r
    for r in rows:
        keep[r["ensemble"]] = r
    ref = keep.get(REFERENCE)
    fields = list(rows[0].keys()) + ["diff_from_reference_sigmas"]
    with open(old, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for name in sorted(keep, key=lambda n: (n != REFERENCE, n)):
            r = dict(keep[name])
            d = ""
            if ref is not None and name != REFERENCE and name.startswith("v-"):
                a, ea = float(r["velocity"]), float(r["velocity_err"])
                b, eb = float(ref["velocity"]), float(ref["velocity_err"])
                d = f"{(a - b) / math.hypot(ea, eb):.2f}"
            r["diff_from_reference_sigmas"] = d
            w.writerow({k: r.get(k, "") for k in fields})
    print(open(old).read())


if __name__ == "__main__":
    main()
