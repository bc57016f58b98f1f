// SPDX-License-Identifier: Apache-2.0
// An independent ONVIF client, npm onvif@0.8.3 (agsh/onvif), against the project's ONVIF PTZ
// simulator (reach-ptz serve onvif): connect, GetNodes, GetStatus, AbsoluteMove, GetStatus at
// the new position, Stop, and a wrong password refused. Run by tests/devices/onvif_npm.sh.
//   node onvif_npm_client.js HOST PORT USER PASSWORD
'use strict';
const { Cam } = require('onvif');
const [host, port, user, password] = process.argv.slice(2);
const profileToken = 'profile0';

function fail(what, err) {
  console.error(`onvif npm client: ${what}: ${err && err.message ? err.message : err}`);
  process.exit(1);
}
const call = (cam, method, ...args) =>
  new Promise((resolve, reject) =>
    cam[method](...args, (err, result) => (err ? reject(err) : resolve(result))));
const connect = (options) =>
  new Promise((resolve, reject) => {
    const cam = new Cam(options, (err) => (err ? reject(err) : resolve(cam)));
  });
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

(async () => {
  // preserveAddress: never follow an XAddr to another host (the simulator's are loopback anyway).
  const base = { hostname: host, port: Number(port), username: user, preserveAddress: true, timeout: 5000 };
  const cam = await connect({ ...base, password }).catch((e) => fail('connect', e));
  const nodes = await call(cam, 'getNodes').catch((e) => fail('GetNodes', e));
  const nodeTokens = Object.keys(nodes);
  if (!nodeTokens.includes('node0')) fail('GetNodes', `expected node0, got ${nodeTokens}`);
  const before = await call(cam, 'getStatus', { profileToken }).catch((e) => fail('GetStatus', e));
  console.log(JSON.stringify({ step: 'status', position: before.position }));
  const target = { x: 0.25, y: -0.5, zoom: 0.5 };
  await call(cam, 'absoluteMove', { profileToken, ...target }).catch((e) => fail('AbsoluteMove', e));
  let after = null;
  for (let i = 0; i < 60; i++) {
    await sleep(100);
    after = await call(cam, 'getStatus', { profileToken }).catch((e) => fail('GetStatus', e));
    const p = after.position;
    if (Math.abs(p.x - target.x) < 1e-6 && Math.abs(p.y - target.y) < 1e-6 && Math.abs(p.zoom - target.zoom) < 1e-6) break;
  }
  const p = after.position;
  if (Math.abs(p.x - target.x) > 1e-6 || Math.abs(p.y - target.y) > 1e-6)
    fail('AbsoluteMove', `the camera is at ${JSON.stringify(p)}, not at ${JSON.stringify(target)}`);
  console.log(JSON.stringify({ step: 'moved', position: p }));
  await call(cam, 'stop', { profileToken, panTilt: true, zoom: true }).catch((e) => fail('Stop', e));
  // A wrong password: the camera refuses (connect or the first authenticated call fails).
  let refused = false;
  try {
    const bad = await connect({ ...base, password: password + 'x' });
    await call(bad, 'getStatus', { profileToken });
  } catch (e) {
    refused = /NotAuthorized|not authorized|sender is not authorized/i.test(String(e.message || e));
    console.log(JSON.stringify({ step: 'wrong password', error: String(e.message || e).slice(0, 120) }));
  }
  if (!refused) fail('wrong password', 'was not refused with ter:NotAuthorized');
  console.log('onvif npm client: ok');
})().catch((e) => fail('unexpected', e));
