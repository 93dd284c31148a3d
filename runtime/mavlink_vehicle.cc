#include "runtime/mavlink_vehicle.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <thread>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "core/common/angles.h"
#include "core/geometry/camera_view.h"
#include "formats/mavlink.h"
#include "formats/tlog.h"

namespace vantage {

namespace mav = mavlink;

namespace {

std::string Fmt(const char* format, double value) {
  char text[160];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

const char* ResultName(uint8_t result) {
  switch (result) {
    case mav::kMavResultAccepted:
      return "accepted";
    case mav::kMavResultTemporarilyRejected:
      return "temporarily rejected";
    case mav::kMavResultDenied:
      return "denied";
    case mav::kMavResultUnsupported:
      return "unsupported";
    case mav::kMavResultFailed:
      return "failed";
    case mav::kMavResultInProgress:
      return "in progress";
    default:
      return "unknown result";
  }
}

const char* Px4ModeName(uint32_t custom_mode) {
  switch (mav::Px4MainMode(custom_mode)) {
    case 1:
      return "Manual";
    case 2:
      return "Altitude";
    case 3:
      return "Position";
    case 4:
      return "Auto";
    case 5:
      return "Acro";
    case 6:
      return "Offboard";
    case 7:
      return "Stabilized";
    default:
      return "another mode";
  }
}

}  // namespace

double SteadyLoopClock::NowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void SteadyLoopClock::SleepUntilS(double t_s) {
  const double now = NowS();
  if (t_s > now) std::this_thread::sleep_for(std::chrono::duration<double>(t_s - now));
}

Status MavlinkVehicleOptions::Validate() const {
  auto bad = [](const char* field, const char* range) {
    return Status::InvalidArgument(std::string("MavlinkVehicleOptions.") + field + " must be " +
                                   range);
  };
  if (system_id < 1 || system_id > 255) return bad("system_id", "in 1..255");
  if (component_id < 1 || component_id > 255) return bad("component_id", "in 1..255");
  if (target_system < 0 || target_system > 255) return bad("target_system", "in 0..255");
  if (target_component < 0 || target_component > 255) {
    return bad("target_component", "in 0..255");
  }
  if (!(heartbeat_period_s > 0.0 && heartbeat_period_s <= 1.0)) {
    return bad("heartbeat_period_s", "in (0, 1] (MAVLink peers expect at least 1 Hz)");
  }
  if (!(state_timeout_s > 0.0 && state_timeout_s <= 5.0)) {
    return bad("state_timeout_s", "in (0, 5]");
  }
  if (!(state_lost_land_s >= state_timeout_s && state_lost_land_s <= 30.0)) {
    return bad("state_lost_land_s", "in [state_timeout_s, 30]");
  }
  if (!(autopilot_timeout_s >= 1.0 && autopilot_timeout_s <= 30.0)) {
    return bad("autopilot_timeout_s", "in [1, 30]");
  }
  if (!(stream_before_offboard_s >= 1.0 && stream_before_offboard_s <= 10.0)) {
    return bad("stream_before_offboard_s", "in [1, 10] (PX4 wants about 1 s of setpoints)");
  }
  if (!(ack_timeout_s > 0.0 && ack_timeout_s <= 10.0)) return bad("ack_timeout_s", "in (0, 10]");
  if (command_retries < 0 || command_retries > 10) return bad("command_retries", "in 0..10");
  if (!(clock_fallback_s >= 0.1 && clock_fallback_s <= 10.0)) {
    return bad("clock_fallback_s", "in [0.1, 10]");
  }
  if (!(status_text_period_s >= 0.0 && status_text_period_s <= 10.0)) {
    return bad("status_text_period_s", "in [0, 10]");
  }
  if (status_text_queue < 1 || status_text_queue > 100000) {
    return bad("status_text_queue", "in 1..100000");
  }
  return Status::Ok();
}

const char* OffboardStateName(OffboardState state) {
  switch (state) {
    case OffboardState::kWaitingForAutopilot:
      return "waiting for the autopilot";
    case OffboardState::kWaitingForState:
      return "waiting for a position estimate";
    case OffboardState::kStreaming:
      return "streaming setpoints";
    case OffboardState::kRequestingOffboard:
      return "requesting OFFBOARD";
    case OffboardState::kRequestingArm:
      return "requesting arming";
    case OffboardState::kEngaged:
      return "engaged";
    case OffboardState::kModeTaken:
      return "mode taken away";
    case OffboardState::kFailed:
      return "failed";
  }
  return "?";
}

Eigen::Vector3d EnuToNed(const Eigen::Vector3d& v) { return {v.y(), v.x(), -v.z()}; }
Eigen::Vector3d NedToEnu(const Eigen::Vector3d& v) { return {v.y(), v.x(), -v.z()}; }
double YawEnuToNed(double yaw_enu_rad) { return WrapAngle(kPi / 2.0 - yaw_enu_rad); }
double YawNedToEnu(double yaw_ned_rad) { return WrapAngle(kPi / 2.0 - yaw_ned_rad); }

struct MavlinkVehicle::Impl {
  mav::FrameParser parser;
  uint8_t sequence = 0;
  int target_system = 0;
  int target_component = 0;
  double autopilot_heard_s = -1.0;
  mav::Heartbeat autopilot;
  bool saw_offboard = false;
  bool saw_armed = false;
  double heartbeat_sent_s = -1e9;
  double streaming_since_s = -1.0;
  double last_setpoint_s = -1.0;
  // The command waiting for its ACK.
  uint16_t command = 0;
  float command_param1 = 0;
  float command_param2 = 0;
  double command_sent_s = -1.0;
  int command_attempts = 0;
  bool ack_pending = false;
  bool ack_received = false;
  uint8_t ack_result = 0;
  // Yaw: from ODOMETRY; LOCAL_POSITION_NED has none, so it keeps the last known.
  bool have_yaw = false;
  double yaw_enu_rad = 0.0;
  double last_commanded_yaw_enu_rad = 0.0;
  bool have_odometry = false;
  // STATUSTEXT messages waiting to go out, the last one's send time, the last chunk id.
  std::deque<mav::StatusText> status_texts;
  double status_text_sent_s = -1e9;
  uint16_t status_text_id = 0;
};

MavlinkVehicle::MavlinkVehicle(const MavlinkVehicleOptions& options, std::unique_ptr<ByteLink> link,
                               LoopClock* clock, SensorSource* sensors, TlogWriter* tlog)
    : options_(options),
      link_(std::move(link)),
      clock_(clock),
      sensors_(sensors),
      tlog_(tlog),
      impl_(std::make_unique<Impl>()) {
  t0_s_ = clock_->NowS();
  impl_->target_system = options_.target_system;
  impl_->target_component = options_.target_component;
}

MavlinkVehicle::~MavlinkVehicle() = default;

double MavlinkVehicle::WallS() const { return clock_->NowS() - t0_s_; }

double MavlinkVehicle::NowS() const {
  const double wall = WallS();
  if (!options_.clock_from_autopilot) return wall;
  if (mapped_s_ < 0.0) return options_.clock_starts_at_first_stamp ? 0.0 : wall;
  return mapped_s_ + std::max(0.0, wall - wall_at_stamp_s_ - options_.clock_fallback_s);
}

void MavlinkVehicle::OnStamp(double stamp_s) {
  if (!options_.clock_from_autopilot || !std::isfinite(stamp_s)) return;
  const double now = NowS();
  // The first stamp, a stamp behind the clock (after a wall-clock fallback, or an autopilot
  // reboot) re-anchors the mapping at the clock's present value: it never goes backwards.
  // With clock_starts_at_first_stamp the clock read 0 until now, so the first stamp is 0.
  if (mapped_s_ < 0.0 || stamp_s + stamp_offset_s_ < now) stamp_offset_s_ = now - stamp_s;
  if (mapped_s_ < 0.0 && options_.clock_starts_at_first_stamp) {
    impl_->heartbeat_sent_s = -1e9;  // Was on the wall clock: the next tick sends one.
  }
  mapped_s_ = stamp_s + stamp_offset_s_;
  wall_at_stamp_s_ = WallS();
}

void MavlinkVehicle::SendFrame(const std::vector<uint8_t>& frame) {
  if (tlog_ != nullptr) {
    tlog_->Write(static_cast<uint64_t>(std::llround(std::max(0.0, NowS()) * 1e6)), frame);
  }
  if (link_->Send(frame.data(), frame.size()).ok()) ++counters_.frames_sent;
}

void MavlinkVehicle::SendCommand(uint16_t command, float param1, float param2) {
  mav::CommandLong cmd;
  cmd.command = command;
  cmd.param[0] = param1;
  cmd.param[1] = param2;
  cmd.target_system = static_cast<uint8_t>(impl_->target_system);
  cmd.target_component = static_cast<uint8_t>(impl_->target_component);
  cmd.confirmation = static_cast<uint8_t>(std::min(impl_->command_attempts, 255));
  SendFrame(mav::EncodeMessage(cmd, impl_->sequence++, static_cast<uint8_t>(options_.system_id),
                               static_cast<uint8_t>(options_.component_id)));
  ++counters_.commands_sent;
}

void MavlinkVehicle::Receive() {
  uint8_t buffer[2048];
  const double now = NowS();
  for (int datagrams = 0; datagrams < 1000; ++datagrams) {
    const size_t n = link_->Receive(buffer, sizeof(buffer));
    if (n == 0) break;
    impl_->parser.Push(buffer, n);
    mav::Frame frame;
    while (impl_->parser.Next(&frame)) {
      ++counters_.frames_received;
      if (tlog_ != nullptr) {
        tlog_->Write(static_cast<uint64_t>(std::llround(std::max(0.0, now) * 1e6)), frame.raw);
      }
      if (!frame.verified) {
        ++counters_.frames_ignored;
        continue;
      }
      if (frame.message_id == mav::Heartbeat::kId) {
        const auto hb = mav::DecodeAs<mav::Heartbeat>(frame);
        const bool is_autopilot = hb->autopilot != mav::kMavAutopilotInvalid &&
                                  hb->type != mav::kMavTypeGcs &&
                                  hb->type != mav::kMavTypeOnboardController;
        if (!is_autopilot) {
          ++counters_.frames_ignored;
          continue;
        }
        if (impl_->target_system == 0) impl_->target_system = frame.system_id;
        if (impl_->target_component == 0) impl_->target_component = frame.component_id;
      }
      // Everything else must come from the autopilot we talk to.
      if (impl_->target_system == 0 || frame.system_id != impl_->target_system ||
          frame.component_id != impl_->target_component) {
        ++counters_.frames_ignored;
        continue;
      }
      if (const auto hb = mav::DecodeAs<mav::Heartbeat>(frame)) {
        impl_->autopilot = *hb;
        impl_->autopilot_heard_s = now;
        const bool offboard = mav::Px4MainMode(hb->custom_mode) == mav::kPx4MainModeOffboard;
        const bool armed = (hb->base_mode & mav::kMavModeFlagSafetyArmed) != 0;
        if (offboard_ == OffboardState::kEngaged || offboard_ == OffboardState::kRequestingArm) {
          if (impl_->saw_offboard && !offboard) {
            Fail(OffboardState::kModeTaken,
                 std::string("the autopilot left OFFBOARD for ") + Px4ModeName(hb->custom_mode) +
                     " (a pilot or a failsafe took control); vantage-fly stops sending");
          } else if (offboard_ == OffboardState::kEngaged && impl_->saw_armed && !armed) {
            Fail(OffboardState::kModeTaken, "the vehicle was disarmed; vantage-fly stops");
          }
        }
        if (offboard) impl_->saw_offboard = true;
        if (armed && offboard_ == OffboardState::kEngaged) impl_->saw_armed = true;
      } else if (const auto lp = mav::DecodeAs<mav::LocalPositionNed>(frame)) {
        if (impl_->have_odometry) continue;  // ODOMETRY carries yaw too; prefer it.
        const Eigen::Vector3d p(lp->x, lp->y, lp->z);
        const Eigen::Vector3d v(lp->vx, lp->vy, lp->vz);
        if (!p.allFinite() || !v.allFinite()) continue;
        OnStamp(1e-3 * lp->time_boot_ms);
        state_.p_W = NedToEnu(p);
        state_.v_W = NedToEnu(v);
        state_.yaw_rad = impl_->have_yaw ? impl_->yaw_enu_rad : impl_->last_commanded_yaw_enu_rad;
        state_.valid = true;
        have_state_ = true;
        state_received_s_ = now;
      } else if (const auto od = mav::DecodeAs<mav::Odometry>(frame)) {
        const Eigen::Vector3d p(od->x, od->y, od->z);
        Eigen::Vector3d v(od->vx, od->vy, od->vz);
        const Eigen::Quaterniond q(od->q[0], od->q[1], od->q[2], od->q[3]);
        if (!p.allFinite() || !v.allFinite() || !q.coeffs().allFinite() || q.norm() < 0.5) {
          continue;
        }
        OnStamp(1e-6 * static_cast<double>(od->time_usec));
        const Eigen::Quaterniond qn = q.normalized();  // Body FRD to local NED.
        // PX4 reports the velocity in the body frame (child_frame_id MAV_FRAME_BODY_FRD, 12);
        // a local-frame velocity (1, MAV_FRAME_LOCAL_NED, or 0) is taken as is.
        if (od->child_frame_id == 12 || od->child_frame_id == mav::kMavFrameBodyNed) {
          v = qn * v;
        }
        const double yaw_ned = std::atan2(2.0 * (qn.w() * qn.z() + qn.x() * qn.y()),
                                          1.0 - 2.0 * (qn.y() * qn.y() + qn.z() * qn.z()));
        impl_->yaw_enu_rad = YawNedToEnu(yaw_ned);
        impl_->have_yaw = true;
        impl_->have_odometry = true;
        state_.p_W = NedToEnu(p);
        state_.v_W = NedToEnu(v);
        state_.yaw_rad = impl_->yaw_enu_rad;
        state_.valid = true;
        have_state_ = true;
        state_received_s_ = now;
      } else if (const auto ack = mav::DecodeAs<mav::CommandAck>(frame)) {
        if (impl_->ack_pending && ack->command == impl_->command) {
          if (ack->result == mav::kMavResultInProgress) continue;
          impl_->ack_pending = false;
          impl_->ack_received = true;
          impl_->ack_result = ack->result;
        }
      } else {
        ++counters_.frames_ignored;  // POSITION_TARGET_LOCAL_NED and the like: not used.
      }
    }
  }
}

bool MavlinkVehicle::ReadState(VehicleState* state) {
  Receive();
  if (!have_state_ || NowS() - state_received_s_ > options_.state_timeout_s) return false;
  *state = state_;
  state->t_s = NowS();
  return true;
}

bool MavlinkVehicle::PollPointCloud(PointCloudInput* cloud) {
  if (sensors_ == nullptr) return false;
  if (!sensors_->PollPointCloud(NowS(), cloud)) return false;
  last_lidar_s_ = NowS();
  pending_scan_wall_s_ = sensors_->last_scan_completed_wall_s();
  return true;
}

bool MavlinkVehicle::PollObstacles(DynamicObstacleInput* obstacles) {
  return sensors_ != nullptr && sensors_->PollObstacles(NowS(), obstacles);
}

bool MavlinkVehicle::LidarArriving(double within_s) const {
  return last_lidar_s_ >= 0.0 && NowS() - last_lidar_s_ <= within_s;
}

void MavlinkVehicle::SendSetpoint(const FlightSetpoint& setpoint) {
  if (offboard_ == OffboardState::kModeTaken || offboard_ == OffboardState::kFailed) return;
  if (!have_state_ || impl_->target_system == 0) return;  // Nothing to send to, or from.
  if (!setpoint.p_W.allFinite() || !setpoint.v_W.allFinite() || !setpoint.a_W.allFinite() ||
      !std::isfinite(setpoint.yaw_rad)) {
    ++counters_.nan_setpoints_refused;  // The executor guarantees this never happens.
    return;
  }
  const double now = NowS();
  mav::SetPositionTargetLocalNed sp;
  sp.time_boot_ms = static_cast<uint32_t>(std::llround(std::max(0.0, now) * 1000.0));
  const Eigen::Vector3d p = EnuToNed(setpoint.p_W);
  const Eigen::Vector3d v = EnuToNed(setpoint.v_W);
  const Eigen::Vector3d a = EnuToNed(setpoint.a_W);
  sp.x = static_cast<float>(p.x());
  sp.y = static_cast<float>(p.y());
  sp.z = static_cast<float>(p.z());
  sp.vx = static_cast<float>(v.x());
  sp.vy = static_cast<float>(v.y());
  sp.vz = static_cast<float>(v.z());
  sp.afx = static_cast<float>(a.x());
  sp.afy = static_cast<float>(a.y());
  sp.afz = static_cast<float>(a.z());
  sp.yaw = static_cast<float>(YawEnuToNed(setpoint.yaw_rad));
  sp.type_mask = mav::kTypeMaskPositionVelocityAccelYaw;
  sp.coordinate_frame = mav::kMavFrameLocalNed;
  sp.target_system = static_cast<uint8_t>(impl_->target_system);
  sp.target_component = static_cast<uint8_t>(impl_->target_component);
  SendFrame(mav::EncodeMessage(sp, impl_->sequence++, static_cast<uint8_t>(options_.system_id),
                               static_cast<uint8_t>(options_.component_id)));
  ++counters_.setpoints_sent;
  if (pending_scan_wall_s_ >= 0.0) {
    const double wall_now =
        std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    scan_to_setpoint_ms_.push_back(1e3 * (wall_now - pending_scan_wall_s_));
    pending_scan_wall_s_ = -1.0;
  }
  impl_->last_commanded_yaw_enu_rad = setpoint.yaw_rad;
  // The stream counts as continuous while setpoints come faster than 2 Hz (PX4's rule).
  if (impl_->streaming_since_s < 0.0 || now - impl_->last_setpoint_s > 0.5) {
    impl_->streaming_since_s = now;
  }
  impl_->last_setpoint_s = now;
  // One waiting status line after the setpoint, when its turn has come.
  if (!impl_->status_texts.empty() &&
      now - impl_->status_text_sent_s >= options_.status_text_period_s - 1e-9) {
    SendNextStatusText();
    impl_->status_text_sent_s = now;
  }
}

void MavlinkVehicle::SendNextStatusText() {
  SendFrame(mav::EncodeMessage(impl_->status_texts.front(), impl_->sequence++,
                               static_cast<uint8_t>(options_.system_id),
                               static_cast<uint8_t>(options_.component_id)));
  impl_->status_texts.pop_front();
  ++counters_.status_texts_sent;
}

void MavlinkVehicle::FlushStatusTexts() {
  if (impl_->target_system == 0) return;  // No autopilot heard: nobody to tell.
  while (!impl_->status_texts.empty()) SendNextStatusText();
  impl_->status_text_sent_s = NowS();
}

void MavlinkVehicle::QueueStatusText(uint8_t severity, const std::string& text) {
  // Ids 1..65535 in turn for chunked lines (0 means a line in one message).
  impl_->status_text_id = static_cast<uint16_t>(impl_->status_text_id % 65535 + 1);
  const std::vector<mav::StatusText> chunks =
      mav::StatusTextChunks(severity, text, impl_->status_text_id);
  if (impl_->status_texts.size() + chunks.size() >
      static_cast<size_t>(options_.status_text_queue)) {
    ++counters_.status_texts_dropped;
    return;
  }
  impl_->status_texts.insert(impl_->status_texts.end(), chunks.begin(), chunks.end());
}

void MavlinkVehicle::Fail(OffboardState state, const std::string& why) {
  if (offboard_ == OffboardState::kModeTaken || offboard_ == OffboardState::kFailed) return;
  offboard_ = state;
  failure_ = why;
}

void MavlinkVehicle::Advance(double now) {
  Impl& m = *impl_;
  // Command bookkeeping: an ACK, or a timeout and a bounded retry.
  auto command_done = [&](const char* what) -> int {  // 1 accepted, 0 waiting, -1 failed
    if (m.ack_received) {
      m.ack_received = false;
      if (m.ack_result == mav::kMavResultAccepted) return 1;
      if (m.ack_result != mav::kMavResultTemporarilyRejected ||
          m.command_attempts > options_.command_retries) {
        Fail(OffboardState::kFailed,
             std::string("the autopilot refused ") + what + ": " + ResultName(m.ack_result));
        return -1;
      }
      // Temporarily rejected: ask again after ack_timeout_s. PX4 says this while the stream is
      // still too short, which does not change within a tick.
      m.command_sent_s = now;
      m.ack_pending = false;
    }
    if (now - m.command_sent_s >= options_.ack_timeout_s) {
      if (m.command_attempts > options_.command_retries) {
        Fail(OffboardState::kFailed, std::string("no COMMAND_ACK for ") + what + " after " +
                                         std::to_string(m.command_attempts) +
                                         " attempts; check the link and that the "
                                         "autopilot is PX4");
        return -1;
      }
      ++m.command_attempts;
      m.ack_pending = true;
      m.command_sent_s = now;
      SendCommand(m.command, m.command_param1, m.command_param2);
    }
    return 0;
  };
  auto start_command = [&](uint16_t command, float p1, float p2) {
    m.command = command;
    m.command_param1 = p1;
    m.command_param2 = p2;
    m.command_attempts = 0;
    m.ack_received = false;
    m.ack_pending = false;
    m.command_sent_s = -1e9;
  };
  switch (offboard_) {
    case OffboardState::kWaitingForAutopilot:
      if (m.autopilot_heard_s >= 0.0) {
        offboard_ = OffboardState::kWaitingForState;
        // Ask for ODOMETRY at 50 Hz (it carries yaw); PX4 streams LOCAL_POSITION_NED anyway.
        // Fire and forget: the estimate's arrival is what the pre-arm check waits for.
        start_command(mav::kMavCmdSetMessageInterval, static_cast<float>(mav::Odometry::kId),
                      20000.0f);
        ++m.command_attempts;
        SendCommand(mav::kMavCmdSetMessageInterval, static_cast<float>(mav::Odometry::kId),
                    20000.0f);
      }
      break;
    case OffboardState::kWaitingForState:
      if (have_state_) offboard_ = OffboardState::kStreaming;
      break;
    case OffboardState::kStreaming:
      if (engage_requested_ && m.streaming_since_s >= 0.0 &&
          now - m.streaming_since_s >= options_.stream_before_offboard_s &&
          now - m.last_setpoint_s < 0.5) {
        offboard_ = OffboardState::kRequestingOffboard;
        start_command(mav::kMavCmdDoSetMode, mav::kMavModeFlagCustomModeEnabled,
                      mav::kPx4MainModeOffboard);
        command_done("OFFBOARD mode");
      }
      break;
    case OffboardState::kRequestingOffboard:
      if (command_done("OFFBOARD mode") == 1) {
        offboard_ = OffboardState::kRequestingArm;
        start_command(mav::kMavCmdComponentArmDisarm, 1.0f, 0.0f);
        command_done("arming");
      }
      break;
    case OffboardState::kRequestingArm:
      if (command_done("arming") == 1) offboard_ = OffboardState::kEngaged;
      break;
    case OffboardState::kEngaged:
    case OffboardState::kModeTaken:
    case OffboardState::kFailed:
      break;
  }
}

Status MavlinkVehicle::WaitForTick(double t_s) {
  if (!options_.clock_from_autopilot || mapped_s_ < 0.0) {
    clock_->SleepUntilS(t0_s_ + t_s);
    Receive();
  } else {
    // Until the autopilot's time reaches t_s (or the wall clock takes over).
    // Stamps are whole milliseconds (LOCAL_POSITION_NED) or microseconds (ODOMETRY): a stamp
    // within half a millisecond of the tick is the tick's.
    Receive();
    while (NowS() < t_s - 5e-4) {
      const double wall_target = wall_at_stamp_s_ + options_.clock_fallback_s + (t_s - mapped_s_);
      clock_->SleepUntilS(t0_s_ + std::min(WallS() + 0.0005, wall_target));
      Receive();
    }
  }
  const double now = NowS();
  // Before the first stamp a clock that starts there stands at 0: the heartbeat, which lets
  // the autopilot find us, keeps to the wall clock until then.
  const bool clock_waits = options_.clock_starts_at_first_stamp && !HasClock();
  const double heartbeat_now = clock_waits ? WallS() : now;
  if (heartbeat_now - impl_->heartbeat_sent_s >= options_.heartbeat_period_s) {
    mav::Heartbeat hb;
    hb.type = mav::kMavTypeOnboardController;
    hb.autopilot = mav::kMavAutopilotInvalid;
    hb.system_status = mav::kMavStateActive;
    SendFrame(mav::EncodeMessage(hb, impl_->sequence++, static_cast<uint8_t>(options_.system_id),
                                 static_cast<uint8_t>(options_.component_id)));
    ++counters_.heartbeats_sent;
    impl_->heartbeat_sent_s = heartbeat_now;
  }
  Advance(now);
  if (impl_->autopilot_heard_s >= 0.0 &&
      now - impl_->autopilot_heard_s > options_.autopilot_timeout_s) {
    Fail(OffboardState::kFailed, Fmt("no heartbeat from the autopilot for %.1f s: the link is lost",
                                     now - impl_->autopilot_heard_s));
  }
  if (offboard_ == OffboardState::kEngaged && have_state_ &&
      now - state_received_s_ > options_.state_lost_land_s) {
    CommandLand();
    Fail(OffboardState::kFailed,
         Fmt("no position estimate for %.1f s: landing commanded", now - state_received_s_));
  }
  if (offboard_ == OffboardState::kModeTaken || offboard_ == OffboardState::kFailed) {
    return Status(StatusCode::kInfeasible, failure_);
  }
  return Status::Ok();
}

void MavlinkVehicle::CommandLand() {
  if (impl_->target_system == 0) return;
  impl_->command_attempts = 0;
  SendCommand(mav::kMavCmdNavLand, 0.0f, 0.0f);
}

Status MavlinkVehicle::HandBack(double timeout_s) {
  if (impl_->target_system == 0) return Status::NotFound("no autopilot was heard");
  if (offboard_ == OffboardState::kModeTaken) return Status::Ok();  // Someone has it already.
  impl_->command = mav::kMavCmdDoSetMode;
  impl_->ack_pending = true;
  impl_->ack_received = false;
  impl_->command_attempts = 0;
  const double start = NowS();
  double sent = -1e9;
  while (NowS() - start < timeout_s) {
    if (NowS() - sent >= 0.3) {
      SendCommand(mav::kMavCmdDoSetMode, mav::kMavModeFlagCustomModeEnabled,
                  mav::kPx4MainModePosition);
      sent = NowS();
    }
    clock_->SleepUntilS(t0_s_ + WallS() + 0.02);
    Receive();
    if (impl_->ack_received) {
      return impl_->ack_result == mav::kMavResultAccepted
                 ? Status::Ok()
                 : Status::Infeasible(std::string("Position mode ") +
                                      ResultName(impl_->ack_result));
    }
  }
  return Status(StatusCode::kTimeout, "no COMMAND_ACK for Position mode");
}

}  // namespace vantage
