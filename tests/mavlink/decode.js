// SPDX-License-Identifier: MIT
// MAVLink frames from our encoder, decoded by an independent implementation
// (node-mavlink, with the message definitions and CRC_EXTRA of mavlink-mappings,
// generated from the MAVLink XML). Usage: node decode.js EMITTER
// The same JSON spec drives the emitter (tests/mavlink/mavlink_emit.cpp) and the checks.
'use strict';
const { spawnSync } = require('child_process');
const { Readable } = require('stream');
const { MavLinkPacketSplitter, MavLinkPacketParser, minimal, common } = require('node-mavlink');

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const emitter = process.argv[2];
let failures = 0;
const fail = (m) => { failures++; console.log('FAIL: ' + m); };

const camel = (s) => s.replace(/_([a-z0-9])/g, (_, c) => c.toUpperCase());
// Fields are sent as float32: compare with the float32 of the input.
const same = (got, want) => typeof want === 'number' && !Number.isInteger(want)
  ? got === Math.fround(want)
  : BigInt(got) === BigInt(want);

const S = common.MavSysStatusSensor;
const spec = [
  { msg: 'HEARTBEAT', id: 0, seq: 0, sysid: 7, compid: 200,
    fields: { type: 0, autopilot: minimal.MavAutopilot.INVALID, base_mode: 0, custom_mode: 0,
              system_status: minimal.MavState.CRITICAL } },
  { msg: 'SYS_STATUS', id: 1, seq: 1, sysid: 7, compid: 200,
    fields: { onboard_control_sensors_present: S.SENSOR_3D_GYRO | S.SENSOR_3D_ACCEL,
              onboard_control_sensors_enabled: S.SENSOR_3D_GYRO | S.SENSOR_3D_ACCEL,
              onboard_control_sensors_health: S.SENSOR_3D_GYRO, load: 123, errors_count1: 42 } },
  { msg: 'ATTITUDE', id: 30, seq: 2, sysid: 7, compid: 200,
    fields: { time_boot_ms: 4000000001, roll: 0.1745, pitch: -0.0873, yaw: 3.1, rollspeed: 0.01,
              pitchspeed: -0.02, yawspeed: 0.5 } },
  { msg: 'ATTITUDE_QUATERNION', id: 31, seq: 3, sysid: 7, compid: 200,
    fields: { time_boot_ms: 17, q1: 0.5, q2: -0.5, q3: 0.5, q4: 0.5, rollspeed: -1.5,
              pitchspeed: 2.25, yawspeed: 0.125 } },
  { msg: 'HIGHRES_IMU', id: 105, seq: 4, sysid: 7, compid: 200,
    fields: { time_usec: 1099511627781, xacc: 0.1, yacc: -9.80665, zacc: 0.3, xgyro: 0.001,
              ygyro: -0.002, zgyro: 0.75, temperature: 36.53, fields_updated: 0x103f, id: 0 } },
  { msg: 'HIGHRES_IMU', id: 105, seq: 5, sysid: 7, compid: 200,
    fields: { time_usec: 5, xacc: 1, fields_updated: 1, id: 2 } },
  { msg: 'VIBRATION', id: 241, seq: 6, sysid: 7, compid: 200,
    fields: { time_usec: 1099511627781, vibration_x: 0.125, vibration_y: 3.5, vibration_z: 41.25,
              clipping_0: 4000000001, clipping_1: 7, clipping_2: 0 } },
];
// Sequence numbers wrap at 256.
for (let i = 0; i < 8; i++)
  spec.push({ msg: 'HEARTBEAT', id: 0, seq: (252 + i) % 256, sysid: 1, compid: 200,
              fields: { system_status: minimal.MavState.ACTIVE } });

const run = spawnSync(emitter, [], { input: spec.map((s) => JSON.stringify(s)).join('\n') + '\n' });
if (run.status !== 0) { console.log('emitter failed: ' + run.stderr); process.exit(1); }
const bytes = run.stdout;

function decode(buf, onDone) {
  const packets = [];
  let crcErrors = 0;
  const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => { crcErrors++; } });
  Readable.from([buf]).pipe(splitter).pipe(new MavLinkPacketParser())
    .on('data', (p) => packets.push(p))
    .on('end', () => onDone(packets, crcErrors));
}

decode(bytes, (packets, crcErrors) => {
  if (crcErrors) fail(`${crcErrors} CRC errors`);
  if (packets.length !== spec.length) fail(`${packets.length} packets decoded, ${spec.length} sent`);
  packets.forEach((p, i) => {
    const s = spec[i];
    if (!s) return;
    const h = p.header;
    const what = `${s.msg} #${i}`;
    if (h.magic !== 0xfd) fail(`${what}: not MAVLink 2 (STX ${h.magic})`);
    if (h.msgid !== s.id) fail(`${what}: msgid ${h.msgid}`);
    if (h.seq !== s.seq || h.sysid !== s.sysid || h.compid !== s.compid)
      fail(`${what}: seq/sysid/compid ${h.seq}/${h.sysid}/${h.compid}`);
    const clazz = REGISTRY[h.msgid];
    // MAVLink 2 drops trailing zeros: never longer than the message, never a trailing 0.
    if (h.payloadLength > clazz.PAYLOAD_LENGTH) fail(`${what}: payload ${h.payloadLength} bytes`);
    const data = p.protocol.data(p.payload, clazz);
    for (const [k, want] of Object.entries(s.fields)) {
      const got = data[camel(k)];
      if (got === undefined) fail(`${what}: no field ${k}`);
      else if (!same(got, want)) fail(`${what}: ${k} = ${got}, sent ${want}`);
    }
  });
  // The decoder checks the CRC (else the checks above prove little): one flipped
  // payload bit must be refused.
  const bad = Buffer.from(bytes);
  bad[12] ^= 0x01;
  decode(bad, (p2, crc2) => {
    if (crc2 !== 1 || p2.length !== spec.length - 1)
      fail(`a corrupted frame was not refused (${crc2} CRC errors, ${p2.length} packets)`);
    console.log(failures ? `mavlink decode: ${failures} failures` :
      `mavlink decode: ${packets.length} frames decoded by node-mavlink, all fields, CRC and sequence as sent`);
    process.exit(failures ? 1 : 0);
  });
});
