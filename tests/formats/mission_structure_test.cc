#include <gtest/gtest.h>

#include "core/common/errors.h"
#include "formats/atomic_file.h"
#include "formats/mission_json.h"
#include "formats/mission_problem.h"

namespace vantage {
namespace {

const std::string kBase = std::string(VANTAGE_SOURCE_DIR) + "/tests/data/review/base.mission.json";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(MissionStructureTest, APlannedMissionHasNoProblem) {
  EXPECT_TRUE(CheckMissionStructure(ReadFileToString(kBase)).empty());
}

TEST(MissionStructureTest, NamesEveryProblemByItsPath) {
  std::string text = ReadFileToString(kBase);
  text = Replace(text, "\"yaw\":-1.5708,\"repair\":false}", "\"yaw\":\"west\",\"repair\":false}");
  text = Replace(text, "\"frame_rate_hz\":5.0", "\"frame_rate_hz\":-5.0");
  text = Replace(text, "\"bounds\": {", "\"colour\": 1,\n  \"bounds\": {");
  const auto problems = CheckMissionStructure(text);
  ASSERT_EQ(problems.size(), 3u);
  // Keys of the top level first, then field by field in document order.
  EXPECT_EQ(problems[0].path, "colour");
  EXPECT_EQ(problems[0].message, "unknown key (a typo, or a field of another version?)");
  EXPECT_EQ(problems[1].path, "camera.frame_rate_hz");
  EXPECT_EQ(problems[1].message, "-5 Hz is below the allowed (0, 1000]");
  EXPECT_EQ(problems[2].path, "viewpoints[3].yaw");
  EXPECT_EQ(problems[2].ToString(), "viewpoints[3].yaw: must be a number, not a string");
}

TEST(MissionStructureTest, StopsAtAForeignFormatOrVersion) {
  const auto other = CheckMissionStructure(R"({"format": "vantage.scenario", "version": 1})");
  ASSERT_EQ(other.size(), 1u);
  EXPECT_EQ(other[0].path, "format");
  const auto v2 = CheckMissionStructure(R"({"format": "vantage.mission", "version": 2})");
  ASSERT_EQ(v2.size(), 1u);
  EXPECT_NE(v2[0].message.find("unsupported mission version 2"), std::string::npos);
  const auto junk = CheckMissionStructure("[1, 2");
  ASSERT_EQ(junk.size(), 1u);
  EXPECT_EQ(junk[0].path, "");
}

TEST(MissionStructureTest, ReaderRefusesWhatTheStructureRefusesAndCountsTheRest) {
  std::string text = ReadFileToString(kBase);
  text = Replace(text, "\"standoff_m\": 1.2", "\"standoff\": 1.2");
  text = Replace(text, "\"max_speed_mps\":1.0,", "\"max_speed_mps\":0.0,");
  try {
    MissionFromJson(text, "m.json");
    FAIL() << "accepted an unknown planner option";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "m.json");
    EXPECT_EQ(std::string(e.what()).rfind("limits.max_speed_mps: 0 m/s is below", 0), 0u)
        << e.what();
    EXPECT_NE(
        std::string(e.what()).find("(and 1 more problems; 'vantage validate' lists them all)"),
        std::string::npos)
        << e.what();
  }
}

TEST(MissionStructureTest, IntegersWrittenWithAFractionPointAreIntegers) {
  // JSON Schema's "integer" accepts 3.0; so does the reader.
  std::string text = ReadFileToString(kBase);
  text = Replace(text, "{\"id\":28,", "{\"id\":28.0,");
  EXPECT_TRUE(CheckMissionStructure(text).empty());
  EXPECT_EQ(MissionFromJson(text, "m.json").viewpoints[0].id, ViewpointId(28));
}

}  // namespace
}  // namespace vantage
