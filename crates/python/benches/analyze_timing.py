"""Times cellsim.analyze on a numpy array against `cellsim analyze` on the same data as CSV.

    python crates/python/benches/analyze_timing.py [--runs 10 --times 1000 --points 4096] [--repeats 3]

The CLI is timed as a whole process (the CSV parse included, plots off); the module from the
array in memory to the Analysis object. The two alternate, `--repeats` times each. Nothing is
asserted: this prints the figures.
"""

import argparse
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

import cellsim

p = argparse.ArgumentParser()
p.add_argument("--runs", type=int, default=10)
p.add_argument("--times", type=int, default=1000)
p.add_argument("--points", type=int, default=4096)
p.add_argument("--repeats", type=int, default=3)
p.add_argument("--cli", default=None, help="the cellsim binary (default: target/release/cellsim)")
a = p.parse_args()

root = pathlib.Path(__file__).resolve().parents[3]
cli = a.cli or os.environ.get("CELLSIM_BIN") or str(
    pathlib.Path(os.environ.get("CARGO_TARGET_DIR", root / "target")) / "release" / "cellsim"
)
rng = np.random.default_rng(0)
h = np.cumsum(rng.random((a.runs, a.times, a.points)), axis=1)
times = np.arange(1, a.times + 1, dtype=float)

with tempfile.TemporaryDirectory() as d:
    csv = pathlib.Path(d) / "fronts.csv"
    with open(csv, "w") as f:
        f.write("run,t,x,h\n")
        x = np.arange(a.points)
        for r in range(a.runs):
            for ti, t in enumerate(times):
                block = np.column_stack([np.full(a.points, r), np.full(a.points, t), x, h[r, ti]])
                np.savetxt(f, block, fmt=["%d", "%.17g", "%d", "%.17g"], delimiter=",")
    size = csv.stat().st_size / 1e6
    print(f"{a.runs} runs x {a.times} times x {a.points} points; CSV {size:.0f} MB", flush=True)
    cli_s, py_s = [], []
    for k in range(a.repeats):
        start = time.perf_counter()
        subprocess.run([cli, "analyze", str(csv), "--out", str(pathlib.Path(d) / "out"), "--no-plots"],
                       check=True, stdout=subprocess.DEVNULL)
        cli_s.append(time.perf_counter() - start)
        start = time.perf_counter()
        cellsim.analyze(h, times, dx=1.0)
        py_s.append(time.perf_counter() - start)
        print(f"repeat {k + 1}: cli {cli_s[-1]:.2f} s, python {py_s[-1]:.2f} s", flush=True)
    print(f"median: cli {np.median(cli_s):.2f} s, python {np.median(py_s):.2f} s, "
          f"python / cli = {np.median(py_s) / np.median(cli_s):.3f}")
    sys.exit(0)
