#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Imported model files named with bytes that are not UTF-8 load, solve and export (issue 30:
# "[json.exception.type_error.316] invalid UTF-8 byte", exit 1), and FIFOs or devices as model
# files are refused with exit 6 instead of hanging in open() or reading /dev/zero until memory
# runs out.
#   import_odd_files.sh REACH SOURCE_DIR WORK_DIR
set -euo pipefail
reach=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "FAIL: $*"; exit 1; }
# expect CODE TEXT COMMAND...: the exit code and a line of stderr; a hang ends at 60 s (124).
expect() {
  local code=$1 text=$2 got=0
  shift 2
  timeout 60 "$@" > out.txt 2> err.txt || got=$?
  [ "$got" = "$code" ] || { cat err.txt; fail "$* exited $got, expected $code"; }
  grep -qF -- "$text" err.txt || { cat err.txt; fail "$*: stderr lacks '$text'"; }
}
ex=$src/examples/interchange
bad=$'t\xff'
cp "$ex/tiny.tra" "$bad.tra"
cp "$ex/tiny.lab" "$bad.lab"
prop='Pmax=? [ F "target" ]'
"$reach" check --prism "$bad.tra" > /dev/null || fail "check --prism t\\xff.tra"
"$reach" solve --prism "$bad.tra" "$bad.lab" --property "$prop" -q -o $'o\xff' > /dev/null ||
  fail "solve --prism t\\xff.tra -o o\\xff"
[ -s $'o\xff/summary.json' ] || fail "no summary.json"
grep -q '"escaped_strings"' $'o\xff/summary.json' || fail "summary.json does not note the escaped name"
"$reach" export --prism "$bad.tra" "$bad.lab" --property "$prop" -o $'e\xff' > /dev/null ||
  fail "export --prism t\\xff.tra"
for f in tra lab sta props; do [ -s $'e\xff'.$f ] || fail "export wrote no e\\xff.$f"; done
"$reach" export "$src/examples/explicit/corridor.json" --to matrix_market -o k > /dev/null
cp k.mtx $'k\xff.mtx'
"$reach" solve --mm $'k\xff.mtx' k.groups.mtx --labels k.lab --property "$(cat k.props)" -q \
  -o mmo > /dev/null || fail "solve --mm k\\xff.mtx"
# FIFOs and devices.
mkfifo f.tra f.lab
expect 6 "f.tra: it is a FIFO (named pipe), not a regular file" "$reach" check --prism f.tra
expect 6 "f.lab: it is a FIFO" "$reach" check --prism "$ex/tiny.tra" f.lab
expect 6 "f.tra: it is a FIFO" "$reach" check --mm f.tra k.groups.mtx
expect 6 "/dev/zero: it is a character device" \
  "$reach" check --mm /dev/zero /dev/zero --labels "$ex/tiny.lab"
expect 6 "/dev/urandom: it is a character device" "$reach" check --mm k.mtx /dev/urandom
cat > fifo.json <<'JSON'
{"model": {"type": "prism", "transitions": "f.tra"},
 "objective": {"type": "reach", "optimize": "max", "horizon": 0, "target": {"type": "nothing"}}}
JSON
expect 6 "f.tra: it is a FIFO" "$reach" check fifo.json
sed 's/"prism", "transitions": "f.tra"/"matrix_market", "matrix": "\/dev\/zero", "row_groups": "k.groups.mtx"/' \
  fifo.json > zero.json
expect 6 "/dev/zero: it is a character device" "$reach" check zero.json
echo "odd file names and file types: all as expected"
