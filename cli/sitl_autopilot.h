#pragma once

// `vantage sim --sitl HOST:PORT`: the simulator plays a PX4 autopilot for vantage-fly over
// loopback (docs/onboard.md). MAVLink v2 on HOST:PORT (vantage-fly connects with
// --connect udp://HOST:PORT), the LiDAR scans and tracks on the sensor channel at the derived
// port, and PX4's offboard rules: mode and arming through COMMAND_LONG with ACKs, OFFBOARD
// refused before 1 s of setpoints, arming only in OFFBOARD, a hold when the stream stops.
// Lockstep by default: each tick waits for vantage-fly's setpoint, so the pair runs as fast as
// both compute; `realtime` paces the ticks to the wall clock.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/sim/simulator.h"

namespace vantage {

class ByteLink;

struct SitlOptions {
  /// Where to listen for vantage-fly (numeric IPv4), and the MAVLink port.
  std::string host = "127.0.0.1";
  int port = 14580;
  /// Pace the simulation to the wall clock instead of running in lockstep. Default false.
  bool realtime = false;
  /// Wall seconds to wait for vantage-fly's first frame. Default 120.
  double connect_timeout_s = 120.0;
  /// Wall seconds without a setpoint, once streaming, before vantage-fly counts as gone.
  /// Default 15 (a tick of vantage-fly's planner is far shorter).
  double stall_timeout_s = 15.0;
  /// PX4's COM_OF_LOSS_T: simulated seconds without a setpoint in OFFBOARD before it holds.
  double offboard_loss_s = 1.0;
};

/// Parses "HOST:PORT" (HOST numeric IPv4, may be empty for 127.0.0.1). Throws InputError.
SitlOptions ParseSitlAddress(const std::string& text);

class SitlAutopilot : public ExternalFlightStack {
 public:
  /// Opens the MAVLink socket (throws InputError when the port is taken).
  explicit SitlAutopilot(const SitlOptions& options);
  ~SitlAutopilot() override;

  Status Exchange(double t_s, const ExecutorInputs& inputs, FlightSetpoint* setpoint) override;
  bool done() const override { return done_; }
  bool mission_completed() const override { return landed_; }
  /// The viewpoints' outcomes vantage-fly reported in its status lines (STATUSTEXT,
  /// ViewpointStatusLine), the latest per viewpoint, by id.
  std::vector<ViewpointRecord> viewpoint_outcomes() const override;
  /// What happened, for the terminal ("vantage-fly landed after its mission", ...).
  const std::string& ending() const { return ending_; }
  int port() const { return options_.port; }
  int sensor_port() const;

 private:
  struct Impl;
  SitlOptions options_;
  std::unique_ptr<Impl> impl_;
  bool done_ = false;
  bool landed_ = false;
  std::string ending_;
};

}  // namespace vantage
