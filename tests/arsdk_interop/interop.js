#!/usr/bin/env node
// Interoperability of doac's ARSDK implementation with node-bebop, an
// independent controller-side implementation of the same protocol:
//   1. doac -> node: doac encodes one of every message it knows, each framed
//      on its sender's buffer, plus a ping. node-bebop's own receive path
//      (_packetReceiver) must decode every event to the same values, ack
//      every acknowledged frame and answer the ping; every command doac sends
//      must be byte-for-byte what node-bebop's encoders produce.
//   2. node -> doac: node-bebop's commands, acks and pong; doac must decode
//      every one to the same values.
//   3. Live: node-bebop discovers `doac sim-vehicle --arsdk`, takes off,
//      climbs and flies forward with PCMD, receives position, altitude and
//      flying-state events, and lands.
// Usage: node interop.js DOAC_BINARY WORK_DIR        (exit 0 = pass)
'use strict';
const fs = require('fs');
const path = require('path');
const dgram = require('dgram');
const { execFileSync, spawn } = require('child_process');
const bebop = require('node-bebop');  // loads storotype, which node-bebop's lookups need
const commands = require('node-bebop/lib/commands.json');
const commandToBuffer = require('node-bebop/lib/commandToBuffer');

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

// node-bebop's definition of project / class / command, or null.
function nodeDef(project, cls, id) {
  const p = commands.find(x => Number(x.id) === project);
  if (!p) return null;
  const c = [].concat(p.class).find(x => Number(x.id) === cls);
  if (!c) return null;
  const cmd = [].concat(c.cmd)[id];
  return cmd ? { project: p.name, cls: c.name, cmd } : null;
}

function args(def) {
  return def.cmd.arg === undefined ? [] : [].concat(def.cmd.arg);
}

// node's value for an argument equals doac's JSON value.
function sameArg(arg, nodeValue, doacValue) {
  if (doacValue === undefined) return false;
  switch (arg.type) {
    case 'float': return Math.fround(doacValue) === nodeValue;
    case 'enum': {
      const e = [].concat(arg.enum)[doacValue];
      return e !== undefined && e.name === nodeValue;
    }
    default: return doacValue === nodeValue;
  }
}

// A parser-only node-bebop client: what it would send goes to `sent`.
function nodeClient() {
  const b = bebop.createClient();
  const sent = [];
  const events = [];
  b._writePacket = p => sent.push(Buffer.from(p));
  const emit = b.emit.bind(b);
  b.emit = (name, a) => { events.push({ name, args: a }); return emit(name, a); };
  return { b, sent, events };
}

function header(buf) {
  return { type: buf[0], id: buf[1], seq: buf[2], size: buf.readUInt32LE(3) };
}

// The bytes node-bebop's encoders give for the command doac encoded as `j`.
function nodeCommandBytes(j, b) {
  switch (j.msg) {
    case 'ardrone3.Piloting.FlatTrim': return commandToBuffer(1, 'Piloting', 'FlatTrim');
    case 'ardrone3.Piloting.TakeOff': return commandToBuffer(1, 'Piloting', 'TakeOff');
    case 'ardrone3.Piloting.PCMD':
      return commandToBuffer(1, 'Piloting', 'PCMD', j.flag, j.roll, j.pitch, j.yaw, j.gaz,
                             j.timestampAndSeqNum);
    case 'ardrone3.Piloting.Landing': return commandToBuffer(1, 'Piloting', 'Landing');
    case 'ardrone3.Piloting.Emergency': return commandToBuffer(1, 'Piloting', 'Emergency');
    case 'ardrone3.Piloting.NavigateHome':
      return commandToBuffer(1, 'Piloting', 'NavigateHome', j.start);
    case 'ardrone3.Piloting.moveBy':
      return commandToBuffer(1, 'Piloting', 'moveBy', j.dX, j.dY, j.dZ, j.dPsi);
    case 'ardrone3.PilotingSettings.MaxTilt':
      return commandToBuffer(1, 'PilotingSettings', 'MaxTilt', j.current);
    case 'ardrone3.SpeedSettings.MaxVerticalSpeed':
      return commandToBuffer(1, 'SpeedSettings', 'MaxVerticalSpeed', j.current);
    case 'ardrone3.SpeedSettings.MaxRotationSpeed':
      return commandToBuffer(1, 'SpeedSettings', 'MaxRotationSpeed', j.current);
    case 'common.Settings.AllSettings': return commandToBuffer(0, 'Settings', 'AllSettings');
    case 'common.Common.AllStates': return commandToBuffer(0, 'Common', 'AllStates');
    default: return null;  // not in node-bebop (camera and gimbal features are Anafi-only)
  }
}

// 1. doac -> node. Returns node's acks and pong, for part 2.
function doacToNode() {
  const bin = path.join(work, 'doac.bin');
  const json = path.join(work, 'doac.jsonl');
  execFileSync(doac, ['arsdk-selftest', '--encode', bin, '--json', json], { stdio: 'inherit' });
  const bytes = fs.readFileSync(bin);
  const frames = fs.readFileSync(json, 'utf8').trim().split('\n').map(l => JSON.parse(l));
  const replies = [];
  let events = 0, cmds = 0, unknownToNode = [];
  for (const j of frames) {
    const frame = bytes.subarray(j._offset, j._offset + j._size);
    const h = header(frame);
    if (h.type !== j._type || h.id !== j._buffer || h.seq !== j._seq || h.size !== j._size) {
      fail(`doac->node: ${j.msg}: header ${JSON.stringify(h)}`);
    }
    const c = nodeClient();
    if (j.msg === 'ping') {
      c.b._packetReceiver(frame);
      const pong = c.sent[0];
      if (!pong || pong[0] !== 2 || pong[1] !== 1 ||
          !pong.subarray(7).equals(frame.subarray(7))) {
        fail('doac->node: ping not answered with the same bytes on buffer 1');
      } else {
        replies.push({ bytes: pong, want: { msg: 'pong', payload: [...frame.subarray(7)] } });
      }
      if (Math.abs(c.b.navData.flyingTime - (j.seconds + j.nanoseconds / 1e9)) > 1e-9) {
        fail(`doac->node: ping time ${c.b.navData.flyingTime}`);
      }
      continue;
    }
    const payload = frame.subarray(7);
    const def = nodeDef(payload[0], payload[1], payload.readUInt16LE(2));
    const name = j.msg.split('.').pop();
    if (j._buffer === 126 || j._buffer === 127) {
      events++;
      c.b._packetReceiver(frame);
      if (!def) {
        unknownToNode.push(j.msg);
        if (!c.events.some(e => e.name === 'unknown')) fail(`doac->node: ${j.msg} not flagged unknown`);
      } else {
        if (def.cmd.name !== name) fail(`doac->node: ${j.msg} is ${def.cls}.${def.cmd.name} to node`);
        const ev = c.events.find(e => e.name === def.cmd.name);
        if (!ev) {
          fail(`doac->node: node emitted no ${def.cmd.name}`);
        } else {
          for (const a of args(def)) {
            if (!sameArg(a, ev.args[a.name], j[a.name])) {
              fail(`doac->node: ${j.msg}.${a.name}: doac ${j[a.name]} node ${ev.args[a.name]}`);
            }
          }
        }
      }
      if (j._type === 4) {  // acknowledged: node must ack this sequence number on id + 128
        const ack = c.sent.find(p => p[0] === 1);
        if (!ack || ack[1] !== j._buffer + 128 || ack[7] !== j._seq || ack.length !== 8) {
          fail(`doac->node: ${j.msg}: no ack for seq ${j._seq}`);
        } else {
          replies.push({ bytes: ack, want: { msg: 'ack', for_buffer: j._buffer, acked_seq: j._seq } });
        }
      }
    } else {
      cmds++;
      const want = nodeCommandBytes(j, c.b);
      if (!want) {
        unknownToNode.push(j.msg);
        continue;
      }
      if (!want.equals(payload)) {
        fail(`doac->node: ${j.msg}: doac ${payload.toString('hex')} node ${want.toString('hex')}`);
      }
    }
  }
  console.log(`doac->node: ${events} events decoded, ${cmds} commands compared; ` +
              `not in node-bebop: ${unknownToNode.join(', ')}`);
  return replies;
}

// 2. node -> doac: node-bebop builds commands; doac decodes them.
function nodeToDoac(replies) {
  const c = nodeClient();
  const expected = [];
  const mark = (want) => { while (expected.length < c.sent.length) expected.push(want); };
  c.b.takeOff(); mark({ msg: 'ardrone3.Piloting.TakeOff' });
  c.b.land(); mark({ msg: 'ardrone3.Piloting.Landing' });
  c.b.emergency(); mark({ msg: 'ardrone3.Piloting.Emergency' });
  c.b.flatTrim(); mark({ msg: 'ardrone3.Piloting.FlatTrim' });
  c.b.generateAllStates(); mark({ msg: 'common.Common.AllStates' });
  c.b.Settings.allSettings(); mark({ msg: 'common.Settings.AllSettings' });
  c.b.PilotingSettings.maxTilt(17.5); mark({ msg: 'ardrone3.PilotingSettings.MaxTilt', current: 17.5 });
  c.b.SpeedSettings.maxVerticalSpeed(1.25);
  mark({ msg: 'ardrone3.SpeedSettings.MaxVerticalSpeed', current: 1.25 });
  c.b.SpeedSettings.maxRotationSpeed(90);
  mark({ msg: 'ardrone3.SpeedSettings.MaxRotationSpeed', current: 90 });
  c.b.Piloting.navigateHome(1); mark({ msg: 'ardrone3.Piloting.NavigateHome', start: 1 });
  c.b.Piloting.moveBy(2.5, -1.25, -0.5, 0.75);
  mark({ msg: 'ardrone3.Piloting.moveBy', dX: 2.5, dY: -1.25, dZ: -0.5, dPsi: 0.75 });
  // What node-bebop streams at 40 Hz once connected (its psi float reads as timestampAndSeqNum).
  c.b._writePacket(c.b.forward(40).clockwise(30).up(10)._generatePCMD(c.b._pcmd));
  mark({ msg: 'ardrone3.Piloting.PCMD', flag: 1, roll: 0, pitch: 40, yaw: 30, gaz: 10,
         timestampAndSeqNum: 0 });
  c.b.Piloting.pcmd(1, -25, 0, -7, -100, 123456);
  mark({ msg: 'ardrone3.Piloting.PCMD', flag: 1, roll: -25, pitch: 0, yaw: -7, gaz: -100,
         timestampAndSeqNum: 123456 });
  for (const r of replies) { c.sent.push(r.bytes); expected.push(r.want); }
  const bin = path.join(work, 'node.bin');
  fs.writeFileSync(bin, Buffer.concat(c.sent));
  const out = execFileSync(doac, ['arsdk-selftest', '--decode', bin]).toString();
  const decoded = out.trim().split('\n').filter(Boolean).map(l => JSON.parse(l));
  if (decoded.length !== expected.length) {
    fail(`node->doac: doac decoded ${decoded.length} of ${expected.length} frames`);
  }
  decoded.forEach((d, i) => {
    const want = expected[i];
    if (!want) return;
    const h = header(c.sent[i]);
    if (d._buffer !== h.id || d._seq !== h.seq || d._type !== h.type) {
      fail(`node->doac: frame ${i} header ${JSON.stringify(d)} vs ${JSON.stringify(h)}`);
    }
    for (const [k, v] of Object.entries(want)) {
      if (JSON.stringify(d[k]) !== JSON.stringify(v)) {
        fail(`node->doac: frame ${i} ${want.msg}.${k}: doac ${JSON.stringify(d[k])} want ${JSON.stringify(v)}`);
      }
    }
  });
  console.log(`node->doac: ${decoded.length} frames checked`);
}

function freeUdpPort() {
  return new Promise(resolve => {
    const s = dgram.createSocket('udp4');
    s.bind(0, '127.0.0.1', () => { const p = s.address().port; s.close(() => resolve(p)); });
  });
}

function within(ms, what, start) {
  return new Promise((resolve, reject) => {
    const t = setTimeout(() => reject(new Error('timed out waiting for ' + what)), ms);
    start(v => { clearTimeout(t); resolve(v); });
  });
}

// 3. node-bebop flies doac's simulated Anafi.
async function live() {
  const sim = spawn(doac, ['sim-vehicle', '--arsdk', '127.0.0.1:0', '--c2d-port', '0',
                           '--on-ground', '--duration', '60', '--seed', '3'],
                    { stdio: ['ignore', 'inherit', 'pipe'] });
  let stderr = '';
  sim.stderr.on('data', d => { stderr += d.toString(); });
  const exited = new Promise(resolve => sim.on('exit', code => resolve(code)));
  try {
    const ports = await within(10000, 'sim-vehicle to start', done => {
      const poll = setInterval(() => {
        const m = stderr.match(/discovery port (\d+), c2d port (\d+)/);
        if (m) { clearInterval(poll); done({ discovery: Number(m[1]), c2d: Number(m[2]) }); }
      }, 20);
    });
    const client = bebop.createClient({ ip: '127.0.0.1', discoveryPort: ports.discovery,
                                        c2dPort: ports.c2d, d2cPort: await freeUdpPort() });
    const seen = { states: [], positions: [], altitude: -1 };
    client.on('FlyingStateChanged', a => seen.states.push(a.state));
    client.on('PositionChanged', a => seen.positions.push(a));
    client.on('AltitudeChanged', a => { seen.altitude = a.altitude; });
    await within(10000, 'discovery', done => client.connect(done));
    await within(10000, 'landed state and a position', done => {
      const poll = setInterval(() => {
        if (seen.states.includes('landed') && seen.positions.length) { clearInterval(poll); done(); }
      }, 20);
    });
    client.takeOff();
    await within(10000, 'hovering after TakeOff', done => client.once('hovering', done));
    client.up(50);  // PCMD gaz: climb at half the max vertical speed
    await within(10000, 'climbing above 3 m', done => {
      const poll = setInterval(() => { if (seen.altitude > 3) { clearInterval(poll); done(); } }, 20);
    });
    const start = seen.positions[seen.positions.length - 1];
    client.stop().forward(50);  // PCMD pitch: fly forward (north at heading 0)
    await within(10000, 'flying state', done => {
      if (seen.states[seen.states.length - 1] === 'flying') return done();
      client.once('flying', done);
    });
    await within(15000, 'the position to move north by 3 m', done => {
      const poll = setInterval(() => {
        const p = seen.positions[seen.positions.length - 1];
        if ((p.latitude - start.latitude) * 111320 > 3) { clearInterval(poll); done(); }
      }, 20);
    });
    client.stop();
    client.land();
    await within(20000, 'landed after Landing', done => client.once('landed', done));
    console.log(`live: states ${[...new Set(seen.states)].join(' ')}; ` +
                `${seen.positions.length} positions; flew ` +
                `${((seen.positions[seen.positions.length - 1].latitude - start.latitude) * 111320).toFixed(1)} m north`);
  } catch (e) {
    fail('live: ' + e.message);
  }
  sim.kill('SIGTERM');
  const code = await exited;
  if (code !== 0) fail(`live: sim-vehicle exited with ${code}`);
  const m = stderr.match(/(\d+) PCMD, \d+ photos, state (\w+), unknown commands (\d+), events acked (\d+), given up (\d+)/);
  if (!m) {
    fail('live: no summary from sim-vehicle:\n' + stderr);
  } else {
    if (Number(m[1]) < 40) fail(`live: only ${m[1]} PCMD reached the drone`);
    if (m[2] !== 'landed') fail(`live: final state ${m[2]}`);
    if (Number(m[3]) !== 0) fail(`live: ${m[3]} commands from node-bebop unknown to doac`);
    if (Number(m[4]) === 0 || Number(m[5]) !== 0) {
      fail(`live: node-bebop acked ${m[4]} events, ${m[5]} given up`);
    }
    console.log(`live: sim-vehicle got ${m[1]} PCMD; node-bebop acked ${m[4]} events`);
  }
}

(async () => {
  const replies = doacToNode();
  nodeToDoac(replies);
  await live();
  if (failures) {
    console.error(`${failures} interop failure(s)`);
    process.exit(1);
  }
  console.log('interop: doac and node-bebop agree');
  process.exit(0);  // node-bebop's 40 Hz PCMD timer would keep node alive
})().catch(e => {
  console.error(e);
  process.exit(1);
});
