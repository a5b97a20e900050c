#!/usr/bin/env bash
# Builds and runs the tests of the curand-compatible layer with the host C++ compiler. Needs
# nothing fetched (the layer is the project's own code), so CI runs it.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="$(mktemp -d "${TMPDIR:-/tmp}/curand-layer.XXXXXX")"
trap 'rm -rf "$out"' EXIT
"${CXX:-g++}" -std=c++17 -O2 -Wall -Wextra -Werror -I"$here/../include" \
    "$here/curand_layer.cpp" -o "$out/curand_layer"
"$out/curand_layer"
