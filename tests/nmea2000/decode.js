// SPDX-License-Identifier: MIT
// NMEA 2000 frames from our sender, decoded by an independent implementation
// (canboatjs, with canboat's PGN database). Usage: node decode.js EMITTER
// The emitter (tests/nmea2000/n2k_emit.cpp) prints candump lines in phases; the
// expectations are the script's inputs: roll 25 deg, pitch -12 deg, yaw 30 deg
// turning at 5 deg/s while referenced.
'use strict';
const { spawnSync } = require('child_process');
const { FromPgn } = require('@canboat/canboatjs');

const emitter = process.argv[2];
let failures = 0;
const fail = (m) => { failures++; console.log('FAIL: ' + m); };
const near = (got, want, tol, what) => {
  if (typeof got !== 'number' || Math.abs(got - want) > tol)
    fail(`${what}: ${got}, want ${want} +- ${tol}`);
};
const rad = (deg) => deg * Math.PI / 180;

const run = spawnSync(emitter, []);
if (run.status !== 0) { console.log('emitter failed: ' + run.stderr); process.exit(1); }

const parser = new FromPgn({ returnNulls: true });
parser.on('error', (pgn, e) => fail(`canboatjs error on ${JSON.stringify(pgn)}: ${e}`));
const phases = {};
let phase = null;
let order = [];
for (const line of run.stdout.toString().split('\n')) {
  if (line.startsWith('# ')) { phase = line.slice(2); phases[phase] = []; continue; }
  if (!line) continue;
  const m = parser.parseString(line);
  order.push(m ? m.pgn : null);
  if (m) phases[phase].push(m);
}
const of = (ph, pgn) => (phases[ph] || []).filter((m) => m.pgn === pgn);

// Address claim first, with our NAME's fields as canboat names them.
if (order[0] !== 60928) fail(`first frame is PGN ${order[0]}, want the address claim 60928`);
const claim = of('claim', 60928)[0];
if (!claim) fail('no address claim');
else {
  const f = claim.fields;
  if (f.uniqueNumber !== 12345) fail(`claim uniqueNumber ${f.uniqueNumber}`);
  if (f.deviceClass !== 'Navigation') fail(`claim deviceClass ${f.deviceClass}`);
  // canboatjs leaves the class-dependent function code as a number (canboat: 60/140
  // "Ownship Attitude").
  if (f.deviceFunction !== 140) fail(`claim deviceFunction ${f.deviceFunction}`);
  if (f.industryGroup !== 'Marine Industry') fail(`claim industryGroup ${f.industryGroup}`);
  if (f.arbitraryAddressCapable !== 'Yes') fail(`claim arbitraryAddressCapable ${f.arbitraryAddressCapable}`);
  if (claim.src !== 0xE3) fail(`claim from ${claim.src}`);
}
// Heartbeat once claimed: 60 s interval, operational.
const hb = of('claim', 126993)[0];
if (!hb) fail('no heartbeat after the claim stood');
else {
  // 60000 ms. canboat's database has the field in ms since d6afb2a (2026-06-29, #696);
  // canboatjs's (ts-pgns 1.11.18, database 6.2.0) still at 0.01 s, so it reads the same
  // raw 60000 as 600 s ("00:10:00"): the raw value is what is checked.
  const [h, mi, se] = String(hb.fields.dataTransmitOffset).split(':').map(Number);
  near((h * 3600 + mi * 60 + se) / 0.01, 60000, 1e-6, 'heartbeat interval raw (1 ms/bit)');
  if (hb.fields.equipmentStatus !== 'Operational') fail(`heartbeat status ${hb.fields.equipmentStatus}`);
}

// Unreferenced: 10 Hz attitude without yaw, ROT 0, no vessel heading.
let att = of('unref', 127257);
if (att.length !== 10) fail(`unref: ${att.length} Attitude frames in 1 s, want 10`);
for (const a of att) {
  near(a.fields.roll, rad(25), 1e-4, 'unref roll');
  near(a.fields.pitch, rad(-12), 1e-4, 'unref pitch');
  if (a.fields.yaw !== null && a.fields.yaw !== undefined) fail(`unref yaw ${a.fields.yaw}, want not available`);
}
for (const r of of('unref', 127251)) near(r.fields.rate, 0, 3.2e-8, 'unref rate of turn');
if (of('unref', 127250).length !== 0) fail('unref: Vessel Heading sent while yaw is unreferenced');

// Referenced: yaw, the heading's rate, the heading (magnetic), one SID per sample.
att = of('ref', 127257);
const rot = of('ref', 127251);
const hdg = of('ref', 127250);
if (att.length !== 10 || rot.length !== 10 || hdg.length !== 10)
  fail(`ref: ${att.length} Attitude, ${rot.length} Rate of Turn, ${hdg.length} Vessel Heading in 1 s, want 10 each`);
for (const a of att) {
  near(a.fields.yaw, rad(30), 1e-4, 'ref yaw');
  near(a.fields.roll, rad(25), 1e-4, 'ref roll');
  near(a.fields.pitch, rad(-12), 1e-4, 'ref pitch');
}
for (const r of rot) near(r.fields.rate, rad(5), 1e-6, 'ref rate of turn rad/s');
for (const h of hdg) {
  near(h.fields.heading, rad(30), 1e-4, 'ref heading');
  if (h.fields.reference !== 'Magnetic') fail(`ref heading reference ${h.fields.reference}`);
}
for (let i = 0; i < Math.min(att.length, rot.length); i++)
  if (att[i].fields.sid !== rot[i].fields.sid) fail(`SIDs differ: ${att[i].fields.sid} ${rot[i].fields.sid}`);

// Stale: every field not available, no heading.
const stale = of('stale', 127257);
if (stale.length !== 5) fail(`stale: ${stale.length} Attitude frames in 0.5 s, want 5`);
for (const a of stale)
  for (const k of ['yaw', 'pitch', 'roll'])
    if (a.fields[k] !== null && a.fields[k] !== undefined) fail(`stale ${k} ${a.fields[k]}, want not available`);
for (const r of of('stale', 127251))
  if (r.fields.rate !== null && r.fields.rate !== undefined) fail(`stale rate ${r.fields.rate}`);
if (of('stale', 127250).length !== 0) fail('stale: Vessel Heading sent');

// ISO Requests: Product Information (fast packet, reassembled by canboatjs) and the claim.
const pi = of('request', 126996)[0];
if (!pi) fail('no Product Information answered');
else {
  const f = pi.fields;
  if (f.modelId !== 'attituded') fail(`modelId ${JSON.stringify(f.modelId)}`);
  if (f.softwareVersionCode !== '0.1.0') fail(`softwareVersionCode ${JSON.stringify(f.softwareVersionCode)}`);
  near(f.nmea2000Version, 2.1, 1e-9, 'nmea2000Version');
}
if (of('request', 60928).length !== 1) fail('the request for the address claim was not answered');

const total = Object.values(phases).reduce((n, p) => n + p.length, 0);
console.log(`${total} messages decoded by canboatjs, ${failures} failures`);
process.exit(failures ? 1 : 0);
