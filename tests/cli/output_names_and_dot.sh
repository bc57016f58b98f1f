#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Issue 30, second round: result directory names. An -o name with a 256-byte component is an
# I/O error naming the limit (exit 6; it was exit 1, "internal error: filesystem error"); as a
# spec's output.directory it is a spec error saying the name is too long (it said "not inside
# the current directory"). "res/." and "res/./" mean res; "-o ." (the current directory, which
# cannot be replaced by rename) is refused with a message that says so, and reach's own staging
# entries are never listed as entries it did not write.
#   output_names_and_dot.sh REACH SOURCE_DIR WORK_DIR
set -uo pipefail
reach=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
corridor=$src/examples/explicit/corridor.json
passed=0 failed=0
fail() { echo "FAIL: $*"; failed=$((failed + 1)); }
# expect CODE TEXT COMMAND...: the exit code is CODE and stderr contains TEXT (and never names
# a staging entry).
expect() {
  local want=$1 text=$2
  shift 2
  "$@" >/dev/null 2>"$work/err.txt"
  local code=$?
  if [ "$code" != "$want" ]; then
    fail "$*: exit $code, expected $want: $(cat "$work/err.txt")"
  elif [ -n "$text" ] && ! grep -qF -- "$text" "$work/err.txt"; then
    fail "$*: stderr lacks '$text': $(cat "$work/err.txt")"
  elif grep -qF ".reach-staging" "$work/err.txt"; then
    fail "$*: stderr names a staging entry: $(cat "$work/err.txt")"
  else
    passed=$((passed + 1))
  fi
}
kept() { [ -e "$1" ] && passed=$((passed + 1)) || fail "$1 is missing"; }
gone() { [ -e "$1" ] && fail "$1 exists" || passed=$((passed + 1)); }

# 256 bytes: one more than NAME_MAX (255) of Linux file systems.
long=$(printf 'r%.0s' $(seq 256))
expect 6 "is 256 bytes long, more than the 255" "$reach" solve "$corridor" -q -o "$long"
expect 6 "is 256 bytes long" "$reach" solve "$corridor" -q -o "sub/$long/x"
python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); s["output"]={"directory": sys.argv[2]}; json.dump(s, open("long.json", "w"))' \
  "$corridor" "$long"
expect 3 "is 256 bytes long" "$reach" solve long.json -q
grep -qF "not inside the current directory" err.txt && fail "long.json: said 'not inside'" || passed=$((passed + 1))
# 255 bytes is allowed.
expect 0 "" "$reach" solve "$corridor" -q -o "${long:1}"
kept "${long:1}/values.npy"

# res/. and res/./ are res: written, then replaced.
mkdir res1
expect 0 "" "$reach" solve "$corridor" -q -o res1/.
kept res1/values.npy
expect 0 "" "$reach" solve "$corridor" -q -o res1/./
kept res1/.reach-result
expect 0 "" "$reach" solve "$corridor" -q -o ./res1/.
gone res1/res1
# The current directory, as "." or by its path, even when empty: refused, nothing left behind.
mkdir empty && cd empty || exit 1
expect 6 "the current directory" "$reach" solve "$corridor" -q -o .
expect 6 "the current directory" "$reach" solve "$corridor" -q -o ./
expect 6 "the current directory" "$reach" solve "$corridor" -q -o "$work/empty"
expect 6 "the current directory" "$reach" solve "$corridor" -q -o ../empty/.
[ -z "$(ls -A)" ] && passed=$((passed + 1)) || fail "-o . left $(ls -A)"
# A directory that holds the current directory cannot be replaced either.
expect 6 "contains the current directory" "$reach" solve "$corridor" -q -o ..
cd .. || exit 1
kept empty

echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
