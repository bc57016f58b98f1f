#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Issue 30, items 5 and 17: a truncated plugin library, by --plugin or on REACH_PLUGIN_PATH, is
# refused with exit 7 naming the file (it was SIGBUS, exit 135); a spec's plugin name with '/'
# or '..' is refused before a file is looked up (it loaded DIR/reach-plugin-x/../ctor.so).
#   plugin_truncated_and_names.sh REACH PLUGIN_SO SOURCE_DIR WORK_DIR
set -euo pipefail
reach=$1 plugin=$2 src=$3 work=$4
rm -rf "$work" && mkdir -p "$work/path" "$work/path/reach-plugin-x"
so="$work/path/reach-plugin-example.so"
head -c $(( $(stat -c %s "$plugin") / 4 )) "$plugin" > "$so"

expect() {  # expect CODE TEXT COMMAND...: exit code CODE and TEXT in stderr
  local code=$1 text=$2; shift 2
  set +e
  "$@" > "$work/out" 2> "$work/err"
  local got=$?
  set -e
  [ "$got" = "$code" ] || { echo "FAIL: $* exited $got, expected $code"; cat "$work/err"; exit 1; }
  grep -qF -- "$text" "$work/err" || { echo "FAIL: $* stderr lacks '$text'"; cat "$work/err"; exit 1; }
}

expect 7 "cannot load plugin $so: truncated" "$reach" --plugin "$so" describe
expect 7 "cannot load plugin $so: truncated" \
  env REACH_PLUGIN_PATH="$work/path" "$reach" check "$src/plugins/example/example.json"

# DIR/reach-plugin-x/../ctor.so is DIR/ctor.so, a real plugin: the old loader loaded it.
cp "$plugin" "$work/path/ctor.so"
sed 's/"plugin": *"example"/"plugin": "x\/..\/ctor"/' "$src/plugins/example/example.json" \
  > "$work/ctor.json"
grep -q 'x/../ctor' "$work/ctor.json" || { echo "FAIL: the spec was not rewritten"; exit 1; }
expect 7 "invalid plugin name 'x/../ctor'" \
  env REACH_PLUGIN_PATH="$work/path" "$reach" check "$work/ctor.json"
echo "ok"
