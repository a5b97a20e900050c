#!/usr/bin/env python3
"""Makes a scratch copy of CellSim3D's CUDA sources compilable by a host C++17 compiler
against the HIP CPU runtime.

Usage: prepare.py CELLSIM3D_TREE OUT_DIR  (the tree's src/ and inc/ go flat into OUT_DIR)

Every edit is programmatic and keyed on identifiers or constructs, never on copied lines:
- each kernel launch `NAME<<<GRID, BLOCK[, SHMEM[, STREAM]]>>>(ARGS)` becomes
  `CELLSIM_LAUNCH(NAME, dim3(GRID), dim3(BLOCK), SHMEM, STREAM, ARGS)` (include/cuda.h: HIP-CPU's
  hipLaunchKernelGGL followed by a device synchronisation);
- the inline-PTX trap `asm("trap;")` becomes `CELLSIM_CPU_TRAP()` (an abort with a message);
- `.cu` files are written as `.cpp`;
- the edits listed in EDITS below, each a (file, regular expression, replacement, reason).
The script fails unless each edit matches exactly once, so a changed upstream is noticed.
"""

import pathlib
import shutil
import re
import sys

LAUNCH = re.compile(r"\b([A-Za-z_][A-Za-z_0-9]*)\s*<<<")


def split_top(text, sep=","):
    """Splits at `sep` outside (), [], {} and <<< >>>-free angle contexts."""
    parts, depth, cur = [], 0, []
    for ch in text:
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == sep and depth == 0:
            parts.append("".join(cur))
            cur = []
        else:
            cur.append(ch)
    parts.append("".join(cur))
    return parts


def matching(text, start, open_ch="(", close_ch=")"):
    """Index just after the bracket closing the one at `start`."""
    depth = 0
    i = start
    in_str = None
    while i < len(text):
        ch = text[i]
        if in_str:
            if ch == "\\":
                i += 2
                continue
            if ch == in_str:
                in_str = None
        elif ch in "\"'":
            in_str = ch
        elif ch == open_ch:
            depth += 1
        elif ch == close_ch:
            depth -= 1
            if depth == 0:
                return i + 1
        i += 1
    raise ValueError("unbalanced bracket at offset %d" % start)


def convert_launches(text, name):
    out, pos, count = [], 0, 0
    for m in LAUNCH.finditer(text):
        if m.start() < pos:
            continue
        # Skip launches inside line comments.
        line_start = text.rfind("\n", 0, m.start()) + 1
        if "//" in text[line_start:m.start()]:
            continue
        end_cfg = text.index(">>>", m.end())
        cfg = [c.strip() for c in split_top(text[m.end():end_cfg])]
        j = end_cfg + 3
        while text[j].isspace():
            j += 1
        if text[j] != "(":
            raise ValueError("%s: launch of %s without arguments" % (name, m.group(1)))
        k = matching(text, j)
        args = text[j + 1:k - 1].strip()
        grid, block = cfg[0], cfg[1]
        shmem = cfg[2] if len(cfg) > 2 else "0"
        stream = cfg[3] if len(cfg) > 3 else "0"
        call = "CELLSIM_LAUNCH(%s, dim3(%s), dim3(%s), %s, %s%s)" % (
            m.group(1), grid, block, shmem, stream, (", " + args) if args else "")
        out.append(text[pos:m.start()])
        out.append(call)
        pos = k
        count += 1
    out.append(text[pos:])
    return "".join(out), count


# (file, pattern, replacement, why). Patterns are keyed on identifiers.
EDITS = [
    # The HIP CPU runtime's float3 brings its own (equivalent) equality operator, and the two
    # would be ambiguous: the project's own float3 helpers keep theirs under another name.
    ("VectorFunctions.hpp", r"\bbool\s+operator==\s*\(\s*const\s+float3\s*&",
     "bool cellsim_unused_float3_equal(const float3 &", "equality is the runtime's"),
    # Read-only probes (include/cellsim_hooks.h): after the initial force evaluation, after
    # each step's last force evaluation, and after each step's division phase.
    ("GPUbounce.cu", r"^(\s*)(int\s+lentrajfile\b)",
     r"\1CELLSIM_HOOK_NODES(0); cellsim_hooks::maybe_stop(0);\n\1\2", "initial probe"),
    ("GPUbounce.cu", r"^(\s*)(if\s*\(\s*Polarity\s*&&)",
     r"\1CELLSIM_HOOK_NODES(step);\n\1\2", "per-step probe"),
    ("GPUbounce.cu", r"^(\s*)(if\s*\(\s*correct_com\s*==\s*true\s*\)\s*\{)",
     r"\1CELLSIM_HOOK_CELLS(step);\n\1\2", "cell probe"),
]


def main():
    src, dst = pathlib.Path(sys.argv[1]) / "src", pathlib.Path(sys.argv[2])
    inc = src.parent / "inc"
    dst.mkdir(parents=True, exist_ok=True)
    total = 0
    files = sorted(src.iterdir()) + sorted(inc.iterdir())
    for f in files:
        if f.is_dir():
            # Third-party folders (jsoncpp's header and source) are copied unchanged.
            shutil.copytree(f, dst / f.name, dirs_exist_ok=True)
            continue
        text = f.read_text(encoding="utf-8", errors="surrogateescape")
        text, n = convert_launches(text, f.name)
        total += n
        text = re.sub(r'asm\s*\(\s*"trap;"\s*\)', "CELLSIM_CPU_TRAP()", text)
        for fname, pat, rep, why in EDITS:
            if fname == f.name:
                new, k = re.subn(pat, rep, text, flags=re.M)
                if k != 1:
                    sys.exit("prepare.py: edit for %s (%s) matched %d times, not once: %s"
                             % (fname, why, k, pat))
                text = new
        out_name = f.name[:-3] + ".cpp" if f.suffix == ".cu" else f.name
        (dst / out_name).write_text(text, encoding="utf-8", errors="surrogateescape")
    print("prepare.py: %d kernel launches converted" % total)


if __name__ == "__main__":
    main()
