#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The main job: install dependencies, build, and run the paper's four surveillance tasks
# (Kariotoglou et al., Sec. V): prints the comparison table and the sensor sweep, writes results
# and pictures to out/surveillance/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3
cmake --build build -j2 --target reach_surveillance_tool reach_cli
./build/surveillance/reach-surveillance table --examples examples/surveillance --out out/surveillance
/usr/bin/python3 surveillance/plot_tasks.py out/surveillance
