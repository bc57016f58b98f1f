#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Issue 30, second round: command-line values that were accepted silently are usage errors
# (exit 2) naming the option and the valid range. Before: --precision 0, -0.3 and nan were
# ignored (the output claimed the default 1e-06), inf said "got null"; --sum-tolerance nan was
# the default; --max-spec-size -1 meant no limit and 2^64 was accepted; simulate --seed -1 became
# 18446744073709551615; export --initial-state -1 and -2 were ignored; -o "" wrote nothing
# (solve) or hidden files .tra, .lab, .sta, .props (export), with exit 0.
#   option_values_refused.sh REACH SOURCE_DIR WORK_DIR
set -uo pipefail
reach=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
corridor=$src/examples/explicit/corridor.json
fx=$src/tests/interchange/fixtures
prism=(--prism "$fx/tiny.tra" "$fx/tiny.lab")
passed=0 failed=0
fail() { echo "FAIL: $*"; failed=$((failed + 1)); }
# expect CODE TEXT COMMAND...: the exit code is CODE and stderr contains TEXT.
expect() {
  local want=$1 text=$2
  shift 2
  "$@" >out.txt 2>err.txt
  local code=$?
  if [ "$code" != "$want" ]; then
    fail "$*: exit $code, expected $want: $(cat err.txt) $(tail -n 3 out.txt)"
  elif [ -n "$text" ] && ! grep -qF -- "$text" err.txt; then
    fail "$*: stderr lacks '$text': $(cat err.txt)"
  else
    passed=$((passed + 1))
  fi
}

ii=(solve "${prism[@]}" --property 'Pmax=? [ F "target" ]' --solver interval_iteration)
for p in 0 -0.3 nan inf -inf 1e-300 0.6; do
  expect 2 "--precision: expected a finite number in [1e-15, 0.5], got $p" "$reach" "${ii[@]}" "--precision=$p"
done
expect 0 "" "$reach" "${ii[@]}" --precision 1e-15
expect 0 "" "$reach" "${ii[@]}" --precision 0.5
for t in nan inf -1 0.6; do
  expect 2 "--sum-tolerance: expected a finite number in [0, 0.5], got $t" \
    "$reach" check "${prism[@]}" "--sum-tolerance=$t"
done
expect 0 "" "$reach" check "${prism[@]}" --sum-tolerance 0
for m in -1 -5 " -1" -1kb; do
  expect 2 "--max-spec-size: must not be negative" "$reach" check "$corridor" "--max-spec-size=$m"
done
# 2^64 (by hand: 18446744073709551615 + 1) and 2^64 - 1 KiB of 1024 bytes both overflow.
for m in 18446744073709551616 99999999999999999999999 18014398509481984kib; do
  expect 2 "--max-spec-size" "$reach" check "$corridor" "--max-spec-size=$m"
done
expect 0 "" "$reach" check "$corridor" --max-spec-size 18446744073709551615
for s in -1 " -1" 18446744073709551616; do
  expect 2 "--seed" "$reach" simulate "$corridor" --episodes 10 "--seed=$s"
done
expect 0 "" "$reach" simulate "$corridor" --episodes 10 --seed 18446744073709551615
grep -qF "seed 18446744073709551615" out.txt && passed=$((passed + 1)) || fail "seed not printed"
for i in -1 -2; do
  expect 2 "--initial-state: must not be negative" "$reach" export "$corridor" -o ex "--initial-state=$i"
done
[ -e ex.tra ] && fail "export --initial-state -1 wrote ex.tra" || passed=$((passed + 1))
expect 0 "" "$reach" export "$corridor" -o ex --initial-state 0
expect 2 "--output: the name is empty" "$reach" solve "$corridor" -o ""
expect 2 "--output: the name is empty" "$reach" export "$corridor" -o ""
[ -z "$(ls -A | grep '^\.')" ] && passed=$((passed + 1)) || fail "hidden files written: $(ls -A)"

echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
