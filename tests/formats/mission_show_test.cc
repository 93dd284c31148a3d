#include "formats/mission_show.h"

#include <gtest/gtest.h>

#include "formats/atomic_file.h"
#include "formats/mission_json.h"

namespace vantage {
namespace {

const std::string kReview = std::string(VANTAGE_SOURCE_DIR) + "/tests/data/review/";

Mission Read(const std::string& name) {
  return MissionFromJson(ReadFileToString(kReview + name), name);
}

TEST(MissionShowTest, OneLinePerViewpointAndLeg) {
  const Mission m = Read("base.mission.json");
  const std::string text = MissionShowText(m);
  size_t viewpoint_lines = 0, leg_lines = 0;
  size_t pos = 0;
  while ((pos = text.find("\nviewpoint ", pos)) != std::string::npos) ++viewpoint_lines, ++pos;
  pos = 0;
  while ((pos = text.find("\nleg ", pos)) != std::string::npos) ++leg_lines, ++pos;
  EXPECT_EQ(viewpoint_lines, m.viewpoints.size());
  EXPECT_EQ(leg_lines, m.legs.size());
  EXPECT_NE(text.find("\nplanner_options.standoff_m = 1.2\n"), std::string::npos);
  EXPECT_NE(
      text.find(
          "\nviewpoint 28: segment 5 at [2.7500, 1.0500, 0.6500] yaw 0.00000 rad (0.00 deg)\n"),
      std::string::npos);
  EXPECT_EQ(text, MissionShowText(m));  // deterministic
}

TEST(MissionShowTest, AMovedViewpointChangesOnlyItsLineAndItsLegs) {
  const std::string a = MissionShowText(Read("base.mission.json"));
  const std::string b = MissionShowText(Read("moved_one.mission.json"));
  auto lines = [](const std::string& s) {
    std::vector<std::string> out;
    size_t start = 0;
    for (size_t i = 0; i < s.size(); ++i)
      if (s[i] == '\n') {
        out.push_back(s.substr(start, i - start));
        start = i + 1;
      }
    return out;
  };
  const auto la = lines(a), lb = lines(b);
  ASSERT_EQ(la.size(), lb.size());
  std::vector<std::string> changed;
  for (size_t i = 0; i < la.size(); ++i)
    if (la[i] != lb[i]) changed.push_back(lb[i]);
  // The viewpoint, its two legs, and the path and time stats.
  ASSERT_EQ(changed.size(), 5u);
  EXPECT_EQ(changed[0], "stats.path_length = 52.243 m");
  EXPECT_EQ(changed[1], "stats.flight_time_estimate = 101.91 s");
  EXPECT_EQ(changed[2],
            "viewpoint 6: segment 0 at [1.0500, 1.3000, 0.6500] yaw -1.57080 rad (-90.00 deg)");
  EXPECT_EQ(changed[3], "leg 4 -> 6: 1.4036 m straight");
}

}  // namespace
}  // namespace vantage
