#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Cross-checks libreach against PRISM or Storm, where one of them is on PATH: every example and
# every imported fixture is exported (reach export), the tool computes the exported property, and
# its value at the initial state must equal libreach's V_0 within 1e-9. With neither tool
# installed it says so and exits 0 (docs/interchange.md says how to get them).
#   bash scripts/crosscheck-prism.sh [BUILD_DIR]      (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
reach="$build/libreach/cli/reach"
tool=""
if command -v prism >/dev/null 2>&1; then tool=prism; elif command -v storm >/dev/null 2>&1; then tool=storm; fi
if [ -z "$tool" ]; then
  echo "crosscheck: neither prism nor storm is on PATH; nothing to compare (docs/interchange.md: getting PRISM or Storm)"
  exit 0
fi
[ -x "$reach" ] || { echo "crosscheck: $reach not built" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
checked=0

# Runs the tool on PREFIX.{tra,lab} and PROPERTY; prints its value at the initial state.
tool_value() {
  local prefix=$1 property=$2 out
  if [ "$tool" = prism ]; then
    printf '%s\n' "$property" > "$prefix.check.props"
    out=$(prism -importtrans "$prefix.tra" -importlabels "$prefix.lab" -mdp -explicit \
                -javamaxmem 8g "$prefix.check.props" 2>&1) || { echo "$out" >&2; return 1; }
    sed -n 's/^Result: \([-0-9.eE+]*\).*/\1/p' <<< "$out" | tail -1
  else
    out=$(storm --explicit "$prefix.tra" "$prefix.lab" --prop "$property" \
                --exportresult "$prefix.result.json" 2>&1) || { echo "$out" >&2; return 1; }
    /usr/bin/python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); print(repr(float(r[0] if isinstance(r, list) else r)))' \
      "$prefix.result.json" 2>/dev/null || sed -n 's/^Result (for initial states): \([-0-9.eE+]*\).*/\1/p' <<< "$out"
  fi
}

compare() {  # NAME OURS THEIRS
  local verdict
  verdict=$(/usr/bin/python3 -c 'import sys; a, b = float(sys.argv[1]), float(sys.argv[2]); print("ok" if abs(a - b) <= 1e-9 else "DIFFERS")' "$2" "$3")
  printf '%-40s libreach %-22s %s %-22s %s\n' "$1" "$2" "$tool" "$3" "$verdict"
  checked=$((checked + 1))
  [ "$verdict" = ok ] || failures=$((failures + 1))
}

# The examples: export with the first report state as the initial state.
for spec in examples/explicit/*.json examples/grid/*.json examples/surveillance/*.json; do
  name=$(basename "$spec" .json)
  "$reach" solve "$spec" -q -o "$work/$name.out" 2>/dev/null || { echo "skip $name (does not solve)"; continue; }
  read -r index ours < <(/usr/bin/python3 -c 'import json,sys; s=json.load(open(sys.argv[1]))["initial_states"]; print(s[0]["index"], repr(s[0]["V0"])) if s else print(0, "nan")' "$work/$name.out/summary.json")
  [ "$ours" != nan ] || { echo "skip $name (no report state)"; continue; }
  out=$("$reach" export "$spec" -o "$work/$name" --initial-state "$index")
  property=$(sed -n 's/^property: //p' <<< "$out")
  compare "$name" "$ours" "$(tool_value "$work/$name" "$property")"
done
# The hand-made fixtures and their properties.
while read -r fixture property; do
  ours=$("$reach" solve --prism "tests/interchange/fixtures/$fixture.tra" "tests/interchange/fixtures/$fixture.lab" \
         --property "$property" | sed -n 's/^V_0([^)]*) = \([0-9.]*\).*/\1/p' | head -1)
  compare "$fixture $property" "$ours" "$(tool_value "tests/interchange/fixtures/$fixture" "$property")"
done <<'PROPS'
tiny Pmax=? [ "safe" U<=9 "target" ]
tiny Pmin=? [ F<=9 "target" ]
tiny Pmax=? [ F<=9 "target" ]
tiny Pmax=? [ "safe" U "target" ]
tiny Pmin=? [ "safe" U "target" ]
tiny Pmin=? [ F "target" ]
PROPS
echo "crosscheck with $tool: $checked compared, $failures differ"
[ "$failures" -eq 0 ]
