#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Solves every shipped example with `reach` and prints V_0 at its report states and the time of
# each stage (kernel, covering functions, dynamic programming). Needs a build (scripts/main.sh).
# Results go to out/examples/NAME/.
set -euo pipefail
cd "$(dirname "$0")/.."
reach=./build/libreach/cli/reach
[ -x "$reach" ] || { echo "build first: bash scripts/main.sh" >&2; exit 1; }
export REACH_PLUGIN_PATH=${REACH_PLUGIN_PATH:-$PWD/build/tests/plugins}  # the example plugin
for spec in examples/explicit/*.json examples/grid/*.json examples/arch/*.json \
            examples/surveillance/*.json plugins/example/example.json; do
  name=$(basename "$spec" .json)
  out="out/examples/$(basename "$(dirname "$spec")")-$name"
  "$reach" solve "$spec" -o "$out" -q
  python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
t = s["timings"]
for e in s.get("initial_states", []):
    print(f'{s["name"]:24s} {e["state"]:42s} V_0 = {e["V0"]:.6f}   '
          f'kernel {t["kernel_seconds"]*1e3:8.1f} ms  covering {t["covering_seconds"]*1e3:6.1f} ms  '
          f'DP {t["solve_seconds"]*1e3:8.1f} ms  ({s["model"]["states"]} states, {s["model"]["nonzeros"]} nonzeros)')
PY
done
