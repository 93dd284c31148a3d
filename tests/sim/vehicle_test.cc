#include "core/sim/vehicle.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/common/angles.h"

namespace vantage {
namespace {

TEST(VehicleTest, ReachesAPositionSetpointWithinLimits) {
  VehicleModelOptions o;
  o.max_speed_mps = 1.0;
  o.max_accel_mps2 = 2.0;
  VehicleModel v(o, SimVehicleState());
  VehicleSetpoint sp;
  sp.p_W = {5.0, 0.0, 1.0};
  double max_speed = 0.0, max_accel = 0.0;
  for (int k = 0; k < 2000; ++k) {
    v.Step(sp, 0.01);
    max_speed = std::max(max_speed, v.state().v_W.norm());
    max_accel = std::max(max_accel, v.state().a_W.norm());
  }
  EXPECT_NEAR(v.state().t_s, 20.0, 1e-6);
  EXPECT_LT((v.state().p_W - sp.p_W).norm(), 1e-3);
  EXPECT_LE(max_speed, 1.0 + 1e-12);
  EXPECT_LE(max_accel, 2.0 + 1e-12);
  EXPECT_GT(max_speed, 0.99);  // The limit is reached on a 5 m move.
}

TEST(VehicleTest, AccelerationLagsTheCommand) {
  VehicleModelOptions o;
  o.lag_s = 0.5;
  o.position_gain = 0.0;
  o.velocity_gain = 0.0;
  VehicleModel v(o, SimVehicleState());
  VehicleSetpoint sp;
  sp.a_W = {1.0, 0.0, 0.0};
  v.Step(sp, 0.5);  // One time constant: 1 - e^-1 of the command.
  EXPECT_NEAR(v.state().a_W.x(), 1.0 - std::exp(-1.0), 1e-9);
}

TEST(VehicleTest, YawFollowsWithRateLimitTheShortWay) {
  VehicleModelOptions o;
  o.max_yaw_rate_radps = 0.5;
  SimVehicleState s0;
  s0.yaw_rad = 3.0;
  VehicleModel v(o, s0);
  VehicleSetpoint sp;
  sp.yaw_rad = -3.0;  // 0.283 rad away across +-pi.
  v.Step(sp, 0.1);
  // Turns counter-clockwise (through pi), by at most 0.05 rad.
  EXPECT_GT(v.state().yaw_rad, 3.0);
  EXPECT_LE(v.state().yaw_rad - 3.0, 0.05 + 1e-12);
  for (int k = 0; k < 100; ++k) v.Step(sp, 0.1);
  EXPECT_NEAR(std::remainder(v.state().yaw_rad + 3.0, 2 * kPi), 0.0, 1e-6);
}

TEST(VehicleTest, OdometryNoiseIsSeeded) {
  VehicleModelOptions o;
  o.odometry_position_noise_m = 0.1;
  o.seed = 3;
  VehicleModel a(o, SimVehicleState()), b(o, SimVehicleState());
  const SimVehicleState oa = a.Odometry(), ob = b.Odometry();
  EXPECT_EQ(oa.p_W, ob.p_W);
  EXPECT_GT(oa.p_W.norm(), 0.0);
  EXPECT_TRUE(a.state().p_W.isZero());
  VehicleModel exact{VehicleModelOptions(), SimVehicleState()};
  EXPECT_TRUE(exact.Odometry().p_W.isZero());
}

TEST(VehicleTest, ValidateNamesBrokenField) {
  VehicleModelOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.max_accel_mps2 = 0.0;
  EXPECT_NE(o.Validate().message().find("max_accel_mps2"), std::string::npos);
}

}  // namespace
}  // namespace vantage
