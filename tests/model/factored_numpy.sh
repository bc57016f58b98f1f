#!/bin/bash
# SPDX-License-Identifier: Apache-2.0
# The factored kernel's example against an independent solve: bench/numpy_cube3d.py computes the
# same DP with NumPy/SciPy (erf differences, einsum), exactly; V_0 must agree at every state to
# 1e-12. Usage: factored_numpy.sh REACH_BINARY SOURCE_DIR
set -euo pipefail
reach=$1 src=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$reach" solve "$src/examples/grid/cube3d_factored.json" -o "$out/r" --quiet
/usr/bin/python3 "$src/bench/numpy_cube3d.py" --repeat 1 --spec "$src/examples/grid/cube3d_factored.json" \
  --compare "$out/r/values.npy" --tolerance 1e-12
