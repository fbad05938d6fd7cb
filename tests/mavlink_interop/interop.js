#!/usr/bin/env node
// Interoperability of doac's MAVLink v2 codec with node-mavlink, an
// independent implementation, in both directions:
//   1. doac encodes its sample messages (v2, then v1); node-mavlink must split,
//      CRC-check and decode every frame to the same values.
//   2. node-mavlink encodes messages (v2 and v1); doac must decode every one
//      to the same values.
// Usage: node interop.js DOAC_BINARY WORK_DIR        (exit 0 = pass)
'use strict';
const fs = require('fs');
const path = require('path');
const { execFileSync } = require('child_process');
const { Readable } = require('stream');
const mav = require('node-mavlink');

const REGISTRY = { ...mav.minimal.REGISTRY, ...mav.common.REGISTRY };
const BY_NAME = {};
for (const clazz of Object.values(REGISTRY)) BY_NAME[clazz.MSG_NAME] = clazz;

const [doac, work] = process.argv.slice(2);
if (!doac || !work) {
  console.error('usage: node interop.js DOAC_BINARY WORK_DIR');
  process.exit(2);
}
fs.mkdirSync(work, { recursive: true });

let failures = 0;
function fail(msg) {
  failures++;
  console.error('FAIL: ' + msg);
}

// Values compare as float32 where the field is a float, exactly otherwise.
function same(type, a, b) {
  if (type.startsWith('float')) return Math.fround(Number(a)) === Math.fround(Number(b));
  if (type.startsWith('char')) return String(a).replace(/\0+$/, '') === String(b);
  return String(a) === String(b);
}

function compare(label, clazz, expected, decodedByField) {
  for (const field of clazz.FIELDS) {
    const want = expected[field.source];
    if (want === undefined) {
      fail(`${label}: ${clazz.MSG_NAME}.${field.source} missing from doac's side`);
      continue;
    }
    const got = decodedByField(field);
    if (Array.isArray(want)) {
      if (!Array.isArray(got) || want.length !== got.length ||
          want.some((w, i) => !same(field.type, w, got[i]))) {
        fail(`${label}: ${clazz.MSG_NAME}.${field.source}: want ${JSON.stringify(want)} got ${got}`);
      }
    } else if (!same(field.type, want, got)) {
      fail(`${label}: ${clazz.MSG_NAME}.${field.source}: want ${want} got ${got}`);
    }
  }
}

async function splitWithNode(buffer) {
  const packets = [];
  let crcErrors = 0;
  const stream = Readable.from([buffer])
    .pipe(new mav.MavLinkPacketSplitter({}, { onCrcError: () => crcErrors++ }))
    .pipe(new mav.MavLinkPacketParser());
  for await (const p of stream) packets.push(p);
  return { packets, crcErrors };
}

// 1. doac -> node
async function doacToNode(v1) {
  const tag = v1 ? 'v1' : 'v2';
  const bin = path.join(work, `doac_${tag}.bin`);
  const json = path.join(work, `doac_${tag}.jsonl`);
  const args = ['mavlink-selftest', '--encode', bin, '--json', json];
  if (v1) args.push('--v1');
  execFileSync(doac, args, { stdio: 'inherit' });
  const expected = fs.readFileSync(json, 'utf8').trim().split('\n').map(l => JSON.parse(l));
  const { packets, crcErrors } = await splitWithNode(fs.readFileSync(bin));
  if (crcErrors) fail(`doac->node ${tag}: node-mavlink reported ${crcErrors} CRC errors`);
  if (packets.length !== expected.length) {
    fail(`doac->node ${tag}: node decoded ${packets.length} of ${expected.length} frames`);
  }
  packets.forEach((p, i) => {
    const want = expected[i];
    if (!want) return;
    const clazz = REGISTRY[p.header.msgid];
    if (!clazz || clazz.MSG_NAME !== want.msg) {
      fail(`doac->node ${tag}: frame ${i} is id ${p.header.msgid}, want ${want.msg}`);
      return;
    }
    const wantMagic = p.header.magic;
    const version = wantMagic === 0xfd ? 2 : 1;
    if (version !== want._version) fail(`doac->node ${tag}: frame ${i} version ${version}`);
    if (p.header.seq !== want._seq) fail(`doac->node ${tag}: frame ${i} seq ${p.header.seq}`);
    const data = p.protocol.data(p.payload, clazz);
    compare(`doac->node ${tag}`, clazz, want, f => data[f.name]);
  });
  console.log(`doac->node ${tag}: ${packets.length} frames checked`);
}

// 2. node -> doac: node-mavlink builds and serialises messages.
function nodeSamples() {
  const c = mav.common;
  const out = [];
  const hb = new mav.minimal.Heartbeat();
  hb.type = mav.minimal.MavType.GCS;
  hb.autopilot = mav.minimal.MavAutopilot.INVALID;
  hb.baseMode = 0;
  hb.customMode = 0;
  hb.systemStatus = mav.minimal.MavState.ACTIVE;
  hb.mavlinkVersion = 3;
  out.push(hb);
  const st = new c.SysStatus();
  Object.assign(st, { onboardControlSensorsPresent: 0x8000ffff, onboardControlSensorsEnabled: 7,
    onboardControlSensorsHealth: 3, load: 999, voltageBattery: 12600, currentBattery: 1500,
    dropRateComm: 1, errorsComm: 2, errorsCount1: 3, errorsCount2: 4, errorsCount3: 5,
    errorsCount4: 6, batteryRemaining: 88, onboardControlSensorsPresentExtended: 0,
    onboardControlSensorsEnabledExtended: 0, onboardControlSensorsHealthExtended: 0 });
  out.push(st);
  const at = new c.Attitude();
  Object.assign(at, { timeBootMs: 1000, roll: 0.1, pitch: -0.2, yaw: 1.25, rollspeed: 0,
    pitchspeed: 0.5, yawspeed: -0.75 });
  out.push(at);
  const lp = new c.LocalPositionNed();
  Object.assign(lp, { timeBootMs: 2000, x: 10.5, y: -3.25, z: -25, vx: 0.5, vy: 0, vz: -0.1 });
  out.push(lp);
  const gp = new c.GlobalPositionInt();
  Object.assign(gp, { timeBootMs: 3000, lat: 479000000, lon: -75000000, alt: 250000,
    relativeAlt: 25000, vx: 50, vy: -60, vz: 7, hdg: 18000 });
  out.push(gp);
  const cl = new c.CommandLong();
  Object.assign(cl, { _param1: 1, _param2: 0, _param3: 0, _param4: 0, _param5: 0, _param6: 0,
    _param7: 0, command: c.MavCmd.COMPONENT_ARM_DISARM, targetSystem: 1, targetComponent: 1,
    confirmation: 0 });
  out.push(cl);
  const ack = new c.CommandAck();
  Object.assign(ack, { command: c.MavCmd.NAV_TAKEOFF, result: c.MavResult.ACCEPTED, progress: 100,
    resultParam2: 42, targetSystem: 255, targetComponent: 190 });
  out.push(ack);
  const sp = new c.SetPositionTargetLocalNed();
  Object.assign(sp, { timeBootMs: 4000, x: 0, y: 0, z: 0, vx: 1.5, vy: 0.5, vz: -0.25, afx: 0,
    afy: 0, afz: 0, yaw: 0, yawRate: 0.2, typeMask: 0x05c7, targetSystem: 1, targetComponent: 1,
    coordinateFrame: c.MavFrame.BODY_NED });
  out.push(sp);
  const pt = new c.PositionTargetLocalNed();
  Object.assign(pt, { timeBootMs: 4001, x: 1, y: 2, z: 3, vx: 4, vy: 5, vz: 6, afx: 7, afy: 8,
    afz: 9, yaw: 0.5, yawRate: 0.25, typeMask: 0x0dc7, coordinateFrame: c.MavFrame.LOCAL_NED });
  out.push(pt);
  const tx = new c.StatusText();
  Object.assign(tx, { severity: c.MavSeverity.INFO, text: 'Takeoff detected', id: 0, chunkSeq: 0 });
  out.push(tx);
  // The second chunk of a chunked text, as doac's live mission sends them.
  const tx2 = new c.StatusText();
  Object.assign(tx2, { severity: c.MavSeverity.CRITICAL, text: 'e: land, battery critical',
    id: 513, chunkSeq: 1 });
  out.push(tx2);
  const ci = new c.CameraImageCaptured();
  Object.assign(ci, { timeUtc: 1700000000000001n, timeBootMs: 5000, lat: 1, lon: 2, alt: 3,
    relativeAlt: 4, q: [1, 0, 0, 0], imageIndex: 7, cameraId: 1, captureResult: 1,
    fileUrl: 'http://10.0.0.1/img7.jpg' });
  out.push(ci);
  return out;
}

function toExpected(msg) {
  const clazz = msg.constructor;
  const j = { msg: clazz.MSG_NAME };
  for (const f of clazz.FIELDS) {
    const v = msg[f.name];
    j[f.source] = typeof v === 'bigint' ? v.toString() : v;
  }
  return j;
}

function nodeToDoac() {
  const samples = nodeSamples();
  const frames = [];
  const expected = [];
  const v2 = new mav.MavLinkProtocolV2(42, 200);
  const v1 = new mav.MavLinkProtocolV1(43, 201);
  let seq = 0;
  for (const m of samples) {
    frames.push(v2.serialize(m, seq));
    expected.push({ ...toExpected(m), _seq: seq, _version: 2, _sysid: 42 });
    seq++;
    if (m.constructor.MSG_ID < 256) {
      frames.push(v1.serialize(m, seq));
      expected.push({ ...toExpected(m), _seq: seq, _version: 1, _sysid: 43 });
      seq++;
    }
  }
  // A message doac does not know (SYSTEM_TIME, id 2) must be skipped.
  const t = new c_SystemTime();
  frames.splice(3, 0, v2.serialize(t, 250));
  const bin = path.join(work, 'node.bin');
  fs.writeFileSync(bin, Buffer.concat(frames));
  const out = execFileSync(doac, ['mavlink-selftest', '--decode', bin]).toString();
  const decoded = out.trim().split('\n').filter(Boolean).map(l => JSON.parse(l));
  if (decoded.length !== expected.length) {
    fail(`node->doac: doac decoded ${decoded.length} of ${expected.length} frames`);
  }
  decoded.forEach((d, i) => {
    const want = expected[i];
    if (!want) return;
    if (d.msg !== want.msg) return fail(`node->doac: frame ${i} is ${d.msg}, want ${want.msg}`);
    for (const k of ['_seq', '_version', '_sysid']) {
      if (d[k] !== want[k]) fail(`node->doac: frame ${i} ${k} ${d[k]} want ${want[k]}`);
    }
    compare('node->doac', BY_NAME[want.msg], want, f => d[f.source]);
  });
  console.log(`node->doac: ${decoded.length} frames checked`);
}

function c_SystemTime() {
  const t = new mav.common.SystemTime();
  t.timeUnixUsec = 1700000000000000n;
  t.timeBootMs = 1;
  return t;
}

// CRC_EXTRA and lengths doac hard-codes must equal the dialect's.
function checkTable() {
  const out = execFileSync(doac, ['mavlink-selftest', '--table']).toString();
  for (const line of out.trim().split('\n')) {
    const [id, name, crc, minLen, maxLen] = line.split(/\s+/);
    const clazz = REGISTRY[Number(id)];
    if (!clazz) { fail(`table: id ${id} unknown to node-mavlink`); continue; }
    const base = clazz.FIELDS.filter(f => !f.extension).reduce((s, f) => s + f.size * (f.length || 1), 0);
    if (clazz.MSG_NAME !== name) fail(`table: id ${id} is ${clazz.MSG_NAME}, doac says ${name}`);
    if (clazz.MAGIC_NUMBER !== Number(crc)) fail(`table: ${name} CRC_EXTRA ${clazz.MAGIC_NUMBER} vs ${crc}`);
    if (clazz.PAYLOAD_LENGTH !== Number(maxLen)) fail(`table: ${name} length ${clazz.PAYLOAD_LENGTH} vs ${maxLen}`);
    if (base !== Number(minLen)) fail(`table: ${name} base length ${base} vs ${minLen}`);
  }
  console.log('table: checked');
}

(async () => {
  checkTable();
  await doacToNode(false);
  await doacToNode(true);
  nodeToDoac();
  if (failures) {
    console.error(`${failures} interop failure(s)`);
    process.exit(1);
  }
  console.log('interop: all frames agree');
})().catch(e => {
  console.error(e);
  process.exit(1);
});
