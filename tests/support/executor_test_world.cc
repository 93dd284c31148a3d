#include "tests/support/executor_test_world.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <utility>

#include <gtest/gtest.h>

#include "core/flight/flight_log.h"

namespace vantage {
namespace executor_test {

std::vector<Box> CorridorWalls(double half_width_m, double end_x_m) {
  const double h = half_width_m;
  return {{{-1.0, h, -0.1}, {end_x_m, h + 0.1, 3.0}},
          {{-1.0, -h - 0.1, -0.1}, {end_x_m, -h, 3.0}},
          {{-1.0, -h - 0.1, -0.1}, {end_x_m, h + 0.1, 0.0}}};
}

std::vector<Eigen::Vector3d> VoxelPoints(const std::vector<Box>& boxes) {
  std::vector<Eigen::Vector3d> points;
  for (const Box& b : boxes) {
    for (double x = std::floor(b.min.x() * 10) / 10 + 0.05; x < b.max.x(); x += 0.1) {
      for (double y = std::floor(b.min.y() * 10) / 10 + 0.05; y < b.max.y(); y += 0.1) {
        for (double z = std::floor(b.min.z() * 10) / 10 + 0.05; z < b.max.z(); z += 0.1) {
          if (x > b.min.x() && y > b.min.y() && z > b.min.z()) points.emplace_back(x, y, z);
        }
      }
    }
  }
  return points;
}

Segment WallSegment(int id, double y, double normal_y) {
  Segment s;
  s.id = SegmentId(id);
  s.center_W = Eigen::Vector3d(5.5, y, 1.5);
  s.axes_W.col(0) = Eigen::Vector3d::UnitX();
  s.axes_W.col(1) = Eigen::Vector3d::UnitZ();
  s.axes_W.col(2) = Eigen::Vector3d(0.0, normal_y, 0.0);
  s.normal_W = Eigen::Vector3d(0.0, normal_y, 0.0);
  s.extent_m = Eigen::Vector3d(12.0, 2.8, 0.0);
  return s;
}

Mission CorridorMission(const std::vector<Eigen::Vector3d>& viewpoints_p,
                        const std::vector<double>& yaws) {
  Mission m;
  m.start_p_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  m.start_yaw_rad = 0.0;
  m.bounds_min_W = Eigen::Vector3d(-1.0, -1.6, 0.0);
  m.bounds_max_W = Eigen::Vector3d(12.0, 1.6, 3.0);
  m.return_to_start = false;
  m.segments = {WallSegment(0, 1.5, -1.0), WallSegment(1, -1.5, 1.0)};
  for (size_t i = 0; i < viewpoints_p.size(); ++i) {
    Viewpoint v;
    v.id = ViewpointId(static_cast<int>(i));
    v.segment = SegmentId(yaws[i] > 0 ? 0 : 1);
    v.p_W = viewpoints_p[i];
    v.yaw_rad = yaws[i];
    m.viewpoints.push_back(v);
  }
  return m;
}

RunResult Fly(const World& world, const Mission& mission, MissionExecutorOptions options,
              double max_time_s) {
  OccupancyMapOptions map_options;
  map_options.bounds_min_W = mission.bounds_min_W - Eigen::Vector3d::Constant(0.3);
  map_options.bounds_max_W = mission.bounds_max_W + Eigen::Vector3d::Constant(0.3);
  map_options.shadow_depth_m = world.shadow_depth_m;
  std::unique_ptr<OccupancyMap> map;
  EXPECT_TRUE(OccupancyMap::CreateFromPoints(map_options, VoxelPoints(world.reference), &map).ok());
  std::ostringstream log_text;
  FlightLogWriter log(&log_text);
  MissionExecutor executor(options, mission, std::move(map), &log);
  EXPECT_TRUE(executor.status().ok()) << executor.status().ToString();

  IdealVehicle vehicle;
  vehicle.state.p_W = mission.start_p_W;
  if (std::isfinite(world.vehicle_start_z)) vehicle.state.p_W.z() = world.vehicle_start_z;
  vehicle.state.yaw_rad = mission.start_yaw_rad;
  RunResult result;
  std::mt19937 noise_rng(world.track_noise_seed);
  std::normal_distribution<double> unit_normal(0.0, 1.0);
  const double dt = 0.02;  // 50 Hz setpoints.
  int tick = 0;
  for (double t = 0.0; t <= max_time_s && !executor.done(); t = (++tick) * dt) {
    ExecutorInputs inputs;
    VehicleState state = vehicle.state;
    state.t_s = t;
    const bool offset = t >= world.state_offset_from_s;
    if (offset) state.p_W += world.state_offset_W;
    if (t >= world.inject_failures_at_s && t < world.inject_failures_at_s + dt / 2) {
      executor.InjectFailures(MissionExecutor::InjectedFailure::kMpc, world.mpc_failures);
      executor.InjectFailures(MissionExecutor::InjectedFailure::kPlanner, world.planner_failures);
    }
    const bool state_dropout = t >= world.state_dropout_begin_s && t < world.state_dropout_end_s;
    if (state_dropout) state.p_W.x() = std::numeric_limits<double>::quiet_NaN();
    inputs.state = &state;
    PointCloudInput cloud;
    const bool scan_dropout = t >= world.scan_dropout_begin_s && t < world.scan_dropout_end_s;
    if (tick % 5 == 0 && !scan_dropout) {  // 10 Hz LiDAR.
      cloud = world.Scan(vehicle.state.p_W, t);
      if (offset) cloud.T_WS = Eigen::Translation3d(world.state_offset_W) * cloud.T_WS;
      if (t >= world.pose_error_begin_s && t < world.pose_error_end_s) {
        cloud.T_WS = Eigen::Translation3d(0.0, 0.6, 0.0) * cloud.T_WS *
                     Eigen::AngleAxisd(kPi / 6.0, Eigen::Vector3d::UnitZ());
      }
      inputs.cloud = &cloud;
    }
    DynamicObstacleInput obstacles;
    if (tick % 5 == 0) {  // 10 Hz tracks, from ground truth.
      obstacles.t_s = t;
      for (size_t i = 0; i < world.people.size(); ++i) {
        const Person& q = world.people[i];
        if (!q.Active(t)) continue;
        DynamicObstacleTrack track;
        track.track_id = static_cast<int>(i);
        track.center_W = q.start_W + q.velocity_W * (t - q.t_begin_s);
        track.velocity_W = q.velocity_W;
        track.half_size_m = q.half_size_m;
        if (world.track_position_noise_m > 0.0 || world.track_velocity_noise_mps > 0.0) {
          for (int a = 0; a < 2; ++a) {
            track.center_W[a] += world.track_position_noise_m * unit_normal(noise_rng);
            track.velocity_W[a] += world.track_velocity_noise_mps * unit_normal(noise_rng);
          }
        }
        obstacles.tracks.push_back(track);
      }
      inputs.obstacles = &obstacles;
    }
    const FlightSetpoint sp = executor.Step(t, inputs);
    if (!sp.p_W.allFinite() || !sp.v_W.allFinite() || !sp.a_W.allFinite() ||
        !std::isfinite(sp.yaw_rad) || !std::isfinite(sp.yaw_rate_radps)) {
      result.finite = false;
      break;
    }
    const VehicleLimits& lim = mission.limits;
    // With people about, the people guard may evade at the airframe's evasion limits.
    const double v_lim = world.people.empty()
                             ? lim.max_speed_mps
                             : std::max(lim.max_speed_mps, options.give_way.evasion_speed_mps);
    const double a_lim = world.people.empty()
                             ? lim.max_accel_mps2
                             : std::max(lim.max_accel_mps2, options.give_way.evasion_accel_mps2);
    // Braking may always use the airframe's deceleration, the evasion's (the executor's rule).
    const bool accel_ok = SetpointAccelerationWithin(sp, a_lim, options.give_way.evasion_accel_mps2,
                                                     options.limit_tolerance + 1e-9);
    if (sp.v_W.norm() > v_lim * options.limit_tolerance + 1e-9 || !accel_ok ||
        std::abs(sp.yaw_rate_radps) > lim.max_yaw_rate_radps + 1e-9) {
      result.within_limits = false;
    }
    if ((sp.p_W.array() < mission.bounds_min_W.array()).any() ||
        (sp.p_W.array() > mission.bounds_max_W.array()).any()) {
      result.in_fence = false;
    }
    // The autopilot controls on the same (jumped) estimate as the executor.
    FlightSetpoint followed = sp;
    if (offset) followed.p_W -= world.state_offset_W;
    vehicle.Follow(followed, dt);
    result.min_true_distance_m =
        std::min(result.min_true_distance_m, world.TrueDistance(vehicle.state.p_W, t + dt));
    result.max_speed_mps = std::max(result.max_speed_mps, vehicle.state.v_W.norm());
    for (const Person& q : world.people) {
      if (q.Active(t + dt)) {
        result.min_person_distance_m =
            std::min(result.min_person_distance_m, q.At(t + dt).Distance(vehicle.state.p_W));
      }
    }
  }
  executor.WriteSummaryToLog(tick * dt);
  result.summary = executor.Summary();
  result.log = log_text.str();
  result.final_p_W = vehicle.state.p_W;
  if (const char* dir = std::getenv("VANTAGE_EXEC_TEST_LOG")) {
    std::ofstream(std::string(dir) + "/" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".jsonl")
        << result.log;
  }
  return result;
}

MissionExecutorOptions TestOptions() {
  MissionExecutorOptions options;
  options.deterministic = true;  // Lift wall-time caps: outcomes do not depend on CPU speed.
  options.land_at_end = false;
  return options;
}

void ExpectSafe(const RunResult& r, double drone_radius_m) {
  EXPECT_TRUE(r.finite);
  EXPECT_TRUE(r.within_limits);
  EXPECT_TRUE(r.in_fence);
  EXPECT_GT(r.min_true_distance_m, drone_radius_m);
}

World CorridorWithTrolley(double until_s) {
  World world;
  world.reference = CorridorWalls();
  Person person;
  person.start_W = Eigen::Vector3d(4.0, 0.0, 0.9);
  person.velocity_W = Eigen::Vector3d::Zero();
  person.half_size_m = Eigen::Vector3d(0.3, 0.9, 0.9);
  person.t_begin_s = 0.0;
  person.t_end_s = until_s;
  world.people = {person};
  return world;
}

std::string WithoutTimings(const std::string& log) {
  std::istringstream in(log);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.find("\"type\":\"timing") == std::string::npos) out += line + "\n";
  }
  return out;
}

}  // namespace executor_test
}  // namespace vantage
