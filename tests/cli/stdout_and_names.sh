#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Other write paths (issue 30, items 3 and 8): a full stdout is an I/O error (exit 6), not a
# silent exit 0; an -o name of 240 characters works (the staging name does not grow with it);
# a spec whose file and directory names are not UTF-8 still gets its results, with those bytes
# escaped as \xNN in summary.json.
#   stdout_and_names.sh REACH SOURCE_DIR WORK_DIR
set -uo pipefail
reach=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
corridor=$src/examples/explicit/corridor.json
passed=0 failed=0
fail() { echo "FAIL: $*"; failed=$((failed + 1)); }
pass() { passed=$((passed + 1)); }

# stdout on a full device: exit 6 and a message on stderr, for each command that prints.
for args in "solve $corridor" "check $corridor" "describe" "schema"; do
  # shellcheck disable=SC2086
  "$reach" $args >/dev/full 2>err.txt
  code=$?
  if [ "$code" = 6 ] && grep -qF "standard output" err.txt; then pass; else
    fail "reach $args >/dev/full: exit $code: $(cat err.txt)"
  fi
done

# A 240-character -o name, written and then replaced.
long=$(printf 'r%.0s' $(seq 240))
for run in 1 2; do
  if "$reach" solve "$corridor" -q -o "$long" 2>err.txt && [ -f "$long/values.npy" ]; then pass; else
    fail "run $run: -o with a 240-character name: $(cat err.txt)"
  fi
done

# A spec in a directory named d<0xff>, in a file named s<0xff>.json, into out<0xff>.
dir=$(printf 'd\xff') file=$(printf 's\xff.json') out=$(printf 'out\xff')
mkdir "$dir" && cp "$corridor" "$dir/$file"
if "$reach" solve "$dir/$file" -q -o "$out" 2>err.txt; then pass; else
  fail "solve of a spec named with byte 0xff: exit $?: $(cat err.txt)"
fi
if python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1], encoding="utf-8"))  # strict UTF-8
assert s["spec_file"].endswith("d\\xff/s\\xff.json"), s["spec_file"]
assert s["provenance"]["spec_file"] == s["spec_file"]
assert "/spec_file" in s["escaped_strings"]["fields"], s["escaped_strings"]
assert abs(s["initial_states"][0]["V0"] - 0.49) < 1e-12  # by hand: 0.7 * 0.7
PY
then pass; else fail "summary.json of the 0xff spec"; fi
[ -f "$out/values.npy" ] && pass || fail "no values.npy for the 0xff spec"

echo "$passed passed, $failed failed"
[ "$failed" = 0 ]
