#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Builds the libFuzzer targets with clang under ASan + UBSan and runs the spec target for
# SECONDS (default 60), then the model-file target (tests/fuzz/fuzz_explicit.cpp) for a third
# as long, then the camera protocols (tests/fuzz/fuzz_devices.cpp) for a quarter. The spec target starts from a seed corpus of every example and every malformed spec in
# tests/spec_errors/. Exits non-zero if the fuzzer finds a crash, a leak, a sanitizer report, an
# escaped exception or a timeout; the input is left in build-fuzz/findings/ to be turned into a
# regression fixture (tests/fuzz/regressions/, replayed by the tests).
#   bash scripts/fuzz.sh [SECONDS] [extra libFuzzer flags...]
# The corpus grows in build-fuzz/corpus/ across runs. REACH_FUZZ_BUILD_DIR=DIR uses another
# build tree configured with -DREACH_FUZZ=ON instead of build-fuzz/ (scripts/test.sh passes its
# sanitizer build, which is one: the library is then compiled once for both).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
build=${REACH_FUZZ_BUILD_DIR:-build-fuzz}
if ! grep -q '^REACH_FUZZ:BOOL=ON$' "$build/CMakeCache.txt" 2>/dev/null; then
  CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DREACH_FUZZ=ON \
    -DREACH_BUILD_TESTS=OFF -DREACH_BUILD_CLI=OFF -DREACH_BUILD_BENCH=OFF >/dev/null
fi
# The camera target needs the device code (not in a -DREACH_WITH_DEVICES=OFF build).
devices=1
grep -Eq '^REACH_(WITH_DEVICES|BUILD_SURVEILLANCE):BOOL=OFF$' "$build/CMakeCache.txt" && devices=0
cmake --build "$build" -j2 --target fuzz_spec fuzz_explicit
[ "$devices" = 0 ] || cmake --build "$build" -j2 --target fuzz_devices
mkdir -p "$build"/corpus "$build"/seeds "$build"/findings
find examples plugins/example tests/spec_errors tests/fuzz/regressions -name '*.json' \
  -exec cp {} "$build"/seeds/ \; 2>/dev/null || true
# A dictionary of the spec's keys and type names, taken from the generated schema.
{
  grep -o '"[a-z_][a-z0-9_]*"' docs/schema/reach-spec.schema.json | sort -u
  printf '"{"\n"}"\n"["\n"]"\n":"\n","\n"true"\n"false"\n"null"\n"1e308"\n"-0"\n'
} > "$build"/spec.dict
ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 \
  "$build"/tests/fuzz/fuzz_spec "$build"/corpus "$build"/seeds \
  -dict="$build"/spec.dict -max_total_time="$seconds" -timeout=20 -rss_limit_mb=4096 \
  -max_len=65536 -artifact_prefix="$build"/findings/ -print_final_stats=1 "$@"

# The model-file readers (PRISM/Storm explicit, Matrix Market, properties) for a third as long,
# seeded with the interchange fixtures: each seed is NAME.tra, then NAME.lab and NAME.sta after
# lines "---" (the target's input format, tests/fuzz/fuzz_explicit.cpp).
mkdir -p "$build"/corpus-explicit "$build"/seeds-explicit
for tra in tests/interchange/fixtures/*.tra tests/interchange/bad/*.tra; do
  base=${tra%.tra}
  {
    cat "$tra"
    if [ -f "$base.lab" ] || [ -f "$base.sta" ]; then printf -- '---\n'; cat "$base.lab" 2>/dev/null || true; fi
    if [ -f "$base.sta" ]; then printf -- '---\n'; cat "$base.sta"; fi
  } > "$build/seeds-explicit/$(basename "$base")"
done
printf 'Pmax=? [ "safe" U<=9 "target" ]\n' > "$build"/seeds-explicit/property
# Earlier findings, already in the target's format (tests/fuzz/explicit_regressions/README.md).
find tests/fuzz/explicit_regressions -type f ! -name '*.expected' ! -name README.md \
  -exec cp {} "$build"/seeds-explicit/ \;
ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 \
  "$build"/tests/fuzz/fuzz_explicit "$build"/corpus-explicit "$build"/seeds-explicit \
  -max_total_time="$(( (seconds + 2) / 3 ))" -timeout=20 -rss_limit_mb=4096 -max_len=16384 \
  -artifact_prefix="$build"/findings/explicit- -print_final_stats=1 "$@"

# The camera protocols (tests/fuzz/fuzz_devices.cpp) for a quarter as long: the Pelco-D stream
# parser, the ONVIF reply parsers, the ONVIF simulator's request handling and the WS-Discovery
# ProbeMatches parser, seeded with the ONVIF captures and the Pelco-D test vectors (the first byte
# of a seed picks the part).
if [ "$devices" = 1 ] && [ -x "$build"/tests/fuzz/fuzz_devices ]; then
  mkdir -p "$build"/corpus-devices "$build"/seeds-devices
  printf '\000\377\001\000\010\000\077\110\377\001\000\113\043\050\227' > "$build"/seeds-devices/pelco
  # Earlier findings (their regression tests are in tests/devices/test_onvif_messages.cpp).
  cp tests/devices/fuzz_findings/* "$build"/seeds-devices/ 2>/dev/null || true
  i=0
  { printf '\003'; cat tests/devices/onvif_captures/Probe.xml; } > "$build"/seeds-devices/probe
  for f in tests/devices/onvif_captures/*; do
    i=$((i + 1))
    { printf '\001'; cat "$f"; } > "$build/seeds-devices/reply$i"
    { printf '\002\n'; cat "$f"; } > "$build/seeds-devices/request$i"
  done
  ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "$build"/tests/fuzz/fuzz_devices "$build"/corpus-devices "$build"/seeds-devices \
    -max_total_time="$(( (seconds + 3) / 4 ))" -timeout=20 -rss_limit_mb=4096 -max_len=65536 \
    -artifact_prefix="$build"/findings/devices- -print_final_stats=1 "$@"
fi
