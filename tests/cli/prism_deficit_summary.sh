#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# An unbounded property on a model whose choices sum to less than 1 (within the tolerance):
# the warning is on stderr and in summary.json; with --normalize there is none (issue 30).
#   prism_deficit_summary.sh REACH SOURCE_DIR WORK_DIR
set -euo pipefail
reach=$1 src=$2 work=$3
fx="$src/tests/interchange/fixtures"
rm -rf "$work" && mkdir -p "$work"
"$reach" solve --prism "$fx/leaky.tra" "$fx/leaky.lab" --property 'Pmax=? [ G "safe" ]' \
  -q -o "$work/kept" 2> "$work/kept.err"
grep -q 'warning: 3 choices sum to less than 1' "$work/kept.err" ||
  { echo "FAIL: no warning on stderr:"; cat "$work/kept.err"; exit 1; }
grep -q '"warnings"' "$work/kept/summary.json" ||
  { echo "FAIL: no warning in summary.json"; exit 1; }
grep -q -- '--normalize' "$work/kept/summary.json" ||
  { echo "FAIL: summary.json does not suggest --normalize"; exit 1; }
"$reach" solve --prism "$fx/leaky.tra" "$fx/leaky.lab" --property 'Pmax=? [ G "safe" ]' \
  --normalize -q -o "$work/normalized" 2> "$work/normalized.err"
if grep -q warning "$work/normalized.err" "$work/normalized/summary.json"; then
  echo "FAIL: a warning after --normalize"; exit 1
fi
# A bounded property: the deficit costs at most N * 1e-7, no warning.
"$reach" solve --prism "$fx/leaky.tra" "$fx/leaky.lab" --property 'Pmax=? [ G<=5 "safe" ]' \
  -q 2> "$work/bounded.err"
if grep -q warning "$work/bounded.err"; then echo "FAIL: a warning for a bounded property"; exit 1; fi
echo ok
