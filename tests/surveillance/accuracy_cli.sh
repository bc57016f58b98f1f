#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# reach-surveillance accuracy, as a user runs it: the rows it prints, and a row that compares the
# reference with itself (the same samples and seed) must show differences of exactly 0.
set -euo pipefail
tool=$1 src=$2
out=$("$tool" accuracy --examples "$src/examples/surveillance" --samples 1000 --reference 1000 \
  --sequence pseudo sobol --seeds 1000 7 --density 32)
echo "$out"
fail() { echo "FAIL: $1" >&2; exit 1; }
# Seed 1000 + 1000 samples is the reference's own seed: every difference is 0.
for task in acquire_1 track_1 track_1_acquire_2 track_1_and_2; do
  echo "$out" | grep -Eq "^$task +M=1000/1000 +0\.00000 +0\.00000 +0\.00000 " ||
    fail "$task: the reference against itself is not 0"
  echo "$out" | grep -Eq "^$task +M=1000/7 " || fail "$task: no row for seed 7"
  echo "$out" | grep -Eq "^$task +Q=1000/7 " || fail "$task: no Sobol row"
  echo "$out" | grep -Eq "^$task +B=32 " || fail "$task: no density row"
done
# Another seed differs somewhere (the rows are measurements, not copies of the reference).
echo "$out" | grep -E "M=1000/7 " | grep -Evq " 0\.00000 +0\.00000 +0\.00000 " ||
  fail "seed 7 gives the reference's marginals"
# Bad options are refused with exit code 2.
set +e
"$tool" accuracy --density 4 >/dev/null 2>&1
[ $? -eq 2 ] || fail "--density 4 (below 8 bins) was accepted"
"$tool" accuracy --sequence quasi >/dev/null 2>&1
[ $? -eq 2 ] || fail "--sequence quasi was accepted"
echo "accuracy CLI: ok"
