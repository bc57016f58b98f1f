#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# `reach export --to matrix_market` reads back: `reach solve --mm K.mtx G.mtx --labels L
# --property "$(cat P)"` prints the V_0 that solving the spec prints (issue 30: rows leaving a
# grid summed to less than 1 and no labels or property were written).
#   mm_round_trip.sh REACH SOURCE_DIR WORK_DIR
set -euo pipefail
reach=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
values() { sed -n 's/^V_0(.*) = \([0-9.]*\).*/\1/p' | sort -g; }
# Explicit; random sets (absorbing encoding); a grid whose edge rows lose mass (labels + sink).
for spec in explicit/corridor explicit/gamble explicit/random_target grid/thermostat; do
  name=$(basename "$spec")
  "$reach" solve "$src/examples/$spec.json" > "$work/$name.solve"
  "$reach" export "$src/examples/$spec.json" --to matrix_market -o "$work/$name" > "$work/$name.export"
  for f in mtx groups.mtx lab props; do
    [ -s "$work/$name.$f" ] || { echo "FAIL: $spec: no $name.$f"; exit 1; }
  done
  "$reach" solve --mm "$work/$name.mtx" "$work/$name.groups.mtx" --labels "$work/$name.lab" \
    --property "$(cat "$work/$name.props")" > "$work/$name.back" ||
    { echo "FAIL: $spec: the export does not read back"; exit 1; }
  want=$(values < "$work/$name.solve" | tr '\n' ' ')
  got=$(values < "$work/$name.back" | tr '\n' ' ')
  [ -n "$want" ] || { echo "FAIL: $spec: no V_0 printed"; exit 1; }
  python3 - "$want" "$got" "$spec" <<'PY'
import sys
want, got = [list(map(float, a.split())) for a in sys.argv[1:3]]
assert len(want) == len(got), f"FAIL: {sys.argv[3]}: {len(want)} initial states, read back {len(got)}"
for w, g in zip(want, got):
    # Both are printed to 10 decimals; the encodings are exact up to rounding.
    assert abs(w - g) <= 2e-10, f"FAIL: {sys.argv[3]}: V_0 {w} read back as {g}"
PY
  echo "$spec: V_0 $want read back"
done
