// The independent-peer test of Vantage's MAVLink v2 codec (formats/mavlink.h, issue 14), against
// node-mavlink 2.3.0 / mavlink-mappings 1.0.21-20250824-1 (pinned in package-lock.json).
// (a) `mavlink_peer_tool encode` prints 13 frames of the seven messages; node-mavlink's
//     MavLinkPacketSplitter (CRC with CRC_EXTRA) and MavLinkPacketParser split them from one
//     stream, and every header field (seq, sysid, compid, msgid, LEN) and payload field must equal
//     ORACLE below. (b) node-mavlink's MavLinkProtocolV2 encodes the same ORACLE (plus one frame
//     only it sends); its bytes must equal the tool's and the reference vectors, and
//     `mavlink_peer_tool decode` must give back every field, frame by frame and as one stream.
// By hand: bash scripts/install-node-deps.sh; make -j1 mavlink_peer_tool (in build/); then
//   node tests/peer/mavlink_peer_test.js build/tests/peer/mavlink_peer_tool
// Exit 0 pass, 1 mismatch, 77 skip (no node_modules; a failure when CI=true), 2 usage.
'use strict';

const { spawnSync } = require('node:child_process');
const fs = require('node:fs');
const path = require('node:path');

const SKIP = 77;
const PINS = { 'node-mavlink': '2.3.0', 'mavlink-mappings': '1.0.21-20250824-1' };

function unavailable(why) {
  if (process.env.CI === 'true') {
    console.error(`mavlink_peer_test: node-mavlink is required in CI: ${why}`);
    process.exit(1);
  }
  console.log(`mavlink_peer_test: SKIP: ${why}`);
  process.exit(SKIP);
}

const toolPath = process.argv[2];
if (!toolPath || process.argv.length !== 3) {
  console.error('usage: node tests/peer/mavlink_peer_test.js <path to mavlink_peer_tool>');
  process.exit(2);
}
for (const [name, version] of Object.entries(PINS)) {
  const manifest = path.join(__dirname, 'node_modules', name, 'package.json');
  if (!fs.existsSync(manifest)) {
    unavailable(`${manifest} is missing; run scripts/install-node-deps.sh (needs node and npm)`);
  }
  const installed = JSON.parse(fs.readFileSync(manifest, 'utf8')).version;
  if (installed !== version) {
    console.error(`mavlink_peer_test: ${name} ${installed} is installed, the lockfile pins ` +
                  `${version}; run scripts/install-node-deps.sh`);
    process.exit(1);
  }
}

const {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common, x25crc,
  MSG_ID_MAGIC_NUMBER,
} = require('node-mavlink');

// The reference's test vectors (../shared/reference/mavlink.md), made by the MAVLink C library.
const REFERENCE_HEARTBEAT = 'fd0900000001bf000000000000001208000403aec6';
const REFERENCE_SETPOINT =
  'fd3500000101bf540000e80300000000803f000000400000c0bf00000000000000000000000000000000000000' +
  '00000000000000003f00000000f809010101c02d';
const REFERENCE_LOCAL_POSITION = 'fd140000020101200000d00700000000803f000000400000c0bfcdcccc3d2afb';

const zeros = (n) => new Array(n).fill(0);
const poseCovariance = Array.from({ length: 21 }, (_, i) => (i % 2 === 0 ? 1 : -1) * (i + 1) / 16);
const velocityCovariance = Array.from({ length: 21 }, (_, i) => (i - 10) / 4);
const sparsePose = zeros(21);
sparsePose[0] = 0.01;
sparsePose[6] = 0.01;
sparsePose[11] = 0.04;
sparsePose[20] = 0.5;
const unknownVelocity = zeros(21);
unknownVelocity[0] = NaN;

// The oracle: the frames mavlink_peer_tool encodes, in its order, with MAVLink's field names.
// `len` is the payload length after trailing-zero trimming. Entries with `peerOnly` are encoded
// by node-mavlink alone (part b). Floats are compared as float32 (Math.fround of both sides).
const ORACLE = [
  { name: 'HEARTBEAT', seq: 0, sysid: 1, compid: 191, len: 9, hex: REFERENCE_HEARTBEAT,
    fields: { custom_mode: 0, type: 18, autopilot: 8, base_mode: 0, system_status: 4,
              mavlink_version: 3 } },
  { name: 'SET_POSITION_TARGET_LOCAL_NED', seq: 1, sysid: 1, compid: 191, len: 53,
    hex: REFERENCE_SETPOINT,
    fields: { time_boot_ms: 1000, x: 1, y: 2, z: -1.5, vx: 0, vy: 0, vz: 0, afx: 0, afy: 0,
              afz: 0, yaw: 0.5, yaw_rate: 0, type_mask: 0x09F8, target_system: 1,
              target_component: 1, coordinate_frame: 1 } },
  { name: 'LOCAL_POSITION_NED', seq: 2, sysid: 1, compid: 1, len: 20,
    hex: REFERENCE_LOCAL_POSITION,
    fields: { time_boot_ms: 2000, x: 1, y: 2, z: -1.5, vx: 0.1, vy: 0, vz: 0 } },
  { name: 'HEARTBEAT', seq: 17, sysid: 1, compid: 1, len: 9,
    fields: { custom_mode: 0x06040000, type: 2, autopilot: 12, base_mode: 157, system_status: 4,
              mavlink_version: 3 } },
  { name: 'LOCAL_POSITION_NED', seq: 200, sysid: 1, compid: 1, len: 28,
    fields: { time_boot_ms: 123456, x: 12.5, y: -3.25, z: -1.75, vx: 0.5, vy: -0.25,
              vz: 0.125 } },
  { name: 'COMMAND_LONG', seq: 3, sysid: 1, compid: 191, len: 32,
    fields: { param1: 1, param2: 6, param3: 0, param4: 0, param5: 0, param6: 0, param7: 0,
              command: 176, target_system: 1, target_component: 1, confirmation: 0 } },
  { name: 'COMMAND_LONG', seq: 4, sysid: 1, compid: 191, len: 33,
    fields: { param1: 331, param2: 20000, param3: -0.5, param4: 0.1, param5: 1000000,
              param6: -65536, param7: 1, command: 511, target_system: 1, target_component: 1,
              confirmation: 3 } },
  { name: 'COMMAND_ACK', seq: 9, sysid: 1, compid: 1, len: 1,
    fields: { command: 176, result: 0, progress: 0, result_param2: 0, target_system: 0,
              target_component: 0 } },
  { name: 'COMMAND_ACK', seq: 10, sysid: 1, compid: 1, len: 10,
    fields: { command: 400, result: 5, progress: 42, result_param2: -123456789,
              target_system: 1, target_component: 191 } },
  { name: 'SET_POSITION_TARGET_LOCAL_NED', seq: 255, sysid: 1, compid: 191, len: 53,
    fields: { time_boot_ms: 987654, x: 3.5, y: -2.25, z: -1.5, vx: 0.75, vy: -0.5, vz: 0.0625,
              afx: 0.125, afy: -0.375, afz: 0.25, yaw: 1.2345, yaw_rate: 0, type_mask: 0x0800,
              target_system: 1, target_component: 1, coordinate_frame: 8 } },
  { name: 'POSITION_TARGET_LOCAL_NED', seq: 33, sysid: 1, compid: 1, len: 51,
    fields: { time_boot_ms: 4000000000, x: -7.5, y: 8.25, z: -2, vx: 0, vy: 0, vz: 0, afx: 0,
              afy: 0, afz: 0, yaw: 3.14159274, yaw_rate: -0.75, type_mask: 0x09F8,
              coordinate_frame: 1 } },
  { name: 'ODOMETRY', seq: 128, sysid: 1, compid: 1, len: 233,
    fields: { time_usec: 0x1122334455667788n, x: 1.25, y: -2.5, z: -0.75, q: [0.5, 0.5, -0.5, 0.5],
              vx: 0.25, vy: -0.125, vz: 0.0625, rollspeed: 0.01, pitchspeed: -0.02, yawspeed: 0.5,
              pose_covariance: poseCovariance, velocity_covariance: velocityCovariance,
              frame_id: 20, child_frame_id: 12, reset_counter: 7, estimator_type: 3,
              quality: -1 } },
  { name: 'ODOMETRY', seq: 129, sysid: 1, compid: 1, len: 230,
    fields: { time_usec: 5000000n, x: -0.5, y: 0.25, z: -3, q: [1, 0, 0, 0], vx: 0, vy: 0, vz: 0,
              rollspeed: 0, pitchspeed: 0, yawspeed: 0, pose_covariance: sparsePose,
              velocity_covariance: unknownVelocity, frame_id: 20, child_frame_id: 12,
              reset_counter: 0, estimator_type: 0, quality: 0 } },
  { name: 'STATUSTEXT', seq: 40, sysid: 1, compid: 191, len: 40,
    fields: { severity: 6, text: 'vantage: viewpoint 12 relocated: 0.42 m', id: 0, chunk_seq: 0 } },
  { name: 'STATUSTEXT', seq: 41, sysid: 1, compid: 191, len: 54,
    fields: { severity: 4, text: 'nt 7 skipped: no plan after 3 attempts: static pla', id: 513,
              chunk_seq: 2 } },
  // A vehicle at its origin at boot: every byte zero. node-mavlink trims it to LEN 0, where the
  // reference C library keeps one byte (mavlink.md: "keeping at least 1"); a receiver must
  // accept both.
  { name: 'LOCAL_POSITION_NED', seq: 5, sysid: 1, compid: 1, len: 0, peerOnly: true,
    fields: { time_boot_ms: 0, x: 0, y: 0, z: 0, vx: 0, vy: 0, vz: 0 } },
];

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const CLASS_BY_NAME = {};
for (const clazz of Object.values(REGISTRY)) CLASS_BY_NAME[clazz.MSG_NAME] = clazz;

const failures = [];
function check(ok, what) {
  if (!ok) failures.push(what);
  return ok;
}

function toNumber(value) {
  // The tool writes non-finite floats as the strings "NaN", "Infinity", "-Infinity".
  return typeof value === 'string' ? Number(value) : value;
}

// Whether `actual` equals `expected` for a field of node-mavlink type `type`.
function same(type, actual, expected) {
  if (type === 'char[]') return actual === expected;  // A string: up to the first null byte.
  if (type.endsWith('[]')) {
    const itemType = type.slice(0, -2);
    return Array.isArray(actual) && actual.length === expected.length &&
           expected.every((e, i) => same(itemType, actual[i], e));
  }
  if (type === 'float') {
    const a = toNumber(actual);
    if (typeof a !== 'number') return false;
    if (Number.isNaN(expected)) return Number.isNaN(a);
    return Object.is(Math.fround(a), Math.fround(expected));
  }
  if (type === 'uint64_t' || type === 'int64_t') {
    return (typeof actual === 'bigint' || typeof actual === 'string') &&
           BigInt(actual) === BigInt(expected);
  }
  return actual === expected;
}

function show(value) {
  if (Array.isArray(value)) return `[${value.map(show).join(', ')}]`;
  return typeof value === 'bigint' ? `${value}n` : JSON.stringify(value) ?? String(value);
}

// Compares every field of `actual` (keyed by MAVLink names) against the oracle entry.
function checkFields(where, clazz, entry, actualOf) {
  const oracleNames = Object.keys(entry.fields).sort();
  const classNames = clazz.FIELDS.map((f) => f.source).sort();
  check(show(oracleNames) === show(classNames),
        `${where}: the oracle's fields ${show(oracleNames)} are not node-mavlink's ${show(classNames)}`);
  for (const field of clazz.FIELDS) {
    const expected = entry.fields[field.source];
    const actual = actualOf(field);
    check(same(field.type, actual, expected),
          `${where}: ${field.source} is ${show(actual)}, expected ${show(expected)}` +
          (field.type.startsWith('float') ? ' (compared as float32)' : ''));
  }
}

// node-mavlink splits and parses `bytes` as one stream, fed in 7-byte chunks (frames straddle
// chunk boundaries). Resolves with the packets, the splitter and the CRC errors it reported.
function nodeDecode(bytes) {
  return new Promise((resolve, reject) => {
    const crcErrors = [];
    const splitter = new MavLinkPacketSplitter({}, { onCrcError: (b) => crcErrors.push(b) });
    const parser = new MavLinkPacketParser();
    const packets = [];
    splitter.pipe(parser);
    parser.on('data', (packet) => packets.push(packet));
    parser.on('end', () => resolve({ packets, splitter, crcErrors }));
    splitter.on('error', reject);
    parser.on('error', reject);
    for (let i = 0; i < bytes.length; i += 7) splitter.write(bytes.subarray(i, i + 7));
    splitter.end();
  });
}

function runTool(mode, input) {
  const r = spawnSync(toolPath, [mode], { input, encoding: 'utf8' });
  if (r.error) {
    console.error(`mavlink_peer_test: cannot run ${toolPath}: ${r.error.message}`);
    process.exit(1);
  }
  return r;
}

// (a) Vantage encodes, node-mavlink decodes.
async function vantageToNode() {
  const expected = ORACLE.filter((e) => !e.peerOnly);
  const r = runTool('encode', '');
  if (!check(r.status === 0, `(a) mavlink_peer_tool encode exited ${r.status}: ${r.stderr}`)) return;
  const lines = r.stdout.split('\n').filter((l) => l.length > 0);
  if (!check(lines.length === expected.length,
             `(a) the tool printed ${lines.length} frames, the oracle has ${expected.length}`)) {
    return;
  }
  const frames = lines.map((line, i) => {
    const [name, hex, ...rest] = line.split(' ');
    check(rest.length === 0 && /^[0-9a-f]+$/.test(hex), `(a) line ${i + 1} is not "NAME hex": ${line}`);
    check(name === expected[i].name, `(a) line ${i + 1} is ${name}, the oracle's is ${expected[i].name}`);
    if (expected[i].hex) {
      check(hex === expected[i].hex,
            `(a) frame ${i + 1} (${name}) is not the reference vector:\n  got      ${hex}\n` +
            `  expected ${expected[i].hex}`);
    }
    expected[i].toolHex = hex;
    return Buffer.from(hex, 'hex');
  });

  const { packets, splitter, crcErrors } = await nodeDecode(Buffer.concat(frames));
  check(crcErrors.length === 0,
        `(a) node-mavlink reported ${crcErrors.length} CRC errors: ` +
        crcErrors.map((b) => b.toString('hex')).join(' '));
  check(splitter.validPackages === frames.length && splitter.invalidPackages === 0 &&
        splitter.unknownPackagesCount === 0,
        `(a) node-mavlink's splitter counted ${splitter.validPackages} valid, ` +
        `${splitter.invalidPackages} invalid, ${splitter.unknownPackagesCount} unknown packets ` +
        `of ${frames.length}`);
  if (!check(packets.length === frames.length,
             `(a) node-mavlink parsed ${packets.length} packets of ${frames.length}`)) {
    return;
  }
  packets.forEach((packet, i) => {
    const entry = expected[i];
    const where = `(a) frame ${i + 1} (${entry.name} seq ${entry.seq})`;
    const clazz = CLASS_BY_NAME[entry.name];
    const h = packet.header;
    check(packet.protocol instanceof MavLinkProtocolV2, `${where}: not parsed as MAVLink v2`);
    check(packet.buffer.equals(frames[i]),
          `${where}: node-mavlink split out ${packet.buffer.toString('hex')}`);
    check(h.msgid === clazz.MSG_ID, `${where}: msgid ${h.msgid}, expected ${clazz.MSG_ID}`);
    check(h.seq === entry.seq && h.sysid === entry.sysid && h.compid === entry.compid,
          `${where}: seq/sysid/compid ${h.seq}/${h.sysid}/${h.compid}, expected ` +
          `${entry.seq}/${entry.sysid}/${entry.compid}`);
    check(h.payloadLength === entry.len, `${where}: LEN ${h.payloadLength}, expected ${entry.len}`);
    check(h.incompatibilityFlags === 0 && h.compatibilityFlags === 0,
          `${where}: flags ${h.incompatibilityFlags}/${h.compatibilityFlags}, expected 0/0`);
    // The splitter validated the CRC; recompute it here too with the message's CRC_EXTRA.
    check(MSG_ID_MAGIC_NUMBER[h.msgid] === clazz.MAGIC_NUMBER &&
          x25crc(packet.buffer, 1, 2, clazz.MAGIC_NUMBER) === packet.crc,
          `${where}: checksum ${packet.crc} does not verify with CRC_EXTRA ${clazz.MAGIC_NUMBER}`);
    const data = packet.protocol.data(packet.payload, clazz);
    checkFields(where, clazz, entry, (field) => data[field.name]);
  });
  console.log(`mavlink_peer_test: (a) node-mavlink decoded ${packets.length} frames that ` +
              'Vantage encoded');
}

// (b) node-mavlink encodes, Vantage decodes.
function nodeToVantage() {
  const encoded = ORACLE.map((entry) => {
    const clazz = CLASS_BY_NAME[entry.name];
    const message = new clazz();
    for (const field of clazz.FIELDS) {
      const value = entry.fields[field.source];
      message[field.name] = field.type === 'uint64_t' ? BigInt(value) : value;
    }
    const bytes = new MavLinkProtocolV2(entry.sysid, entry.compid).serialize(message, entry.seq);
    const hex = bytes.toString('hex');
    const where = `(b) ${entry.name} seq ${entry.seq}`;
    if (entry.hex) {
      check(hex === entry.hex,
            `${where}: node-mavlink's bytes are not the reference vector:\n  got      ${hex}\n` +
            `  expected ${entry.hex}`);
    }
    if (entry.toolHex) {
      check(hex === entry.toolHex,
            `${where}: node-mavlink and Vantage encode different bytes:\n  node-mavlink ${hex}\n` +
            `  Vantage      ${entry.toolHex}`);
    }
    return hex;
  });
  // One line per frame, then all of them on one line (one stream through one parser).
  const input = encoded.join('\n') + '\n' + encoded.join('') + '\n';
  const r = runTool('decode', input);
  check(r.status === 0, `(b) mavlink_peer_tool decode exited ${r.status}: ${r.stderr.trim()}`);
  const records = r.stdout.split('\n').filter((l) => l.length > 0).map((l) => JSON.parse(l));
  for (const record of records) {
    if (record.error) check(false, `(b) the tool rejected line ${record.line}: ${record.error}`);
  }
  const decoded = records.filter((rec) => !rec.error);
  if (!check(decoded.length === 2 * ORACLE.length,
             `(b) the tool decoded ${decoded.length} frames, expected ${2 * ORACLE.length}`)) {
    return;
  }
  decoded.forEach((rec, k) => {
    const i = k % ORACLE.length;
    const entry = ORACLE[i];
    const clazz = CLASS_BY_NAME[entry.name];
    const line = k < ORACLE.length ? i + 1 : ORACLE.length + 1;
    const where = `(b) ${k < ORACLE.length ? 'frame' : 'stream frame'} ${i + 1} ` +
                  `(${entry.name} seq ${entry.seq})`;
    check(rec.line === line, `${where}: came from line ${rec.line}, expected ${line}`);
    check(rec.name === entry.name && rec.msgid === clazz.MSG_ID,
          `${where}: decoded as ${rec.name} (${rec.msgid})`);
    check(rec.seq === entry.seq && rec.sysid === entry.sysid && rec.compid === entry.compid,
          `${where}: seq/sysid/compid ${rec.seq}/${rec.sysid}/${rec.compid}, expected ` +
          `${entry.seq}/${entry.sysid}/${entry.compid}`);
    check(rec.len === entry.len, `${where}: LEN ${rec.len}, expected ${entry.len}`);
    check(rec.incompat_flags === 0 && rec.compat_flags === 0,
          `${where}: flags ${rec.incompat_flags}/${rec.compat_flags}, expected 0/0`);
    const fields = rec.fields || {};
    check(show(Object.keys(fields).sort()) === show(Object.keys(entry.fields).sort()),
          `${where}: the tool printed the fields ${show(Object.keys(fields))}`);
    checkFields(where, clazz, entry, (field) => fields[field.source]);
  });
  console.log(`mavlink_peer_test: (b) Vantage decoded ${ORACLE.length} frames that ` +
              'node-mavlink encoded, one a line and as one stream');
}

(async () => {
  await vantageToNode();
  nodeToVantage();
  if (failures.length > 0) {
    console.error(`mavlink_peer_test: ${failures.length} mismatches:`);
    for (const f of failures) console.error(`  ${f}`);
    process.exit(1);
  }
  console.log('mavlink_peer_test: every field agrees both ways');
})().catch((err) => {
  console.error(`mavlink_peer_test: ${err.stack || err}`);
  process.exit(1);
});
