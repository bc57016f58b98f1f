#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Builds the benchmarks (Release) and prints the table of docs/performance.md: for every row the
# median time, throughput, peak memory of its process and the ratio to its reference measured
# in the same run. Never part of the tests. Takes 5 to 10 minutes on the project machine.
#
#   bash scripts/bench.sh [--repetitions N] [--skip GROUP] ...   (arguments go to bench/run_bench.py)
#
# The table is also written to out/bench/bench.json.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DREACH_WERROR=ON -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
cmake --build build -j2 --target reach_cli reach_bench reach_kernel_bench reach_bounds_bench >/dev/null
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(free -g | awk '/Mem:/ {print $2}') GiB"
/usr/bin/python3 bench/run_bench.py build --json out/bench/bench.json "$@"
