#include "core/sim/faults.h"

#include <string>

#include <gtest/gtest.h>

namespace vantage {
namespace {

FaultSpec Parse(const std::string& text) {
  FaultSpec f;
  const Status s = ParseFaultSpec(text, &f);
  EXPECT_TRUE(s.ok()) << text << ": " << s.message();
  return f;
}

std::string Error(const std::string& text) {
  FaultSpec f;
  const Status s = ParseFaultSpec(text, &f);
  EXPECT_FALSE(s.ok()) << text << " was accepted";
  return s.message();
}

TEST(FaultSpecTest, ParsesEachKindsArgument) {
  const FaultSpec dropout = Parse("lidar-dropout@60:5");
  EXPECT_EQ(dropout.kind, FaultKind::kLidarDropout);
  EXPECT_DOUBLE_EQ(dropout.start_s, 60.0);
  EXPECT_DOUBLE_EQ(dropout.duration_s, 5.0);
  EXPECT_TRUE(dropout.ActiveAt(60.0));
  EXPECT_TRUE(dropout.ActiveAt(64.99));
  EXPECT_FALSE(dropout.ActiveAt(65.0));
  EXPECT_FALSE(dropout.ActiveAt(59.99));

  const FaultSpec jump = Parse("odom-jump@12.5:0.75");
  EXPECT_EQ(jump.kind, FaultKind::kOdometryJump);
  EXPECT_DOUBLE_EQ(jump.magnitude_m, 0.75);
  EXPECT_DOUBLE_EQ(jump.duration_s, 0.0);

  EXPECT_EQ(Parse("mpc-fail@30:20").count, 20);
  EXPECT_EQ(Parse("planner-fail@30:3").kind, FaultKind::kPlannerFailure);
  EXPECT_EQ(Parse("viewpoint-blocked@0:0").count, 0);
  EXPECT_EQ(Parse("person-steps-in@45").kind, FaultKind::kPersonStepsIn);
  EXPECT_EQ(Parse("door-closes@45").kind, FaultKind::kDoorCloses);
  EXPECT_EQ(Parse("tracks-lost@1:2").kind, FaultKind::kTracksLost);
  EXPECT_EQ(Parse("state-invalid@1:2").kind, FaultKind::kStateInvalid);
  EXPECT_EQ(Parse("lidar-nan@1:2").kind, FaultKind::kLidarNan);
  EXPECT_EQ(Parse("lidar-zero@1:2").kind, FaultKind::kLidarZeroRange);
  EXPECT_EQ(Parse("lidar-pose@1:2").kind, FaultKind::kLidarWrongPose);
}

TEST(FaultSpecTest, NormalisesTheText) {
  EXPECT_EQ(Parse("lidar-dropout@60.000:5.50").text, "lidar-dropout@60:5.5");
  EXPECT_EQ(Parse("mpc-fail@1e1:20").text, "mpc-fail@10:20");
  EXPECT_EQ(Parse("door-closes@45").text, "door-closes@45");
  // The canonical form parses to itself.
  for (const char* text : {"odom-jump@1:0.3", "viewpoint-blocked@0:7", "tracks-lost@2.25:10"}) {
    EXPECT_EQ(Parse(Parse(text).text).text, Parse(text).text);
  }
}

TEST(FaultSpecTest, RefusesBrokenSpecsNamingWhatIsWrong) {
  EXPECT_NE(Error("lidar-dropout").find("no '@T'"), std::string::npos);
  EXPECT_NE(Error("gps-loss@3:1").find("unknown kind 'gps-loss'"), std::string::npos);
  EXPECT_NE(Error("gps-loss@3:1").find("lidar-dropout"), std::string::npos);  // Lists the kinds.
  EXPECT_NE(Error("lidar-dropout@-1:5").find("start time"), std::string::npos);
  EXPECT_NE(Error("lidar-dropout@nan:5").find("start time"), std::string::npos);
  EXPECT_NE(Error("lidar-dropout@10").find("duration"), std::string::npos);
  EXPECT_NE(Error("lidar-dropout@10:0").find("duration"), std::string::npos);
  EXPECT_NE(Error("lidar-dropout@10:1e9").find("duration"), std::string::npos);
  EXPECT_NE(Error("odom-jump@10:inf").find("jump"), std::string::npos);
  EXPECT_NE(Error("mpc-fail@10:2.5").find("whole number"), std::string::npos);
  EXPECT_NE(Error("mpc-fail@10:0").find("whole number"), std::string::npos);
  EXPECT_NE(Error("viewpoint-blocked@0:-1").find("index"), std::string::npos);
  EXPECT_NE(Error("door-closes@10:3").find("takes no"), std::string::npos);
  // Every message shows the form.
  EXPECT_NE(Error("x").find("KIND@T[:ARG]"), std::string::npos);
}

TEST(FaultSpecTest, GrammarListsEveryKind) {
  const std::string g = FaultGrammar();
  for (FaultKind k :
       {FaultKind::kLidarDropout, FaultKind::kLidarNan, FaultKind::kLidarZeroRange,
        FaultKind::kLidarWrongPose, FaultKind::kOdometryJump, FaultKind::kStateInvalid,
        FaultKind::kMpcFailure, FaultKind::kPlannerFailure, FaultKind::kTracksLost,
        FaultKind::kPersonStepsIn, FaultKind::kDoorCloses, FaultKind::kViewpointBlocked}) {
    EXPECT_NE(g.find(std::string(FaultKindName(k)) + "@"), std::string::npos) << FaultKindName(k);
  }
}

}  // namespace
}  // namespace vantage
