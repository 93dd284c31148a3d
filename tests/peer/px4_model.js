// PX4 played with node-mavlink for fly_peer_test.js (see there): the MAVLink numbers, the
// sensor channel's scan datagram written from docs/onboard.md alone, and the autopilot model
// (HEARTBEAT, LOCAL_POSITION_NED and ODOMETRY, COMMAND_ACKs, OFFBOARD only after 1 s of
// setpoints, arming only in OFFBOARD, a double-integrator vehicle, LiDAR scans at 10 Hz).
// Required after fly_peer_test.js has checked that the pinned node-mavlink is installed.
'use strict';

const dgram = require('node:dgram');

const {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common,
} = require('node-mavlink');

// MAVLink numbers (common.xml, minimal.xml, PX4's custom modes).
const MAV_CMD_NAV_LAND = 21;
const MAV_CMD_DO_SET_MODE = 176;
const MAV_CMD_COMPONENT_ARM_DISARM = 400;
const MAV_CMD_SET_MESSAGE_INTERVAL = 511;
const MAV_RESULT_ACCEPTED = 0;
const MAV_RESULT_TEMPORARILY_REJECTED = 1;
const MAV_RESULT_DENIED = 2;
const MAV_RESULT_UNSUPPORTED = 3;
const PX4_POSITION = 3;
const PX4_AUTO = 4;
const PX4_AUTO_LAND = 6;  // Sub mode of AUTO.
const PX4_OFFBOARD = 6;
const ODOMETRY_ID = 331;
// Who is who: this script is the autopilot 1/1; vantage-fly is the companion 1/191.
const PX4_SYS = 1;
const PX4_COMP = 1;
const FLY_SYS = 1;
const FLY_COMP = 191;

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };

const T0 = process.hrtime.bigint();
/** Seconds since this script started (monotonic). */
function nowS() {
  return Number(process.hrtime.bigint() - T0) / 1e9;
}
// The autopilot booted a while before the test: its stamps do not start at zero.
const BOOT_OFFSET_S = 12.5;

// ---------------------------------------------------------------------------------------------
// The sensor channel, from docs/onboard.md ("Layout") alone.

const CRC_TABLE = (() => {
  const table = new Uint32Array(256);
  for (let n = 0; n < 256; ++n) {
    let c = n;
    for (let k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320 ^ (c >>> 1) : c >>> 1;
    table[n] = c >>> 0;
  }
  return table;
})();

/** zlib's CRC-32 (reflected 0xEDB88320, initial value and final xor 0xFFFFFFFF). */
function crc32(bytes) {
  let c = 0xFFFFFFFF;
  for (const b of bytes) c = CRC_TABLE[(c ^ b) & 0xFF] ^ (c >>> 8);
  return (c ^ 0xFFFFFFFF) >>> 0;
}

/** One scan datagram (kind 1, one fragment, at most 114 points): p_W [x,y,z], q [w,x,y,z]. */
function scanDatagram(epoch, sequence, tS, pW, qWS, pointsS) {
  const n = pointsS.length;
  const d = Buffer.alloc(100 + 12 * n);
  d.write('VSCH', 0, 'latin1');
  d.writeUInt8(1, 4);                 // version
  d.writeUInt8(1, 5);                 // kind: scan fragment
  d.writeUInt16LE(d.length, 6);       // datagram_bytes, CRC included
  d.writeUInt32LE(epoch >>> 0, 8);
  d.writeUInt32LE(sequence >>> 0, 12);
  d.writeUInt16LE(0, 16);             // fragment_index
  d.writeUInt16LE(1, 18);             // fragment_count
  d.writeUInt32LE(n, 20);             // item_total
  d.writeUInt32LE(0, 24);             // item_offset
  d.writeUInt32LE(n, 28);             // item_count
  d.writeDoubleLE(tS, 32);
  [...pW, ...qWS].forEach((v, i) => d.writeDoubleLE(v, 40 + 8 * i));
  pointsS.forEach((p, i) => p.forEach((v, k) => d.writeFloatLE(v, 96 + 12 * i + 4 * k)));
  d.writeUInt32LE(crc32(d.subarray(0, d.length - 4)), d.length - 4);
  return d;
}

// ---------------------------------------------------------------------------------------------
// PX4, played with node-mavlink.

const enuToNed = ([x, y, z]) => [y, x, -z];
const nedToEnu = ([n, e, d]) => [e, n, -d];
const finite = (v) => (Array.isArray(v) ? v.every(finite) : Number.isFinite(v));

class Px4 {
  constructor(startNed, { lidar, sensorPort }) {
    this.p = [...startNed];
    this.v = [0, 0, 0];
    this.minZ = startNed[2];
    this.mainMode = PX4_POSITION;
    this.subMode = 0;
    this.armed = false;
    this.odometry = false;
    this.lidar = lidar;
    this.sensorPort = sensorPort;
    this.peer = null;
    this.seq = 0;
    this.protocol = new MavLinkProtocolV2(PX4_SYS, PX4_COMP);
    // What vantage-fly sent.
    this.received = [];          // every frame, as node-mavlink split it
    this.heartbeats = [];        // { t, sysid, compid, type, autopilot }
    this.setpoints = [];         // { t, data, sysid, compid }
    this.commands = [];          // { t, command, params, targetSystem, targetComponent, result }
    this.statusTexts = [];       // { t, severity, text, id, chunkSeq }: STATUSTEXT as decoded
    this.otherMessages = {};     // msgid -> count
    this.crcErrors = [];
    this.notV2 = 0;
    this.wrongSource = 0;
    this.firstSetpointS = -1;
    this.lastSetpointS = -1e9;
    this.offboardAcceptedS = -1;
    this.lastSetpoint = null;
    // What it sent.
    this.sentFrames = [];
    this.sentCounts = {};
    this.scansSent = 0;
  }

  async start() {
    this.socket = dgram.createSocket('udp4');
    this.sensorSocket = dgram.createSocket('udp4');
    this.splitter = new MavLinkPacketSplitter({}, { onCrcError: (b) => this.crcErrors.push(b) });
    this.parser = new MavLinkPacketParser();
    this.splitter.pipe(this.parser);
    this.parser.on('data', (packet) => this.onPacket(packet));
    this.socket.on('message', (msg, rinfo) => {
      this.peer = { address: rinfo.address, port: rinfo.port };
      this.splitter.write(msg);
    });
    await new Promise((resolve, reject) => {
      this.socket.once('error', reject);
      this.socket.bind(0, '127.0.0.1', resolve);
    });
    this.port = this.socket.address().port;
    this.epoch = (Math.floor(Date.now() / 1000) ^ process.pid) >>> 0;
    this.scanSequence = 0;
    this.lastStepS = nowS();
    this.nextTickS = this.lastStepS;
    this.nextHeartbeatS = this.lastStepS;
    this.nextScanS = this.lastStepS;
    this.running = true;
    this.tick();
  }

  stop() {
    this.running = false;
    clearTimeout(this.timer);
    for (const s of [this.socket, this.sensorSocket]) {
      try { s.close(); } catch (_) { /* already closed */ }
    }
  }

  send(message) {
    if (!this.peer) return;  // vantage-fly speaks first: until then there is no one to answer.
    const frame = this.protocol.serialize(message, this.seq);
    this.seq = (this.seq + 1) & 0xFF;
    this.sentFrames.push(frame);
    this.sentCounts[message.constructor.MSG_NAME] =
      (this.sentCounts[message.constructor.MSG_NAME] || 0) + 1;
    this.socket.send(frame, this.peer.port, this.peer.address);
  }

  onPacket(packet) {
    const t = nowS();
    this.received.push(packet.buffer);
    const h = packet.header;
    if (!(packet.protocol instanceof MavLinkProtocolV2)) ++this.notV2;
    if (h.sysid !== FLY_SYS || h.compid !== FLY_COMP) ++this.wrongSource;
    const clazz = REGISTRY[h.msgid];
    if (!clazz) {
      this.otherMessages[h.msgid] = (this.otherMessages[h.msgid] || 0) + 1;
      return;
    }
    const m = packet.protocol.data(packet.payload, clazz);
    switch (h.msgid) {
      case minimal.Heartbeat.MSG_ID:
        this.heartbeats.push({ t, sysid: h.sysid, compid: h.compid, type: m.type,
                               autopilot: m.autopilot });
        break;
      case common.SetPositionTargetLocalNed.MSG_ID:
        if (this.firstSetpointS < 0 || t - this.lastSetpointS > 0.5) this.firstSetpointS = t;
        this.lastSetpointS = t;
        this.lastSetpoint = m;
        this.setpoints.push({ t, data: m, sysid: h.sysid, compid: h.compid });
        break;
      case common.CommandLong.MSG_ID:
        this.onCommand(t, m);
        break;
      case common.StatusText.MSG_ID:
        this.statusTexts.push({ t, severity: m.severity, text: String(m.text).replace(/\0+$/, ''),
                                id: m.id, chunkSeq: m.chunkSeq });
        break;
      default:
        this.otherMessages[clazz.MSG_NAME] = (this.otherMessages[clazz.MSG_NAME] || 0) + 1;
    }
  }

  onCommand(t, m) {
    const params = [m._param1, m._param2, m._param3, m._param4, m._param5, m._param6, m._param7];
    const record = { t, command: m.command, params, targetSystem: m.targetSystem,
                     targetComponent: m.targetComponent, result: MAV_RESULT_UNSUPPORTED };
    this.commands.push(record);
    switch (m.command) {
      case MAV_CMD_DO_SET_MODE: {
        const mode = Math.round(params[1]);
        record.result = MAV_RESULT_ACCEPTED;
        if (mode === PX4_OFFBOARD) {
          // PX4: OFFBOARD needs a live setpoint stream of about 1 s.
          record.streamedS = this.firstSetpointS < 0 ? 0 : t - this.firstSetpointS;
          const live = this.firstSetpointS >= 0 && t - this.lastSetpointS < 0.5 &&
                       record.streamedS >= 1.0;
          if (!live) {
            record.result = MAV_RESULT_TEMPORARILY_REJECTED;
          } else if (this.offboardAcceptedS < 0) {
            this.offboardAcceptedS = t;
          }
        }
        if (record.result === MAV_RESULT_ACCEPTED) {
          this.mainMode = mode;
          this.subMode = 0;
        }
        break;
      }
      case MAV_CMD_COMPONENT_ARM_DISARM:
        if (params[0] === 1 && this.mainMode !== PX4_OFFBOARD) {
          record.result = MAV_RESULT_DENIED;
        } else {
          this.armed = params[0] === 1;
          record.result = MAV_RESULT_ACCEPTED;
        }
        break;
      case MAV_CMD_SET_MESSAGE_INTERVAL:
        if (Math.round(params[0]) === ODOMETRY_ID) this.odometry = true;
        record.result = MAV_RESULT_ACCEPTED;
        break;
      case MAV_CMD_NAV_LAND:
        this.mainMode = PX4_AUTO;
        this.subMode = PX4_AUTO_LAND;
        record.result = MAV_RESULT_ACCEPTED;
        break;
      default:
        break;
    }
    const ack = new common.CommandAck();
    ack.command = m.command;
    ack.result = record.result;
    ack.targetSystem = FLY_SYS;
    ack.targetComponent = FLY_COMP;
    this.send(ack);
  }

  // The 50 Hz loop: vehicle, estimate; the 1 Hz heartbeat and 10 Hz scans ride on it. Scheduled
  // on absolute times so that the rates do not drift with timer latency.
  tick() {
    if (!this.running) return;
    const t = nowS();
    const dt = Math.min(0.1, t - this.lastStepS);
    this.lastStepS = t;
    this.stepVehicle(dt);
    this.sendState(t);
    if (t >= this.nextHeartbeatS) {
      this.sendHeartbeat();
      this.nextHeartbeatS += 1.0;
      if (this.nextHeartbeatS < t) this.nextHeartbeatS = t + 1.0;
    }
    if (this.lidar && t >= this.nextScanS) {
      this.sendScan(t);
      this.nextScanS += 0.1;
      if (this.nextScanS < t) this.nextScanS = t + 0.1;
    }
    this.nextTickS += 0.02;
    if (this.nextTickS < t) this.nextTickS = t + 0.02;
    this.timer = setTimeout(() => this.tick(), Math.max(0, (this.nextTickS - nowS()) * 1000));
  }

  stepVehicle(dt) {
    const sp = this.lastSetpoint;
    if (this.armed && this.mainMode === PX4_OFFBOARD && sp) {
      // PX4's position controller, roughly: track position and velocity, add the acceleration
      // feed-forward, clip to 4 m/s^2, integrate.
      const pSp = [sp.x, sp.y, sp.z];
      const vSp = [sp.vx, sp.vy, sp.vz];
      const aFf = [sp.afx, sp.afy, sp.afz];
      for (let i = 0; i < 3; ++i) {
        let a = aFf[i] + 4 * (pSp[i] - this.p[i]) + 3 * (vSp[i] - this.v[i]);
        a = Math.max(-4, Math.min(4, a));
        this.p[i] += this.v[i] * dt + 0.5 * a * dt * dt;
        this.v[i] += a * dt;
      }
    } else {
      // Disarmed it sits; in Position (or landing) it brakes and holds.
      for (let i = 0; i < 3; ++i) {
        this.p[i] += this.v[i] * dt;
        this.v[i] *= this.armed ? 0.5 : 0;
      }
    }
    if (this.p[2] > 0) {  // The floor (NED z = 0).
      this.p[2] = 0;
      this.v[2] = Math.min(0, this.v[2]);
    }
    this.minZ = Math.min(this.minZ, this.p[2]);
  }

  sendState(t) {
    const bootS = t + BOOT_OFFSET_S;
    const lp = new common.LocalPositionNed();
    lp.timeBootMs = Math.round(bootS * 1000);
    [lp.x, lp.y, lp.z] = this.p;
    [lp.vx, lp.vy, lp.vz] = this.v;
    this.send(lp);
    if (this.odometry) {
      const od = new common.Odometry();
      od.timeUsec = BigInt(Math.round(bootS * 1e6));
      [od.x, od.y, od.z] = this.p;
      od.q = [1, 0, 0, 0];  // Facing north: the body FRD velocity equals NED.
      [od.vx, od.vy, od.vz] = this.v;
      od.rollspeed = 0;
      od.pitchspeed = 0;
      od.yawspeed = 0;
      od.poseCovariance = new Array(21).fill(0);
      od.velocityCovariance = new Array(21).fill(0);
      od.frameId = 1;        // MAV_FRAME_LOCAL_NED
      od.childFrameId = 12;  // MAV_FRAME_BODY_FRD
      od.resetCounter = 0;
      od.estimatorType = 0;
      od.quality = 100;
      this.send(od);
    }
  }

  sendHeartbeat() {
    const hb = new minimal.Heartbeat();
    hb.type = 2;        // MAV_TYPE_QUADROTOR
    hb.autopilot = 12;  // MAV_AUTOPILOT_PX4
    hb.baseMode = 1 | (this.armed ? 128 : 0);  // CUSTOM_MODE_ENABLED, SAFETY_ARMED
    hb.customMode = ((this.mainMode << 16) | (this.subMode << 24)) >>> 0;
    hb.systemStatus = this.armed ? 4 : 3;  // MAV_STATE_ACTIVE : MAV_STATE_STANDBY
    hb.mavlinkVersion = 3;
    this.send(hb);
  }

  sendScan(t) {
    // A ring of returns on the floor around the vehicle, in the sensor frame (the sensor at the
    // vehicle, level): what a LiDAR sees of the floor.
    const pW = nedToEnu(this.p);
    const points = [];
    for (let i = 0; i < 100; ++i) {
      const a = (2 * Math.PI * i) / 100;
      points.push([1.5 * Math.cos(a), 1.5 * Math.sin(a), -pW[2] + 0.02]);
    }
    const d = scanDatagram(this.epoch, this.scanSequence++, t, pW, [1, 0, 0, 0], points);
    this.sensorSocket.send(d, this.sensorPort, '127.0.0.1');
    ++this.scansSent;
  }
}


module.exports = {
  MAV_CMD_NAV_LAND,
  MAV_CMD_DO_SET_MODE,
  MAV_CMD_COMPONENT_ARM_DISARM,
  MAV_CMD_SET_MESSAGE_INTERVAL,
  MAV_RESULT_ACCEPTED,
  MAV_RESULT_TEMPORARILY_REJECTED,
  MAV_RESULT_DENIED,
  MAV_RESULT_UNSUPPORTED,
  PX4_POSITION,
  PX4_AUTO,
  PX4_AUTO_LAND,
  PX4_OFFBOARD,
  ODOMETRY_ID,
  PX4_SYS,
  PX4_COMP,
  FLY_SYS,
  FLY_COMP,
  REGISTRY,
  nowS,
  BOOT_OFFSET_S,
  crc32,
  scanDatagram,
  enuToNed,
  nedToEnu,
  finite,
  Px4,
};
