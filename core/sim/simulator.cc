#include "core/sim/simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>

#include "core/sim/coverage.h"

namespace vantage {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

bool StartsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

}  // namespace

Status SimulatorOptions::Validate() const {
  if (!(std::isfinite(setpoint_rate_hz) && setpoint_rate_hz >= 20.0 && setpoint_rate_hz <= 1000.0))
    return Status::InvalidArgument("setpoint_rate_hz must be in [20, 1000] Hz");
  if (!(std::isfinite(max_time_s) && max_time_s >= 0.0))
    return Status::InvalidArgument("max_time_s must be finite and >= 0 (0 = from the mission)");
  if (!std::isfinite(body_radius_m))
    return Status::InvalidArgument("body_radius_m must be finite (<= 0 = from the mission)");
  if (Status s = lidar.Validate(); !s.ok()) return Status::InvalidArgument("lidar." + s.message());
  if (Status s = perception.Validate(); !s.ok())
    return Status::InvalidArgument("perception." + s.message());
  if (Status s = vehicle.Validate(); !s.ok())
    return Status::InvalidArgument("vehicle." + s.message());
  if (Status s = executor.Validate(); !s.ok())
    return Status::InvalidArgument("executor." + s.message());
  return Status::Ok();
}

SimulationSummary RunSimulation(const World& world, const Mission& mission,
                                const Eigen::Vector3d& start_W, std::unique_ptr<OccupancyMap> map,
                                const SimulatorOptions& options, FlightLogWriter* log,
                                ProgressSink* progress, SimRecord* record) {
  SimulationSummary summary;
  *record = SimRecord();
  summary.status = options.Validate();
  if (!summary.status.ok()) return summary;
  if (!start_W.allFinite()) {
    summary.status = Status::InvalidArgument("start_W is not finite");
    return summary;
  }
  if (!(mission.camera.frame_rate_hz >= 5.0)) {
    summary.status = Status::InvalidArgument(
        "the mission camera's frame_rate_hz must be at least 5 Hz for the simulation");
    return summary;
  }
  const Clock::time_point wall_start = Clock::now();

  Mission flown = mission;
  if (!options.view_angle_adaptation) flown.segments.clear();
  MissionExecutorOptions executor_options = options.executor;
  executor_options.deterministic = true;
  MissionExecutor executor(executor_options, flown, std::move(map), log);
  if (!executor.status().ok()) {
    summary.status = executor.status();
    return summary;
  }

  LidarOptions lidar_options = options.lidar;
  lidar_options.seed = options.seed;
  PerceptionOptions perception_options = options.perception;
  perception_options.seed = options.seed + 1;
  VehicleModelOptions vehicle_options = options.vehicle;
  vehicle_options.seed = options.seed + 2;

  LidarModel lidar(lidar_options);
  ObstaclePerception perception(perception_options);
  SimVehicleState initial;
  initial.p_W = start_W;
  initial.yaw_rad = mission.start_yaw_rad;
  VehicleModel vehicle(vehicle_options, initial);
  const double body_radius_m =
      options.body_radius_m > 0.0 ? options.body_radius_m : mission.limits.drone_radius_m;
  CollisionMonitor monitor(body_radius_m);

  const double period_s = 1.0 / options.setpoint_rate_hz;
  const double scan_period_s = 1.0 / lidar_options.rate_hz;
  const double frame_period_s = 1.0 / mission.camera.frame_rate_hz;
  const double max_time_s = options.max_time_s > 0.0
                                ? options.max_time_s
                                : 120.0 + 4.0 * mission.stats.flight_time_s +
                                      10.0 * static_cast<double>(mission.viewpoints.size());
  const int total = static_cast<int>(mission.viewpoints.size());
  if (progress != nullptr) progress->BeginStage("flying", total);

  int64_t scan_index = 0;
  int64_t frame_index = 0;
  int reported = -1;
  int64_t tick = 0;
  double t_s = 0.0;
  monitor.Update(world, t_s, vehicle.state().p_W);
  while (true) {
    const SimVehicleState truth = vehicle.state();
    record->states.push_back(truth);
    // Camera frames from the true pose, on the camera's own clock.
    while (static_cast<double>(frame_index) * frame_period_s <= t_s + 1e-9) {
      CameraFrame frame;
      frame.t_s = static_cast<double>(frame_index) * frame_period_s;
      frame.p_W = truth.p_W;
      frame.yaw_rad = truth.yaw_rad;
      record->frames.push_back(frame);
      ++frame_index;
    }
    if (executor.done() || t_s > max_time_s) break;
    // Polled once per simulated second: a Ctrl-C stops within a fraction of a second.
    constexpr int64_t kStopPollTicks = 50;
    if (progress != nullptr && tick % kStopPollTicks == 0 && progress->StopRequested()) {
      summary.interrupted = true;
      break;
    }

    const SimVehicleState odometry = vehicle.Odometry();
    VehicleState state;
    state.t_s = t_s;
    state.p_W = odometry.p_W;
    state.v_W = odometry.v_W;
    state.yaw_rad = odometry.yaw_rad;
    ExecutorInputs inputs;
    inputs.state = &state;

    PointCloudInput cloud;
    DynamicObstacleInput obstacles;
    if (static_cast<double>(scan_index) * scan_period_s <= t_s + 1e-9) {
      ++scan_index;
      // The LiDAR and the detector sit at the vehicle's true pose.
      LidarScan scan = lidar.Scan(world, truth.p_W, truth.yaw_rad, t_s);
      cloud.t_s = t_s;
      cloud.points_S = std::move(scan.points_S);
      cloud.T_WS = scan.T_W_S;
      inputs.cloud = &cloud;
      ++summary.lidar_scans;
      obstacles.t_s = t_s;
      obstacles.tracks = perception.Perceive(world, truth.p_W, t_s);
      summary.tracks_perceived += static_cast<int64_t>(obstacles.tracks.size());
      if (options.dynamic_avoidance) {
        inputs.obstacles = &obstacles;
        ++summary.track_messages;
      }
    }

    const Clock::time_point step_start = Clock::now();
    const FlightSetpoint sp = executor.Step(t_s, inputs);
    record->planner_cycle_ms.push_back(1e3 * SecondsSince(step_start));

    VehicleSetpoint vs;
    vs.p_W = sp.p_W;
    vs.v_W = sp.v_W;
    vs.a_W = sp.a_W;
    vs.yaw_rad = sp.yaw_rad;
    vehicle.Step(vs, period_s);
    ++tick;
    t_s = static_cast<double>(tick) * period_s;
    monitor.Update(world, t_s, vehicle.state().p_W);

    if (progress != nullptr) {
      const int index = executor.current_viewpoint_index();
      if (index != reported) {
        reported = index;
        progress->Update(std::min(index, total));
      }
    }
  }
  summary.steps = tick;
  summary.sim_time_s = t_s;
  summary.mission_done = executor.done();
  executor.WriteSummaryToLog(t_s);
  summary.executor = executor.Summary();

  record->collisions = monitor.events();
  record->min_clearance_m = monitor.min_clearance_m();
  record->min_clearance_by_kind = monitor.min_clearance_by_kind();
  record->timed_out = !summary.mission_done;
  record->give_ways = summary.executor.give_ways;
  record->give_way_s = summary.executor.give_way_s;
  for (const ViewpointRecord& r : summary.executor.viewpoints) {
    switch (r.outcome) {
      case ViewpointOutcome::kVisited:
      case ViewpointOutcome::kAdapted:
      case ViewpointOutcome::kRelocated:
        record->viewpoints_visited.push_back(r.id);
        if (!r.reason.empty()) record->viewpoints_blocked.push_back(r.id);
        break;
      case ViewpointOutcome::kSkipped:
        record->viewpoints_skipped.push_back(r.id);
        record->skipped.push_back({r.id, r.reason});
        if (StartsWith(r.reason, "blocked")) record->viewpoints_blocked.push_back(r.id);
        break;
      case ViewpointOutcome::kPending:
        break;
    }
  }
  record->wall_time_s = SecondsSince(wall_start);
  if (progress != nullptr) {
    progress->EndStage(
        std::string(summary.mission_done ? "mission done" : "stopped at the time limit") +
        " after " + std::to_string(static_cast<int>(std::lround(t_s))) + " s simulated, " +
        std::to_string(record->viewpoints_visited.size()) + "/" + std::to_string(total) +
        " viewpoints, " + std::to_string(record->collisions.size()) + " collisions");
  }
  return summary;
}

}  // namespace vantage
