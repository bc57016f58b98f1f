#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The ONVIF simulator driven first by an independent client, npm onvif@0.8.3 (installed here,
# pinned), then by the C++ client through reach-ptz; loopback only.
#   bash tests/devices/onvif_npm.sh REACH_PTZ NPM_DIR
set -euo pipefail
ptz=$1
npm_dir=$2
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$npm_dir"
if [ ! -f "$npm_dir/node_modules/onvif/package.json" ] ||
   ! grep -q '"version": "0.8.3"' "$npm_dir/node_modules/onvif/package.json"; then
  (cd "$npm_dir" && npm install --no-audit --no-fund --loglevel=error onvif@0.8.3)
fi
tmp=$(mktemp -d)
pid=
cleanup() { [ -n "$pid" ] && kill "$pid" 2>/dev/null; wait 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT
printf 'correct horse' > "$tmp/pw"
chmod 600 "$tmp/pw"
"$ptz" serve onvif --listen 127.0.0.1:0 --user admin --password-file "$tmp/pw" > "$tmp/url" 2> "$tmp/err" &
pid=$!
for _ in $(seq 100); do [ -s "$tmp/url" ] && break; sleep 0.05; done
url=$(head -1 "$tmp/url")
port=${url##*:}
port=${port%%/*}
echo "simulator at $url"
NODE_PATH="$npm_dir/node_modules" node "$here/onvif_npm_client.js" 127.0.0.1 "$port" admin 'correct horse'

# The C++ client on the same simulator, as a person at a camera would use it.
export REACH_ONVIF_USER=admin REACH_ONVIF_PASSWORD_FILE="$tmp/pw"
"$ptz" status "onvif://127.0.0.1:$port" | tee "$tmp/status"
grep -q '"pan":0.78539816' "$tmp/status"  # generic x = 0.25 is pan pi/4 under the default calibration
"$ptz" move "onvif://127.0.0.1:$port" --pan -30 --tilt 40 > /dev/null

"$ptz" status "onvif://127.0.0.1:$port" | tee "$tmp/status"
grep -q '"pan_deg":-30.0,' "$tmp/status"
"$ptz" stop "onvif://127.0.0.1:$port"
# A wrong password is refused with exit code 8 (device error) and never moves the camera.
printf 'battery staple' > "$tmp/bad"
chmod 600 "$tmp/bad"
set +e
REACH_ONVIF_PASSWORD_FILE="$tmp/bad" "$ptz" move "onvif://127.0.0.1:$port" --pan 10 --tilt 40 2> "$tmp/refused"
code=$?
set -e
cat "$tmp/refused"
[ "$code" = 8 ] && grep -q 'ter:NotAuthorized' "$tmp/refused"
"$ptz" status "onvif://127.0.0.1:$port" | grep -q '"pan_deg":-30.0,'
# A world-readable password file is refused before anything is sent.
chmod 644 "$tmp/bad"
set +e
REACH_ONVIF_PASSWORD_FILE="$tmp/bad" "$ptz" status "onvif://127.0.0.1:$port" 2> "$tmp/perm"
code=$?
set -e
[ "$code" = 8 ] && grep -q 'chmod 600' "$tmp/perm"
echo "onvif: npm client and C++ client ok"
