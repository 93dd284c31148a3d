#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "core/common/mission.h"
#include "core/common/progress.h"
#include "core/common/status.h"
#include "core/flight/flight_log.h"
#include "core/flight/mission_executor.h"
#include "core/flight/occupancy_map.h"
#include "core/sim/faults.h"
#include "core/sim/lidar.h"
#include "core/sim/perception.h"
#include "core/sim/report.h"
#include "core/sim/vehicle.h"
#include "core/sim/world.h"

namespace vantage {

/// A flight stack outside the simulator (vantage sim --sitl, docs/onboard.md): instead of
/// stepping the in-process executor, the simulator hands each tick's inputs over and gets that
/// tick's setpoint back, in lockstep.
class ExternalFlightStack {
 public:
  virtual ~ExternalFlightStack() = default;
  /// Inputs of the tick at `t_s` (the estimate may be invalid, the scan and tracks absent);
  /// blocks until the setpoint for it is known. Not OK when the other side is gone.
  virtual Status Exchange(double t_s, const ExecutorInputs& inputs, FlightSetpoint* setpoint) = 0;
  /// The other side has ended the flight (it asked to land, or gave control back).
  virtual bool done() const = 0;
  /// It ended by landing after its mission (not by giving up or a time limit).
  virtual bool mission_completed() const = 0;
  /// The viewpoints' outcomes as the other side reported them (id, outcome, reason; no pose),
  /// in any order; the report is built from them. Empty when it reports none.
  virtual std::vector<ViewpointRecord> viewpoint_outcomes() const { return {}; }
};

/// Settings of the closed-loop simulation (docs/simulator.md).
struct SimulatorOptions {
  /// Rate at which the executor is stepped and setpoints are sent [Hz]. Default 50 Hz.
  double setpoint_rate_hz = 50.0;
  /// Simulated time after which the flight is stopped [s]. 0 (default) derives it from the
  /// mission: 120 s + 4 x its estimated flight time + 10 s per viewpoint.
  double max_time_s = 0.0;
  /// Let the executor adapt the capture yaw of blocked viewpoints with the view-angle planner.
  /// When false the executor gets the mission without its segments, so it has no surface to
  /// score and flies the nominal yaws. Default true.
  bool view_angle_adaptation = true;
  /// Feed the perceived tracks of moving obstacles to the executor (and so to the MPC and the
  /// map's dynamic-return filter). When false the obstacles still move in the world and are
  /// still seen by the LiDAR, but no track reaches the flight stack. Default true.
  bool dynamic_avoidance = true;
  /// Body radius for the collision monitor [m]; <= 0 (default) takes the mission's
  /// drone_radius_m.
  double body_radius_m = 0.0;
  /// Seed of every noise source, as in the scenario format: the LiDAR gets `seed`, perception
  /// `seed + 1`, odometry `seed + 2`. Default 1.
  uint64_t seed = 1;
  /// Sensor and vehicle models. Their own seeds are overwritten from `seed`.
  LidarOptions lidar;
  PerceptionOptions perception;
  VehicleModelOptions vehicle;
  /// Executor settings. `deterministic` is forced on (simulated time must not depend on the
  /// speed of the machine).
  MissionExecutorOptions executor;
  /// Fly the mission this many times back to back (a soak test): when the executor is done,
  /// it is replaced by a new one, with a new onboard map from `next_map`, which takes off from
  /// where the vehicle is. The world's clock and people go on. Default 1; at most 10000.
  int repeat = 1;
  /// Onboard maps for the repeats after the first (required when repeat > 1).
  std::function<std::unique_ptr<OccupancyMap>()> next_map;
  /// Keep every true state in SimRecord::states (50 Hz, about 16 MB per simulated hour).
  /// SimRecord::flight_time_s and path_length_m are filled either way. Default true.
  bool keep_states = true;
  /// Faults to inject (`vantage sim --fault`, core/sim/faults.h); default none. Each is
  /// logged as a "fault" record when it starts (and ends), with where it was put.
  std::vector<FaultSpec> faults;
  /// When set (not owned), this flight stack flies instead of the in-process executor; the
  /// executor is still built, to check the mission. Needs repeat == 1 and no fault that acts
  /// inside the executor (mpc-fail, planner-fail). Default null.
  ExternalFlightStack* external = nullptr;

  /// OK, or names the first field that is out of range.
  Status Validate() const;
};

/// How the simulated flight went.
struct SimulationSummary {
  /// OK when the flight ran (even if it stopped at max_time_s); otherwise why it could not
  /// start (invalid options, mission rejected by the executor).
  Status status;
  /// The executor reached its Done phase before max_time_s.
  bool mission_done = false;
  /// The progress sink asked to stop (ProgressSink::StopRequested) before the end.
  bool interrupted = false;
  /// Simulated time at the end [s].
  double sim_time_s = 0.0;
  int64_t steps = 0;
  int lidar_scans = 0;
  /// Track messages handed to the executor (0 with dynamic_avoidance off).
  int track_messages = 0;
  /// Tracks perceived in total (also counted with dynamic_avoidance off).
  int64_t tracks_perceived = 0;
  /// The executor's own summary at the end (of the last repeat). With an external flight
  /// stack only `viewpoints` (the outcomes it reported) and `viewpoints_blocked` (derived from
  /// them) are filled; its own summary is in its log.
  MissionExecutorSummary executor;
  /// Repeats whose executor reached its Done phase, of SimulatorOptions::repeat.
  int missions_done = 0;
  /// Per entry of SimulatorOptions::faults: whether it started before the end, and where it
  /// was put or why it could not be (e.g. "panel at (3.10, 2.00) across the route").
  std::vector<bool> faults_started;
  std::vector<std::string> fault_details;
  /// With an external flight stack: why the exchange stopped, if it did (OK otherwise).
  Status external_status;
};

/// Flies `mission` in `world`: the onboard mission executor (the code the drone runs) is
/// stepped at setpoint_rate_hz; a VehicleModel follows its setpoints; the LiDAR scans the world
/// at its rate and the scans go to the executor's occupancy map; perception reports moving
/// obstacles at the LiDAR rate; the inspection camera records the true pose at the mission
/// camera's frame rate; a CollisionMonitor checks the body against the whole world at every
/// step. The vehicle starts at rest at `start_W` with the mission's start yaw.
///
/// `map` is the onboard map seeded with the reference (the mission's reference OctoMap).
/// `log` and `progress` may be null. Fills `record` (frames, states, collisions, viewpoints,
/// planner cycle wall times, wall time). Deterministic for the same inputs, except for the
/// wall-time fields.
SimulationSummary RunSimulation(const World& world, const Mission& mission,
                                const Eigen::Vector3d& start_W, std::unique_ptr<OccupancyMap> map,
                                const SimulatorOptions& options, FlightLogWriter* log,
                                ProgressSink* progress, SimRecord* record);

}  // namespace vantage
