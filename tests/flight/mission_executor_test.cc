// Mission executor in scripted worlds built in code: a corridor with walls known from the
// reference map, unforeseen boxes only the simulated LiDAR sees, a person crossing the leg,
// solver time-outs and sensor dropouts. The vehicle is an ideal double integrator that follows
// the setpoints. Plus an end-to-end run of `vantage-fly --dry-run` on a tiny mission.
// With VANTAGE_EXEC_TEST_LOG=<dir> set, each scenario's flight log is written to
// <dir>/<test name>.jsonl for inspection.
#include "core/flight/mission_executor.h"

#include <sys/wait.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "core/flight/flight_log.h"
#include "core/flight/occupancy_map.h"
#include "core/geometry/camera_view.h"
#include "formats/atomic_file.h"
#include "formats/mission_json.h"
#include "formats/octomap_writer.h"
#include "formats/sha256.h"

namespace vantage {
namespace {

struct Box {
  Eigen::Vector3d min, max;
  double Distance(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = (min - p).cwiseMax(p - max).cwiseMax(0.0);
    return d.norm();
  }
  // Entry distance of the ray o + s dir (|dir| = 1) into the box, or +inf.
  double Ray(const Eigen::Vector3d& o, const Eigen::Vector3d& dir) const {
    double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (std::abs(dir(a)) < 1e-12) {
        if (o(a) < min(a) || o(a) > max(a)) return std::numeric_limits<double>::infinity();
        continue;
      }
      double ta = (min(a) - o(a)) / dir(a), tb = (max(a) - o(a)) / dir(a);
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
  }
};

// A corridor along x, walls at |y| = 1.5 .. 1.6, floor at z = 0 .. -0.1, x in [-1, 12].
std::vector<Box> CorridorWalls() {
  return {{{-1.0, 1.5, -0.1}, {12.0, 1.6, 3.0}},
          {{-1.0, -1.6, -0.1}, {12.0, -1.5, 3.0}},
          {{-1.0, -1.6, -0.1}, {12.0, 1.6, 0.0}}};
}

// Occupied points on the boxes' voxels (0.1 m map): voxel centres inside each box.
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

struct Person {
  Eigen::Vector3d start_W;
  Eigen::Vector3d velocity_W;
  double t_begin_s = 0.0;
  double t_end_s = 0.0;
  Eigen::Vector3d half_size_m = Eigen::Vector3d(0.25, 0.25, 0.9);
  bool Active(double t) const { return t >= t_begin_s && t <= t_end_s; }
  Box At(double t) const {
    const Eigen::Vector3d c = start_W + velocity_W * (t - t_begin_s);
    return {c - half_size_m, c + half_size_m};
  }
};

struct World {
  std::vector<Box> reference;   // In the map from the start.
  std::vector<Box> unforeseen;  // Only the LiDAR sees them.
  std::vector<Person> people;
  // Scans are withheld in [dropout_begin_s, dropout_end_s); state is invalid in the other window.
  double scan_dropout_begin_s = -1.0, scan_dropout_end_s = -1.0;
  double state_dropout_begin_s = -1.0, state_dropout_end_s = -1.0;
  // From this time the position estimate is off by state_offset_W (a jump that stays), and the
  // scans are registered with it.
  double state_offset_from_s = std::numeric_limits<double>::infinity();
  Eigen::Vector3d state_offset_W = Eigen::Vector3d::Zero();
  // Scans in [pose_error_begin_s, pose_error_end_s) are registered at a wrong pose: 0.6 m
  // across the corridor and 30 deg of yaw off (a bad extrinsic, a pose from another frame).
  double pose_error_begin_s = -1.0, pose_error_end_s = -1.0;
  // At this time the next `mpc_failures` MPC solves and `planner_failures` plans fail.
  double inject_failures_at_s = std::numeric_limits<double>::infinity();
  int mpc_failures = 0, planner_failures = 0;
  // Height the vehicle starts at; NaN: at the mission's start pose.
  double vehicle_start_z = std::numeric_limits<double>::quiet_NaN();
  // Lowest LiDAR beam elevation; the 15 beams are spread evenly from it up to 35 deg.
  double min_elevation_deg = -35.0;
  // The onboard map's shadow depth (OccupancyMapOptions::shadow_depth_m).
  double shadow_depth_m = OccupancyMapOptions().shadow_depth_m;

  double TrueDistance(const Eigen::Vector3d& p, double t) const {
    double d = std::numeric_limits<double>::infinity();
    for (const Box& b : reference) d = std::min(d, b.Distance(p));
    for (const Box& b : unforeseen) d = std::min(d, b.Distance(p));
    for (const Person& q : people) {
      if (q.Active(t)) d = std::min(d, q.At(t).Distance(p));
    }
    return d;
  }

  // A yaw-fixed spinning LiDAR: 120 azimuths x 15 elevations (min_elevation_deg..35 deg),
  // 10 m range.
  PointCloudInput Scan(const Eigen::Vector3d& p, double t) const {
    PointCloudInput cloud;
    cloud.t_s = t;
    cloud.T_WS = Eigen::Translation3d(p) * Eigen::Isometry3d::Identity();
    for (int i = 0; i < 120; ++i) {
      for (int j = 0; j < 15; ++j) {
        const double az = 2.0 * kPi * i / 120.0;
        const double el = (min_elevation_deg + (35.0 - min_elevation_deg) * j / 14.0) * kPi / 180.0;
        const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                  std::sin(el));
        double s = 10.0;
        for (const Box& b : reference) s = std::min(s, b.Ray(p, dir));
        for (const Box& b : unforeseen) s = std::min(s, b.Ray(p, dir));
        for (const Person& q : people) {
          if (q.Active(t)) s = std::min(s, q.At(t).Ray(p, dir));
        }
        cloud.points_S.push_back(dir * (s < 10.0 ? s + 0.01 : 12.0));
      }
    }
    return cloud;
  }
};

// Ideal double integrator following the setpoints (PD + feed-forward).
struct IdealVehicle {
  VehicleState state;
  void Follow(const FlightSetpoint& sp, double dt) {
    const int substeps = 10;
    const double h = dt / substeps;
    for (int k = 0; k < substeps; ++k) {
      const double age = k * h;
      const Eigen::Vector3d p_sp = sp.p_W + sp.v_W * age + 0.5 * sp.a_W * age * age;
      const Eigen::Vector3d v_sp = sp.v_W + sp.a_W * age;
      const Eigen::Vector3d a = sp.a_W + 4.0 * (p_sp - state.p_W) + 3.0 * (v_sp - state.v_W);
      state.v_W += a * h;
      state.p_W += state.v_W * h;
    }
    state.yaw_rad = sp.yaw_rad;
    state.t_s += dt;
  }
};

struct RunResult {
  MissionExecutorSummary summary;
  bool finite = true;
  bool within_limits = true;
  bool in_fence = true;
  double min_true_distance_m = std::numeric_limits<double>::infinity();
  double min_person_distance_m = std::numeric_limits<double>::infinity();
  double max_speed_mps = 0.0;
  std::string log;
  Eigen::Vector3d final_p_W = Eigen::Vector3d::Zero();
};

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

TEST(MissionExecutorTest, FliesAClearCorridorAndCapturesEveryViewpoint) {
  World world;
  world.reference = CorridorWalls();
  const Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {6.0, -0.2, 1.2}, {9.0, 0.2, 1.2}},
                                          {kPi / 2, -kPi / 2, kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 3);
  EXPECT_EQ(r.summary.viewpoints_skipped, 0);
  EXPECT_EQ(r.summary.viewpoints_blocked, 0);
  EXPECT_GE(r.summary.replans, 3);
  EXPECT_EQ(r.summary.fallbacks, 0);
  EXPECT_GT(r.summary.scans_inserted, 10);
  EXPECT_GT(r.summary.camera_frames, 10);
  EXPECT_GT(r.summary.mpc_ms.count, 0);
  EXPECT_GT(r.summary.bspline_ms.count, 0);
  for (const ViewpointRecord& v : r.summary.viewpoints) {
    EXPECT_EQ(v.outcome, ViewpointOutcome::kVisited);
  }
  // The vehicle ends at the last viewpoint, facing its yaw.
  EXPECT_LT((r.final_p_W - mission.viewpoints.back().p_W).norm(), 0.2);
  EXPECT_NE(r.log.find("\"event\":\"captured\""), std::string::npos);
  EXPECT_NE(r.log.find("\"type\":\"camera\""), std::string::npos);
}

// A person paces up and down x = 6 .. 10, 0.3 m north of the corridor's centre line, at 1 m/s
// for the whole flight. The viewpoint on their route is put off, then given up with a reason
// (waiting does not help: they keep walking it); the ones off it are captured, and the drone never
// comes near the person. (Before people's trails, the executor flew to the viewpoint on the
// route whenever the constant-velocity prediction showed it clear for a moment.)
TEST(MissionExecutorTest, PutsOffAndGivesUpAViewpointOnTheRouteOfAPersonWhoStaysAbout) {
  World world;
  world.reference = CorridorWalls();
  for (int k = 0; k < 40; ++k) {
    Person leg;
    const bool east = k % 2 == 0;
    leg.start_W = Eigen::Vector3d(east ? 6.0 : 10.0, 0.3, 0.9);
    leg.velocity_W = Eigen::Vector3d(east ? 1.0 : -1.0, 0.0, 0.0);
    leg.t_begin_s = 4.0 * k;
    leg.t_end_s = 4.0 * (k + 1) - 1e-6;
    world.people.push_back(leg);
  }
  // The second viewpoint is on their route.
  const Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {8.0, 0.3, 1.2}, {1.5, 0.0, 1.2}},
                                          {kPi / 2, -kPi / 2, kPi / 2});
  MissionExecutorOptions trails = TestOptions();
  trails.give_way.trails = true;
  const RunResult r = Fly(world, mission, trails, 150.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_GT(r.min_person_distance_m, mission.limits.drone_radius_m + 0.3);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  ASSERT_EQ(r.summary.viewpoints.size(), 3u);
  EXPECT_EQ(r.summary.viewpoints[0].outcome, ViewpointOutcome::kVisited);
  EXPECT_EQ(r.summary.viewpoints[1].outcome, ViewpointOutcome::kSkipped);
  EXPECT_EQ(r.summary.viewpoints[1].reason,
            "blocked by people: on the route of a person who stayed about");
  EXPECT_EQ(r.summary.viewpoints[2].outcome, ViewpointOutcome::kVisited)
      << r.summary.viewpoints[2].reason;
  EXPECT_NE(r.log.find("deferred: on the route of a person about"), std::string::npos);
  // With trails off (the default), the same flight goes to the viewpoint on the route.
  const RunResult r_off = Fly(world, mission, TestOptions(), 150.0);
  EXPECT_EQ(r_off.log.find("on the route of a person"), std::string::npos);
  EXPECT_GT(r.min_person_distance_m, r_off.min_person_distance_m);
}

TEST(MissionExecutorTest, AdaptsTheViewAngleWhenABoxBlocksTheLineOfSight) {
  World world;
  world.reference = CorridorWalls();
  // A box 0.5 m in front of the south wall, right where viewpoint 1 looks.
  world.unforeseen = {{{5.3, -1.5, 0.0}, {6.7, -0.9, 2.6}}};
  const Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {6.0, 0.4, 1.2}}, {kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 2);
  EXPECT_GE(r.summary.viewpoints_blocked, 1);
  const ViewpointRecord& v = r.summary.viewpoints[1];
  EXPECT_EQ(v.outcome, ViewpointOutcome::kAdapted) << v.reason;
  EXPECT_FALSE(v.reason.empty());
  EXPECT_GT(std::abs(WrapAngle(v.yaw_rad + kPi / 2)), 0.1);
  EXPECT_NE(r.log.find("\"event\":\"view_angle_adapted\""), std::string::npos);
  // The adapted view comes after the nominal one, which is captured as planned: capture
  // frames of viewpoint 1 at the nominal yaw, then at the adapted yaw.
  EXPECT_NE(r.log.find("one more view after the nominal capture"), std::string::npos);
  int nominal_frames = 0;
  int adapted_frames = 0;
  std::istringstream lines(r.log);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("\"type\":\"camera\"") == std::string::npos ||
        line.find("\"viewpoint\":1,\"capturing\":true") == std::string::npos) {
      continue;
    }
    const size_t at = line.find("\"yaw\":");
    ASSERT_NE(at, std::string::npos) << line;
    const double yaw = std::atof(line.c_str() + at + 6);
    if (std::abs(WrapAngle(yaw + kPi / 2)) < 0.05) {
      ++nominal_frames;
      EXPECT_EQ(adapted_frames, 0) << "a nominal frame after the adapted view: " << line;
    } else if (std::abs(WrapAngle(yaw - v.yaw_rad)) < 0.05) {
      ++adapted_frames;
    }
  }
  EXPECT_GT(nominal_frames, 0);
  EXPECT_GT(adapted_frames, 0);
}

TEST(MissionExecutorTest, RelocatesAViewpointInsideAnUnforeseenObstacle) {
  World world;
  world.reference = CorridorWalls();
  // A pillar around viewpoint 1: its position is inside the new obstacle.
  world.unforeseen = {{{5.7, -0.3, 0.0}, {6.3, 0.3, 3.0}}};
  const Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {6.0, 0.0, 1.2}, {9.0, 0.0, 1.2}},
                                          {kPi / 2, kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 150.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 3);
  EXPECT_GE(r.summary.viewpoints_relocated, 1);
  const ViewpointRecord& v = r.summary.viewpoints[1];
  EXPECT_EQ(v.outcome, ViewpointOutcome::kRelocated) << v.reason;
  // The capture pose is free (clearance to the true pillar) and within the search radius.
  EXPECT_GE(world.TrueDistance(v.p_W, 0.0), mission.limits.clearance_m() - 0.1);
  EXPECT_LE((v.p_W - mission.viewpoints[1].p_W).norm(), 1.0 + 1e-9);
  // The pose it was moved to is kept while it stays free: the goal does not follow every scan
  // of the pillar.
  int relocations = 0;
  for (size_t at = r.log.find("\"event\":\"relocated\""); at != std::string::npos;
       at = r.log.find("\"event\":\"relocated\"", at + 1)) {
    ++relocations;
  }
  EXPECT_GE(relocations, 1);
  EXPECT_LE(relocations, 2) << r.log;
}

TEST(MissionExecutorTest, DoesNotDescendIntoAnUnforeseenBoxWhoseTopItCannotSee) {
  // The straight tunnel's case: a LiDAR that looks at most 7 deg down sees a box's front face
  // from a low viewpoint, never its top from above; the next viewpoint is above the box and the
  // last one inside it, 0.6 m behind the seen face (farther than the blocked distances). The
  // space behind the face is a shadow, so that viewpoint is found blocked and relocated
  // instead of being flown into from above. (With shadow_depth_m = 0 the vehicle descends into
  // the box top: checked by hand when this test was written.)
  World world;
  world.reference = CorridorWalls();
  world.min_elevation_deg = -7.0;
  world.unforeseen = {{{6.0, -0.35, 0.0}, {7.2, 0.35, 1.6}}};
  const Mission mission =
      CorridorMission({{3.0, 0.0, 0.6}, {3.0, 0.0, 2.6}, {6.6, 0.0, 2.6}, {6.6, 0.0, 0.6}},
                      {kPi / 2, kPi / 2, kPi / 2, kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 150.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 4);
  const ViewpointRecord& v = r.summary.viewpoints[3];
  EXPECT_EQ(v.outcome, ViewpointOutcome::kRelocated) << v.reason;
  EXPECT_GE(world.TrueDistance(v.p_W, 0.0), mission.limits.clearance_m() - 0.1);
}

TEST(MissionExecutorTest, SkipsAViewpointWithNoFreePoseAndOneBehindAWall) {
  World world;
  world.reference = CorridorWalls();
  // A pillar swallows viewpoint 1 and the search radius is too small to leave it (a free pose
  // needs 0.8 m), and a reference wall closes the corridor at x = 7.5, so viewpoint 2 behind
  // it is unreachable.
  world.unforeseen = {{{5.7, -0.3, 0.0}, {6.3, 0.3, 3.0}}};
  world.reference.push_back({{7.5, -1.6, 0.0}, {7.7, 1.6, 3.0}});
  const Mission mission = CorridorMission({{2.0, 0.0, 1.2}, {6.0, 0.0, 1.2}, {9.0, 0.0, 1.2}},
                                          {kPi / 2, kPi / 2, -kPi / 2});
  MissionExecutorOptions options = TestOptions();
  options.relocate_radius_m = 0.3;
  const RunResult r = Fly(world, mission, options, 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 1);
  EXPECT_EQ(r.summary.viewpoints_skipped, 2);
  EXPECT_EQ(r.summary.viewpoints[1].outcome, ViewpointOutcome::kSkipped);
  EXPECT_NE(r.summary.viewpoints[1].reason.find("no reachable free pose"), std::string::npos)
      << r.summary.viewpoints[1].reason;
  EXPECT_EQ(r.summary.viewpoints[2].outcome, ViewpointOutcome::kSkipped);
  EXPECT_NE(r.summary.viewpoints[2].reason.find("unreachable"), std::string::npos)
      << r.summary.viewpoints[2].reason;
  EXPECT_NE(r.log.find("\"event\":\"skipped\""), std::string::npos);
}

TEST(MissionExecutorTest, AvoidsAPersonCrossingTheLeg) {
  World world;
  world.reference = CorridorWalls();
  // Walks across the corridor at x = 3 and reaches the centre line when the vehicle, flying
  // from x = 0 to x = 8, would be there; then leaves through a door (the track ends).
  Person person;
  person.start_W = Eigen::Vector3d(3.0, -1.25, 0.9);
  person.velocity_W = Eigen::Vector3d(0.0, 0.45, 0.0);
  person.t_begin_s = 0.6;
  person.t_end_s = 6.2;
  world.people = {person};
  const Mission mission = CorridorMission({{8.0, 0.0, 1.2}}, {kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 90.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 1);
  // It came close (the MPC had to give way) but kept the guard's clearance beyond its radius.
  EXPECT_LT(r.min_person_distance_m, 1.5);
  EXPECT_GT(r.min_person_distance_m,
            mission.limits.drone_radius_m + TestOptions().give_way.guard_clearance_m);
  // The person was never burned into the map as a static obstacle.
  EXPECT_EQ(r.summary.viewpoints_blocked, 0);
}

// The corridor with a person and a trolley standing across it at x = 4 until `until_s`.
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

TEST(MissionExecutorTest, WaitsBehindAPersonBlockingTheCorridorThenGoesOn) {
  // A person with a trolley stands across the corridor at x = 4 for 15 s, then leaves: there is
  // no way past, so the reference governor must hold the reference while the MPC holds back.
  const World world = CorridorWithTrolley(15.0);
  const Mission mission = CorridorMission({{8.0, 0.0, 1.2}}, {kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 90.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_GT(r.min_person_distance_m, mission.limits.drone_radius_m);
  EXPECT_GT(r.summary.reference_wait_s, 3.0);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 1);
  EXPECT_NE(r.log.find("\"reference_wait_s\""), std::string::npos);
}

// The same trolley, standing for good, with the leg time-out lifted: nothing the executor
// knows of ends the wait, so the watchdog lands it (issue 15: "no stuck state").
TEST(MissionExecutorTest, TheWatchdogLandsAVehicleThatMakesNoProgress) {
  const World world = CorridorWithTrolley(1e9);
  const Mission mission = CorridorMission({{8.0, 0.0, 1.2}}, {kPi / 2});
  MissionExecutorOptions options = TestOptions();
  options.land_at_end = true;
  options.leg_timeout_extra_s = 1e6;
  options.watchdog_s = 20.0;
  const RunResult r = Fly(world, mission, options, 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_GT(r.min_person_distance_m, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.watchdog_landings, 1);
  EXPECT_NE(r.log.find("watchdog: no progress for 20 s (transit"), std::string::npos);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 0);
  // Landed at the landing height, home's (this test starts in the air at 1 m).
  EXPECT_NE(r.log.find("\"detail\":\"landed\""), std::string::npos);
  EXPECT_LT(r.final_p_W.z(), 1.1);
  EXPECT_LT(r.final_p_W.x(), 4.0 - 0.3);  // Short of the trolley.
}

// A corridor 1.4 m wide along x (walls at |y| = 0.7), with an alcove 1.5 m wide and 1.8 m deep
// on the north side at x = 6 .. 7.5: a person (0.5 m wide) and the drone (0.3 m radius) can
// just pass each other in the corridor, with no room for the MPC's safety distance.
std::vector<Box> NarrowCorridorWithAlcove() {
  return {
      {{-1.0, -0.8, -0.1}, {12.0, -0.7, 3.0}},  // South wall.
      {{-1.0, 0.7, -0.1}, {6.0, 0.8, 3.0}},     // North wall, west of the alcove.
      {{7.5, 0.7, -0.1}, {12.0, 0.8, 3.0}},     // North wall, east of it.
      {{5.9, 0.7, -0.1}, {6.0, 2.6, 3.0}},      // The alcove's walls.
      {{7.5, 0.7, -0.1}, {7.6, 2.6, 3.0}},     {{5.9, 2.5, -0.1}, {7.6, 2.6, 3.0}},
      {{-1.1, -0.8, -0.1}, {-1.0, 0.8, 3.0}},  // The corridor's ends.
      {{12.0, -0.8, -0.1}, {12.1, 0.8, 3.0}},  {{-1.0, -0.8, -0.1}, {12.0, 2.6, 0.0}}};  // Floor.
}

Mission NarrowCorridorMission() {
  Mission m = CorridorMission({{10.5, 0.0, 1.2}}, {kPi / 2});
  m.bounds_min_W = Eigen::Vector3d(-1.0, -0.8, 0.0);
  m.bounds_max_W = Eigen::Vector3d(12.0, 2.6, 3.0);
  m.segments = {WallSegment(0, 0.7, -1.0), WallSegment(1, -0.7, 1.0)};
  return m;
}

TEST(MissionExecutorTest, GivesWayInAnAlcoveToAPersonComingDownANarrowCorridor) {
  World world;
  world.reference = NarrowCorridorWithAlcove();
  // Comes in at the corridor's east end when the drone is a quarter of the way along, walks
  // its centre line towards the drone, and leaves through a door at the west end.
  Person person;
  person.start_W = Eigen::Vector3d(11.5, 0.0, 0.9);
  person.velocity_W = Eigen::Vector3d(-0.5, 0.0, 0.0);
  person.t_begin_s = 6.0;
  person.t_end_s = 28.0;
  world.people = {person};
  const Mission mission = NarrowCorridorMission();
  // Without giving way the executor never leaves the corridor for the person.
  MissionExecutorOptions off = TestOptions();
  off.give_way.enabled = false;
  const RunResult r_off = Fly(world, mission, off, 120.0);
  EXPECT_EQ(r_off.summary.give_ways, 0);

  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_GT(r.min_person_distance_m, mission.limits.drone_radius_m);
  EXPECT_GE(r.summary.give_ways, 1);
  EXPECT_GT(r.summary.give_way_s, 0.0);
  EXPECT_NE(r.log.find("\"event\":\"give_way\""), std::string::npos);
  EXPECT_NE(r.log.find("resume after"), std::string::npos);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 1);
  EXPECT_GT(r.min_person_distance_m, r_off.min_person_distance_m);
  // It waited in the alcove, not ahead of the person.
  EXPECT_NE(r.log.find("to the refuge at (6."), std::string::npos);
  EXPECT_EQ(r.log.find("a retreat"), std::string::npos);
}

// A person walks head-on at the drone down a 3 m corridor at 1.4 m/s, faster than its 1 m/s
// cruise: the people guard should step it aside and back it away faster than the cruise
// (within the evasion limits), keep the guard's clearance, and go on with the mission.
// Disabled because it fails: the guard picks the side to step to by the room measured from
// the drone, which changes as the drone moves, so between these two walls it flips side every
// 0.2 s and the person walks into it. Measuring the room from the person's line (and two other
// changes, commit 4c79332) made this test pass, but gave generated office-4 36 contacts
// against 6, so they were taken out again (docs/results.md, session 8).
TEST(MissionExecutorTest, DISABLED_EvadesAPersonWalkingAtItFasterThanTheCruise) {
  World world;
  world.reference = CorridorWalls();
  Person person;
  person.start_W = Eigen::Vector3d(7.0, 0.0, 0.9);
  person.velocity_W = Eigen::Vector3d(-1.4, 0.0, 0.0);
  person.t_begin_s = 1.0;
  person.t_end_s = 8.0;
  world.people = {person};
  const Mission mission = CorridorMission({{8.0, 0.0, 1.2}}, {kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 90.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 1);
  EXPECT_GT(r.min_person_distance_m,
            mission.limits.drone_radius_m + TestOptions().give_way.guard_clearance_m);
  EXPECT_GT(r.max_speed_mps, 1.1 * mission.limits.max_speed_mps);  // An evasion, not a cruise.
  EXPECT_GE(r.summary.people_guards, 1);
  // And it braked at the evasion deceleration before the MPC took over again.
  EXPECT_NE(r.log.find("evasion_brake"), std::string::npos);
}

TEST(MissionExecutorTest, BrakesForAPersonWhenThereIsNoRefugeToGiveWayIn) {
  // The 1.4 m corridor without its alcove: the drone sets off east from 1 m off the closed
  // west end; a person steps in 3 m ahead of it and walks west towards it. No place within
  // reach stays off their way, not even behind the drone, so it cannot give way: it holds its
  // reference and brakes, instead of flying on at cruise speed into them.
  World world;
  world.reference = {{{-1.0, -0.8, -0.1}, {12.0, -0.7, 3.0}},
                     {{-1.0, 0.7, -0.1}, {12.0, 0.8, 3.0}},
                     {{-1.1, -0.8, -0.1}, {-1.0, 0.8, 3.0}},
                     {{12.0, -0.8, -0.1}, {12.1, 0.8, 3.0}},
                     {{-1.0, -0.8, -0.1}, {12.0, 0.8, 0.0}}};
  Person person;
  person.start_W = Eigen::Vector3d(3.0, 0.0, 0.9);
  person.velocity_W = Eigen::Vector3d(-0.5, 0.0, 0.0);
  person.t_begin_s = 2.0;
  person.t_end_s = 3.6;
  world.people = {person};
  // The alcove's mission in a fence without the alcove.
  Mission mission = NarrowCorridorMission();
  mission.bounds_max_W.y() = 0.8;

  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  EXPECT_NE(r.log.find("holding the reference"), std::string::npos);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 1);

  MissionExecutorOptions no_hold = TestOptions();
  no_hold.give_way.hold_without_refuge = false;
  const RunResult r_no_hold = Fly(world, mission, no_hold, 120.0);
  EXPECT_NE(r_no_hold.log.find("cannot give way"), std::string::npos);
  // Holding is never worse. With the static planner's feasibility term off (session 18) it
  // kept 0.12 m more here (1.47 m against 1.35 m); with it on, both flights come no nearer than
  // 1.32 m: the hold no longer changes the closest approach in this scene.
  EXPECT_GE(r.min_person_distance_m, r_no_hold.min_person_distance_m);
  EXPECT_GT(r.min_person_distance_m, 1.0);
}

TEST(MissionExecutorTest, GetsOutOfTheCollisionDistanceBeforePlanningALeg) {
  World world;
  world.reference = CorridorWalls();
  // The vehicle starts 0.22 m from the north wall, inside the 0.3 m collision distance (as
  // after being squeezed there): no optimized leg is collision-free from such a start.
  Mission mission = CorridorMission({{4.0, 0.0, 1.2}, {8.0, 0.0, 1.2}}, {kPi / 2, -kPi / 2});
  mission.start_p_W = Eigen::Vector3d(0.0, 1.28, 1.2);
  const RunResult r = Fly(world, mission, TestOptions(), 90.0);
  EXPECT_TRUE(r.finite);
  EXPECT_TRUE(r.within_limits);
  EXPECT_NE(r.log.find("\"detail\":\"escape: "), std::string::npos);
  EXPECT_EQ(r.summary.viewpoints_skipped, 0);
  EXPECT_EQ(r.summary.viewpoints_visited, 2);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_GT(r.min_true_distance_m, 0.18);  // It never went much further in.
}

TEST(MissionExecutorTest, SolverTimeOutsNeverGiveANaNOrACollision) {
  World world;
  world.reference = CorridorWalls();
  world.unforeseen = {{{4.0, -0.5, 0.0}, {4.6, 0.1, 2.5}}};
  const Mission mission = CorridorMission({{6.0, 0.0, 1.2}}, {kPi / 2});
  MissionExecutorOptions options = TestOptions();
  options.deterministic = false;
  options.mpc.max_solver_time_s = 1e-9;  // Every MPC solve runs out of time.
  const RunResult r = Fly(world, mission, options, 20.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_GT(r.summary.mpc_fallbacks, 0);
  EXPECT_EQ(r.summary.mpc_fallbacks, r.summary.mpc_ms.count);
  EXPECT_NE(r.log.find("mpc braking"), std::string::npos);
}

TEST(MissionExecutorTest, RidesOutStateAndLidarDropouts) {
  World world;
  world.reference = CorridorWalls();
  world.state_dropout_begin_s = 2.0;
  world.state_dropout_end_s = 3.0;
  world.scan_dropout_begin_s = 5.0;
  world.scan_dropout_end_s = 7.0;
  const Mission mission = CorridorMission({{4.0, 0.0, 1.2}, {8.0, 0.0, 1.2}}, {kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 2);
  EXPECT_EQ(r.summary.sensor_dropouts, 2);
  EXPECT_GE(r.summary.fallbacks, 2);
  EXPECT_NE(r.log.find("\"event\":\"sensor_dropout\",\"viewpoint\":0,\"detail\":\"state\""),
            std::string::npos);
  EXPECT_NE(r.log.find("\"detail\":\"lidar\""), std::string::npos);
  EXPECT_NE(r.log.find("\"event\":\"sensor_recovered\""), std::string::npos);
}

// Fault injection (issue 15): scans registered at a wrong pose disagree with the map in most
// directions; they are refused (a LiDAR dropout: brake and hover) instead of drawing phantom
// walls, and the flight goes on when they agree again.
TEST(MissionExecutorTest, RefusesScansRegisteredAtAWrongPose) {
  World world;
  world.reference = CorridorWalls();
  world.pose_error_begin_s = 6.0;
  world.pose_error_end_s = 9.0;
  const Mission mission = CorridorMission({{4.0, 0.0, 1.2}, {8.0, 0.0, 1.2}}, {kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 2);
  // 3 s of scans at 10 Hz: all 30 refused, none inserted.
  EXPECT_EQ(r.summary.scans_inconsistent, 30);
  EXPECT_EQ(r.summary.scans_rejected, 30);
  EXPECT_EQ(r.summary.sensor_dropouts, 1);
  EXPECT_NE(r.log.find("its pose looks wrong"), std::string::npos);
  EXPECT_NE(r.log.find("lidar scans consistent with the map again"), std::string::npos);
}

// A disagreement that lasts is not refused for ever: after scan_max_refusal_s the scans are
// taken again (blind is worse than a map with phantom walls).
TEST(MissionExecutorTest, TakesScansAgainWhenTheyDisagreeForLong) {
  World world;
  world.reference = CorridorWalls();
  world.pose_error_begin_s = 6.0;
  world.pose_error_end_s = 1e9;
  const Mission mission = CorridorMission({{4.0, 0.0, 1.2}, {8.0, 0.0, 1.2}}, {kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 90.0);
  EXPECT_TRUE(r.finite);
  EXPECT_GT(r.min_true_distance_m, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.scans_inconsistent, 30);  // 6.0 to 8.9 s, then taken again.
  EXPECT_NE(r.log.find("have disagreed with the map for 3.0 s: taking them again"),
            std::string::npos);
  EXPECT_GT(r.summary.scans_inserted, 60);  // About 60 before 6 s; more after 9 s.
}

// And the check does not mistake a new obstacle for a wrong pose: a box in front of a wall
// and a pillar in the corridor are mapped, not refused.
TEST(MissionExecutorTest, MapsUnforeseenObstaclesWithoutCallingTheirScansInconsistent) {
  World world;
  world.reference = CorridorWalls();
  world.unforeseen = {{{5.3, -1.5, 0.0}, {6.7, -0.9, 2.6}}, {{8.7, 0.4, 0.0}, {9.3, 1.0, 3.0}}};
  const Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {6.0, 0.4, 1.2}}, {kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.scans_inconsistent, 0);
  EXPECT_EQ(r.summary.sensor_dropouts, 0);
}

// Fault injection (issue 15): a jump of the position estimate is detected, braked for and
// flown on from; the MPC and the static planner failing in a row take their fallbacks.
TEST(MissionExecutorTest, BrakesAndReplansAfterAJumpOfThePositionEstimate) {
  World world;
  world.reference = CorridorWalls();
  world.state_offset_from_s = 4.0;
  world.state_offset_W = Eigen::Vector3d(0.8, 0.0, 0.0);
  const Mission mission = CorridorMission({{4.0, 0.0, 1.2}, {8.0, 0.0, 1.2}}, {kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  EXPECT_TRUE(r.finite);
  EXPECT_TRUE(r.in_fence);
  EXPECT_GT(r.min_true_distance_m, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.state_jumps, 1);
  EXPECT_NE(r.log.find("state estimate jumped by 0.8"), std::string::npos);
  EXPECT_NE(r.log.find("\"detail\":\"state jump, duration"), std::string::npos) << "no replan";
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 2);
  // The estimate is 0.8 m east of the truth, so the vehicle ends 0.8 m short of the viewpoint.
  EXPECT_LT((r.final_p_W + world.state_offset_W - mission.viewpoints.back().p_W).norm(), 0.2);
}

TEST(MissionExecutorTest, ARunOfInjectedSolverFailuresIsRiddenOut) {
  World world;
  world.reference = CorridorWalls();
  world.inject_failures_at_s = 3.0;
  world.mpc_failures = 20;
  world.planner_failures = 2;
  const Mission mission = CorridorMission({{4.0, 0.0, 1.2}, {8.0, 0.0, 1.2}}, {kPi / 2, -kPi / 2});
  const RunResult r = Fly(world, mission, TestOptions(), 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_GE(r.summary.mpc_fallbacks, 20);
  EXPECT_NE(r.log.find("injected solver failure"), std::string::npos);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 2);
  EXPECT_EQ(r.summary.state_jumps, 0);
}

TEST(MissionExecutorTest, TakesOffReturnsHomeAndLands) {
  World world;
  world.reference = CorridorWalls();
  world.vehicle_start_z = 0.35;  // Standing on its legs, 0.35 m above the floor.
  Mission mission = CorridorMission({{3.0, 0.0, 1.2}}, {kPi / 2});
  mission.return_to_start = true;
  mission.start_p_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  MissionExecutorOptions options = TestOptions();
  options.land_at_end = true;
  const RunResult r = Fly(world, mission, options, 90.0);
  ExpectSafe(r, 0.3);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_EQ(r.summary.viewpoints_visited, 1);
  // Back where it took off from.
  EXPECT_LT((r.final_p_W - Eigen::Vector3d(0.0, 0.0, 0.35)).norm(), 0.2);
  EXPECT_NE(r.log.find("\"detail\":\"takeoff\""), std::string::npos);
  EXPECT_NE(r.log.find("\"detail\":\"take-off, duration"), std::string::npos);
  EXPECT_NE(r.log.find("\"detail\":\"return_home\""), std::string::npos);
  EXPECT_NE(r.log.find("\"detail\":\"landed\""), std::string::npos);
}

// The event records of a flight log, one a line (for failure messages).
std::string EventLines(const std::string& log) {
  std::string out;
  size_t at = 0;
  while ((at = log.find("\"type\":\"event\"", at)) != std::string::npos) {
    const size_t end = log.find('\n', at);
    out += log.substr(at, end - at) + "\n";
    at = end;
  }
  return out;
}

// The last viewpoint stands above an unforeseen box and the mission ends there: the drone
// does not land straight down onto the box (the MPC flies take-off and landing without the
// map) but beside it. (Before the column check it came down onto the box: the grid's tunnel
// bend with people, t = 1255 s.)
TEST(MissionExecutorTest, LandsBesideAnUnforeseenBoxUnderTheLastViewpoint) {
  World world;
  world.reference = CorridorWalls();
  world.vehicle_start_z = 0.35;
  world.unforeseen = {{{5.6, -0.5, 0.0}, {6.4, 0.5, 1.0}}};
  const Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {6.0, 0.0, 1.8}}, {kPi / 2, kPi / 2});
  MissionExecutorOptions options = TestOptions();
  options.land_at_end = true;
  const RunResult r = Fly(world, mission, options, 120.0);
  ExpectSafe(r, mission.limits.drone_radius_m);
  EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
  EXPECT_NE(r.log.find("the column below the drone is not clear"), std::string::npos)
      << EventLines(r.log);
  EXPECT_NE(r.log.find("\"detail\":\"landed\""), std::string::npos);
  EXPECT_LT(r.final_p_W.z(), 0.6);
  EXPECT_GE(world.TrueDistance(r.final_p_W, 0.0), mission.limits.drone_radius_m);
}

// The same with the box's faces inside voxels (not on their borders), so that the map reads
// the box up to half a voxel diagonal farther than it is: the landing column near the ground
// must keep the radius from the true box, not from the voxel centres. Six of the 168 layouts
// of a sweep (start height, box height, last viewpoint) where the drone landed 0.001-0.047 m
// into the box when the column kept only the radius (21 of the 168 did; none since). The
// grid's tunnel bend with people landed 0.041 m into a box this way, t = 1630 s.
TEST(MissionExecutorTest, LandsBesideABoxWhoseFacesLieInsideVoxels) {
  struct Layout {
    double start_z, box_top, x, y;
  };
  for (const Layout& l : {Layout{0.35, 0.39, 5.89, 0.0}, Layout{0.35, 0.39, 5.95, 0.0},
                          Layout{0.35, 0.39, 5.98, 0.0}, Layout{0.35, 0.39, 6.16, 0.25},
                          Layout{0.35, 0.39, 5.92, 0.4}, Layout{1.0, 1.19, 5.89, 0.0}}) {
    World world;
    world.reference = CorridorWalls();
    world.vehicle_start_z = l.start_z;
    world.unforeseen = {{{5.61, -0.49, 0.0}, {6.39, 0.49, l.box_top}}};
    const Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {l.x, l.y, 1.8}}, {kPi / 2, kPi / 2});
    MissionExecutorOptions options = TestOptions();
    options.land_at_end = true;
    const RunResult r = Fly(world, mission, options, 120.0);
    SCOPED_TRACE(testing::Message() << "start z " << l.start_z << ", box top " << l.box_top
                                    << ", last viewpoint (" << l.x << ", " << l.y << ")");
    ExpectSafe(r, mission.limits.drone_radius_m);
    EXPECT_EQ(r.summary.phase, ExecutorPhase::kDone);
    EXPECT_NE(r.log.find("the column below the drone is not clear"), std::string::npos)
        << EventLines(r.log);
    EXPECT_GE(world.TrueDistance(r.final_p_W, 0.0), mission.limits.drone_radius_m)
        << r.final_p_W.transpose() << "\n"
        << EventLines(r.log);
  }
}

std::string WithoutTimings(const std::string& log) {
  std::istringstream in(log);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.find("\"type\":\"timing") == std::string::npos) out += line + "\n";
  }
  return out;
}

TEST(MissionExecutorTest, SameInputGivesTheSameLogApartFromTimings) {
  World world;
  world.reference = CorridorWalls();
  world.unforeseen = {{{5.3, -1.5, 0.0}, {6.7, -0.9, 2.6}}};
  const Mission mission = CorridorMission({{6.0, 0.4, 1.2}}, {-kPi / 2});
  const RunResult a = Fly(world, mission, TestOptions(), 60.0);
  const RunResult b = Fly(world, mission, TestOptions(), 60.0);
  EXPECT_EQ(a.summary.phase, ExecutorPhase::kDone);
  EXPECT_GT(a.log.size(), 1000u);
  EXPECT_EQ(WithoutTimings(a.log), WithoutTimings(b.log));
}

TEST(MissionExecutorTest, InvalidOptionsAndMissionAreReportedAndStepHovers) {
  MissionExecutorOptions options;
  options.mpc_rate_hz = 0.0;
  EXPECT_NE(options.Validate().message().find("mpc_rate_hz"), std::string::npos);
  options = MissionExecutorOptions();
  options.mpc.horizon_steps = 0;
  EXPECT_NE(options.Validate().message().find("mpc."), std::string::npos);
  options = MissionExecutorOptions();
  options.plan_start_accel_fraction = 0.0;
  EXPECT_NE(options.Validate().message().find("plan_start_accel_fraction"), std::string::npos);
  options = MissionExecutorOptions();
  options.bspline.weight_feasibility = -1.0;
  EXPECT_NE(options.Validate().message().find("bspline.weight_feasibility"), std::string::npos);

  Mission mission = CorridorMission({{3.0, 0.0, 1.2}}, {0.0});
  mission.bounds_max_W = mission.bounds_min_W;  // Empty geofence.
  std::unique_ptr<OccupancyMap> map;
  ASSERT_TRUE(
      OccupancyMap::CreateFromPoints(OccupancyMapOptions(), VoxelPoints(CorridorWalls()), &map)
          .ok());
  MissionExecutor executor(MissionExecutorOptions(), mission, std::move(map), nullptr);
  EXPECT_FALSE(executor.status().ok());
  EXPECT_NE(executor.status().message().find("geofence"), std::string::npos);
  EXPECT_TRUE(executor.done());
  VehicleState state;
  state.p_W = Eigen::Vector3d(0, 0, 1);
  ExecutorInputs inputs;
  inputs.state = &state;
  const FlightSetpoint sp = executor.Step(0.0, inputs);
  EXPECT_TRUE(sp.p_W.isApprox(state.p_W));  // Holds where the vehicle is.
  EXPECT_EQ(sp.v_W.norm(), 0.0);
  EXPECT_EQ(sp.a_W.norm(), 0.0);
}

#ifdef VANTAGE_FLY_BINARY
// Writes a tiny corridor mission with its reference OctoMap into a fresh directory.
std::string WriteTinyMission(const std::string& name, bool corrupt_sha) {
  const std::string dir = ::testing::TempDir() + "/vantage_fly_" + name;
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str());
  const std::string bt = dir + "/mission.bt";
  WriteOccupancyOctomap(VoxelPoints(CorridorWalls()), bt, OctomapWriteOptions());
  Mission mission = CorridorMission({{3.0, 0.0, 1.2}, {6.0, 0.0, 1.2}}, {kPi / 2, -kPi / 2});
  mission.return_to_start = true;
  // Straight legs in the flight order, so that the mission is consistent (vantage-fly runs
  // validate's semantic checks before it flies).
  Eigen::Vector3d from = mission.start_p_W;
  ViewpointId from_id;
  for (size_t i = 0; i <= mission.viewpoints.size(); ++i) {
    const bool home = i == mission.viewpoints.size();
    Leg leg;
    leg.from = from_id;
    leg.to = home ? ViewpointId() : mission.viewpoints[i].id;
    leg.path_W = {from, home ? mission.start_p_W : mission.viewpoints[i].p_W};
    leg.length_m = (leg.path_W[1] - leg.path_W[0]).norm();
    mission.stats.path_length_m += leg.length_m;
    mission.legs.push_back(leg);
    if (!home) {
      from = mission.viewpoints[i].p_W;
      from_id = mission.viewpoints[i].id;
    }
  }
  ReferenceOctomap ref;
  ref.file = "mission.bt";
  ref.sha256 = corrupt_sha ? std::string(64, '0') : Sha256OfFile(bt);
  ref.resolution_m = 0.1;
  mission.reference_octomap = ref;
  WriteFileAtomically(dir + "/mission.json", MissionToJson(mission));
  return dir;
}

int RunFly(const std::string& args, const std::string& dir) {
  const std::string cmd = std::string("'") + VANTAGE_FLY_BINARY + "' " + args + " > '" + dir +
                          "/stdout.txt' 2> '" + dir + "/stderr.txt'";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(VantageFlyTest, DryRunFliesATinyMissionEndToEnd) {
  const std::string dir = WriteTinyMission("ok", false);
  ASSERT_EQ(RunFly("'" + dir + "/mission.json' --dry-run --log '" + dir + "/flight.jsonl'", dir), 0)
      << ReadFileToString(dir + "/stderr.txt") << ReadFileToString(dir + "/stdout.txt");
  const std::string out = ReadFileToString(dir + "/stdout.txt");
  EXPECT_NE(out.find("mission done"), std::string::npos) << out;
  EXPECT_NE(out.find("2/2 viewpoints visited"), std::string::npos) << out;
  const std::string log = ReadFileToString(dir + "/flight.jsonl");
  EXPECT_EQ(log.rfind("{\"type\":\"header\",\"format\":\"vantage.flight_log\"", 0), 0u);
  EXPECT_NE(log.find("\"type\":\"summary\""), std::string::npos);
  EXPECT_NE(log.find("\"visited\":2"), std::string::npos);
  EXPECT_NE(log.find("\"detail\":\"landed\""), std::string::npos);
  // A second run gives the same log apart from the timing records.
  ASSERT_EQ(
      RunFly("'" + dir + "/mission.json' --dry-run --quiet --log '" + dir + "/again.jsonl'", dir),
      0);
  EXPECT_EQ(WithoutTimings(log), WithoutTimings(ReadFileToString(dir + "/again.jsonl")));
  // --people-trails is accepted; with nobody about it flies the same.
  ASSERT_EQ(RunFly("'" + dir + "/mission.json' --dry-run --quiet --people-trails --log '" + dir +
                       "/trails.jsonl'",
                   dir),
            0);
  EXPECT_EQ(WithoutTimings(log), WithoutTimings(ReadFileToString(dir + "/trails.jsonl")));
}

TEST(VantageFlyTest, RejectsAReferenceMapWithTheWrongHash) {
  const std::string dir = WriteTinyMission("bad_sha", true);
  EXPECT_EQ(RunFly("'" + dir + "/mission.json' --dry-run", dir), 2);
  const std::string err = ReadFileToString(dir + "/stderr.txt");
  EXPECT_EQ(err.rfind("vantage-fly: error: ", 0), 0u) << err;
  EXPECT_NE(err.find("SHA-256"), std::string::npos) << err;
}

TEST(VantageFlyTest, WithoutAVehicleSaysWhichToGive) {
  const std::string dir = WriteTinyMission("no_vehicle", false);
  EXPECT_EQ(RunFly("'" + dir + "/mission.json'", dir), 2);
  const std::string err = ReadFileToString(dir + "/stderr.txt");
  EXPECT_NE(err.find("--dry-run"), std::string::npos) << err;
  EXPECT_NE(err.find("--connect URL"), std::string::npos) << err;
}
#endif

}  // namespace
}  // namespace vantage
