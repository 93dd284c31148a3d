#pragma once

// The MAVLink v2 vehicle adapter (docs/onboard.md): PX4 offboard control of a multicopter from
// the companion computer. It implements VehicleInterface for the executor's loop, runs the
// offboard hand-shake (stream first, then OFFBOARD, then arm, each command acknowledged with a
// timeout and a bounded retry), sends the 1 Hz heartbeat from the control loop, watches for a
// pilot taking the mode away, and converts ENU (the executor's world) to NED and back. NED
// exists only in this file and its .cc.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/status.h"
#include "core/flight/vehicle_interface.h"
#include "runtime/link.h"

namespace vantage {

class TlogWriter;

/// The loop's clock: real time on the vehicle, a manual clock in tests.
class LoopClock {
 public:
  virtual ~LoopClock() = default;
  /// Seconds since an arbitrary origin.
  virtual double NowS() = 0;
  /// Returns at `t_s` (immediately when it has passed).
  virtual void SleepUntilS(double t_s) = 0;
};

/// std::chrono::steady_clock, sleeping with sleep_until.
class SteadyLoopClock : public LoopClock {
 public:
  double NowS() override;
  void SleepUntilS(double t_s) override;
};

/// Where scans and tracks come from (the sensor channel); polled like the vehicle.
class SensorSource {
 public:
  virtual ~SensorSource() = default;
  virtual bool PollPointCloud(double now_s, PointCloudInput* cloud) = 0;
  virtual bool PollObstacles(double now_s, DynamicObstacleInput* obstacles) = 0;
  /// Wall time (steady clock, seconds) at which the scan last handed out arrived whole; < 0
  /// when unknown. For the scan-to-setpoint latency only.
  virtual double last_scan_completed_wall_s() const { return -1.0; }
};

struct MavlinkVehicleOptions {
  /// Our system id. PX4 expects its companion computer on its own system id (1).
  int system_id = 1;
  /// Our component id: MAV_COMP_ID_ONBOARD_COMPUTER.
  int component_id = 191;
  /// The autopilot's system and component id; 0 = the first autopilot heard.
  int target_system = 0;
  int target_component = 0;
  /// Heartbeat period, seconds (MAVLink's 1 Hz).
  double heartbeat_period_s = 1.0;
  /// A state estimate older than this is no estimate: ReadState() returns false and the
  /// executor holds. Seconds.
  double state_timeout_s = 0.5;
  /// With no estimate for this long in flight, the adapter commands a landing and the loop
  /// stops. Seconds.
  double state_lost_land_s = 2.0;
  /// No heartbeat from the autopilot for this long: the link is lost. Seconds (about 3
  /// missed 1 Hz heartbeats).
  double autopilot_timeout_s = 3.5;
  /// Setpoints stream this long before OFFBOARD is requested (PX4 wants about 1 s). Seconds.
  double stream_before_offboard_s = 1.2;
  /// Each command waits this long for its COMMAND_ACK, seconds, and is sent at most
  /// 1 + command_retries times.
  double ack_timeout_s = 1.0;
  int command_retries = 3;
  /// Take the loop's clock from the autopilot's time stamps (ODOMETRY time_usec,
  /// LOCAL_POSITION_NED time_boot_ms) once the first arrives: WaitForTick(t) returns when the
  /// autopilot's time has reached t. A real autopilot's stamps run with real time; a lockstep
  /// simulator's (vantage sim --sitl) advance only as setpoints arrive, so the pair runs as fast
  /// as both can compute. When no stamp arrives for clock_fallback_s of wall time, the clock
  /// runs on with the wall clock, so the failsafes still fire. Default true.
  bool clock_from_autopilot = true;
  /// Seconds of wall time without a stamp before the clock falls back to the wall clock.
  double clock_fallback_s = 1.0;
  /// With clock_from_autopilot: the loop clock reads 0 until the first stamp arrives, and
  /// that stamp is its 0. The flight's times then do not depend on how long vantage-fly
  /// waited for the autopilot, so that a lockstep SITL flight repeats exactly
  /// (vantage-fly --deterministic). The caller restarts its ticks at HasClock(). Default false.
  bool clock_starts_at_first_stamp = false;
  /// Status lines for the ground station (QueueStatusText): at most one STATUSTEXT message
  /// every status_text_period_s seconds, sent after a tick's setpoint, so that a burst of
  /// events does not crowd the setpoint stream; at most status_text_queue messages wait,
  /// newer ones are dropped (and counted). Defaults 0.1 s (10 Hz) and 256.
  double status_text_period_s = 0.1;
  int status_text_queue = 256;
  /// OK, or which field is out of range.
  Status Validate() const;
};

/// Where the offboard hand-shake stands.
enum class OffboardState {
  kWaitingForAutopilot,  ///< No autopilot heartbeat yet.
  kWaitingForState,      ///< Heard the autopilot; no position estimate yet.
  kStreaming,            ///< Streaming setpoints before asking for OFFBOARD.
  kRequestingOffboard,   ///< DO_SET_MODE sent, waiting for its ACK and the mode.
  kRequestingArm,        ///< ARM sent, waiting for its ACK and the armed flag.
  kEngaged,              ///< Armed in OFFBOARD: the executor flies.
  kModeTaken,            ///< Someone else took the mode away or disarmed: we stop.
  kFailed,               ///< A command was refused or never acknowledged, or the link died.
};

const char* OffboardStateName(OffboardState state);

/// ENU <-> NED (MAVLink's local frame): x_ned = y_enu, y_ned = x_enu, z_ned = -z_enu.
Eigen::Vector3d EnuToNed(const Eigen::Vector3d& v_enu);
Eigen::Vector3d NedToEnu(const Eigen::Vector3d& v_ned);
/// yaw_ned = pi/2 - yaw_enu, wrapped to (-pi, pi]; the same map takes NED back to ENU.
double YawEnuToNed(double yaw_enu_rad);
double YawNedToEnu(double yaw_ned_rad);

class MavlinkVehicle : public VehicleInterface {
 public:
  /// `clock` must outlive the adapter; `sensors` and `tlog` may be null.
  MavlinkVehicle(const MavlinkVehicleOptions& options, std::unique_ptr<ByteLink> link,
                 LoopClock* clock, SensorSource* sensors, TlogWriter* tlog);
  ~MavlinkVehicle() override;

  bool ReadState(VehicleState* state) override;
  bool PollPointCloud(PointCloudInput* cloud) override;
  bool PollObstacles(DynamicObstacleInput* obstacles) override;
  void SendSetpoint(const FlightSetpoint& setpoint) override;
  /// Sleeps until `t_s` on the loop clock (seconds since construction), then reads the link,
  /// sends the heartbeat when due and advances the hand-shake. Not OK when the hand-shake
  /// failed, the mode was taken, the autopilot went silent or the state was lost too long
  /// (after commanding a landing).
  Status WaitForTick(double t_s) override;

  OffboardState offboard_state() const { return offboard_; }
  bool engaged() const { return offboard_ == OffboardState::kEngaged; }
  /// The latest estimate, even when old (for the pre-arm checks).
  bool HasState() const { return have_state_; }
  /// Whether a stamp from the autopilot arrived (the loop clock follows the stamps).
  bool HasClock() const { return mapped_s_ >= 0.0; }
  /// Whether a LiDAR scan arrived in the last `within_s` seconds.
  bool LidarArriving(double within_s) const;
  /// Why the adapter stopped (empty while fine).
  const std::string& failure() const { return failure_; }
  /// Gives control back: asks the autopilot for Position mode (it holds), waiting up to
  /// `timeout_s` for the ACK. Best effort; returns what happened.
  Status HandBack(double timeout_s);
  /// Asks the autopilot to land where it is (MAV_CMD_NAV_LAND). Best effort.
  void CommandLand();
  /// Seconds on the loop clock since construction.
  double NowS() const;
  /// Queues a line for the operator's ground station (MAVLink STATUSTEXT, chunked when longer
  /// than 50 bytes, cut at 250). MAV_SEVERITY `severity` (4 warning, 5 notice, 6 info). Sent
  /// with the setpoints (see status_text_period_s), from this system and component; the
  /// autopilot forwards them to the ground station. Nothing is sent before the autopilot is
  /// heard.
  void QueueStatusText(uint8_t severity, const std::string& text);
  /// Sends every waiting status line now (at the end of a flight, before landing or handing
  /// back, when no more setpoints carry them).
  void FlushStatusTexts();
  /// Starts the hand-shake once the pre-arm checks passed: after streaming for
  /// stream_before_offboard_s, OFFBOARD is requested, then arming.
  void BeginEngage() { engage_requested_ = true; }

  struct Counters {
    int64_t frames_sent = 0;
    int64_t frames_received = 0;
    int64_t frames_ignored = 0;  ///< From other systems or components, or not decoded.
    int64_t heartbeats_sent = 0;
    int64_t setpoints_sent = 0;
    int64_t commands_sent = 0;
    int64_t nan_setpoints_refused = 0;
    int64_t status_texts_sent = 0;     ///< STATUSTEXT messages (chunks count one each).
    int64_t status_texts_dropped = 0;  ///< Not queued: the queue was full.
  };
  const Counters& counters() const { return counters_; }
  /// Wall time from the datagram that completed a scan to the first setpoint sent after the
  /// executor took that scan, milliseconds, one entry per scan (needs a SensorChannelSource).
  const std::vector<double>& scan_to_setpoint_ms() const { return scan_to_setpoint_ms_; }

 private:
  struct Impl;
  void Receive();
  void SendCommand(uint16_t command, float param1, float param2);
  void SendFrame(const std::vector<uint8_t>& frame);
  // Sends the first waiting status-text message (there must be one).
  void SendNextStatusText();
  void Advance(double now_s);
  void Fail(OffboardState state, const std::string& why);

  MavlinkVehicleOptions options_;
  std::unique_ptr<ByteLink> link_;
  LoopClock* clock_;
  SensorSource* sensors_;
  TlogWriter* tlog_;
  std::unique_ptr<Impl> impl_;
  double t0_s_ = 0.0;
  OffboardState offboard_ = OffboardState::kWaitingForAutopilot;
  std::string failure_;
  bool have_state_ = false;
  VehicleState state_;
  double state_received_s_ = -1.0;
  double last_lidar_s_ = -1.0;
  bool engage_requested_ = false;
  double pending_scan_wall_s_ = -1.0;
  std::vector<double> scan_to_setpoint_ms_;
  // The autopilot clock: loop time = stamp + stamp_offset_s_, frozen between stamps for at
  // most clock_fallback_s of wall time.
  void OnStamp(double stamp_s);
  double WallS() const;
  double stamp_offset_s_ = 0.0;
  double mapped_s_ = -1.0;  ///< Loop time of the newest stamp; < 0 before the first.
  double wall_at_stamp_s_ = 0.0;
  Counters counters_;
};

}  // namespace vantage
