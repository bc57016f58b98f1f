#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# PRISM headers that claim 10^9 states or transitions over a one-line body are refused with
# file:line (exit 3) under a 1 GiB address-space limit: nothing is allocated from the header's
# counts (issue 30: it allocated 8 GB from them, exit 10 under the limit).
#   prism_header_limits.sh REACH WORK_DIR
set -euo pipefail
reach=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
printf '1000000000 1000000000 1000000000\n0 0 0 1\n' > "$work/huge.tra"
printf '1000000000 1 1\n0 0 0 1\n' > "$work/states.tra"
printf '1000000000 1000000000\n0 0 1\n' > "$work/chain.tra"
check() {  # FILE EXPECTED-TEXT
  set +e
  err=$( (ulimit -v 1048576; "$reach" check --prism "$work/$1") 2>&1 >/dev/null)
  code=$?
  set -e
  [ "$code" = 3 ] || { echo "FAIL: $1: exit $code, expected 3: $err"; exit 1; }
  case "$err" in *"$2"*) ;; *) echo "FAIL: $1: '$err' lacks '$2'"; exit 1 ;; esac
}
check huge.tra "huge.tra:1:23: the header declares 1000000000 transitions, but the 8 bytes after it hold at most 1"
check states.tra "states.tra:2: state 1 has no transitions (the header declares 1000000000 states"
check chain.tra "chain.tra:1:12: the header declares 1000000000 transitions, but the 6 bytes after it hold at most 1"
echo ok
