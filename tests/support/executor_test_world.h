#pragma once

// The scripted worlds the executor's tests fly (mission_executor*_test.cc): a corridor whose
// walls and floor are in the reference map, unforeseen boxes only the simulated LiDAR sees,
// people walking along scripted lines, sensor dropouts and faults at set times, and an ideal
// double integrator that follows the setpoints. Fly() runs the executor over such a world and
// records what the tests assert.
// With VANTAGE_EXEC_TEST_LOG=<dir> set, each flight's log is written to <dir>/<test name>.jsonl
// for inspection.

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/common/angles.h"
#include "core/common/mission.h"
#include "core/flight/mission_executor.h"
#include "core/flight/occupancy_map.h"

namespace vantage {
namespace executor_test {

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
// With half_width_m and end_x_m: walls 0.1 m thick at |y| = half_width_m, x in [-1, end_x_m].
std::vector<Box> CorridorWalls(double half_width_m = 1.5, double end_x_m = 12.0);

// Occupied points on the boxes' voxels (0.1 m map): voxel centres inside each box.
std::vector<Eigen::Vector3d> VoxelPoints(const std::vector<Box>& boxes);

// One wall of the corridor as a mission segment: at y, facing normal_y (+1 or -1).
Segment WallSegment(int id, double y, double normal_y);

// A mission in the corridor: one viewpoint per position with its yaw (yaw > 0 looks at the
// wall at y = +1.5), start at (0, 0, 1), geofence the corridor, no return to the start.
Mission CorridorMission(const std::vector<Eigen::Vector3d>& viewpoints_p,
                        const std::vector<double>& yaws);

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
  // Noise of the reported tracks: white, Gaussian, per horizontal axis and per report, on the
  // centre [m] and on the velocity [m/s] (the simulator's perception uses 0.11 m and
  // 0.23 m/s); drawn from `track_noise_seed`. 0 reports the ground truth.
  double track_position_noise_m = 0.0;
  double track_velocity_noise_mps = 0.0;
  uint32_t track_noise_seed = 1;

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

// Flies `mission` in `world` for at most max_time_s: setpoints at 50 Hz, LiDAR and
// ground-truth tracks at 10 Hz, the world's faults at their times. Checks every setpoint
// (finite, limits, geofence) and the vehicle's true clearance after every tick.
RunResult Fly(const World& world, const Mission& mission, MissionExecutorOptions options,
              double max_time_s);

// The defaults, deterministic (no wall-time caps) and without landing at the end.
MissionExecutorOptions TestOptions();

// Finite setpoints within the limits and the geofence, and a true clearance above the drone's
// radius at every tick.
void ExpectSafe(const RunResult& r, double drone_radius_m);

// The corridor with a person and a trolley standing across it at x = 4 until `until_s`.
World CorridorWithTrolley(double until_s);

// A flight log without its timing records (they depend on the machine).
std::string WithoutTimings(const std::string& log);

}  // namespace executor_test
}  // namespace vantage
