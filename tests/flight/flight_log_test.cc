#include "core/flight/flight_log.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace vantage {
namespace {

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

TEST(FlightLogTest, NumbersHaveFixedDecimalsNoNegativeZeroAndNullForNonFinite) {
  EXPECT_EQ(FlightLogWriter::Number(1.23456789, 4), "1.2346");
  EXPECT_EQ(FlightLogWriter::Number(-0.00001, 4), "0.0000");
  EXPECT_EQ(FlightLogWriter::Number(-0.0, 3), "0.000");
  EXPECT_EQ(FlightLogWriter::Number(-2.5, 1), "-2.5");
  EXPECT_EQ(FlightLogWriter::Number(std::numeric_limits<double>::quiet_NaN(), 3), "null");
  EXPECT_EQ(FlightLogWriter::Number(std::numeric_limits<double>::infinity(), 3), "null");
  EXPECT_EQ(FlightLogWriter::Vector(Eigen::Vector3d(1, -0.00001, 2), 2), "[1.00,0.00,2.00]");
}

TEST(FlightLogTest, StringsAreEscaped) {
  EXPECT_EQ(FlightLogWriter::String("a\"b\\c\nd\x01"), "\"a\\\"b\\\\c\\nd\\u0001\"");
}

TEST(FlightLogTest, WritesOneRecordPerLineInAFixedKeyOrder) {
  std::ostringstream out;
  FlightLogWriter log(&out);
  log.WriteHeader({{"mission", FlightLogWriter::String("m.json")}});
  VehicleState state;
  state.t_s = 1.5;
  state.p_W = Eigen::Vector3d(1, 2, 3);
  state.yaw_rad = 0.5;
  log.WriteState(state);
  FlightSetpoint sp;
  sp.t_s = 1.5;
  sp.p_W = Eigen::Vector3d(1, 2, 3.25);
  log.WriteSetpoint(sp, "mpc");
  log.WriteCamera(1.6, Eigen::Vector3d(1, 2, 3), 0.25, 0.0, ViewpointId(4), true);
  log.WriteEvent(2.0, FlightEventType::kSkipped, ViewpointId(7), "no free pose");
  log.WriteTiming(2.0, "mpc", 3.14159);
  EXPECT_EQ(log.records_written(), 6);
  const std::vector<std::string> lines = Lines(out.str());
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_EQ(lines[0],
            "{\"type\":\"header\",\"format\":\"vantage.flight_log\",\"version\":1,"
            "\"mission\":\"m.json\"}");
  EXPECT_EQ(lines[1],
            "{\"type\":\"state\",\"t\":1.500,\"p\":[1.0000,2.0000,3.0000],"
            "\"v\":[0.0000,0.0000,0.0000],\"yaw\":0.50000,\"valid\":true}");
  EXPECT_EQ(lines[2],
            "{\"type\":\"setpoint\",\"t\":1.500,\"p\":[1.0000,2.0000,3.2500],"
            "\"v\":[0.0000,0.0000,0.0000],\"a\":[0.0000,0.0000,0.0000],\"yaw\":0.00000,"
            "\"yaw_rate\":0.00000,\"source\":\"mpc\"}");
  EXPECT_EQ(lines[3],
            "{\"type\":\"camera\",\"t\":1.600,\"p\":[1.0000,2.0000,3.0000],\"yaw\":0.25000,"
            "\"pitch\":0.00000,\"viewpoint\":4,\"capturing\":true}");
  EXPECT_EQ(lines[4],
            "{\"type\":\"event\",\"t\":2.000,\"event\":\"skipped\",\"viewpoint\":7,"
            "\"detail\":\"no free pose\"}");
  EXPECT_EQ(lines[5], "{\"type\":\"timing\",\"t\":2.000,\"what\":\"mpc\",\"ms\":3.142}");
}

TEST(FlightLogTest, EveryEventTypeHasADistinctName) {
  std::vector<std::string> names;
  for (int i = 0; i <= static_cast<int>(FlightEventType::kMissionDone); ++i) {
    names.push_back(FlightEventTypeName(static_cast<FlightEventType>(i)));
  }
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_NE(names[i], "unknown");
    for (size_t j = i + 1; j < names.size(); ++j) EXPECT_NE(names[i], names[j]);
  }
}

TEST(FlightLogTest, NullStreamWritesNothing) {
  FlightLogWriter log(nullptr);
  log.WriteEvent(0.0, FlightEventType::kPhase, ViewpointId(), "takeoff");
  EXPECT_EQ(log.records_written(), 0);
}

}  // namespace
}  // namespace vantage
