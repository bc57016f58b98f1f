#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The result directory rule (issue 30, item 1). reach replaces an existing directory only when
# its .reach-result marker (written by reach) names every entry in it; otherwise the run exits 6
# naming the directory and the entries reach did not write, before solving and before anything
# is deleted. A spec's own output.directory must lie inside the current directory unless the
# command line says --allow-output-outside (exit 3 otherwise); -o is the user's own choice.
#   output_directory_rule.sh REACH SOURCE_DIR WORK_DIR
set -uo pipefail
reach=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
corridor=$src/examples/explicit/corridor.json
outside=$(dirname "$work")/outside-$$
passed=0 failed=0
fail() { echo "FAIL: $*"; failed=$((failed + 1)); }
# expect CODE TEXT COMMAND...: the exit code is CODE and stderr contains TEXT.
expect() {
  local want=$1 text=$2
  shift 2
  "$@" >/dev/null 2>err.txt
  local code=$?
  if [ "$code" != "$want" ]; then
    fail "$*: exit $code, expected $want: $(cat err.txt)"
  elif [ -n "$text" ] && ! grep -qF -- "$text" err.txt; then
    fail "$*: stderr lacks '$text': $(cat err.txt)"
  else
    passed=$((passed + 1))
  fi
}
kept() { [ -e "$1" ] && passed=$((passed + 1)) || fail "$1 was deleted"; }

# A user's folder with an empty summary.json is not a result directory.
mkdir -p thesis/Documents && : > thesis/summary.json && echo precious > thesis/Documents/thesis.tex
expect 6 "reach did not write: Documents" "$reach" solve "$corridor" -q -o thesis
kept thesis/Documents/thesis.tex
# Nor is a folder holding a directory named summary.json.
mkdir -p sdir/summary.json && echo keep > sdir/summary.json/keep
expect 6 "summary.json" "$reach" solve "$corridor" -q -o sdir
kept sdir/summary.json/keep
# The spec being solved is not in the marker: `reach solve res/spec.json -o res` keeps it.
mkdir res && cp "$corridor" res/spec.json
expect 6 "reach did not write: spec.json" "$reach" solve res/spec.json -q -o res
kept res/spec.json
# A complete result of an older reach (no marker) is not replaced either.
"$reach" solve "$corridor" -q -o fresh || fail "solve -o fresh"
mkdir older && cp fresh/summary.json fresh/values.npy fresh/policy.npy older/
expect 6 "no .reach-result" "$reach" solve "$corridor" -q -o older
kept older/values.npy
# reach's own result is replaced; once a user adds a file to it, it is not.
expect 0 "" "$reach" solve "$corridor" -q -o fresh
echo mine > fresh/notes.txt
expect 6 "reach did not write: notes.txt" "$reach" solve "$corridor" -q -o fresh
kept fresh/notes.txt
# An empty directory is replaced.
mkdir empty
expect 0 "" "$reach" solve "$corridor" -q -o empty
kept empty/values.npy

# A spec's output.directory outside the current directory: absolute, `..`, a symlink out.
spec_with() {
  python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); s["output"]={"directory": sys.argv[2]}; json.dump(s, open(sys.argv[3], "w"))' \
    "$corridor" "$1" "$2"
}
mkdir -p "$outside" && ln -s "$outside" link
spec_with "$outside/abs" abs.json
spec_with "../outside-$$/up" up.json
spec_with "link/sym" sym.json
spec_with "sub/inside" inside.json
for s in abs up sym; do
  expect 3 "at /output/directory" "$reach" solve $s.json -q
  [ -e "$outside/$s" ] && fail "$s.json wrote $outside/$s" || passed=$((passed + 1))
done
expect 3 "--allow-output-outside" "$reach" solve abs.json -q
expect 0 "" "$reach" solve inside.json -q
kept sub/inside/values.npy
expect 0 "" "$reach" solve abs.json -q --allow-output-outside
kept "$outside/abs/values.npy"
# -o typed by the user may point anywhere (still under the marker rule).
expect 0 "" "$reach" solve "$corridor" -q -o "$outside/typed"
kept "$outside/typed/values.npy"

# Refused before solving: a run of some seconds (2 x 10^5 cells, N = 80) refused at once.
cat > big.json <<'JSON'
{"name": "big", "model": {"type": "grid", "state": [{"name": "x", "lo": 0, "hi": 1, "cells": 200000}],
  "dynamics": {"type": "affine", "A": [[1]], "c": [0.00001], "noise": {"type": "none"}}},
 "objective": {"type": "reach", "optimize": "max", "horizon": 80,
               "target": {"type": "box", "bounds": {"x": [0.9, 1]}}},
 "output": {"directory": "thesis"}}
JSON
t0=$(date +%s%N)
expect 6 "refusing to replace" "$reach" solve big.json -q -o thesis
t1=$(date +%s%N)
expect 6 "refusing to replace" "$reach" solve big.json -q
t2=$(date +%s%N)
"$reach" solve big.json -q -o bigout || fail "big solve"
t3=$(date +%s%N)
kept thesis/Documents/thesis.tex
rm -rf "$outside"
echo "times: refused -o in $(((t1 - t0) / 1000000)) ms, refused output.directory in $(((t2 - t1) / 1000000)) ms, the solve takes $(((t3 - t2) / 1000000)) ms"
echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
