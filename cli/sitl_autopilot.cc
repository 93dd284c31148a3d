#include "cli/sitl_autopilot.h"

#include <chrono>
#include <cmath>
#include <map>
#include <thread>
#include <utility>
#include <vector>

#include "core/common/errors.h"
#include "formats/mavlink.h"
#include "formats/sensor_channel.h"
#include "runtime/link.h"
#include "runtime/mavlink_vehicle.h"  // EnuToNed and the like: the same edge, other side.

namespace vantage {

namespace mav = mavlink;

namespace {

double WallNowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

SitlOptions ParseSitlAddress(const std::string& text) {
  SitlOptions options;
  const size_t colon = text.rfind(':');
  const std::string port = colon == std::string::npos ? std::string() : text.substr(colon + 1);
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos || std::stoi(port) < 1 ||
      std::stoi(port) > 64535) {
    throw InputError("", "--sitl " + text +
                             ": expected HOST:PORT with a port in 1-64535, e.g. "
                             "--sitl 127.0.0.1:14580");
  }
  options.host = text.substr(0, colon).empty() ? "127.0.0.1" : text.substr(0, colon);
  options.port = std::stoi(port);
  return options;
}

struct SitlAutopilot::Impl {
  std::unique_ptr<ByteLink> link;
  std::unique_ptr<ByteLink> sensors;
  mav::FrameParser parser;
  uint8_t sequence = 0;
  bool peer_known = false;
  uint8_t peer_system = 0;
  uint8_t peer_component = 0;
  // PX4's state.
  uint8_t main_mode = mav::kPx4MainModePosition;
  bool armed = false;
  bool was_offboard = false;
  bool have_setpoint = false;
  mav::SetPositionTargetLocalNed setpoint;
  int64_t setpoints_received = 0;
  double stream_since_s = -1.0;  ///< Simulated time of the first setpoint of the live stream.
  double last_setpoint_s = -1e9;
  double heartbeat_s = -1e9;
  Eigen::Vector3d hold_p_W = Eigen::Vector3d::Zero();
  double hold_yaw_rad = 0.0;
  bool hold_set = false;
  double last_state_s = -1e9;
  // The sensor channel.
  uint32_t scan_sequence = 0;
  uint32_t tracks_sequence = 0;
  SensorChannelOptions channel;
  double wall_start_s = 0.0;
  // vantage-fly's status lines (STATUSTEXT): the viewpoints' outcomes, the latest per id.
  mav::StatusTextAssembler status_texts;
  std::map<int, ViewpointRecord> outcomes;
};

SitlAutopilot::SitlAutopilot(const SitlOptions& options)
    : options_(options), impl_(std::make_unique<Impl>()) {
  const std::string where = options.host + ":" + std::to_string(options.port);
  impl_->link = OpenLink(ParseLinkUrl("udpin://" + where, "--sitl"), "--sitl");
  impl_->sensors = OpenLink(
      ParseLinkUrl("udp://" + options.host + ":" + std::to_string(sensor_port()), "--sitl"),
      "--sitl");
  impl_->channel.sender_epoch = 1;
  impl_->wall_start_s = WallNowS();
}

SitlAutopilot::~SitlAutopilot() = default;

std::vector<ViewpointRecord> SitlAutopilot::viewpoint_outcomes() const {
  std::vector<ViewpointRecord> out;
  for (const auto& [id, record] : impl_->outcomes) out.push_back(record);
  return out;
}

int SitlAutopilot::sensor_port() const { return DefaultSensorChannelPort(options_.port); }

Status SitlAutopilot::Exchange(double t_s, const ExecutorInputs& inputs, FlightSetpoint* setpoint) {
  Impl& m = *impl_;
  if (options_.realtime) {
    const double wait = m.wall_start_s + t_s - WallNowS();
    if (wait > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  }
  const VehicleState* state = inputs.state;
  const bool state_ok = state != nullptr && state->valid && state->p_W.allFinite();
  if (state_ok && !m.hold_set) {
    m.hold_p_W = state->p_W;
    m.hold_yaw_rad = state->yaw_rad;
    m.hold_set = true;
  }
  const auto send = [&](const std::vector<uint8_t>& frame) {
    m.link->Send(frame.data(), frame.size());
  };
  const auto send_heartbeat = [&] {
    mav::Heartbeat hb;
    hb.type = 2;  // MAV_TYPE_QUADROTOR
    hb.autopilot = mav::kMavAutopilotPx4;
    hb.base_mode = static_cast<uint8_t>(mav::kMavModeFlagCustomModeEnabled |
                                        (m.armed ? mav::kMavModeFlagSafetyArmed : 0));
    hb.custom_mode = static_cast<uint32_t>(m.main_mode) << 16;
    hb.system_status = m.armed ? mav::kMavStateActive : mav::kMavStateStandby;
    send(mav::EncodeMessage(hb, m.sequence++, 1, mav::kMavCompIdAutopilot));
  };
  const auto send_state = [&] {
    if (!state_ok) return;  // An invalid estimate is not sent: vantage-fly sees it stop.
    mav::Odometry od;
    od.time_usec = static_cast<uint64_t>(std::llround(t_s * 1e6));
    const Eigen::Vector3d p = EnuToNed(state->p_W);
    const Eigen::Vector3d v = EnuToNed(state->v_W);
    od.x = static_cast<float>(p.x());
    od.y = static_cast<float>(p.y());
    od.z = static_cast<float>(p.z());
    const double yaw_ned = YawEnuToNed(state->yaw_rad);
    od.q = {static_cast<float>(std::cos(yaw_ned / 2.0)), 0.0f, 0.0f,
            static_cast<float>(std::sin(yaw_ned / 2.0))};
    od.vx = static_cast<float>(v.x());
    od.vy = static_cast<float>(v.y());
    od.vz = static_cast<float>(v.z());
    od.frame_id = mav::kMavFrameLocalNed;
    od.child_frame_id = mav::kMavFrameLocalNed;  // Velocity in the local frame.
    od.estimator_type = 3;                       // MAV_ESTIMATOR_TYPE_VIO, as indoors.
    send(mav::EncodeMessage(od, m.sequence++, 1, mav::kMavCompIdAutopilot));
    m.last_state_s = t_s;
  };
  const auto send_sensors = [&] {
    if (inputs.cloud != nullptr) {
      SensorScan scan;
      scan.t_s = t_s;
      scan.T_WS = inputs.cloud->T_WS;
      scan.points_S.reserve(inputs.cloud->points_S.size());
      for (const Eigen::Vector3d& q : inputs.cloud->points_S) {
        scan.points_S.push_back(q.cast<float>());
      }
      try {
        for (const auto& d : EncodeScan(scan, m.scan_sequence++, m.channel)) {
          m.sensors->Send(d.data(), d.size());
        }
      } catch (const std::invalid_argument&) {
        // A pose the format refuses (a fault); the LiDAR is then silent for this scan.
      }
    }
    if (inputs.obstacles != nullptr) {
      SensorTracks tracks;
      tracks.t_s = t_s;
      for (const DynamicObstacleTrack& t : inputs.obstacles->tracks) {
        SensorTrack st;
        st.id = t.track_id;
        st.center_W = t.center_W.cast<float>();
        st.velocity_W = t.velocity_W.cast<float>();
        st.half_size_m = t.half_size_m.cast<float>();
        tracks.tracks.push_back(st);
      }
      try {
        for (const auto& d : EncodeTracks(tracks, m.tracks_sequence++, m.channel)) {
          m.sensors->Send(d.data(), d.size());
        }
      } catch (const std::invalid_argument&) {
      }
    }
  };
  const auto ack = [&](uint16_t command, uint8_t result) {
    mav::CommandAck a;
    a.command = command;
    a.result = result;
    a.target_system = m.peer_system;
    a.target_component = m.peer_component;
    send(mav::EncodeMessage(a, m.sequence++, 1, mav::kMavCompIdAutopilot));
  };
  const auto hold_here = [&] {
    if (state_ok) {
      m.hold_p_W = state->p_W;
      m.hold_yaw_rad = state->yaw_rad;
    }
  };
  const auto handle = [&](const mav::Frame& frame) {
    if (!frame.verified) return;
    if (!m.peer_known) {
      m.peer_known = true;
      m.peer_system = frame.system_id;
      m.peer_component = frame.component_id;
    }
    if (const auto sp = mav::DecodeAs<mav::SetPositionTargetLocalNed>(frame)) {
      if (m.stream_since_s < 0.0 || t_s - m.last_setpoint_s > 0.5) m.stream_since_s = t_s;
      m.last_setpoint_s = t_s;
      m.setpoint = *sp;
      m.have_setpoint = true;
      ++m.setpoints_received;
    } else if (const auto text = mav::DecodeAs<mav::StatusText>(frame)) {
      std::string line;
      uint8_t severity = 0;
      ViewpointRecord record;
      if (m.status_texts.Add(*text, &line, &severity) && ParseViewpointStatusLine(line, &record)) {
        m.outcomes[record.id.value()] = record;
      }
    } else if (const auto cmd = mav::DecodeAs<mav::CommandLong>(frame)) {
      switch (cmd->command) {
        case mav::kMavCmdDoSetMode: {
          const auto mode = static_cast<uint8_t>(cmd->param[1]);
          if (mode == mav::kPx4MainModeOffboard) {
            const bool live = m.stream_since_s >= 0.0 && t_s - m.last_setpoint_s <= 0.5 &&
                              t_s - m.stream_since_s >= 1.0;
            if (!live) {
              ack(cmd->command, mav::kMavResultTemporarilyRejected);
              return;
            }
            m.was_offboard = true;
          } else if (m.was_offboard) {
            done_ = true;
            ending_ = "vantage-fly gave control back (Position mode)";
            hold_here();
          }
          m.main_mode = mode;
          ack(cmd->command, mav::kMavResultAccepted);
          return;
        }
        case mav::kMavCmdComponentArmDisarm:
          if (cmd->param[0] == 1.0f && m.main_mode != mav::kPx4MainModeOffboard) {
            ack(cmd->command, mav::kMavResultDenied);
            return;
          }
          m.armed = cmd->param[0] == 1.0f;
          ack(cmd->command, mav::kMavResultAccepted);
          return;
        case mav::kMavCmdSetMessageInterval:
          ack(cmd->command, mav::kMavResultAccepted);  // ODOMETRY is sent every tick anyway.
          return;
        case mav::kMavCmdNavLand:
          ack(cmd->command, mav::kMavResultAccepted);
          m.main_mode = mav::kPx4MainModeAutoLand;
          done_ = true;
          // vantage-fly also commands a landing when it lost the estimate; only a landing
          // while the estimate was flowing ends the mission.
          landed_ = t_s - m.last_state_s < 0.5;
          ending_ = landed_ ? "vantage-fly landed after its mission"
                            : "vantage-fly commanded a landing (failsafe: no estimate)";
          hold_here();
          return;
        default:
          ack(cmd->command, mav::kMavResultUnsupported);
      }
    }
  };
  const auto drain = [&] {
    uint8_t buffer[2048];
    for (size_t n; (n = m.link->Receive(buffer, sizeof(buffer))) > 0;) {
      m.parser.Push(buffer, n);
      mav::Frame frame;
      while (m.parser.Next(&frame)) handle(frame);
    }
  };

  drain();
  send_sensors();
  if (t_s - m.heartbeat_s >= 1.0 - 1e-9) {
    send_heartbeat();
    m.heartbeat_s = t_s;
  }
  send_state();
  // Lockstep: wait for the setpoint that answers this tick's estimate.
  const int64_t seen = m.setpoints_received;
  const double wait_start = WallNowS();
  double resent = wait_start;
  while (!options_.realtime && !done_ && m.setpoints_received == seen) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    drain();
    const double waited = WallNowS() - wait_start;
    const double limit =
        m.setpoints_received > 0 ? options_.stall_timeout_s : options_.connect_timeout_s;
    if (waited > limit) {
      done_ = true;
      ending_ =
          m.peer_known ? "vantage-fly stopped sending setpoints" : "vantage-fly never connected";
      return Status(
          StatusCode::kTimeout,
          m.peer_known
              ? "no setpoint from vantage-fly for " + std::to_string(static_cast<int>(limit)) + " s"
              : "vantage-fly did not connect within " + std::to_string(static_cast<int>(limit)) +
                    " s; start it with --connect udp://" + options_.host + ":" +
                    std::to_string(options_.port));
    }
    if (WallNowS() - resent > 0.25) {
      // Before vantage-fly has a state (or before it was there at all) it sends no setpoint:
      // repeat the heartbeat and the estimate, with the same stamp (its clock stays put).
      send_heartbeat();
      send_state();
      resent = WallNowS();
    }
  }
  // PX4's failsafe: OFFBOARD without setpoints for COM_OF_LOSS_T holds.
  if (m.main_mode == mav::kPx4MainModeOffboard &&
      t_s - m.last_setpoint_s > options_.offboard_loss_s) {
    m.main_mode = mav::kPx4MainModePosition;
    hold_here();
  }
  const bool flying = m.armed && m.main_mode == mav::kPx4MainModeOffboard && m.have_setpoint;
  *setpoint = FlightSetpoint();
  setpoint->t_s = t_s;
  if (flying) {
    const mav::SetPositionTargetLocalNed& sp = m.setpoint;
    setpoint->p_W = NedToEnu(Eigen::Vector3d(sp.x, sp.y, sp.z));
    setpoint->v_W = NedToEnu(Eigen::Vector3d(sp.vx, sp.vy, sp.vz));
    setpoint->a_W = NedToEnu(Eigen::Vector3d(sp.afx, sp.afy, sp.afz));
    setpoint->yaw_rad = YawNedToEnu(sp.yaw);
    if (!setpoint->p_W.allFinite() || !setpoint->v_W.allFinite() || !setpoint->a_W.allFinite() ||
        !std::isfinite(setpoint->yaw_rad)) {
      // PX4 rejects a non-finite setpoint; so does its model.
      setpoint->p_W = m.hold_p_W;
      setpoint->v_W.setZero();
      setpoint->a_W.setZero();
      setpoint->yaw_rad = m.hold_yaw_rad;
    } else {
      m.hold_p_W = setpoint->p_W;
      m.hold_yaw_rad = setpoint->yaw_rad;
    }
  } else {
    setpoint->p_W = m.hold_p_W;
    setpoint->yaw_rad = m.hold_yaw_rad;
  }
  return Status::Ok();
}

}  // namespace vantage
