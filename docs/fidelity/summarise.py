#!/usr/bin/env python3
"""The fidelity campaign's raw data and every number of docs/fidelity.md computed from it.

Usage:
  summarise.py collect STUDY_DIR...          copy an ensemble's raw data into docs/fidelity/NAME/
  summarise.py tables [--cellsim BIN] [NAME...]   recompute the tables from the raw data

`collect` takes the --out folders of `cellsim ensemble` or `cellsim study` (NAME is the folder's
name) and writes, for every replicate, stalled or not:
  centres.csv.xz    run,t,cell,parent,x,y   every cell centre at every output time (x, y to 1e-4)
  divisions.csv.xz  run,step,t,mother,daughter1,daughter2
  pins.csv.xz       run,pin,x,y
  runs.csv          run,seed,steps,time,cells,divisions,ended,threads,wall_seconds
  config.toml       the ensemble's configuration
and, when the folder holds a finished study, its colony picture at the end and the overlaid
fronts (colony-end.png, fronts.png).

`tables` reads only those files. For each ensemble it extracts the fronts and fits them with
`cellsim analyze` (the binary given, or `cellsim` on the PATH) exactly as `cellsim study` does:
linear colonies in columns of the initial line's spacing across the box, radial ones in
angular bins of that arc length, leaving out radial replicates that never reach 32 cells and
the times at which a kept one has fewer; up to a quarter of a front's columns or bins may be
empty (half for the second campaign's circular colonies, see MAX_EMPTY_BY_ENSEMBLE). It writes docs/fidelity/NAME/replicates.csv (every
replicate: seed, cells, divisions, mean cell cycle, velocity and exponents, empty where a
replicate was left out or a value is undefined), docs/fidelity/NAME/table.md, and the row of
docs/fidelity/ensembles.csv. Errors of the ensemble's exponents are the jackknife over
replicates that the analysis reports; the errors of the cell counts and cycles are standard
errors over replicates. The velocity-gap variants (v-*) are also compared with v-base, and the
noise pairs (NAME-s0001 and NAME-s01) with each other, in units of the errors combined.
"""
import csv
import io
import json
import lzma
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = "v-base"
MIN_RADIAL_CELLS = 32
# The largest fraction of a front's columns or bins that may be empty (filled from their
# neighbours): `cellsim study`'s default, and half for every circular ensemble of the second
# campaign: branched colonies (strong adhesion, and some at weak adhesion on the denser pins)
# leave whole sectors without a cell, and one rule for all keeps their fronts comparable.
MAX_EMPTY = 0.25
MAX_EMPTY_BY_ENSEMBLE = {
    name: 0.5 for name in ["rs-s0001", "rs-s01", "rw-s01", "rw-d010-s01", "rwh-s01"]
}
# The window over which every reduced ensemble's velocity is also fitted, linear and circular
# alike: the circular colonies have 32 cells from about t = 6, and the reduced runs end at
# t = 11 (circular) and 12 (linear).
MATCHED_WINDOW = (6.0, 11.0)
EXPONENTS = ["velocity", "d_f", "alpha_loc", "zeta", "alpha", "beta", "lambda", "d_f_colony"]


def student_factor(runs):
    """The half-width of the central 68.27 % interval of Student's t with runs - 1 degrees of
    freedom, in standard errors (the factor cellsim's analysis widens its errors by)."""
    nu = runs - 1
    if nu < 1:
        return float("nan")
    c = math.exp(math.lgamma((nu + 1) / 2) - math.lgamma(nu / 2)) / math.sqrt(nu * math.pi)

    def cdf(x, steps=4000):  # Simpson's rule from 0 to x of the density
        h = x / steps
        f = lambda u: c * (1 + u * u / nu) ** (-(nu + 1) / 2)
        total = f(0) + f(x) + sum((4 if i % 2 else 2) * f(i * h) for i in range(1, steps))
        return 0.5 + total * h / 3

    lo, hi = 0.0, 20.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if cdf(mid) < 0.5 + 0.6826894921370859 / 2 else (lo, mid)
    return 0.5 * (lo + hi)


def mean_err(xs):
    """Mean and error over replicates: the standard error times Student's factor, as cellsim's
    analysis reports errors (one error is a 68 % interval)."""
    m, se = mean_sem(xs)
    n = len([x for x in xs if x is not None and math.isfinite(x)])
    return m, se * student_factor(n) if n >= 2 else float("nan")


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
    except (TypeError, ValueError):
        return None


def write_xz(path, header, rows):
    with lzma.open(path, "wt", newline="", preset=9) as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)


def read_xz(path):
    with lzma.open(path, "rt", newline="") as f:
        return list(csv.DictReader(f))


def replicate_dirs(folder):
    dirs = sorted(d for d in os.listdir(folder) if re.fullmatch(r"run-\d+", d))
    return [(int(d[4:]), os.path.join(folder, d)) for d in dirs]


def collect(folder):
    name = os.path.basename(os.path.normpath(folder))
    out = os.path.join(HERE, name)
    os.makedirs(out, exist_ok=True)
    centres, divisions, pins, runs = [], [], [], []
    for k, d in replicate_dirs(folder):
        ts = os.path.join(d, "timeseries.csv")
        if not os.path.exists(ts):
            sys.exit(f"{ts}: missing (is replicate {k} finished?)")
        for r in csv.DictReader(open(ts)):
            centres.append([k, r["t"], r["cell"], r["parent"],
                            f"{float(r['x']):.4f}", f"{float(r['y']):.4f}"])
        dv = os.path.join(d, "divisions.csv")
        if os.path.exists(dv):
            for r in csv.DictReader(open(dv)):
                divisions.append([k, r["step"], r["t"], r["mother"], r["daughter1"], r["daughter2"]])
        pp = os.path.join(d, "pins.csv")
        if os.path.exists(pp):
            for r in csv.DictReader(open(pp)):
                pins.append([k, r["pin"], f"{float(r['x']):.4f}", f"{float(r['y']):.4f}"])
        run = json.load(open(os.path.join(d, "run.json")))
        runs.append([k, run.get("seed"), run.get("steps_done"), run.get("time"), run.get("cells"),
                     run.get("divisions"), run.get("ended"), run.get("threads"),
                     run.get("wall_seconds")])
    write_xz(os.path.join(out, "centres.csv.xz"), ["run", "t", "cell", "parent", "x", "y"], centres)
    write_xz(os.path.join(out, "divisions.csv.xz"),
             ["run", "step", "t", "mother", "daughter1", "daughter2"], divisions)
    write_xz(os.path.join(out, "pins.csv.xz"), ["run", "pin", "x", "y"], pins)
    with open(os.path.join(out, "runs.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["run", "seed", "steps", "time", "cells", "divisions", "ended", "threads",
                    "wall_seconds"])
        w.writerows(runs)
    config = os.path.join(folder, "ensemble.toml")
    if os.path.exists(config):
        shutil.copy(config, os.path.join(out, "config.toml"))
    pictures = sorted(f for f in os.listdir(folder) if f.startswith("colony-step"))
    if pictures and os.path.exists(os.path.join(folder, "fronts.png")):
        shutil.copy(os.path.join(folder, pictures[-1]), os.path.join(out, "colony-end.png"))
        shutil.copy(os.path.join(folder, "fronts.png"), out)
    print(f"{out}: {len(runs)} replicates, {len(centres)} centres, {len(divisions)} divisions")


def toml_sections(path):
    """The few keys of a cellsim configuration this script needs, by section (a reader for
    cellsim's own output of `cellsim config`, not a general TOML parser)."""
    sections, current = {}, None
    text = open(path).read()
    # arrays written over several lines
    text = re.sub(r"\[\s*\n([^\]]*)\]", lambda m: "[" + " ".join(m.group(1).split()) + "]", text)
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        m = re.fullmatch(r"\[([\w.]+)\]", line)
        if m:
            current = sections.setdefault(m.group(1), {})
            continue
        m = re.fullmatch(r"(\w+)\s*=\s*(.+)", line)
        if m and current is not None:
            v = m.group(2).strip()
            current[m.group(1)] = v.strip('"') if v.startswith('"') else num(v) if num(v) is not None else v
    return sections


def mean_cycle(divisions):
    """Mean time from a cell's birth to its division over the divisions of one replicate."""
    born, total, n = {}, 0.0, 0
    for r in sorted(divisions, key=lambda r: int(r["step"])):
        t = float(r["t"])
        if r["mother"] in born:
            total += t - born.pop(r["mother"])
            n += 1
        born[r["daughter1"]] = t
        born[r["daughter2"]] = t
    return (total / n, n) if n else (None, 0)


def measured(est):
    """(value, error, p) of an exponents.json estimate, or None where undefined."""
    if not isinstance(est, dict) or "value" not in est:
        return None
    return est["value"], est.get("error"), est.get("p_value")


def analyse(name, cellsim):
    folder = os.path.join(HERE, name)
    cfg = toml_sections(os.path.join(folder, "config.toml"))
    runs = list(csv.DictReader(open(os.path.join(folder, "runs.csv"))))
    centres = read_xz(os.path.join(folder, "centres.csv.xz"))
    divisions = read_xz(os.path.join(folder, "divisions.csv.xz"))
    radial = cfg["layout"]["kind"] == "single"
    spacing = max(float(cfg["layout"]["spacing"]), 0.5)
    by_run = {}
    for r in centres:
        by_run.setdefault(int(r["run"]), {}).setdefault(float(r["t"]), []).append(r)
    labels = sorted(by_run)
    left_out = []
    if radial:
        most = {k: max(len(v) for v in by_run[k].values()) for k in labels}
        left_out = [k for k in labels if most[k] < MIN_RADIAL_CELLS]
        kept = [k for k in labels if k not in left_out]
        times = sorted(set.intersection(*(set(by_run[k]) for k in kept))) if kept else []
        times = [t for t in times if all(len(by_run[k][t]) >= MIN_RADIAL_CELLS for k in kept)]
    else:
        kept = labels
        times = sorted(set.intersection(*(set(by_run[k]) for k in kept)))
    def run_analysis(replicates, times_of, extra=()):
        """exponents.json of `cellsim analyze` on the centres of `replicates` at `times_of(k)`."""
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "centres.csv")
            with open(path, "w", newline="") as f:
                w = csv.writer(f, lineterminator="\n")
                w.writerow(["run", "t", "x", "y"])
                for k in replicates:
                    for t in times_of(k):
                        for r in by_run[k][t]:
                            w.writerow([k, r["t"], r["x"], r["y"]])
            cmd = [cellsim, "analyze", path, "--out", os.path.join(tmp, "a"), "--no-plots",
                   "--max-empty", str(MAX_EMPTY_BY_ENSEMBLE.get(name, MAX_EMPTY)), *extra]
            if radial:
                cmd += ["--geometry", "radial", "--arc-length", str(spacing)]
            else:
                x = cfg["domain.x"]
                cmd += ["--geometry", "linear", "--dx", str(spacing),
                        "--x-range", f"{x['lo']}:{x['hi']}"]
                if x["boundary"] != "periodic":
                    cmd.append("--open")
            done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            if done.returncode != 0:
                print(f"{name}: cellsim analyze: {done.stderr.strip()}", file=sys.stderr)
                return None
            return json.load(open(os.path.join(tmp, "a", "exponents.json")))

    analysis = None
    if len(kept) >= 2 and times:
        analysis = run_analysis(kept, lambda k: times)
    # Each replicate's own velocity over its own times (for a radial colony those at which it
    # has at least 32 cells), so that a slow replicate does not shorten the others' window.
    own_velocity, matched_velocity = {}, {}
    lo, hi = MATCHED_WINDOW
    for k in kept:
        own = sorted(t for t, v in by_run[k].items() if not radial or len(v) >= MIN_RADIAL_CELLS)
        if len(own) >= 3:
            a = run_analysis([k], lambda _k, own=own: own)
            m = measured(a["exponents"].get("velocity")) if a else None
            if m:
                own_velocity[k] = m[0]
        inside = [t for t in own if lo - 1e-9 <= t <= hi + 1e-9]
        if len(inside) >= 3 and inside[0] <= lo + 0.5 and inside[-1] >= hi - 1e-9:
            a = run_analysis([k], lambda _k, own=own: own, ["--velocity-window", f"{lo}:{hi}"])
            m = measured(a["exponents"].get("velocity")) if a else None
            if m:
                matched_velocity[k] = m[0]
    return (cfg, runs, divisions, labels, kept, left_out, times, analysis, own_velocity,
            matched_velocity)


def estimates(analysis):
    """Each exponent's ensemble estimate and per-replicate values from exponents.json."""
    if analysis is None:
        return {}, {}
    e = analysis["exponents"]
    # d_f is the front's, as in the paper's Table III; the colony's box-counting dimension
    # (a compact colony's is near 2, whatever its front) has a column of its own.
    named = {"velocity": e.get("velocity"), "d_f": e.get("df_front"), "alpha_loc": e.get("alpha_loc"),
             "zeta": e.get("zeta"), "alpha": e.get("alpha"), "beta": e.get("beta"),
             "lambda": e.get("lambda"), "d_f_colony": e.get("df_colony")}
    runs = analysis["runs"]
    ensemble, per_run = {}, {}
    for key, est in named.items():
        ensemble[key] = measured(est)
        values = (est or {}).get("per_run", {}).get("values", []) if isinstance(est, dict) else []
        per_run[key] = {int(label): v for label, v in zip(runs, values)}
    return ensemble, per_run


def fmt(v, e=None, p=None):
    if v is None:
        return "–"
    digits = 2 if e is None or not math.isfinite(e) or e >= 0.1 or e == 0 else max(2, 1 - math.floor(math.log10(e)))
    s = f"{v:.{digits}f}"
    if e is not None and math.isfinite(e):
        s += f" ± {e:.{digits}f}"
    if p is not None:
        s += f" (p = {p:.2f})"
    return s


def tables(names, cellsim):
    rows = []
    for name in names:
        (cfg, runs, divisions, labels, kept, left_out, times, analysis, own_v,
         matched_v) = analyse(name, cellsim)
        ensemble, per_run = estimates(analysis)
        folder = os.path.join(HERE, name)
        reps = []
        for r in runs:
            k = int(r["run"])
            cyc, ncyc = mean_cycle([d for d in divisions if int(d["run"]) == k])
            v = own_v.get(k)
            reps.append({
                "replicate": k, "seed": r["seed"], "time": r["time"], "cells": r["cells"],
                "divisions": r["divisions"], "mean_cycle": cyc, "cycles": ncyc,
                "velocity_per_cycle": v * cyc if v is not None and cyc is not None else None,
                **{x: per_run.get(x, {}).get(k) for x in EXPONENTS},
                "velocity_own_times": own_v.get(k),
                "velocity_matched_window": matched_v.get(k),
                "analysed": "yes" if k in kept else "no (fewer than 32 cells)",
            })
        with open(os.path.join(folder, "replicates.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(reps[0].keys()), lineterminator="\n")
            w.writeheader()
            for r in reps:
                w.writerow({k: ("" if v is None else v) for k, v in r.items()})
        cells = mean_sem([num(r["cells"]) for r in reps])
        cyc = mean_sem([r["mean_cycle"] for r in reps])
        vpc = mean_sem([r["velocity_per_cycle"] for r in reps])
        v = ensemble.get("velocity")
        vown = mean_err([r["velocity_own_times"] for r in reps])
        vmatched = mean_err([r["velocity_matched_window"] for r in reps])
        n = len(kept)
        with open(os.path.join(folder, "table.md"), "w") as f:
            f.write(f"# {name}: {len(runs)} replicates, {n} analysed"
                    + (f" (left out, never 32 cells: {', '.join(map(str, left_out))})" if left_out else "")
                    + f"; t = {times[0] if times else '–'} to {times[-1] if times else '–'}\n\n")
            f.write("| " + " | ".join(EXPONENTS) + " |\n|" + "---|" * len(EXPONENTS) + "\n")
            f.write("| " + " | ".join(fmt(*ensemble[x]) if ensemble.get(x) else "–" for x in EXPONENTS) + " |\n\n")
            f.write(f"Mean of the replicates' own velocities (each over its own times) {fmt(*vown)} "
                    f"({len([r for r in reps if r['velocity_own_times'] is not None])} replicates); over "
                    f"t = {MATCHED_WINDOW[0]:g}-{MATCHED_WINDOW[1]:g}, the window common to every reduced ensemble, {fmt(*vmatched)} "
                    f"({len([r for r in reps if r['velocity_matched_window'] is not None])} replicates). ")
            f.write(f"Cells at the end {fmt(*cells)}, mean cell cycle {fmt(*cyc)}, v per cell cycle {fmt(*vpc)} "
                    "(standard errors over replicates). Exponent errors: jackknife over the analysed "
                    "replicates; p: goodness of each fit. Recomputed from the raw data in this folder "
                    "by summarise.py.\n")
        rows.append({
            "ensemble": name, "replicates": len(runs), "analysed": n,
            "t_end": runs[0]["time"] if runs else "",
            "velocity": v[0] if v else "", "velocity_err": v[1] if v else "",
            "velocity_own_mean": vown[0], "velocity_own_err": vown[1],
            "velocity_matched_mean": vmatched[0], "velocity_matched_err": vmatched[1],
            "never_32_cells": len(left_out) if cfg["layout"]["kind"] == "single" else "",
            "cells_end": cells[0], "cells_end_err": cells[1],
            "mean_cycle": cyc[0], "mean_cycle_err": cyc[1],
            "velocity_per_cycle": vpc[0], "velocity_per_cycle_err": vpc[1],
            **{f"{x}": (ensemble[x][0] if ensemble.get(x) else "") for x in EXPONENTS[1:]},
            **{f"{x}_err": (ensemble[x][1] if ensemble.get(x) else "") for x in EXPONENTS[1:]},
        })
        print(f"{name}: {n} of {len(runs)} analysed, v = {fmt(*v) if v else '–'}")
    path = os.path.join(HERE, "ensembles.csv")
    keep = {}
    if os.path.exists(path):
        for r in csv.DictReader(open(path)):
            keep[r["ensemble"]] = r
    for r in rows:
        keep[r["ensemble"]] = r
    fields = list(rows[0].keys()) + ["compared_with", "difference_in_errors", "paired_velocity_difference",
                                      "paired_velocity_difference_err", "paired_cells_difference",
                                      "paired_cells_difference_err", "pairs"] if rows else None
    if fields is None:
        return
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, lineterminator="\n")
        w.writeheader()
        for name in sorted(keep, key=lambda n: (n != REFERENCE, n)):
            r = dict(keep[name])
            other = None
            if name.startswith("v-") and name != REFERENCE:
                other = REFERENCE
            elif name.endswith("-s01") and name[:-4] + "-s0001" in keep:
                other = name[:-4] + "-s0001"
            d = ""
            if other and num(r.get("velocity")) is not None and num(keep[other].get("velocity")) is not None:
                a, ea = float(r["velocity"]), float(r["velocity_err"])
                b, eb = float(keep[other]["velocity"]), float(keep[other]["velocity_err"])
                d = f"{(a - b) / math.hypot(ea, eb):.2f}"
            r["compared_with"] = other or ""
            r["difference_in_errors"] = d
            r.update(paired(name, other) if other else {})
            w.writerow({k: r.get(k, "") for k in fields})


def paired(name, other):
    """Differences name - other replicate by replicate (the same seeds, hence the same pins and,
    for the noise pairs, the same normal numbers scaled), mean and error over the pairs: each
    replicate's own velocity, and its cells at the end."""
    def load(n):
        path = os.path.join(HERE, n, "replicates.csv")
        return {r["replicate"]: r for r in csv.DictReader(open(path))} if os.path.exists(path) else {}
    a, b = load(name), load(other)
    if not a or not b:
        return {}
    both = sorted(set(a) & set(b), key=int)
    dv = [num(a[k].get("velocity_own_times")) - num(b[k].get("velocity_own_times")) for k in both
          if num(a[k].get("velocity_own_times")) is not None
          and num(b[k].get("velocity_own_times")) is not None]
    dc = [num(a[k]["cells"]) - num(b[k]["cells"]) for k in both]
    mv, ev = mean_err(dv)
    mc, ec = mean_err(dc)
    return {"paired_velocity_difference": mv, "paired_velocity_difference_err": ev,
            "paired_cells_difference": mc, "paired_cells_difference_err": ec,
            "pairs": f"{len(dv)} velocities, {len(dc)} cell counts"}


def main():
    args = sys.argv[1:]
    if not args or args[0] not in ("collect", "tables"):
        sys.exit(__doc__)
    if args[0] == "collect":
        for folder in args[1:]:
            collect(folder)
        return
    cellsim = "cellsim"
    if len(args) > 2 and args[1] == "--cellsim":
        cellsim, args = args[2], args[2:]
    names = args[1:] or sorted(
        d for d in os.listdir(HERE) if os.path.exists(os.path.join(HERE, d, "centres.csv.xz")))
    tables(names, cellsim)


if __name__ == "__main__":
    main()
