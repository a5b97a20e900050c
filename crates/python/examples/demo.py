"""Runs the demo preset, analyses its front and plots it.

    python crates/python/examples/demo.py            # the whole preset (t = 1.5)
    python crates/python/examples/demo.py --steps 3000

The front is extracted from the cell centres (as `cellsim study` does for linear colonies:
columns of the initial line's spacing across the periodic box); the plot (with matplotlib, when
installed) shows the colony seen from above, and the width W(t) of its front.
"""

import argparse
import tomllib

import numpy as np

import cellsim

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--steps", type=int, help="steps to run (default: the preset's)")
parser.add_argument("--every", type=int, default=500, help="steps between recorded frames")
parser.add_argument("--out", default="demo.png", help="picture to write")
args = parser.parse_args()

sim = cellsim.Simulation("demo", steps=args.steps)
config = tomllib.loads(sim.config)
steps = config["run"]["steps"]
run, t, x, y = [], [], [], []
while sim.step_count < steps:
    sim.step(min(args.every, steps - sim.step_count))
    c = sim.cells()["centre"]
    run += [0] * len(c)
    t += [sim.time] * len(c)
    x += c[:, 0].tolist()
    y += c[:, 1].tolist()
print(f"{sim}: {len(set(t))} frames recorded")

width = config["domain"]["x"]["hi"] - config["domain"]["x"]["lo"]
result = cellsim.analyze(
    {"run": run, "t": t, "x": x, "y": y},
    geometry="linear",
    dx=config["layout"]["spacing"],
    x_range=(config["domain"]["x"]["lo"], config["domain"]["x"]["hi"]),
    name="demo",
)
print(result.summary)

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot (pip install matplotlib)")
    raise SystemExit(0)

fig, (top, w) = plt.subplots(1, 2, figsize=(10, 4))
pos = sim.positions()
for cell in pos:
    top.scatter(cell[:, 0], cell[:, 1], s=1)
top.set_xlim(0, width)
top.set_aspect("equal")
top.set_title(f"t = {sim.time:.2f}: {sim.cell_count} cells")
top.set_xlabel("x")
top.set_ylabel("y")
ts = result.curves["timeseries"]
w.errorbar(ts["t"], ts["width"], yerr=ts["width_se"], marker="o")
w.set_xlabel("t")
w.set_ylabel("front width W")
beta = result.exponents["beta"]
w.set_title(f"beta = {beta['value']:.3f} ± {beta['error']:.3f}" if "value" in beta else "beta undefined")
fig.tight_layout()
fig.savefig(args.out, dpi=120)
print(f"wrote {args.out}")
