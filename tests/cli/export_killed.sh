#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# `reach export` killed with SIGKILL at any moment leaves each file either old and whole or new
# and whole, and no partial file (issue 30: PREFIX.tra.part stayed). A hidden
# ".reach-tmp-<16 hex>" may stay only from a kill between naming and renaming; the next export
# removes it. Both --to prism and --to matrix_market.
#   export_killed.sh REACH SOURCE_DIR WORK_DIR
set -euo pipefail
reach=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
# 5 * 10^4 cells with narrow noise: about 9 * 10^5 transitions, a 58 MB .tra (1-2 s).
spec="$work/big.json"
cat > "$spec" <<'JSON'
{"name": "big", "model": {"type": "grid", "state": [{"name": "x", "lo": 0, "hi": 1, "cells": 50000}],
  "dynamics": {"type": "affine", "A": [[1]], "c": [0.00001], "noise": {"type": "gaussian", "sigma": [0.00004]}}},
 "objective": {"type": "reach", "optimize": "max", "horizon": 5,
               "target": {"type": "box", "bounds": {"x": [0.9, 1]}}}}
JSON
small="$src/examples/explicit/corridor.json"
for to in prism matrix_market; do
  case $to in
    prism) files="m.tra m.lab m.sta m.props" ;;
    matrix_market) files="m.mtx m.groups.mtx m.lab m.props" ;;
  esac
  "$reach" export "$small" --to "$to" -o "$work/old/m" >/dev/null
  start=$(date +%s%N)
  "$reach" export "$spec" --to "$to" -o "$work/new/m" >/dev/null
  total_ms=$(( ($(date +%s%N) - start) / 1000000 ))
  for pct in 5 20 35 50 65 80 90 95 100 105; do
    rm -rf "$work/out" && cp -r "$work/old" "$work/out"
    "$reach" export "$spec" --to "$to" -o "$work/out/m" >/dev/null &
    pid=$!
    sleep "$(awk -v t="$total_ms" -v p="$pct" 'BEGIN { printf "%.3f", t * p / 100000 }')"
    kill -9 "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
    for f in $files; do
      cmp -s "$work/out/$f" "$work/old/$f" || cmp -s "$work/out/$f" "$work/new/$f" ||
        { echo "FAIL: $to killed at ${pct}%: $f is neither the old nor the new file"; exit 1; }
    done
    for entry in "$work"/out/* "$work"/out/.[!.]*; do
      [ -e "$entry" ] || continue
      name=$(basename "$entry")
      case " $files " in *" $name "*) continue ;; esac
      case $name in .reach-tmp-*) continue ;; esac
      echo "FAIL: $to killed at ${pct}%: $name left behind"; exit 1
    done
  done
  # The next export removes what the killed ones left.
  "$reach" export "$spec" --to "$to" -o "$work/out/m" >/dev/null
  left=$(ls -A "$work/out" | sort | tr '\n' ' ')
  want=$(printf '%s\n' $files | sort | tr '\n' ' ')
  [ "$left" = "$want" ] || { echo "FAIL: $to: after a complete export: $left"; exit 1; }
  rm -rf "$work/old" "$work/new"
  echo "$to: $total_ms ms per export, killed 10 times, no partial file"
done
