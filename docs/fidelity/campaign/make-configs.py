#!/usr/bin/env python3
"""Writes the configurations of the velocity-gap variants and the no-disorder baselines.

Usage: make-configs.py CELLSIM OUTDIR

Each configuration starts from a preset as `cellsim presets show` prints it and changes the
keys listed in VARIANTS below, nothing else; `cellsim config FILE` then validates it. The
variants of the velocity gap are the preset linear-weak-low-reduced run to t = 8 with an output
every 1,000 steps (v-base) and one change each. v-mesh-cellsim3d needs CellSim3D's mesh files
(C180, C180NN, C180_pentahexa) in OUTDIR/cellsim3d-mesh, which are not part of this project.
"""
import os
import re
import subprocess
import sys

V_BASE = ("linear-weak-low-reduced", {"run.steps": 80000, "run.output_every": 1000})

# name: (preset, {section.key: value}); the v-* variants add their keys to v-base's.
VARIANTS = {
    "v-base": V_BASE,
    "v-nopins": (V_BASE[0], {"disorder.placement": "none"}),
    "v-width25": (V_BASE[0], {"domain.x.hi": 25.0, "layout.count": 10}),
    "v-width100": (V_BASE[0], {"domain.x.hi": 100.0, "layout.count": 40}),
    "v-noise01": (V_BASE[0], {"medium.noise_sigma": 0.1}),
    "v-drag02": (V_BASE[0], {"medium.drag": 0.2}),
    "v-density012": (V_BASE[0], {"disorder.density": 0.12}),
    "v-vdiv285": (V_BASE[0], {"division.volume_threshold": 2.85}),
    "v-vdiv295": (V_BASE[0], {"division.volume_threshold": 2.95}),
    "v-balanced": (V_BASE[0], {"growth.pressure_model": "radial-balanced"}),
    "v-mesh-cellsim3d": (V_BASE[0], {"mechanics.cellsim3d_mesh": "cellsim3d-mesh"}),
    # The paper's no-disorder baselines of the linear colony (beta 0.28 weak, 0.25 strong).
    "lw-nodis": ("linear-weak-low-reduced", {"disorder.placement": "none"}),
    "ls-nodis": ("linear-strong-reduced", {"disorder.placement": "none"}),
    # Second campaign. Noise: the paper configurations at strong adhesion (and linear weak) at
    # the two noise amplitudes, sigma 0.001 and 0.1, with the presets' master seed, so replicate
    # K has the same seed, the same pins and the same normal numbers (scaled by sigma) in both.
    "ls-s0001": ("linear-strong-reduced", {"medium.noise_sigma": 0.001}),
    "ls-s01": ("linear-strong-reduced", {"medium.noise_sigma": 0.1}),
    "rs-s0001": ("radial-strong-reduced", {"medium.noise_sigma": 0.001}),
    "rs-s01": ("radial-strong-reduced", {"medium.noise_sigma": 0.1}),
    "lwl-s01": ("linear-weak-low-reduced", {"medium.noise_sigma": 0.1}),
    # Density and geometry apart (sigma 0.1): the linear colony at the circular configuration's
    # weak-adhesion density 0.08, and the circular colony at its own 0.08 and at the linear's 0.10.
    "lwl-d008-s01": ("linear-weak-low-reduced", {"medium.noise_sigma": 0.1, "disorder.density": 0.08}),
    "rw-s01": ("radial-weak-reduced", {"medium.noise_sigma": 0.1}),
    "rw-d010-s01": ("radial-weak-reduced", {"medium.noise_sigma": 0.1, "disorder.density": 0.10}),
    # The other paper configurations at sigma 0.1, for the findings table.
    "lwh-s01": ("linear-weak-high-reduced", {"medium.noise_sigma": 0.1}),
    "rwh-s01": ("radial-weak-high-reduced", {"medium.noise_sigma": 0.1}),
    # Fronts three times wider and longer (150 wide, t = 30), sigma 0.1.
    "lwl-node-s01": ("linear-weak-low-node", {"medium.noise_sigma": 0.1}),
    "ls-node-s01": ("linear-strong-node", {"medium.noise_sigma": 0.1}),
}


def toml_value(v):
    if isinstance(v, str):
        return '"' + v + '"'
    if isinstance(v, float):
        return repr(v)
    return str(v)


def set_key(text, dotted, value):
    """Sets `key = value` in the [section] of `dotted` (section.key or section.sub.key)."""
    section, key = dotted.rsplit(".", 1)
    lines = text.split("\n")
    current = None
    for i, line in enumerate(lines):
        m = re.match(r"^\[(.+)\]\s*$", line)
        if m:
            if current == section:  # the key is missing from its section: add it at the end
                lines.insert(i, f"{key} = {toml_value(value)}")
                return "\n".join(lines)
            current = m.group(1)
            continue
        if current == section and re.match(rf"^{re.escape(key)}\s*=", line):
            lines[i] = f"{key} = {toml_value(value)}"
            return "\n".join(lines)
    if current == section:
        lines.append(f"{key} = {toml_value(value)}")
        return "\n".join(lines)
    sys.exit(f"section [{section}] not found for {dotted}")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    cellsim, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    for name, (preset, keys) in VARIANTS.items():
        text = subprocess.run(
            [cellsim, "presets", "show", preset], check=True, capture_output=True, text=True
        ).stdout
        changes = dict(V_BASE[1]) if name.startswith("v-") else {}
        changes.update(keys)
        for k, v in changes.items():
            text = set_key(text, k, v)
        path = os.path.join(out, name + ".toml")
        with open(path, "w") as f:
            f.write(f"# {name}: preset {preset} with {', '.join(f'{k} = {toml_value(v)}' for k, v in changes.items())}\n")
            f.write(text)
        if name == "v-mesh-cellsim3d" and not os.path.isdir(os.path.join(out, "cellsim3d-mesh")):
            print(f"{path}: written; it needs CellSim3D's mesh files in {out}/cellsim3d-mesh")
            continue
        subprocess.run([cellsim, "config", path], check=True, capture_output=True)
        print(f"{path}: valid")


if __name__ == "__main__":
    main()
