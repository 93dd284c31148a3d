#pragma once

// Test doubles for the MAVLink adapter: an in-memory datagram link pair, a manual clock, and a
// small model of PX4's offboard behaviour (../shared/reference/mavlink.md): 1 Hz heartbeat with
// its mode in custom_mode, LOCAL_POSITION_NED at 50 Hz (ODOMETRY when asked for it), DO_SET_MODE
// OFFBOARD accepted only after about 1 s of setpoints, arming only in OFFBOARD, and a vehicle
// that tracks the setpoint as a double integrator (position and velocity feedback plus the
// acceleration feed-forward).

#include <cmath>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "formats/mavlink.h"
#include "runtime/link.h"
#include "runtime/mavlink_vehicle.h"

namespace vantage::testing {

/// Both ends of an in-memory UDP-like link; datagrams are kept whole.
struct MemoryWire {
  std::deque<std::vector<uint8_t>> to_a;
  std::deque<std::vector<uint8_t>> to_b;
};

class MemoryLink : public ByteLink {
 public:
  MemoryLink(std::shared_ptr<MemoryWire> wire, bool is_a) : wire_(std::move(wire)), a_(is_a) {}
  Status Send(const uint8_t* data, size_t size) override {
    (a_ ? wire_->to_b : wire_->to_a).emplace_back(data, data + size);
    return Status::Ok();
  }
  size_t Receive(uint8_t* buffer, size_t capacity) override {
    auto& q = a_ ? wire_->to_a : wire_->to_b;
    if (q.empty()) return 0;
    const size_t n = std::min(capacity, q.front().size());
    std::copy(q.front().begin(), q.front().begin() + static_cast<std::ptrdiff_t>(n), buffer);
    q.pop_front();
    return n;
  }
  std::string Describe() const override { return "memory"; }

 private:
  std::shared_ptr<MemoryWire> wire_;
  bool a_;
};

class ManualClock : public LoopClock {
 public:
  double NowS() override { return now_s; }
  void SleepUntilS(double t_s) override {
    now_s = std::max(now_s, t_s);
    if (on_sleep) on_sleep(now_s);
  }
  double now_s = 100.0;  // Not zero: the adapter must work from its own origin.
  /// Runs after every sleep (a test lets the autopilot answer while the adapter waits).
  std::function<void(double)> on_sleep;
};

class FakePx4 {
 public:
  explicit FakePx4(std::unique_ptr<ByteLink> link) : link_(std::move(link)) {}

  // Knobs.
  int system_id = 1;
  int component_id = 1;
  int drop_commands = 0;   ///< Ignore this many COMMAND_LONGs (no ACK).
  bool deny_arm = false;   ///< ACK arming with DENIED.
  bool send_state = true;  ///< Stream LOCAL_POSITION_NED (and ODOMETRY if asked).
  bool send_heartbeat = true;
  /// Lockstep, as vantage sim --sitl: the model's clock advances one 20 ms tick per setpoint
  /// received, and its stamps (and heartbeat period) follow that clock, not the caller's.
  bool lockstep = false;
  double sim_time_s = 0.0;
  double max_accel_mps2 = 4.0;
  Eigen::Vector3d p_ned = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ned = Eigen::Vector3d::Zero();

  // What it saw.
  uint8_t main_mode = mavlink::kPx4MainModePosition;
  bool armed = false;
  int setpoints = 0;
  int heartbeats_from_companion = 0;
  int land_commands = 0;
  std::vector<uint16_t> commands;  ///< Every COMMAND_LONG's command, in order.
  /// Called for every COMMAND_LONG received, with the model's time.
  std::function<void(uint16_t command, double now_s)> on_command;
  double offboard_since_s = -1.0;
  double first_setpoint_s = -1.0;
  double offboard_request_s = -1.0;
  mavlink::SetPositionTargetLocalNed last_setpoint;
  bool odometry_requested = false;
  /// The companion's status lines (STATUSTEXT, chunks put together), with the model's time
  /// each was completed at.
  std::vector<std::string> status_lines;
  std::vector<double> status_line_s;
  int status_messages = 0;  ///< STATUSTEXT messages (chunks count one each).

  /// A pilot flips the mode switch.
  void SwitchTo(uint8_t mode) { main_mode = mode; }

  void Step(double wall_s) {
    const int before = setpoints;
    Receive(lockstep ? sim_time_s : wall_s);
    if (lockstep) {
      if (setpoints == before && sim_time_s > 0.0) return;  // Waits for the next setpoint.
      sim_time_s += 0.02;
    }
    const double now_s = lockstep ? sim_time_s : wall_s;
    const double dt = last_s_ < 0.0 ? 0.0 : now_s - last_s_;
    last_s_ = now_s;
    if (armed && main_mode == mavlink::kPx4MainModeOffboard && setpoints > 0) {
      // PX4's position controller, roughly: track position and velocity, add the
      // acceleration feed-forward, clip, integrate.
      const auto& sp = last_setpoint;
      const Eigen::Vector3d p_sp(sp.x, sp.y, sp.z);
      const Eigen::Vector3d v_sp(sp.vx, sp.vy, sp.vz);
      const Eigen::Vector3d a_ff(sp.afx, sp.afy, sp.afz);
      Eigen::Vector3d a = a_ff + 4.0 * (p_sp - p_ned) + 3.0 * (v_sp - v_ned);
      a = a.cwiseMax(-max_accel_mps2).cwiseMin(max_accel_mps2);
      p_ned += v_ned * dt + 0.5 * a * dt * dt;
      v_ned += a * dt;
    } else if (main_mode == mavlink::kPx4MainModePosition) {
      v_ned *= 0.5;  // Position mode holds.
    }
    if (send_heartbeat && now_s - heartbeat_s_ >= 1.0) {
      mavlink::Heartbeat hb;
      hb.type = 2;  // Quadrotor.
      hb.autopilot = mavlink::kMavAutopilotPx4;
      hb.base_mode = static_cast<uint8_t>(mavlink::kMavModeFlagCustomModeEnabled |
                                          (armed ? mavlink::kMavModeFlagSafetyArmed : 0));
      hb.custom_mode = static_cast<uint32_t>(main_mode) << 16;
      hb.system_status = armed ? mavlink::kMavStateActive : mavlink::kMavStateStandby;
      Send(mavlink::EncodeMessage(hb, seq_++, Sys(), Comp()));
      heartbeat_s_ = now_s;
    }
    if (send_state && now_s - state_s_ >= 0.02 - 1e-9) {
      if (odometry_requested) {
        mavlink::Odometry od;
        od.time_usec = static_cast<uint64_t>(std::llround(now_s * 1e6));
        od.x = static_cast<float>(p_ned.x());
        od.y = static_cast<float>(p_ned.y());
        od.z = static_cast<float>(p_ned.z());
        od.vx = static_cast<float>(v_ned.x());  // Body frame; facing north, so equal to NED.
        od.vy = static_cast<float>(v_ned.y());
        od.vz = static_cast<float>(v_ned.z());
        od.q = {1, 0, 0, 0};  // Facing north.
        od.frame_id = mavlink::kMavFrameLocalNed;
        od.child_frame_id = 12;
        Send(mavlink::EncodeMessage(od, seq_++, Sys(), Comp()));
      } else {
        mavlink::LocalPositionNed lp;
        lp.time_boot_ms = static_cast<uint32_t>(std::llround(now_s * 1000.0));
        lp.x = static_cast<float>(p_ned.x());
        lp.y = static_cast<float>(p_ned.y());
        lp.z = static_cast<float>(p_ned.z());
        lp.vx = static_cast<float>(v_ned.x());
        lp.vy = static_cast<float>(v_ned.y());
        lp.vz = static_cast<float>(v_ned.z());
        Send(mavlink::EncodeMessage(lp, seq_++, Sys(), Comp()));
      }
      state_s_ = now_s;
    }
  }

  /// Sends a frame as if from this autopilot (or another system id), for the tests.
  void Send(const std::vector<uint8_t>& frame) { link_->Send(frame.data(), frame.size()); }
  uint8_t Sys() const { return static_cast<uint8_t>(system_id); }
  uint8_t Comp() const { return static_cast<uint8_t>(component_id); }

 private:
  void Ack(uint16_t command, uint8_t result) {
    mavlink::CommandAck ack;
    ack.command = command;
    ack.result = result;
    ack.target_system = 1;
    ack.target_component = 191;
    Send(mavlink::EncodeMessage(ack, seq_++, Sys(), Comp()));
  }

  void Receive(double now_s) {
    uint8_t buffer[512];
    for (size_t n; (n = link_->Receive(buffer, sizeof(buffer))) > 0;) {
      parser_.Push(buffer, n);
      mavlink::Frame frame;
      while (parser_.Next(&frame)) {
        if (const auto sp = mavlink::DecodeAs<mavlink::SetPositionTargetLocalNed>(frame)) {
          if (first_setpoint_s < 0.0 || now_s - last_setpoint_s_ > 0.5) first_setpoint_s = now_s;
          last_setpoint_s_ = now_s;
          last_setpoint = *sp;
          ++setpoints;
        } else if (const auto text = mavlink::DecodeAs<mavlink::StatusText>(frame)) {
          ++status_messages;
          std::string line;
          uint8_t severity = 0;
          if (status_assembler_.Add(*text, &line, &severity)) {
            status_lines.push_back(line);
            status_line_s.push_back(now_s);
          }
        } else if (const auto hb = mavlink::DecodeAs<mavlink::Heartbeat>(frame)) {
          if (hb->type == mavlink::kMavTypeOnboardController) ++heartbeats_from_companion;
        } else if (const auto cmd = mavlink::DecodeAs<mavlink::CommandLong>(frame)) {
          commands.push_back(cmd->command);
          if (on_command) on_command(cmd->command, now_s);
          if (drop_commands > 0) {
            --drop_commands;
            continue;
          }
          Command(*cmd, now_s);
        }
      }
    }
  }

  void Command(const mavlink::CommandLong& cmd, double now_s) {
    switch (cmd.command) {
      case mavlink::kMavCmdDoSetMode: {
        const auto mode = static_cast<uint8_t>(cmd.param[1]);
        if (mode == mavlink::kPx4MainModeOffboard) {
          offboard_request_s = now_s;
          // PX4: offboard needs a live stream of about 1 s.
          const bool live = first_setpoint_s >= 0.0 && now_s - last_setpoint_s_ < 0.5 &&
                            now_s - first_setpoint_s >= 1.0;
          if (!live) {
            Ack(cmd.command, mavlink::kMavResultTemporarilyRejected);
            return;
          }
          offboard_since_s = now_s;
        }
        main_mode = mode;
        Ack(cmd.command, mavlink::kMavResultAccepted);
        return;
      }
      case mavlink::kMavCmdComponentArmDisarm:
        if (deny_arm || (cmd.param[0] == 1.0f && main_mode != mavlink::kPx4MainModeOffboard)) {
          Ack(cmd.command, mavlink::kMavResultDenied);
          return;
        }
        armed = cmd.param[0] == 1.0f;
        Ack(cmd.command, mavlink::kMavResultAccepted);
        return;
      case mavlink::kMavCmdSetMessageInterval:
        if (static_cast<uint32_t>(cmd.param[0]) == mavlink::Odometry::kId) {
          odometry_requested = true;
        }
        Ack(cmd.command, mavlink::kMavResultAccepted);
        return;
      case mavlink::kMavCmdNavLand:
        ++land_commands;
        main_mode = mavlink::kPx4MainModeAutoLand;
        Ack(cmd.command, mavlink::kMavResultAccepted);
        return;
      default:
        Ack(cmd.command, mavlink::kMavResultUnsupported);
    }
  }

  std::unique_ptr<ByteLink> link_;
  mavlink::StatusTextAssembler status_assembler_;
  mavlink::FrameParser parser_;
  uint8_t seq_ = 0;
  double last_s_ = -1.0;
  double heartbeat_s_ = -1e9;
  double state_s_ = -1e9;
  double last_setpoint_s_ = -1e9;
};

}  // namespace vantage::testing
