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

// 3. A simulated mission reports to a ground station (`doac sim --gcs`):
// node-mavlink listens on UDP like QGroundControl and must decode the
// mission's STATUSTEXT and one CAMERA_IMAGE_CAPTURED per capture written.
async function missionToGcs() {
  const dgram = require('dgram');
  const { spawn } = require('child_process');
  const sock = dgram.createSocket('udp4');
  const chunks = [];
  sock.on('message', m => chunks.push(m));
  await new Promise(res => sock.bind(0, '127.0.0.1', res));
  const out = path.join(work, 'gcs_sim');
  fs.rmSync(out, { recursive: true, force: true });
  const args = ['sim', '--seed', '3', '--duration', '40', '--out', out, '--gcs',
    `udp://127.0.0.1:${sock.address().port}`];
  const code = await new Promise(res => spawn(doac, args, { stdio: 'ignore' }).on('exit', res));
  await new Promise(res => setTimeout(res, 200));  // the last datagrams
  sock.close();
  if (code !== 0) return fail(`gcs: doac ${args.join(' ')} exited ${code}`);
  const { packets, crcErrors } = await splitWithNode(Buffer.concat(chunks));
  if (crcErrors) fail(`gcs: ${crcErrors} CRC errors`);
  const texts = [], images = [];
  let heartbeats = 0;
  for (const p of packets) {
    const clazz = REGISTRY[p.header.msgid];
    if (!clazz) continue;
    const d = p.protocol.data(p.payload, clazz);
    if (clazz.MSG_NAME === 'STATUSTEXT') texts.push(d);
    if (clazz.MSG_NAME === 'CAMERA_IMAGE_CAPTURED') images.push(d);
    if (clazz.MSG_NAME === 'HEARTBEAT') heartbeats++;
    if (p.header.sysid !== 1 || p.header.compid !== 191) {
      fail(`gcs: ${clazz.MSG_NAME} from ${p.header.sysid}/${p.header.compid}, want 1/191`);
    }
  }
  const records = fs.readdirSync(path.join(out, 'captures')).filter(f => f.endsWith('.json'))
    .map(f => JSON.parse(fs.readFileSync(path.join(out, 'captures', f), 'utf8')))
    .sort((a, b) => a.frame - b.frame);
  const text = t => String(t.text).replace(/\0+$/, '');
  if (!heartbeats) fail('gcs: no HEARTBEAT');
  if (!texts.some(t => /^doac: \w+ -> \w+$/.test(text(t)) && t.severity === 6)) {
    fail('gcs: no state-change STATUSTEXT at INFO');
  }
  const capTexts = texts.filter(t => text(t).startsWith('doac: capture '));
  if (capTexts.length !== records.length || capTexts.some(t => t.severity !== 5)) {
    fail(`gcs: ${capTexts.length} capture STATUSTEXT (NOTICE) for ${records.length} captures`);
  }
  if (!texts.some(t => text(t).startsWith('doac: mission end'))) fail('gcs: no mission-end text');
  if (!records.length) fail('gcs: the mission captured nothing (seed 3 should)');
  if (images.length !== records.length) {
    fail(`gcs: ${images.length} CAMERA_IMAGE_CAPTURED for ${records.length} captures`);
  }
  images.forEach((im, i) => {
    const r = records[i];
    if (!r) return;
    if (im.imageIndex !== i + 1) fail(`gcs: image_index ${im.imageIndex}, want ${i + 1}`);
    if (String(im.fileUrl).replace(/\0+$/, '') !== r.files.frame) {
      fail(`gcs: file_url ${im.fileUrl}, want ${r.files.frame}`);
    }
    const lat = Math.round(r.telemetry.lat_deg * 1e7), lon = Math.round(r.telemetry.lon_deg * 1e7);
    if (Math.abs(im.lat - lat) > 1 || Math.abs(im.lon - lon) > 1) {
      fail(`gcs: capture ${i + 1} at ${im.lat},${im.lon}, record says ${lat},${lon}`);
    }
    if (im.captureResult !== 1) fail(`gcs: capture_result ${im.captureResult}`);
  });
  console.log(`gcs: ${texts.length} STATUSTEXT, ${images.length} CAMERA_IMAGE_CAPTURED checked`);
}

(async () => {
  checkTable();
  await doacToNode(false);
  await doacToNode(true);
  nodeToDoac();
  await missionToGcs();
  if (failures) {
    console.error(`${failures} interop failure(s)`);
    process.exit(1);
  }
  console.log('interop: all frames agree');
})().catch(e => {
  console.error(e);
  process.exit(1);
});
