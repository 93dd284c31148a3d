#include "runtime/mavlink_vehicle.h"

#include <cmath>
#include <memory>
#include <optional>
#include <sstream>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "formats/mavlink.h"
#include "formats/tlog.h"
#include "tests/runtime/fake_px4.h"

namespace vantage {
namespace {

using testing::FakePx4;
using testing::ManualClock;
using testing::MemoryLink;
using testing::MemoryWire;

// The companion computer's 50 Hz loop against the PX4 model, in simulated time.
struct Rig {
  explicit Rig(MavlinkVehicleOptions options = {}, TlogWriter* tlog = nullptr)
      : wire(std::make_shared<MemoryWire>()), px4(std::make_unique<MemoryLink>(wire, false)) {
    vehicle = std::make_unique<MavlinkVehicle>(options, std::make_unique<MemoryLink>(wire, true),
                                               &clock, nullptr, tlog);
    // The autopilot runs while the adapter sleeps, as a real one runs beside it.
    clock.on_sleep = [this](double now_s) { px4.Step(now_s); };
  }
  /// One tick: read the state, send `setpoint` (default: hold where the vehicle is), wait for
  /// the next tick, then let the autopilot run.
  Status Tick(std::optional<FlightSetpoint> setpoint = std::nullopt) {
    VehicleState state;
    const bool have = vehicle->ReadState(&state);
    if (setpoint.has_value()) {
      vehicle->SendSetpoint(*setpoint);
    } else if (have) {
      FlightSetpoint hold;
      hold.p_W = state.p_W;
      hold.yaw_rad = state.yaw_rad;
      vehicle->SendSetpoint(hold);
    }
    t += 0.02;
    const Status status = vehicle->WaitForTick(t);
    px4.Step(clock.now_s);
    return status;
  }
  /// Ticks until engaged or failed, at most `max_s` seconds; begins the hand-shake at once.
  Status Engage(double max_s = 20.0) {
    vehicle->BeginEngage();
    Status status;
    while (t < max_s && !vehicle->engaged() && status.ok()) status = Tick();
    return status;
  }

  std::shared_ptr<MemoryWire> wire;
  ManualClock clock;
  FakePx4 px4;
  std::unique_ptr<MavlinkVehicle> vehicle;
  double t = 0.0;
};

TEST(FramesTest, ConvertsEnuToNedAndBack) {
  const Eigen::Vector3d enu(1, 2, 3);
  EXPECT_EQ(EnuToNed(enu), Eigen::Vector3d(2, 1, -3));
  EXPECT_EQ(NedToEnu(EnuToNed(enu)), enu);
  EXPECT_NEAR(YawEnuToNed(0.0), kPi / 2, 1e-12);   // East is 90 degrees from north.
  EXPECT_NEAR(YawEnuToNed(kPi / 2), 0.0, 1e-12);   // ENU north is NED yaw 0.
  EXPECT_NEAR(YawEnuToNed(kPi), -kPi / 2, 1e-12);  // West.
  EXPECT_NEAR(YawEnuToNed(-kPi / 2), kPi, 1e-12);  // South, wrapped to (-pi, pi].
  for (double yaw : {-3.0, -1.0, 0.3, 2.9}) EXPECT_NEAR(YawNedToEnu(YawEnuToNed(yaw)), yaw, 1e-12);
}

TEST(MavlinkVehicleOptionsTest, ValidateNamesTheBrokenField) {
  MavlinkVehicleOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.stream_before_offboard_s = 0.5;
  EXPECT_NE(o.Validate().message().find("stream_before_offboard_s"), std::string::npos);
  o = MavlinkVehicleOptions();
  o.heartbeat_period_s = 2.0;
  EXPECT_NE(o.Validate().message().find("heartbeat_period_s"), std::string::npos);
  o = MavlinkVehicleOptions();
  o.state_lost_land_s = 0.1;
  EXPECT_NE(o.Validate().message().find("state_lost_land_s"), std::string::npos);
}

TEST(MavlinkVehicleTest, StreamsForASecondThenRequestsOffboardThenArms) {
  Rig rig;
  ASSERT_TRUE(rig.Engage().ok()) << rig.vehicle->failure();
  EXPECT_TRUE(rig.vehicle->engaged());
  EXPECT_TRUE(rig.px4.armed);
  EXPECT_EQ(rig.px4.main_mode, mavlink::kPx4MainModeOffboard);
  // The first offboard request came after at least stream_before_offboard_s of setpoints.
  ASSERT_GE(rig.px4.offboard_request_s, 0.0);
  // The model sees the first setpoint one tick late, so allow that tick; PX4 needs 1 s.
  EXPECT_GE(rig.px4.offboard_request_s - rig.px4.first_setpoint_s, 1.2 - 0.02 - 1e-9);
  // Order: the message interval request, OFFBOARD, then arming; nothing refused on the way.
  ASSERT_EQ(rig.px4.commands.size(), 3u);
  EXPECT_EQ(rig.px4.commands[0], mavlink::kMavCmdSetMessageInterval);
  EXPECT_EQ(rig.px4.commands[1], mavlink::kMavCmdDoSetMode);
  EXPECT_EQ(rig.px4.commands[2], mavlink::kMavCmdComponentArmDisarm);
  EXPECT_TRUE(rig.px4.odometry_requested);
}

TEST(MavlinkVehicleTest, DoesNotEngageBeforeAskedTo) {
  Rig rig;
  while (rig.t < 5.0) ASSERT_TRUE(rig.Tick().ok());
  EXPECT_EQ(rig.vehicle->offboard_state(), OffboardState::kStreaming);
  EXPECT_FALSE(rig.px4.armed);
  EXPECT_GT(rig.px4.setpoints, 200);  // It streams all the while.
}

TEST(MavlinkVehicleTest, SendsAOneHertzHeartbeatFromTheLoop) {
  Rig rig;
  while (rig.t < 10.0 - 1e-9) ASSERT_TRUE(rig.Tick().ok());
  EXPECT_GE(rig.px4.heartbeats_from_companion, 9);
  EXPECT_LE(rig.px4.heartbeats_from_companion, 11);
  // A stalled loop sends nothing: no tick, no heartbeat.
  const int before = rig.px4.heartbeats_from_companion;
  rig.clock.now_s += 5.0;
  rig.px4.Step(rig.clock.now_s);
  EXPECT_EQ(rig.px4.heartbeats_from_companion, before);
}

TEST(MavlinkVehicleTest, SendsSetpointsInNed) {
  Rig rig;
  ASSERT_TRUE(rig.Engage().ok());
  FlightSetpoint sp;
  sp.p_W = Eigen::Vector3d(1, 2, 3);
  sp.v_W = Eigen::Vector3d(0.5, 0, -0.25);
  sp.a_W = Eigen::Vector3d(0, 0.1, 0);
  sp.yaw_rad = 0.0;  // Facing east.
  ASSERT_TRUE(rig.Tick(sp).ok());
  const mavlink::SetPositionTargetLocalNed& got = rig.px4.last_setpoint;
  EXPECT_FLOAT_EQ(got.x, 2);
  EXPECT_FLOAT_EQ(got.y, 1);
  EXPECT_FLOAT_EQ(got.z, -3);
  EXPECT_FLOAT_EQ(got.vx, 0);
  EXPECT_FLOAT_EQ(got.vy, 0.5);
  EXPECT_FLOAT_EQ(got.vz, 0.25);
  EXPECT_FLOAT_EQ(got.afx, 0.1f);
  EXPECT_NEAR(got.yaw, kPi / 2, 1e-6);
  EXPECT_EQ(got.type_mask, mavlink::kTypeMaskPositionVelocityAccelYaw);
  EXPECT_EQ(got.coordinate_frame, mavlink::kMavFrameLocalNed);
  EXPECT_EQ(got.target_system, 1);
  EXPECT_EQ(got.target_component, 1);
}

TEST(MavlinkVehicleTest, ReportsTheAutopilotsPositionInEnu) {
  Rig rig;
  rig.px4.p_ned = Eigen::Vector3d(4, -1, -2);  // 4 m north, 1 m west, 2 m up.
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(rig.Tick().ok());
  VehicleState state;
  ASSERT_TRUE(rig.vehicle->ReadState(&state));
  EXPECT_NEAR(state.p_W.x(), -1, 1e-6);
  EXPECT_NEAR(state.p_W.y(), 4, 1e-6);
  EXPECT_NEAR(state.p_W.z(), 2, 1e-6);
  EXPECT_NEAR(state.yaw_rad, kPi / 2, 1e-6);  // ODOMETRY's identity quaternion: facing north.
}

TEST(MavlinkVehicleTest, RetriesAnUnacknowledgedCommand) {
  Rig rig;
  rig.px4.drop_commands = 3;  // The interval request and the first two OFFBOARD requests.
  ASSERT_TRUE(rig.Engage().ok()) << rig.vehicle->failure();
  EXPECT_TRUE(rig.px4.armed);
  int mode_requests = 0;
  for (uint16_t c : rig.px4.commands) mode_requests += c == mavlink::kMavCmdDoSetMode;
  EXPECT_EQ(mode_requests, 3);
}

TEST(MavlinkVehicleTest, AsksAgainAfterATemporaryRejection) {
  MavlinkVehicleOptions options;
  options.stream_before_offboard_s = 1.0;  // The model sees 0.98 s of stream: too short.
  Rig rig(options);
  std::vector<double> asked_s;
  rig.px4.on_command = [&](uint16_t command, double now_s) {
    if (command == mavlink::kMavCmdDoSetMode) asked_s.push_back(now_s);
  };
  ASSERT_TRUE(rig.Engage().ok()) << rig.vehicle->failure();
  ASSERT_EQ(asked_s.size(), 2u);                   // Rejected once, accepted the second time.
  EXPECT_GE(asked_s[1] - asked_s[0], 1.0 - 1e-9);  // After ack_timeout_s, not the next tick.
  EXPECT_TRUE(rig.px4.armed);
}

TEST(MavlinkVehicleTest, GivesUpAfterBoundedRetries) {
  Rig rig;
  rig.px4.drop_commands = 100;
  const Status status = rig.Engage();
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(rig.vehicle->offboard_state(), OffboardState::kFailed);
  EXPECT_NE(rig.vehicle->failure().find("no COMMAND_ACK for OFFBOARD"), std::string::npos)
      << rig.vehicle->failure();
  int mode_requests = 0;
  for (uint16_t c : rig.px4.commands) mode_requests += c == mavlink::kMavCmdDoSetMode;
  EXPECT_EQ(mode_requests, 4);  // 1 + command_retries.
  EXPECT_FALSE(rig.px4.armed);
}

TEST(MavlinkVehicleTest, StopsWhenArmingIsDenied) {
  Rig rig;
  rig.px4.deny_arm = true;
  EXPECT_FALSE(rig.Engage().ok());
  EXPECT_NE(rig.vehicle->failure().find("refused arming: denied"), std::string::npos);
}

TEST(MavlinkVehicleTest, APilotSwitchingToPositionModeWins) {
  Rig rig;
  ASSERT_TRUE(rig.Engage().ok());
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(rig.Tick().ok());
  rig.px4.SwitchTo(mavlink::kPx4MainModePosition);
  Status status;
  for (int i = 0; i < 100 && status.ok(); ++i) status = rig.Tick();
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(rig.vehicle->offboard_state(), OffboardState::kModeTaken);
  EXPECT_NE(rig.vehicle->failure().find("Position"), std::string::npos);
  // Nothing more is sent to take it back: no setpoints, no mode requests.
  const int setpoints = rig.px4.setpoints;
  const size_t commands = rig.px4.commands.size();
  for (int i = 0; i < 100; ++i) rig.Tick();
  EXPECT_EQ(rig.px4.setpoints, setpoints);
  EXPECT_EQ(rig.px4.commands.size(), commands);
  EXPECT_EQ(rig.px4.main_mode, mavlink::kPx4MainModePosition);
}

TEST(MavlinkVehicleTest, HoldsThenLandsWhenTheEstimateStops) {
  Rig rig;
  ASSERT_TRUE(rig.Engage().ok());
  rig.px4.send_state = false;
  const double lost_at = rig.t;
  Status status;
  bool held = false;
  while (status.ok() && rig.t < lost_at + 10.0) {
    VehicleState state;
    if (rig.t > lost_at + 0.6 && !rig.vehicle->ReadState(&state)) held = true;
    status = rig.Tick();
  }
  EXPECT_TRUE(held);  // After state_timeout_s the adapter reports no state: the executor holds.
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(rig.px4.land_commands, 1);
  EXPECT_NEAR(rig.t - lost_at, 2.0, 0.1);  // state_lost_land_s.
  EXPECT_NE(rig.vehicle->failure().find("landing commanded"), std::string::npos);
}

TEST(MavlinkVehicleTest, NoticesASilentAutopilot) {
  Rig rig;
  ASSERT_TRUE(rig.Engage().ok());
  rig.px4.send_heartbeat = false;
  Status status;
  for (int i = 0; i < 500 && status.ok(); ++i) status = rig.Tick();
  EXPECT_FALSE(status.ok());
  EXPECT_NE(rig.vehicle->failure().find("no heartbeat from the autopilot"), std::string::npos);
}

TEST(MavlinkVehicleTest, IgnoresOtherSystemsAndComponents) {
  Rig rig;
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(rig.Tick().ok());
  // A second vehicle (system 2) and a camera (component 100) on the same network.
  mavlink::LocalPositionNed far;
  far.x = 50;
  rig.px4.Send(mavlink::EncodeMessage(far, 0, 2, 1));
  rig.px4.Send(mavlink::EncodeMessage(far, 0, 1, 100));
  mavlink::Heartbeat other;
  other.autopilot = mavlink::kMavAutopilotPx4;
  other.custom_mode = static_cast<uint32_t>(mavlink::kPx4MainModePosition) << 16;
  rig.px4.Send(mavlink::EncodeMessage(other, 0, 2, 1));
  VehicleState state;
  ASSERT_TRUE(rig.vehicle->ReadState(&state));
  EXPECT_NEAR(state.p_W.y(), 0.0, 1e-6);
  EXPECT_GE(rig.vehicle->counters().frames_ignored, 3);
}

TEST(MavlinkVehicleTest, NeverSendsANonFiniteSetpoint) {
  Rig rig;
  ASSERT_TRUE(rig.Engage().ok());
  const int before = rig.px4.setpoints;
  FlightSetpoint bad;
  bad.p_W.x() = std::nan("");
  rig.Tick(bad);
  EXPECT_EQ(rig.px4.setpoints, before);
  EXPECT_EQ(rig.vehicle->counters().nan_setpoints_refused, 1);
}

TEST(MavlinkVehicleTest, HandsControlBackInPositionMode) {
  Rig rig;
  ASSERT_TRUE(rig.Engage().ok());
  // While the adapter waits for the ACK, the autopilot runs on each of its sleeps.
  rig.clock.on_sleep = [&rig](double now_s) { rig.px4.Step(now_s); };
  const Status handed = rig.vehicle->HandBack(1.0);
  EXPECT_TRUE(handed.ok()) << handed.ToString();
  EXPECT_EQ(rig.px4.main_mode, mavlink::kPx4MainModePosition);
  EXPECT_EQ(rig.px4.commands.back(), mavlink::kMavCmdDoSetMode);
}

TEST(MavlinkVehicleTest, HandBackTimesOutWithoutAnAck) {
  Rig rig;
  ASSERT_TRUE(rig.Engage().ok());
  rig.px4.drop_commands = 100;
  rig.clock.on_sleep = [&rig](double now_s) { rig.px4.Step(now_s); };
  const double start = rig.clock.now_s;
  EXPECT_EQ(rig.vehicle->HandBack(1.0).code(), StatusCode::kTimeout);
  EXPECT_NEAR(rig.clock.now_s - start, 1.0, 0.05);
}

TEST(MavlinkVehicleTest, TakesItsClockFromALockstepAutopilot) {
  Rig rig;
  rig.px4.lockstep = true;
  rig.clock.on_sleep = [&rig](double wall_s) { rig.px4.Step(wall_s); };
  rig.px4.Step(rig.clock.now_s);  // The first state, at the model's time 0.02 s.
  const double wall_start = rig.clock.now_s;
  ASSERT_TRUE(rig.Engage().ok()) << rig.vehicle->failure();
  while (rig.t < 10.0) ASSERT_TRUE(rig.Tick().ok()) << rig.vehicle->failure();
  // Ten seconds of the autopilot's time went by in far less of the (manual) wall clock: one
  // model tick per setpoint, never waiting for the wall clock's fallback.
  EXPECT_NEAR(rig.px4.sim_time_s, 10.0 + rig.vehicle->NowS() - rig.t, 0.1);
  EXPECT_LT(rig.clock.now_s - wall_start, 1.0);
  EXPECT_GE(rig.px4.heartbeats_from_companion, 9);  // 1 Hz on the autopilot's clock.
  EXPECT_LE(rig.px4.heartbeats_from_companion, 12);
}

// vantage-fly --deterministic: the loop clock stands at 0 until the autopilot's first stamp,
// which is its 0, so that how long the companion waited for the autopilot does not show in the
// flight's times; the heartbeat keeps to the wall clock meanwhile, so the autopilot finds it.
TEST(MavlinkVehicleTest, StartsItsClockAtTheFirstStampWhenAsked) {
  std::vector<double> engaged_at_s;
  std::vector<double> model_time_s;
  for (const double silent_s : {1.3, 2.7}) {
    MavlinkVehicleOptions options;
    options.clock_starts_at_first_stamp = true;
    Rig rig(options);
    rig.px4.send_heartbeat = false;  // Not up yet.
    rig.px4.send_state = false;
    while (rig.t < silent_s) rig.Tick();
    EXPECT_FALSE(rig.vehicle->HasClock());
    EXPECT_EQ(rig.vehicle->NowS(), 0.0);
    EXPECT_GE(rig.px4.heartbeats_from_companion, silent_s > 2.0 ? 3 : 2);  // 1 Hz on the wall.
    rig.px4.send_heartbeat = true;
    rig.px4.send_state = true;
    rig.px4.lockstep = true;  // Up, as vantage sim --sitl: its time starts at 0.
    for (int i = 0; i < 10 && !rig.vehicle->HasClock(); ++i) rig.Tick();
    ASSERT_TRUE(rig.vehicle->HasClock());
    EXPECT_EQ(rig.vehicle->NowS(), 0.0);
    rig.t = 0.0;  // As vantage-fly does: the ticks start again on the autopilot's clock.
    ASSERT_TRUE(rig.Engage().ok()) << rig.vehicle->failure();
    engaged_at_s.push_back(rig.vehicle->NowS());
    model_time_s.push_back(rig.px4.sim_time_s);
  }
  EXPECT_EQ(engaged_at_s[0], engaged_at_s[1]);
  EXPECT_EQ(model_time_s[0], model_time_s[1]);
  EXPECT_GT(engaged_at_s[0], 1.0);  // Streamed stream_before_offboard_s first.
}

TEST(MavlinkVehicleTest, FallsBackToTheWallClockWhenStampsStop) {
  Rig rig;
  ASSERT_TRUE(rig.Engage().ok());
  rig.px4.send_state = false;
  const double wall_start = rig.clock.now_s;
  const double t_start = rig.t;
  for (int i = 0; i < 150; ++i) rig.Tick();
  // Frozen for clock_fallback_s (1 s) of wall time, then running with it.
  EXPECT_NEAR(rig.clock.now_s - wall_start, rig.t - t_start + 1.0, 0.05);
}

TEST(MavlinkVehicleTest, WritesEveryFrameToTheTlog) {
  std::ostringstream out;
  TlogWriter tlog(&out);
  Rig rig(MavlinkVehicleOptions(), &tlog);
  ASSERT_TRUE(rig.Engage().ok());
  const std::string text = out.str();
  bool complete = false;
  const std::vector<TlogRecord> records =
      ParseTlog(std::vector<uint8_t>(text.begin(), text.end()), &complete);
  EXPECT_TRUE(complete);
  const MavlinkVehicle::Counters& c = rig.vehicle->counters();
  EXPECT_EQ(static_cast<int64_t>(records.size()), c.frames_sent + c.frames_received);
  for (size_t i = 1; i < records.size(); ++i) {
    EXPECT_GE(records[i].time_us, records[i - 1].time_us);  // The loop clock never goes back.
  }
}

TEST(MavlinkVehicleTest, SendsStatusLinesWithTheSetpointsAtMostTenAHertz) {
  Rig rig;
  ASSERT_TRUE(rig.Engage().ok());
  std::string long_line = "vantage: viewpoint 7 skipped: ";
  while (long_line.size() < 120) long_line += "no plan after 3 attempts; ";
  rig.vehicle->QueueStatusText(mavlink::kMavSeverityInfo, "vantage: viewpoint 3 visited");
  rig.vehicle->QueueStatusText(mavlink::kMavSeverityWarning, long_line);  // Three chunks.
  rig.vehicle->QueueStatusText(mavlink::kMavSeverityInfo, "vantage: viewpoint 8 adapted");
  const double start = rig.t;
  while (rig.t < start + 1.0) ASSERT_TRUE(rig.Tick().ok());
  ASSERT_EQ(rig.px4.status_lines.size(), 3u);
  EXPECT_EQ(rig.px4.status_lines[0], "vantage: viewpoint 3 visited");
  EXPECT_EQ(rig.px4.status_lines[1], long_line.substr(0, 250));
  EXPECT_EQ(rig.px4.status_lines[2], "vantage: viewpoint 8 adapted");
  EXPECT_EQ(rig.px4.status_messages, 5);
  // One message per 0.1 s: the fifth went out 0.4 s after the first.
  EXPECT_NEAR(rig.px4.status_line_s[2] - rig.px4.status_line_s[0], 0.4, 0.03);
  EXPECT_EQ(rig.vehicle->counters().status_texts_sent, 5);
  // The setpoints kept their 50 Hz all the while.
  EXPECT_GE(rig.vehicle->counters().setpoints_sent, 50);
}

TEST(MavlinkVehicleTest, FlushesStatusLinesAndDropsThoseBeyondTheQueue) {
  MavlinkVehicleOptions options;
  options.status_text_queue = 2;
  Rig rig(options);
  ASSERT_TRUE(rig.Engage().ok());
  for (int i = 0; i < 4; ++i) {
    rig.vehicle->QueueStatusText(mavlink::kMavSeverityInfo,
                                 "vantage: viewpoint " + std::to_string(i) + " visited");
  }
  EXPECT_EQ(rig.vehicle->counters().status_texts_dropped, 2);
  rig.vehicle->FlushStatusTexts();  // At the end of a flight: no setpoint needed.
  rig.px4.Step(rig.clock.now_s);
  ASSERT_EQ(rig.px4.status_lines.size(), 2u);
  EXPECT_EQ(rig.px4.status_lines[1], "vantage: viewpoint 1 visited");
}

}  // namespace
}  // namespace vantage
