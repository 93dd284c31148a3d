// The independent-peer test of vantage-fly itself (issue 14): this script plays PX4 for
// `vantage-fly --connect` over loopback UDP using node-mavlink 2.3.0 / mavlink-mappings
// 1.0.21-20250824-1 only (pinned in package-lock.json; no code of Vantage's), and plays the LiDAR
// driver on the sensor channel with a sender written from docs/onboard.md's specification alone.
//
// (1) A flight: node-mavlink's MavLinkPacketSplitter and MavLinkPacketParser decode everything
//     vantage-fly sends (valid CRCs required); the script answers as PX4 does (1 Hz HEARTBEAT,
//     LOCAL_POSITION_NED and, once requested, ODOMETRY at 50 Hz, COMMAND_ACKs, OFFBOARD only
//     after 1 s of setpoints, arming only in OFFBOARD), with a double-integrator vehicle that
//     tracks the setpoints from the floor below the mission's start, and sends LiDAR scans at
//     10 Hz. vantage-fly must hand back at its 3 s time limit (exit 1). Checked: the command
//     sequence (SET_MESSAGE_INTERVAL ODOMETRY, DO_SET_MODE OFFBOARD after >= 1 s of setpoints,
//     ARM, DO_SET_MODE Position at the end), every setpoint (frame, type_mask, target, finite),
//     the setpoint rate (> 30 Hz) and heartbeat (component 191, type 18, autopilot 8, ~1 Hz),
//     the climb, zero CRC errors, and the .tlog (8-byte big-endian stamps + whole v2 frames that
//     node-mavlink verifies, holding what was exchanged), and the flight log (home at our start,
//     every scan taken: none rejected, no sensor dropout). The sensor-channel sender must also
//     reproduce the doc's example datagram.
// (2) No LiDAR: vantage-fly must refuse to arm (exit 2, "no LiDAR scan arrived") and never send
//     an ARM command.
// By hand: bash scripts/install-node-deps.sh; make -j1 vantage-fly (in build/); then
//   node tests/peer/fly_peer_test.js build/runtime/vantage-fly \
//        samples/missions/office_floor.mission.json
// Exit 0 pass, 1 failure, 77 skip (no node_modules; a failure when CI=true), 2 usage.
'use strict';

const { spawn } = require('node:child_process');
const dgram = require('node:dgram');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');
const zlib = require('node:zlib');

const NAME = 'fly_peer_test';
const SKIP = 77;
const PINS = { 'node-mavlink': '2.3.0', 'mavlink-mappings': '1.0.21-20250824-1' };

function unavailable(why) {
  if (process.env.CI === 'true') {
    console.error(`${NAME}: node-mavlink is required in CI: ${why}`);
    process.exit(1);
  }
  console.log(`${NAME}: SKIP: ${why}`);
  process.exit(SKIP);
}

const [flyPath, missionPath] = process.argv.slice(2);
if (!flyPath || !missionPath || process.argv.length !== 4) {
  console.error('usage: node tests/peer/fly_peer_test.js <path to vantage-fly> <mission.json>');
  process.exit(2);
}
for (const [name, version] of Object.entries(PINS)) {
  const manifest = path.join(__dirname, 'node_modules', name, 'package.json');
  if (!fs.existsSync(manifest)) {
    unavailable(`${manifest} is missing; run scripts/install-node-deps.sh (needs node and npm)`);
  }
  const installed = JSON.parse(fs.readFileSync(manifest, 'utf8')).version;
  if (installed !== version) {
    console.error(`${NAME}: ${name} ${installed} is installed, the lockfile pins ${version}; ` +
                  'run scripts/install-node-deps.sh');
    process.exit(1);
  }
}

const { MavLinkPacketSplitter, MavLinkPacketParser } = require('node-mavlink');
const {
  MAV_CMD_DO_SET_MODE,
  MAV_CMD_COMPONENT_ARM_DISARM,
  MAV_CMD_SET_MESSAGE_INTERVAL,
  MAV_RESULT_ACCEPTED,
  PX4_POSITION,
  PX4_OFFBOARD,
  ODOMETRY_ID,
  PX4_SYS,
  PX4_COMP,
  FLY_SYS,
  FLY_COMP,
  nowS,
  crc32,
  scanDatagram,
  enuToNed,
  nedToEnu,
  finite,
  Px4,
} = require('./px4_model.js');

const failures = [];
function check(ok, what) {
  if (!ok) failures.push(what);
  return ok;
}


// The encoder must reproduce the page's own example (its hex dump), and the CRC its check value.
function checkSensorChannelEncoder() {
  check(crc32(Buffer.from('123456789')) === 0xCBF43926, 'crc32("123456789") is not 0xCBF43926');
  if (typeof zlib.crc32 === 'function') {
    check(zlib.crc32(Buffer.from('123456789')) === crc32(Buffer.from('123456789')),
          'zlib.crc32 disagrees with the CRC-32 written from the doc');
  }
  const docPath = path.join(__dirname, '..', '..', 'docs', 'onboard.md');
  const doc = fs.readFileSync(docPath, 'utf8');
  const marker = doc.indexOf('<!-- sensor_channel_test: example datagram -->');
  if (!check(marker >= 0, `${docPath} has no example datagram`)) return;
  const block = doc.slice(marker).split('```')[1];
  const hex = block.split('\n').filter((l) => /^[0-9a-f]{4}  /.test(l))
    .map((l) => l.slice(6).replace(/\s+/g, '')).join('');
  const mine = scanDatagram(1, 42, 12.5, [1, 2, 0.5], [1, 0, 0, 0],
                           [[1, 0, -0.5], [2.5, -1, 0.25]]);
  check(hex.length > 0 && mine.toString('hex') === hex,
        'the sensor-channel encoder written from docs/onboard.md does not reproduce its ' +
        `example:\n` +
        `  mine ${mine.toString('hex')}\n  doc  ${hex}`);
}



// ---------------------------------------------------------------------------------------------
// Running vantage-fly.

const children = new Set();
const tempDirs = new Set();
function cleanUp() {
  for (const child of children) {
    try { child.kill('SIGKILL'); } catch (_) { /* gone */ }
  }
  for (const dir of tempDirs) fs.rmSync(dir, { recursive: true, force: true });
}
process.on('exit', cleanUp);
process.on('uncaughtException', (err) => {
  console.error(`${NAME}: ${err.stack || err}`);
  process.exit(1);  // Runs cleanUp.
});
for (const signal of ['SIGINT', 'SIGTERM']) {
  process.on(signal, () => {
    console.error(`${NAME}: ${signal}`);
    process.exit(1);  // Runs cleanUp.
  });
}

/** A UDP port on loopback that was free a moment ago. */
async function freePort() {
  const s = dgram.createSocket('udp4');
  await new Promise((resolve, reject) => {
    s.once('error', reject);
    s.bind(0, '127.0.0.1', resolve);
  });
  const { port } = s.address();
  await new Promise((resolve) => s.close(resolve));
  return port;
}

/**
 * Runs vantage-fly against a Px4 at `startNed` (with LiDAR scans when `lidar`); resolves when it
 * has exited (killed after `limitS`) with { code, signal, output, px4, elapsedS }.
 */
async function fly(extraArgs, startNed, lidar, limitS) {
  const sensorPort = await freePort();
  const px4 = new Px4(startNed, { lidar, sensorPort });
  await px4.start();
  const args = [missionPath, '--connect', `udp://127.0.0.1:${px4.port}`,
                '--sensors', `udpin://127.0.0.1:${sensorPort}`, ...extraArgs];
  const started = nowS();
  const child = spawn(flyPath, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  children.add(child);
  let output = '';
  child.stdout.on('data', (b) => { output += b; });
  child.stderr.on('data', (b) => { output += b; });
  let killed = false;
  const killer = setTimeout(() => {
    killed = true;
    child.kill('SIGKILL');
  }, limitS * 1000);
  const { code, signal } = await new Promise((resolve) => {
    child.once('error', (err) => resolve({ code: null, signal: null, error: err }));
    // 'close': the process exited and its output was read to the end.
    child.once('close', (c, s) => resolve({ code: c, signal: s }));
  });
  clearTimeout(killer);
  children.delete(child);
  const elapsedS = nowS() - started;
  // Let the last datagrams in flight arrive and be parsed.
  await new Promise((resolve) => setTimeout(resolve, 100));
  px4.stop();
  check(!killed, `vantage-fly did not finish in ${limitS} s (killed)`);
  return { code, signal, output, px4, elapsedS, args };
}

// The .tlog: records of an 8-byte big-endian microsecond stamp and one whole MAVLink v2 frame.
function readTlog(file) {
  const bytes = fs.readFileSync(file);
  const records = [];
  let at = 0;
  while (at < bytes.length) {
    if (at + 8 + 12 > bytes.length || bytes[at + 8] !== 0xFD) {
      check(false, `${file}: no MAVLink v2 frame at byte ${at + 8} of ${bytes.length}`);
      break;
    }
    const stampUs = bytes.readBigUInt64BE(at);
    const len = bytes[at + 9];
    const signed = (bytes[at + 10] & 0x01) !== 0;
    const size = 10 + len + 2 + (signed ? 13 : 0);
    if (at + 8 + size > bytes.length) {
      check(false, `${file}: the last frame is cut short at byte ${bytes.length}`);
      break;
    }
    records.push({ stampUs, frame: bytes.subarray(at + 8, at + 8 + size) });
    at += 8 + size;
  }
  return records;
}

/** node-mavlink's verdict on frames: resolves with { packets, splitter, crcErrors }. */
function nodeSplit(frames) {
  return new Promise((resolve, reject) => {
    const crcErrors = [];
    const splitter = new MavLinkPacketSplitter({}, { onCrcError: (b) => crcErrors.push(b) });
    const parser = new MavLinkPacketParser();
    const packets = [];
    splitter.pipe(parser);
    parser.on('data', (p) => packets.push(p));
    parser.on('end', () => resolve({ packets, splitter, crcErrors }));
    splitter.on('error', reject);
    parser.on('error', reject);
    for (const f of frames) splitter.write(f);
    splitter.end();
  });
}

/** Whether `needles` occur in `haystack` in order (both arrays of Buffers). */
function isSubsequence(needles, haystack) {
  let j = 0;
  for (let i = 0; i < haystack.length && j < needles.length; ++i) {
    if (haystack[i].equals(needles[j])) ++j;
  }
  return j === needles.length;
}

const describeCommand = (c) => {
  const name = { 21: 'NAV_LAND', 176: 'DO_SET_MODE', 400: 'ARM_DISARM',
                 511: 'SET_MESSAGE_INTERVAL' };
  return `${name[c.command] || c.command}(${c.params.slice(0, 2).join(', ')})` +
         (c.result === MAV_RESULT_ACCEPTED ? '' : `->result ${c.result}`);
};

// ---------------------------------------------------------------------------------------------
// (1) The flight.

async function flightCase(startEnu) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'vantage_fly_peer_'));
  tempDirs.add(dir);
  const log = path.join(dir, 'f.jsonl');
  const tlog = path.join(dir, 'f.tlog');
  // On the floor below the mission's start: the executor climbs to the start pose.
  const startNed = enuToNed([startEnu[0], startEnu[1], 0]);
  const f = await fly(['--max-time-s', '3', '--prearm-timeout-s', '20', '--quiet',
                       '--log', log, '--tlog', tlog], startNed, true, 60);
  const { px4 } = f;
  const where = '(1) flight';
  check(f.code === 1, `${where}: vantage-fly exited ${f.code} (signal ${f.signal}), expected 1 ` +
                      `(the time limit); its output:\n${f.output}`);
  check(!/error/i.test(f.output), `${where}: vantage-fly's output mentions an error:\n${f.output}`);

  // Everything it sent was a valid MAVLink v2 frame from 1/191.
  check(px4.crcErrors.length === 0,
        `${where}: node-mavlink counted ${px4.crcErrors.length} CRC errors: ` +
        px4.crcErrors.slice(0, 5).map((b) => b.toString('hex')).join(' '));
  check(px4.splitter.invalidPackages === 0 && px4.splitter.unknownPackagesCount === 0,
        `${where}: node-mavlink's splitter counted ${px4.splitter.invalidPackages} invalid and ` +
        `${px4.splitter.unknownPackagesCount} unknown packets`);
  check(px4.splitter.validPackages === px4.received.length && px4.received.length > 0,
        `${where}: ${px4.splitter.validPackages} valid packets, ${px4.received.length} parsed`);
  check(px4.notV2 === 0, `${where}: ${px4.notV2} frames were not MAVLink v2`);
  check(px4.wrongSource === 0, `${where}: ${px4.wrongSource} frames were not from 1/191`);
  check(Object.keys(px4.otherMessages).length === 0,
        `${where}: unexpected messages ${JSON.stringify(px4.otherMessages)}`);

  // Its status line for the ground station, as node-mavlink decodes it: the flight stopped at
  // the time limit before any viewpoint was reached. The line is longer than one STATUSTEXT's
  // 50 bytes, so it comes in chunks that share a non-zero id, numbered from 0, the last one
  // shorter than 50 bytes.
  const lines = px4.statusTexts.map((x) => `${x.severity} ${x.id}/${x.chunkSeq} ${x.text}`);
  const chunks = px4.statusTexts;
  const inOrder = chunks.length >= 2 && chunks.every((x, i) => x.id === chunks[0].id &&
                                                          x.chunkSeq === i && x.severity === 4) &&
                  chunks[0].id !== 0 && chunks.slice(0, -1).every((x) => x.text.length === 50) &&
                  chunks[chunks.length - 1].text.length < 50;
  const joined = chunks.map((x) => x.text).join('');
  check(inOrder && /^vantage: stopped: 0\/\d+ viewpoints visited, 0 skipped$/.test(joined),
        `${where}: expected the STATUSTEXT chunks of "vantage: stopped: 0/N viewpoints visited, ` +
        `0 skipped" (severity 4), got ${JSON.stringify(lines)}`);

  // The commands: SET_MESSAGE_INTERVAL(ODOMETRY), DO_SET_MODE OFFBOARD after >= 1 s of setpoints,
  // ARM, and DO_SET_MODE Position at the time limit. Retries (a temporarily rejected command sent
  // again) are collapsed.
  const cmds = px4.commands;
  for (const c of cmds) {
    check(c.targetSystem === PX4_SYS && c.targetComponent === PX4_COMP,
          `${where}: ${describeCommand(c)} targets ${c.targetSystem}/${c.targetComponent}`);
    check(finite(c.params), `${where}: ${describeCommand(c)} has non-finite params`);
  }
  const collapsed = cmds.filter((c, i) => i === 0 || c.command !== cmds[i - 1].command ||
                                          c.params.some((p, k) => p !== cmds[i - 1].params[k]));
  const summary = collapsed.map(describeCommand);
  const is = (c, command, p1, p2) => c && c.command === command && c.params[0] === p1 &&
                                     (p2 === undefined || c.params[1] === p2);
  check(collapsed.length === 4 &&
        is(collapsed[0], MAV_CMD_SET_MESSAGE_INTERVAL, ODOMETRY_ID, 20000) &&
        is(collapsed[1], MAV_CMD_DO_SET_MODE, 1, PX4_OFFBOARD) &&
        is(collapsed[2], MAV_CMD_COMPONENT_ARM_DISARM, 1) &&
        is(collapsed[3], MAV_CMD_DO_SET_MODE, 1, PX4_POSITION),
        `${where}: the commands were ${summary.join(', ')}; expected SET_MESSAGE_INTERVAL(331, ` +
        '20000), DO_SET_MODE(1, 6), ARM_DISARM(1, 0), DO_SET_MODE(1, 3)');
  const offboard = cmds.find((c) => is(c, MAV_CMD_DO_SET_MODE, 1, PX4_OFFBOARD) &&
                                    c.result === MAV_RESULT_ACCEPTED);
  const rejected = cmds.filter((c) => c.result !== MAV_RESULT_ACCEPTED);
  check(offboard && px4.offboardAcceptedS - px4.firstSetpointS >= 1.0,
        `${where}: OFFBOARD was ${offboard ? 'accepted' : 'never accepted'} after ` +
        `${offboard ? offboard.streamedS.toFixed(2) : '-'} s of setpoints`);
  check(px4.offboardAcceptedS < 0 || px4.commands[0].t < px4.offboardAcceptedS,
        `${where}: OFFBOARD before the ODOMETRY request`);
  const arm = cmds.find((c) => c.command === MAV_CMD_COMPONENT_ARM_DISARM);
  check(arm && offboard && arm.t >= offboard.t && arm.result === MAV_RESULT_ACCEPTED,
        `${where}: ARM was not sent (and accepted) after OFFBOARD`);
  check(px4.odometry, `${where}: ODOMETRY was never requested`);

  // Every setpoint: MAV_FRAME_LOCAL_NED, type_mask 0x0800 (yaw rate ignored), to us, finite.
  let bad = 0;
  let firstBad = null;
  for (const { data: s, sysid, compid } of px4.setpoints) {
    const values = [s.x, s.y, s.z, s.vx, s.vy, s.vz, s.afx, s.afy, s.afz, s.yaw, s.yawRate];
    const ok = s.coordinateFrame === 1 && s.typeMask === 0x0800 && s.targetSystem === PX4_SYS &&
               s.targetComponent === PX4_COMP && finite(values) && sysid === FLY_SYS &&
               compid === FLY_COMP && Math.abs(s.yaw) <= Math.PI + 1e-6;
    if (!ok) {
      ++bad;
      firstBad = firstBad || s;
    }
  }
  check(bad === 0, `${where}: ${bad} of ${px4.setpoints.length} setpoints are malformed, the ` +
                   `first: ${JSON.stringify(firstBad)}`);
  const sp = px4.setpoints;
  const spSpanS = sp.length > 1 ? sp[sp.length - 1].t - sp[0].t : 0;
  const spRate = spSpanS > 0 ? (sp.length - 1) / spSpanS : 0;
  check(spRate > 30, `${where}: setpoints at ${spRate.toFixed(1)} Hz (${sp.length} in ` +
                     `${spSpanS.toFixed(2)} s), expected > 30 Hz`);
  // Setpoints went on after arming, right up to the hand-back.
  const handBack = collapsed[collapsed.length - 1];
  const flying = sp.filter((s) => arm && handBack && s.t > arm.t && s.t <= handBack.t).length;
  check(flying > 50, `${where}: only ${flying} setpoints between ARM and the hand-back`);

  // Its heartbeat: the onboard computer, 1 Hz.
  const hbs = px4.heartbeats;
  check(hbs.every((h) => h.sysid === FLY_SYS && h.compid === FLY_COMP && h.type === 18 &&
                         h.autopilot === 8),
        `${where}: heartbeats not all from 1/191 with type 18 (onboard controller) and ` +
        `autopilot 8 (invalid): ${JSON.stringify(hbs.slice(0, 3))}`);
  const hbSpanS = hbs.length > 1 ? hbs[hbs.length - 1].t - hbs[0].t : 0;
  const hbPeriod = hbs.length > 1 ? hbSpanS / (hbs.length - 1) : Infinity;
  check(hbs.length >= 3 && hbPeriod > 0.8 && hbPeriod < 1.25,
        `${where}: ${hbs.length} heartbeats, every ${hbPeriod.toFixed(2)} s, expected ~1 Hz`);

  // The vehicle climbed towards the start pose.
  check(px4.minZ < -0.3,
        `${where}: the vehicle never climbed: lowest NED z ${px4.minZ.toFixed(2)} m`);
  check(px4.scansSent > 10, `${where}: only ${px4.scansSent} scans sent`);

  // The logs: written whole, no .tmp left behind; the .tlog holds what was exchanged.
  const leftovers = fs.readdirSync(dir).filter((n) => n.endsWith('.tmp'));
  check(leftovers.length === 0, `${where}: left behind ${leftovers.join(', ')}`);
  // The flight log: the executor took the doc-written scans all along (none rejected, no
  // dropout), and its home is our start, NED turned back to ENU (yaw: q = identity faces north,
  // pi/2 in ENU).
  let logSummary = 'no flight log';
  if (check(fs.existsSync(log), `${where}: no flight log ${log}`)) {
    const lines = fs.readFileSync(log, 'utf8').split('\n').filter((l) => l.length > 0)
      .map((l) => JSON.parse(l));
    const header = lines.find((l) => l.type === 'header');
    const home = lines.find((l) => l.type === 'home');
    const s = lines.find((l) => l.type === 'summary');
    check(header && header.vehicle === 'mavlink', `${where}: the flight log's header is not ` +
                                                  `vehicle "mavlink": ${JSON.stringify(header)}`);
    const startFloor = [startEnu[0], startEnu[1], 0];
    check(home && home.p.every((v, i) => Math.abs(v - startFloor[i]) < 0.01) &&
          Math.abs(home.yaw - Math.PI / 2) < 0.01,
          `${where}: the flight log's home is ${JSON.stringify(home)}, expected p ` +
          `${JSON.stringify(startFloor)}, yaw pi/2`);
    if (check(s, `${where}: the flight log has no summary`)) {
      check(s.scans >= 15 && s.scans_rejected === 0 && s.sensor_dropouts === 0,
            `${where}: the executor took ${s.scans} scans, rejected ${s.scans_rejected}, ` +
            `${s.sensor_dropouts} sensor dropouts (${px4.scansSent} scans sent)`);
      logSummary = `flight log: ${s.scans} scans taken, ${s.scans_rejected} rejected, ` +
                   `${s.sensor_dropouts} dropouts`;
    }
  }
  let tlogSummary = 'no .tlog';
  if (check(fs.existsSync(tlog), `${where}: no ${tlog}`)) {
    const records = readTlog(tlog);
    const frames = records.map((r) => r.frame);
    const { packets, splitter, crcErrors } = await nodeSplit(frames);
    check(crcErrors.length === 0 && splitter.invalidPackages === 0 &&
          splitter.unknownPackagesCount === 0 && packets.length === records.length,
          `${where}: node-mavlink took ${packets.length} of the .tlog's ${records.length} frames ` +
          `(${crcErrors.length} CRC errors, ${splitter.invalidPackages} invalid, ` +
          `${splitter.unknownPackagesCount} unknown)`);
    const sentByFly = frames.filter((b) => b[5] === FLY_SYS && b[6] === FLY_COMP);
    const fromUs = frames.filter((b) => b[5] === PX4_SYS && b[6] === PX4_COMP);
    check(records.length >= px4.received.length,
          `${where}: the .tlog has ${records.length} frames, fewer than the ` +
          `${px4.received.length} received from vantage-fly`);
    check(isSubsequence(px4.received, sentByFly),
          `${where}: the frames received from vantage-fly are not, in order, among the ` +
          `${sentByFly.length} it logged as sent`);
    check(fromUs.length > 0 && isSubsequence(fromUs, px4.sentFrames),
          `${where}: the .tlog's ${fromUs.length} frames from the autopilot are not, in order, ` +
          'among those it sent');
    let backwards = 0;
    for (let i = 1; i < records.length; ++i) {
      if (records[i].stampUs < records[i - 1].stampUs) ++backwards;
    }
    check(backwards === 0, `${where}: the .tlog's stamps go backwards ${backwards} times`);
    const spanS = records.length > 1
      ? Number(records[records.length - 1].stampUs - records[0].stampUs) / 1e6 : 0;
    tlogSummary = `.tlog ${records.length} frames (${sentByFly.length} sent, ` +
                  `${fromUs.length} received by vantage-fly) over ${spanS.toFixed(2)} s`;
  }

  const endEnu = nedToEnu(px4.p);
  console.log(`${NAME}: (1) vantage-fly exited ${f.code} after ${f.elapsedS.toFixed(1)} s; ` +
              `commands ${cmds.map(describeCommand).join(', ')}` +
              (rejected.length ? ` (${rejected.length} not accepted)` : ''));
  console.log(`${NAME}:     OFFBOARD after ${offboard ? offboard.streamedS.toFixed(2) : '-'} s ` +
              `of setpoints; ${sp.length} setpoints at ${spRate.toFixed(1)} Hz ` +
              `(${flying} while armed); ${hbs.length} heartbeats every ${hbPeriod.toFixed(2)} s`);
  console.log(`${NAME}:     vehicle from NED z 0 to ${px4.p[2].toFixed(2)} m (lowest ` +
              `${px4.minZ.toFixed(2)} m), ENU (${endEnu.map((v) => v.toFixed(2)).join(', ')}); ` +
              `${px4.scansSent} scans sent; ${logSummary}`);
  console.log(`${NAME}:     frames: ${px4.received.length} received from vantage-fly ` +
              `(${px4.crcErrors.length} CRC errors), ${px4.sentFrames.length} sent ` +
              `(${Object.entries(px4.sentCounts).map(([k, v]) => `${v} ${k}`).join(', ')}); ` +
              tlogSummary);
}

// ---------------------------------------------------------------------------------------------
// (2) No LiDAR: refuses to arm.

async function noLidarCase(startEnu) {
  const startNed = enuToNed([startEnu[0], startEnu[1], 0]);
  const f = await fly(['--prearm-timeout-s', '2', '--quiet'], startNed, false, 30);
  const { px4 } = f;
  const where = '(2) no LiDAR';
  check(f.code === 2, `${where}: vantage-fly exited ${f.code} (signal ${f.signal}), expected 2; ` +
                      `its output:\n${f.output}`);
  check(f.output.includes('vantage-fly: error: ') && f.output.includes('no LiDAR scan arrived'),
        `${where}: expected "vantage-fly: error: ... no LiDAR scan arrived", got:\n${f.output}`);
  const arms = px4.commands.filter((c) => c.command === MAV_CMD_COMPONENT_ARM_DISARM);
  check(arms.length === 0, `${where}: ${arms.length} ARM commands were sent`);
  check(!px4.armed, `${where}: the vehicle was armed`);
  check(px4.crcErrors.length === 0, `${where}: ${px4.crcErrors.length} CRC errors`);
  check(px4.heartbeats.length > 0, `${where}: vantage-fly sent no heartbeat`);
  console.log(`${NAME}: (2) without LiDAR vantage-fly exited ${f.code} after ` +
              `${f.elapsedS.toFixed(1)} s: "${f.output.trim()}"; commands ` +
              `${px4.commands.map(describeCommand).join(', ') || 'none'}; ` +
              `${px4.setpoints.length} hold setpoints, ${px4.received.length} frames`);
}

(async () => {
  if (!fs.existsSync(flyPath)) {
    console.error(`${NAME}: ${flyPath} does not exist (make -j1 vantage-fly)`);
    process.exit(1);
  }
  checkSensorChannelEncoder();
  const mission = JSON.parse(fs.readFileSync(missionPath, 'utf8'));
  const startEnu = mission.start && mission.start.position;
  if (!check(Array.isArray(startEnu) && startEnu.length === 3 && finite(startEnu),
             `${missionPath}: no start.position [x, y, z]`)) {
    throw new Error('no start position');
  }
  await flightCase(startEnu);
  await noLidarCase(startEnu);
})().catch((err) => {
  failures.push(`${err.stack || err}`);
}).finally(() => {
  if (failures.length > 0) {
    console.error(`${NAME}: ${failures.length} failures:`);
    for (const f of failures) console.error(`  ${f}`);
    process.exit(1);
  }
  console.log(`${NAME}: vantage-fly flew against node-mavlink's PX4 and refused without LiDAR`);
  process.exit(0);
});
