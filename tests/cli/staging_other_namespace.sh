#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Issue 30, item 2: a run in another PID namespace (a container) writes into a directory that a
# run here writes into too. Its staging directory must survive this run's cleanup of abandoned
# staging directories: the old test kill(pid, 0) saw no such PID here and deleted it. The run in
# the namespace is given a PID that does not exist here (ns_last_pid), and is stopped while its
# staging directory exists, so that the other run's cleanup meets it every time.
#   staging_other_namespace.sh REACH SOURCE_DIR WORK_DIR      (exit 77: no user namespaces)
set -uo pipefail
reach=$1 src=$2 work=$3
unshare -Urpf --mount-proc true 2>/dev/null || { echo "skipped: no unprivileged PID namespaces"; exit 77; }
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
cat > big.json <<'JSON'
{"name": "big", "model": {"type": "grid", "state": [{"name": "x", "lo": 0, "hi": 1, "cells": 200000}],
  "dynamics": {"type": "affine", "A": [[1]], "c": [0.00001], "noise": {"type": "none"}}},
 "objective": {"type": "reach", "optimize": "max", "horizon": 80,
               "target": {"type": "box", "bounds": {"x": [0.9, 1]}}}}
JSON
# A PID that no process here has.
pid=300
while [ -e "/proc/$pid" ]; do pid=$((pid + 1)); done
unshare -Urpf --mount-proc sh -c '
  echo $(($1 - 1)) > /proc/sys/kernel/ns_last_pid 2>/dev/null
  "$2" solve big.json -q -o result & p=$!
  wait $p; echo "exit $? (PID $p in its namespace)" > inner.txt' sh "$pid" "$reach" &
outer=$!
# Wait for the inner run's staging directory, then stop the inner run (by its PID here).
staging=""
for _ in $(seq 6000); do
  staging=$(find . -maxdepth 1 -mindepth 1 -type d -name '.*' | head -1)
  [ -n "$staging" ] && break
  sleep 0.005
done
[ -n "$staging" ] || { echo "FAIL: the run in the namespace made no staging directory"; exit 1; }
echo "the run in the namespace writes through $staging"
read -r sh_pid _ < "/proc/$outer/task/$outer/children"
read -r inner _ < "/proc/$sh_pid/task/$sh_pid/children"
kill -STOP "$inner"
"$reach" solve "$src/examples/explicit/corridor.json" -q -o other || { echo "FAIL: the run here failed"; exit 1; }
failed=0
[ -d "$staging" ] || { echo "FAIL: the run here deleted the other namespace's $staging"; failed=1; }
kill -CONT "$inner"
wait "$outer"
cat inner.txt
grep -q "^exit 0" inner.txt || { echo "FAIL: the run in the namespace failed"; failed=1; }
[ -f result/values.npy ] || { echo "FAIL: the run in the namespace has no values.npy"; failed=1; }
[ "$failed" = 0 ] && echo "1 passed, 0 failed" || echo "0 passed, 1 failed"
exit "$failed"
