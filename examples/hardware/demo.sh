#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The camera demo (docs/hardware.md): the paper's task "track evaders 1 and 2" run by the
# controller on a simulated camera with simulated evaders, once open loop (the paper's
# experiment) and once receding horizon, on the same seeded episode; then a PNG of both runs.
#   bash examples/hardware/demo.sh [SEED] [OUT_DIR]     (after scripts/main.sh built the tools)
set -euo pipefail
cd "$(dirname "$0")/../.."
seed=${1:-18}
out=${2:-out/hardware}
rs=./build/surveillance/reach-surveillance
[ -x "$rs" ] || { echo "build first: bash scripts/main.sh" >&2; exit 1; }
mkdir -p "$out"
spec=examples/hardware/track_1_and_2_camera.json
for mode in open-loop receding-horizon; do
  # --virtual-time: no waiting for the 0.25 s steps (drop it to run at the spec's pace).
  "$rs" run "$spec" --device sim --mode "$mode" --observations "sim:$seed" --seed "$seed" \
        --virtual-time --log "$out/$mode.jsonl"
done
/usr/bin/python3 surveillance/plot_run.py "$out/open-loop.jsonl" "$out/receding-horizon.jsonl" \
        -o "$out/demo.png"
