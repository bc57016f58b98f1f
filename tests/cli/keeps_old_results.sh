#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# `reach solve -o DIR` into a DIR holding earlier results: a failed run leaves them intact, and
# a run killed at any moment leaves either the old or the new complete results, never neither.
#   keeps_old_results.sh REACH SOURCE_DIR WORK_DIR
set -euo pipefail
reach=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
out="$work/result"
"$reach" solve "$src/examples/explicit/corridor.json" -q -o "$out"
old=$(sha256sum "$out/summary.json")

# 1. A spec error: exit 3, the old results untouched.
set +e
"$reach" solve "$src/tests/spec_errors/row_sum_above_one.json" -q -o "$out" 2>/dev/null
code=$?
set -e
[ "$code" = 3 ] || { echo "FAIL: exit code $code, expected 3"; exit 1; }
[ "$(sha256sum "$out/summary.json")" = "$old" ] || { echo "FAIL: a failed run changed $out"; exit 1; }

# 2. Runs killed with SIGKILL at increasing delays, many during the write of ~130 MB of values:
#    2 x 10^5 cells, no noise, N = 80.
spec="$work/big.json"
cat > "$spec" <<'JSON'
{"name": "big", "model": {"type": "grid", "state": [{"name": "x", "lo": 0, "hi": 1, "cells": 200000}],
  "dynamics": {"type": "affine", "A": [[1]], "c": [0.00001], "noise": {"type": "none"}}},
 "objective": {"type": "reach", "optimize": "max", "horizon": 80,
               "target": {"type": "box", "bounds": {"x": [0.9, 1]}}}}
JSON
start=$(date +%s%N)
"$reach" solve "$spec" -q -o "$work/timing"
total_ms=$(( ($(date +%s%N) - start) / 1000000 ))
during=0
for pct in 20 40 55 65 70 75 80 84 88 91 94 97 100 110; do
  "$reach" solve "$src/examples/explicit/corridor.json" -q -o "$out"  # old results
  "$reach" solve "$spec" -q -o "$out" &
  pid=$!
  sleep "$(awk -v t="$total_ms" -v p="$pct" 'BEGIN { printf "%.3f", t * p / 100000 }')"
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  ls -d "$work"/.reach-staging-* >/dev/null 2>&1 && during=$((during + 1))
  [ -f "$out/summary.json" ] || { echo "FAIL: killed at ${pct}%: no $out/summary.json"; exit 1; }
  python3 -c "import json,sys; s=json.load(open(sys.argv[1])); assert s['name'] in ('corridor', 'big'), s['name']" "$out/summary.json" \
    || { echo "FAIL: killed at ${pct}%: $out/summary.json is not a complete result"; exit 1; }
  name=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['name'])" "$out/summary.json")
  [ -f "$out/values.npy" ] || { echo "FAIL: killed at ${pct}%: $name without values.npy"; exit 1; }
done
# The next run into the same directory removes what killed runs left behind.
"$reach" solve "$src/examples/explicit/corridor.json" -q -o "$out"
if ls -d "$work"/.reach-staging-* >/dev/null 2>&1; then
  echo "FAIL: staging directories of killed runs were not removed"; exit 1
fi
echo "ok: old results kept after a failed run; 14 kills (run takes ${total_ms} ms), $during were killed while writing (a staging directory was left, and removed by the next run), every one left complete results"
echo "2 passed, 0 failed"
