// The closed-loop simulation (core/sim/simulator.cc) on its own: options, the flight loop's
// clocks, the time limit, the track switch, an external flight stack, faults and interrupts, in
// a small room built in code. The binaries' end-to-end runs are in tests/system.
#include "core/sim/simulator.h"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "core/common/progress.h"
#include "core/flight/occupancy_map.h"
#include "tests/sim/test_worlds.h"

namespace vantage {
namespace {

// The room of test_worlds.h (0..10 x 0..6 x 0..3 m), with the ceiling at 3 m.
World RoomWorld(const std::vector<MovingBox>& people = {}) {
  WorldDescription d = testing::Room();
  d.ceiling_z_m = 3.0;
  d.moving_boxes = people;
  World world;
  EXPECT_TRUE(World::Build(d, &world).ok());
  return world;
}

// The onboard map's reference: voxel centres of the four walls, the floor and the ceiling.
std::unique_ptr<OccupancyMap> RoomMap() {
  std::vector<Eigen::Vector3d> points;
  for (double a = -0.05; a < 10.1; a += 0.1) {
    for (double z = 0.05; z < 3.0; z += 0.1) {
      points.emplace_back(a, -0.05, z);
      points.emplace_back(a, 6.05, z);
    }
  }
  for (double b = -0.05; b < 6.1; b += 0.1) {
    for (double z = 0.05; z < 3.0; z += 0.1) {
      points.emplace_back(-0.05, b, z);
      points.emplace_back(10.05, b, z);
    }
    for (double a = -0.05; a < 10.1; a += 0.1) {
      points.emplace_back(a, b, -0.05);
      points.emplace_back(a, b, 3.05);
    }
  }
  std::unique_ptr<OccupancyMap> map;
  const Status status = OccupancyMap::CreateFromPoints(OccupancyMapOptions(), points, &map);
  EXPECT_TRUE(status.ok()) << status.ToString();
  return map;
}

// Two viewpoints facing the south and the north wall, no surface segments (so no view-angle
// planner), flown from (1.5, 3, 1).
Mission RoomMission() {
  Mission m;
  m.start_p_W = Eigen::Vector3d(1.5, 3.0, 1.0);
  m.start_yaw_rad = 0.0;
  m.bounds_min_W = Eigen::Vector3d(0.0, 0.0, 0.0);
  m.bounds_max_W = Eigen::Vector3d(10.0, 6.0, 3.0);
  m.return_to_start = false;
  const Eigen::Vector3d p[2] = {{4.0, 2.0, 1.2}, {7.0, 4.0, 1.2}};
  const double yaw[2] = {-kPi / 2, kPi / 2};
  for (int i = 0; i < 2; ++i) {
    Viewpoint v;
    v.id = ViewpointId(i);
    v.p_W = p[i];
    v.yaw_rad = yaw[i];
    m.viewpoints.push_back(v);
  }
  return m;
}

struct SimRun {
  SimulationSummary summary;
  SimRecord record;
};

SimRun Fly(const SimulatorOptions& options, const World& world,
           const Mission& mission = RoomMission(), ProgressSink* progress = nullptr) {
  SimRun run;
  run.summary = RunSimulation(world, mission, mission.start_p_W, RoomMap(), options, nullptr,
                              progress, &run.record);
  return run;
}

// A person pacing across the room between the two viewpoints, away from the drone's route.
MovingBox PacingPerson() {
  MovingBox person;
  person.waypoints_W = {Eigen::Vector3d(9.0, 0.8, 0.0), Eigen::Vector3d(9.0, 5.2, 0.0)};
  person.speed_mps = 0.5;
  person.loop = true;
  return person;
}

TEST(SimulatorOptionsTest, DefaultsAreValidAndValidateNamesTheBrokenField) {
  EXPECT_TRUE(SimulatorOptions().Validate().ok());
  auto message = [](const SimulatorOptions& o) { return o.Validate().message(); };
  SimulatorOptions o;
  o.setpoint_rate_hz = 10.0;
  EXPECT_NE(message(o).find("setpoint_rate_hz"), std::string::npos);
  o = SimulatorOptions();
  o.max_time_s = -1.0;
  EXPECT_NE(message(o).find("max_time_s"), std::string::npos);
  o = SimulatorOptions();
  o.repeat = 2;
  EXPECT_NE(message(o).find("next_map"), std::string::npos);
  o = SimulatorOptions();
  o.repeat = 0;
  EXPECT_NE(message(o).find("repeat"), std::string::npos);
  o = SimulatorOptions();
  o.executor.mpc_rate_hz = -1.0;
  EXPECT_EQ(message(o).rfind("executor.", 0), 0u) << message(o);
}

TEST(SimulatorTest, BadInputsAreRefusedBeforeTheFlight) {
  const World world = RoomWorld();
  Mission slow_camera = RoomMission();
  slow_camera.camera.frame_rate_hz = 2.0;
  const SimRun slow = Fly(SimulatorOptions(), world, slow_camera);
  EXPECT_FALSE(slow.summary.status.ok());
  EXPECT_NE(slow.summary.status.message().find("frame_rate_hz"), std::string::npos);
  EXPECT_EQ(slow.summary.steps, 0);

  SimRecord record;
  const SimulationSummary nan_start =
      RunSimulation(world, RoomMission(), Eigen::Vector3d(std::nan(""), 0.0, 1.0), RoomMap(),
                    SimulatorOptions(), nullptr, nullptr, &record);
  EXPECT_FALSE(nan_start.status.ok());
  EXPECT_TRUE(record.states.empty());

  SimulatorOptions bad;
  bad.setpoint_rate_hz = 5.0;
  EXPECT_FALSE(Fly(bad, world).summary.status.ok());
}

TEST(SimulatorTest, FliesTheMissionOnItsClocks) {
  const World world = RoomWorld();
  const SimRun run = Fly(SimulatorOptions(), world);
  ASSERT_TRUE(run.summary.status.ok()) << run.summary.status.ToString();
  EXPECT_TRUE(run.summary.mission_done);
  EXPECT_FALSE(run.summary.interrupted);
  EXPECT_FALSE(run.record.timed_out);
  EXPECT_EQ(run.summary.missions_done, 1);
  EXPECT_TRUE(run.record.collisions.empty());
  EXPECT_EQ(run.record.viewpoints_visited.size(), 2u);
  EXPECT_TRUE(run.record.viewpoints_skipped.empty());
  // The loop ticks at the setpoint rate (50 Hz): one state per tick, from t = 0.
  const SimulatorOptions d;
  EXPECT_NEAR(run.summary.sim_time_s, static_cast<double>(run.summary.steps) / d.setpoint_rate_hz,
              1e-9);
  EXPECT_EQ(static_cast<int64_t>(run.record.states.size()), run.summary.steps + 1);
  EXPECT_EQ(run.record.planner_cycle_ms.size(), static_cast<size_t>(run.summary.steps));
  // The camera and the LiDAR keep their own clocks, from t = 0 on.
  const double camera_hz = RoomMission().camera.frame_rate_hz;
  const int64_t frames =
      static_cast<int64_t>(std::floor(run.summary.steps / d.setpoint_rate_hz * camera_hz + 1e-9)) +
      1;
  EXPECT_EQ(static_cast<int64_t>(run.record.frames.size()), frames);
  EXPECT_DOUBLE_EQ(run.record.frames[1].t_s, 1.0 / camera_hz);
  const int scans =
      static_cast<int>(std::ceil(run.summary.steps / d.setpoint_rate_hz * d.lidar.rate_hz - 1e-9));
  EXPECT_NEAR(run.summary.lidar_scans, scans, 1);
  // Every scan comes with a track message (possibly empty): dynamic avoidance is on.
  EXPECT_EQ(run.summary.track_messages, run.summary.lidar_scans);
  // The flight went somewhere: past both viewpoints, from the start.
  EXPECT_GT(run.record.path_length_m,
            (RoomMission().viewpoints[0].p_W - RoomMission().start_p_W).norm() +
                (RoomMission().viewpoints[1].p_W - RoomMission().viewpoints[0].p_W).norm() - 0.5);
  EXPECT_NEAR(run.record.flight_time_s, run.record.states.back().t_s, 1e-9);
}

TEST(SimulatorTest, SameInputsSameFlight) {
  const World world = RoomWorld({PacingPerson()});
  const SimRun a = Fly(SimulatorOptions(), world);
  const SimRun b = Fly(SimulatorOptions(), world);
  ASSERT_TRUE(a.summary.status.ok());
  ASSERT_EQ(a.record.states.size(), b.record.states.size());
  for (size_t i = 0; i < a.record.states.size(); ++i) {
    ASSERT_EQ(a.record.states[i].p_W, b.record.states[i].p_W) << "state " << i;
    ASSERT_EQ(a.record.states[i].yaw_rad, b.record.states[i].yaw_rad) << "state " << i;
  }
  EXPECT_EQ(a.summary.tracks_perceived, b.summary.tracks_perceived);
  // Another seed changes the noise, and so the flight.
  SimulatorOptions other;
  other.seed = 2;
  const SimRun c = Fly(other, world);
  ASSERT_TRUE(c.summary.status.ok());
  bool differs = c.record.states.size() != a.record.states.size();
  for (size_t i = 0; !differs && i < a.record.states.size(); ++i) {
    differs = a.record.states[i].p_W != c.record.states[i].p_W;
  }
  EXPECT_TRUE(differs);
}

TEST(SimulatorTest, TheTimeLimitStopsTheFlight) {
  const World world = RoomWorld();
  SimulatorOptions options;
  options.max_time_s = 2.0;
  options.keep_states = false;
  const SimRun run = Fly(options, world);
  ASSERT_TRUE(run.summary.status.ok());
  EXPECT_FALSE(run.summary.mission_done);
  EXPECT_TRUE(run.record.timed_out);
  EXPECT_EQ(run.summary.missions_done, 0);
  // The loop stops at the first tick past the limit.
  EXPECT_GT(run.summary.sim_time_s, 2.0);
  EXPECT_LE(run.summary.sim_time_s, 2.0 + 1.0 / options.setpoint_rate_hz + 1e-9);
  // Without kept states the flight's time and path are still counted.
  EXPECT_TRUE(run.record.states.empty());
  EXPECT_GT(run.record.flight_time_s, 1.9);
  EXPECT_GT(run.record.path_length_m, 0.0);
}

TEST(SimulatorTest, WithoutDynamicAvoidancePeopleAreSeenButNoTrackReachesTheExecutor) {
  const World world = RoomWorld({PacingPerson()});
  SimulatorOptions options;
  options.max_time_s = 4.0;
  const SimRun on = Fly(options, world);
  options.dynamic_avoidance = false;
  const SimRun off = Fly(options, world);
  ASSERT_TRUE(on.summary.status.ok());
  ASSERT_TRUE(off.summary.status.ok());
  EXPECT_GT(on.summary.tracks_perceived, 0);
  EXPECT_EQ(on.summary.track_messages, on.summary.lidar_scans);
  EXPECT_GT(off.summary.tracks_perceived, 0);
  EXPECT_EQ(off.summary.track_messages, 0);
}

// Hovers where it is told the vehicle is, and says the mission is done after `ticks` ticks.
class HoveringStack final : public ExternalFlightStack {
 public:
  explicit HoveringStack(int ticks, bool completed) : ticks_(ticks), completed_(completed) {}
  Status Exchange(double t_s, const ExecutorInputs& inputs, FlightSetpoint* setpoint) override {
    times_.push_back(t_s);
    if (inputs.cloud != nullptr) ++clouds_;
    *setpoint = FlightSetpoint();
    setpoint->p_W = hover_;
    setpoint->yaw_rad = 0.0;
    if (inputs.state != nullptr && inputs.state->valid && times_.size() == 1) {
      hover_ = inputs.state->p_W;
      setpoint->p_W = hover_;
    }
    return Status::Ok();
  }
  bool done() const override { return static_cast<int>(times_.size()) >= ticks_; }
  bool mission_completed() const override { return completed_; }
  const std::vector<double>& times() const { return times_; }
  int clouds() const { return clouds_; }

 private:
  int ticks_;
  bool completed_;
  Eigen::Vector3d hover_ = Eigen::Vector3d::Zero();
  std::vector<double> times_;
  int clouds_ = 0;
};

TEST(SimulatorTest, AnExternalFlightStackFliesInLockstep) {
  const World world = RoomWorld();
  HoveringStack stack(100, /*completed=*/true);
  SimulatorOptions options;
  options.external = &stack;
  const SimRun run = Fly(options, world);
  ASSERT_TRUE(run.summary.status.ok()) << run.summary.status.ToString();
  EXPECT_TRUE(run.summary.external_status.ok());
  // One exchange per tick, at the tick's time, until the stack says it is done.
  ASSERT_EQ(stack.times().size(), 100u);
  EXPECT_EQ(run.summary.steps, 100);
  for (size_t i = 0; i < stack.times().size(); ++i) {
    EXPECT_NEAR(stack.times()[i], static_cast<double>(i) / options.setpoint_rate_hz, 1e-12);
  }
  EXPECT_EQ(stack.clouds(), run.summary.lidar_scans);
  EXPECT_TRUE(run.summary.mission_done);
  EXPECT_EQ(run.summary.missions_done, 1);
  // The drone hovered at the start.
  EXPECT_LT((run.record.states.back().p_W - RoomMission().start_p_W).norm(), 0.1);

  HoveringStack gave_up(50, /*completed=*/false);
  options.external = &gave_up;
  const SimRun stopped = Fly(options, world);
  EXPECT_FALSE(stopped.summary.mission_done);
  EXPECT_TRUE(stopped.record.timed_out);

  // A fault that acts inside the executor cannot be injected into a stack that runs elsewhere.
  FaultSpec mpc;
  ASSERT_TRUE(ParseFaultSpec("mpc-fail@1:3", &mpc).ok());
  options.faults = {mpc};
  EXPECT_FALSE(Fly(options, world).summary.status.ok());
}

TEST(SimulatorTest, AFaultIsPlacedAndReported) {
  const World world = RoomWorld();
  FaultSpec blocked;
  ASSERT_TRUE(ParseFaultSpec("viewpoint-blocked@1:1", &blocked).ok()) << "grammar changed?";
  FaultSpec late;
  ASSERT_TRUE(ParseFaultSpec("odom-jump@100000:0.5", &late).ok());
  SimulatorOptions options;
  options.faults = {blocked, late};
  const SimRun run = Fly(options, world);
  ASSERT_TRUE(run.summary.status.ok()) << run.summary.status.ToString();
  ASSERT_EQ(run.summary.faults_started.size(), 2u);
  EXPECT_TRUE(run.summary.faults_started[0]);
  EXPECT_NE(run.summary.fault_details[0].find("box stands on viewpoint 1"), std::string::npos)
      << run.summary.fault_details[0];
  // The box stands on the viewpoint: it is not visited there (relocated or skipped), and the
  // drone does not hit it.
  EXPECT_TRUE(run.record.collisions.empty());
  EXPECT_FALSE(run.record.viewpoints_blocked.empty());
  // A fault after the end never starts.
  EXPECT_FALSE(run.summary.faults_started[1]);
  EXPECT_TRUE(run.summary.fault_details[1].empty());
}

// A low crate that the floor plan does not show stands beside the start, and the first
// viewpoint is next to it, lower than the start (held-out office-4003 in docs/results.md,
// session 17). A LiDAR whose beams reach only 7 deg below its horizon (a Mid-360 mounted upright)
// never sees the crate's top from there: the drone flew into it. Mounted upside down (the
// default), it sees the crate before the first setpoint, and the flight keeps its distance.
TEST(SimulatorTest, ALowCrateBesideTheStartIsSeenBeforeTheDroneReachesIt) {
  WorldDescription d = testing::Room();
  d.ceiling_z_m = 3.0;
  OrientedBox crate;
  crate.center_W = Eigen::Vector3d(2.30, 3.60, 0.345);
  crate.size_m = Eigen::Vector3d(0.46, 0.58, 0.69);
  d.static_boxes = {crate};
  World world;
  ASSERT_TRUE(World::Build(d, &world).ok());
  // The first viewpoint is 0.36 m from the crate's side, 0.3 m lower than the start.
  Mission mission = RoomMission();
  mission.viewpoints[0].p_W = Eigen::Vector3d(2.2, 2.95, 0.7);
  SimulatorOptions options;
  options.max_time_s = 60.0;
  const SimRun inverted = Fly(options, world, mission);
  ASSERT_TRUE(inverted.summary.status.ok()) << inverted.summary.status.ToString();
  EXPECT_TRUE(inverted.record.collisions.empty());
  EXPECT_GT(inverted.record.min_clearance_by_kind.box_m, 0.1);
  EXPECT_FALSE(inverted.record.viewpoints_blocked.empty());

  SimulatorOptions upright = options;
  upright.lidar.min_elevation_rad = -7.0 * kPi / 180.0;
  upright.lidar.max_elevation_rad = 52.0 * kPi / 180.0;
  const SimRun blind = Fly(upright, world, mission);
  ASSERT_TRUE(blind.summary.status.ok());
  EXPECT_LT(blind.record.min_clearance_by_kind.box_m, inverted.record.min_clearance_by_kind.box_m);
}

class StopAfter final : public ProgressSink {
 public:
  explicit StopAfter(int polls) : polls_(polls) {}
  void BeginStage(const std::string& stage, int64_t total) override {
    stage_ = stage;
    total_ = total;
  }
  void Update(int64_t) override {}
  void EndStage(const std::string& summary) override { end_ = summary; }
  void Warn(const std::string&) override {}
  bool StopRequested() const override { return ++asked_ > polls_; }
  std::string stage_, end_;
  int64_t total_ = -1;

 private:
  int polls_;
  mutable int asked_ = 0;
};

TEST(SimulatorTest, AStopRequestEndsTheFlightWithinASimulatedSecond) {
  const World world = RoomWorld();
  StopAfter progress(2);
  const SimRun run = Fly(SimulatorOptions(), world, RoomMission(), &progress);
  ASSERT_TRUE(run.summary.status.ok());
  EXPECT_TRUE(run.summary.interrupted);
  EXPECT_FALSE(run.summary.mission_done);
  // Polled once per simulated second: the third poll, at t = 2 s, stops it.
  EXPECT_NEAR(run.summary.sim_time_s, 2.0, 1e-9);
  EXPECT_EQ(progress.stage_, "flying");
  EXPECT_EQ(progress.total_, 2);
  EXPECT_NE(progress.end_.find("stopped"), std::string::npos) << progress.end_;
}

}  // namespace
}  // namespace vantage
