#!/usr/bin/env bash
# Install dependencies, build with warnings as errors, and run the whole test suite; then the
# same tests under AddressSanitizer + UndefinedBehaviorSanitizer; then build a consumer project
# against the installed package, and the example plugin built out of tree against it and run by
# the installed reach; then a 60-second fuzzing run of the spec path (clang, libFuzzer, ASan +
# UBSan; scripts/fuzz.sh). Set REACH_SKIP_SANITIZE=1 to skip the sanitizer pass and the fuzzing.
# (The sanitizer pass leaves out the tests labelled heavy: a 10^8-nonzero kernel.)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=2
log=$(mktemp)
passed=0
# Runs ctest, keeping its output, and adds its count of passed tests to the total.
run_ctest() {
  ctest "$@" 2>&1 | tee "$log"
  local n
  n=$(sed -n 's/^100% tests passed, 0 tests failed out of \([0-9]*\)$/\1/p' "$log")
  [ -n "$n" ] || { echo "ctest did not report success" >&2; exit 1; }
  passed=$((passed + n))
}

echo "== release build, -Werror =="
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DREACH_WERROR=ON
cmake --build build -j"$jobs"
run_ctest --test-dir build -j"$jobs" --output-on-failure

if [ "${REACH_SKIP_SANITIZE:-0}" != 1 ]; then
  echo "== ASan + UBSan build =="
  cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DREACH_WERROR=ON -DREACH_SANITIZE=ON -DREACH_BUILD_BENCH=OFF
  cmake --build build-sanitize -j"$jobs"
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    run_ctest --test-dir build-sanitize -j"$jobs" --output-on-failure -LE heavy
fi

echo "== consumer project against the installed package =="
prefix=$(mktemp -d)
cmake --install build --prefix "$prefix" >/dev/null
cmake -S tests/consumer -B build-consumer -DCMAKE_PREFIX_PATH="$prefix" -DREACH_WERROR=ON
cmake --build build-consumer -j"$jobs"
./build-consumer/consumer
passed=$((passed + 1))

echo "== out-of-tree plugin against the installed package =="
rm -rf build-example-plugin
cmake -S plugins/example -B build-example-plugin -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_CXX_FLAGS="-Werror"
cmake --build build-example-plugin -j"$jobs"
# The installed reach finds the plugin through REACH_PLUGIN_PATH; the values are by hand
# (plugins/example/example.json: 1.5 / 6.25 and 2.25 / 6.25).
out=$(REACH_PLUGIN_PATH="$PWD/build-example-plugin" "$prefix/bin/reach" solve plugins/example/example.json)
echo "$out"
grep -q "V_0((x = 0.5)) = 0.2400000000   mu_0 = right" <<< "$out"
grep -q "V_0((x = 1.5)) = 0.3600000000" <<< "$out"
# The installed surveillance plugin is found in <prefix>/lib/reach/plugins with no path set
# (summary.json records which file was loaded).
env -u REACH_PLUGIN_PATH "$prefix/bin/reach" solve examples/surveillance/acquire_1.json -q \
    -o "$prefix/acquire_1"
grep -q "\"path\": \"$prefix/lib/reach/plugins/reach-plugin-surveillance.so\"" \
    "$prefix/acquire_1/summary.json"
echo "installed reach: example plugin 0.24 / 0.36, surveillance plugin from $prefix/lib/reach/plugins"
passed=$((passed + 1))
rm -rf "$prefix" "$log"

if [ "${REACH_SKIP_SANITIZE:-0}" != 1 ]; then
  echo "== fuzzing the spec path for 60 s (scripts/fuzz.sh) =="
  bash scripts/fuzz.sh 60
  passed=$((passed + 1))
fi
echo "total: $passed passed, 0 failed"
