// Runs the review commands (validate, diff, show, render --diff) on the bundled missions and on
// tests/data/review: exit codes, golden outputs, byte-identical reruns, and git integration in
// a temporary repository.
#include <png.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "formats/atomic_file.h"
#include "formats/mission_json.h"
#include "tests/schema/ajv.h"
#include "tests/system/run_binary.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using system_test::RunResult;

const std::string kVantage = std::string(VANTAGE_BINARY_DIR) + "/cli/vantage";
const std::string kSource = VANTAGE_SOURCE_DIR;
const std::string kReview = kSource + "/tests/data/review";

// Runs vantage in `dir` (so that file names in the output are relative).
RunResult RunIn(const std::string& dir, const std::string& args) {
  return system_test::RunBinary("cd '" + dir + "' && '" + kVantage + "'", args);
}
// stdout only (stderr discarded).
RunResult RunStdout(const std::string& dir, const std::string& args) {
  return system_test::RunBinary("cd '" + dir + "' && '" + kVantage + "'", args + " 2>/dev/null");
}

fs::path TempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("vantage_review_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

const char* const kEdits[] = {"moved_one", "swapped_pair", "block_to_end", "changed_option",
                              "added_segment"};

TEST(ValidateSystemTest, BundledMissionsAreValidWithTheirMaps) {
  for (const char* s : {"tunnel_bend", "office_floor", "column_hall", "column_hall_cloud"}) {
    const RunResult r = RunIn(kSource, std::string("validate samples/missions/") + s +
                                           ".mission.json --map samples/" + s + ".ply");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find(": valid ("), std::string::npos) << r.output;
  }
  const RunResult base = RunIn(kReview, "validate base.mission.json --map room.ply");
  EXPECT_EQ(base.exit_code, 0) << base.output;
  EXPECT_EQ(base.output,
            "base.mission.json: valid (44 viewpoints, 44 legs; structure, semantics, reference "
            "OctoMap, clearance against room.ply)\n");
}

TEST(ValidateSystemTest, ALegThroughAWallIsFoundOnlyWithTheMap) {
  const RunResult without = RunIn(kReview, "validate leg_through_wall.mission.json");
  EXPECT_EQ(without.exit_code, 0) << without.output;
  const RunResult with = RunIn(kReview, "validate leg_through_wall.mission.json --map room.ply");
  EXPECT_EQ(with.exit_code, 1) << with.output;
  EXPECT_EQ(with.output,
            "leg_through_wall.mission.json: invalid, 1 problem\n"
            "legs[26].path[2]: the piece from path[1] passes 0.007 m from the reference surface at "
            "[3.94, 0.97, 0.58]; a leg needs the drone radius 0.30 m plus part of the margin, "
            "0.40 m\n");
  const RunResult json =
      RunStdout(kReview, "validate leg_through_wall.mission.json --map room.ply --json");
  EXPECT_EQ(json.exit_code, 1);
  EXPECT_NE(json.output.find("\"valid\": false"), std::string::npos) << json.output;
  EXPECT_NE(json.output.find("\"path\": \"legs[26].path[2]\""), std::string::npos) << json.output;
}

TEST(ValidateSystemTest, BrokenFilesExitOneAndUnreadableOnesTwo) {
  const fs::path dir = TempDir("validate");
  std::string text = ReadFileToString(kReview + "/base.mission.json");
  // Two structural faults: both are listed, by path.
  text.replace(text.find("\"standoff_m\": 1.2"), 17, "\"standoff_m\": \"NaN\"");
  text.replace(text.find("{\"id\":28,"), 9, "{\"id\":28,\"note\":1,");
  WriteFileAtomically((dir / "broken.mission.json").string(), text);
  const RunResult r = RunIn(dir.string(), "validate broken.mission.json");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output,
            "broken.mission.json: invalid, 2 problems in its structure (semantics not checked)\n"
            "planner_options.standoff_m: must be a number, not a string\n"
            "viewpoints[0].note: unknown key (a typo, or a field of another version?)\n");
  // A semantic fault: a duplicate id.
  std::string dup = ReadFileToString(kReview + "/base.mission.json");
  dup.replace(dup.find("{\"id\":29,"), 9, "{\"id\":28,");
  WriteFileAtomically((dir / "dup.mission.json").string(), dup);
  fs::copy_file(kReview + "/base.mission.reference.bt", dir / "base.mission.reference.bt");
  const RunResult d = RunIn(dir.string(), "validate dup.mission.json");
  EXPECT_EQ(d.exit_code, 1) << d.output;
  EXPECT_NE(d.output.find("viewpoints[1].id: 28 is already the id of viewpoints[0]"),
            std::string::npos)
      << d.output;
  // The tools that fly or simulate a mission refuse the inconsistent one (exit 2, the problem
  // named, nothing written); they used to fly it. render, a review tool, draws it with a
  // warning.
  const RunResult drawn = RunIn(dir.string(), "render dup.mission.json -o dup.png");
  EXPECT_EQ(drawn.exit_code, 0) << drawn.output;
  EXPECT_NE(drawn.output.find("vantage: warning: dup.mission.json: the mission is inconsistent"),
            std::string::npos)
      << drawn.output;
  EXPECT_TRUE(fs::exists(dir / "dup.png"));
  std::ofstream(dir / "s.json") << "{\"format\": \"vantage.scenario\", \"version\": 1, "
                                   "\"name\": \"s\", \"reference_map\": \""
                                << kReview << "/room.ply\", \"start\": [1, 1, 1], "
                                << "\"static_obstacles\": [], \"dynamic_obstacles\": []}";
  const std::string fly = std::string(VANTAGE_BINARY_DIR) + "/runtime/vantage-fly";
  for (const RunResult& refused :
       {RunIn(dir.string(), "sim dup.mission.json --scenario s.json -q -o out"),
        system_test::RunBinary("cd '" + dir.string() + "' && '" + fly + "'",
                               "dup.mission.json --dry-run --quiet --log dup.jsonl")}) {
    EXPECT_EQ(refused.exit_code, 2) << refused.output;
    EXPECT_NE(refused.output.find("dup.mission.json: the mission is inconsistent (5 problems: "
                                  "viewpoints[1].id: 28 is already the id of viewpoints[0]"),
              std::string::npos)
        << refused.output;
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
  EXPECT_FALSE(fs::exists(dir / "dup.jsonl"));
  EXPECT_FALSE(fs::exists(dir / "dup.jsonl.tmp"));
  // Unreadable files and the wrong map: exit 2.
  EXPECT_EQ(RunIn(dir.string(), "validate missing.mission.json").exit_code, 2);
  const RunResult wrong_map =
      RunIn(kReview, "validate base.mission.json --map " + kSource + "/samples/tunnel_bend.ply");
  EXPECT_EQ(wrong_map.exit_code, 2) << wrong_map.output;
  EXPECT_NE(wrong_map.output.find("not the map the mission was planned on"), std::string::npos);
  fs::remove_all(dir);
}

TEST(DiffSystemTest, GoldenDiffsOfKnownEdits) {
  for (const char* e : kEdits) {
    const RunResult r =
        RunStdout(kReview, std::string("diff base.mission.json ") + e + ".mission.json");
    EXPECT_EQ(r.exit_code, 1) << e;
    EXPECT_EQ(r.output, ReadFileToString(kReview + "/golden/" + e + ".diff.txt")) << e;
  }
  const RunResult json = RunStdout(kReview, "diff base.mission.json moved_one.mission.json --json");
  EXPECT_EQ(json.output, ReadFileToString(kReview + "/golden/moved_one.diff.json"));
  // The same file, or a move within the tolerance, is equivalent: exit 0.
  const RunResult same = RunStdout(kReview, "diff base.mission.json base.mission.json");
  EXPECT_EQ(same.exit_code, 0);
  const RunResult tolerant =
      RunStdout(kReview, "diff base.mission.json moved_one.mission.json --position-tolerance 0.5");
  EXPECT_EQ(tolerant.exit_code, 1);  // the legs still changed
  EXPECT_NE(tolerant.output.find("0 moved"), std::string::npos) << tolerant.output;
  // Errors: exit 2.
  EXPECT_EQ(RunIn(kReview, "diff base.mission.json nothing.json").exit_code, 2);
  EXPECT_EQ(RunIn(kReview, "diff base.mission.json").exit_code, 2);
  EXPECT_EQ(
      RunIn(kReview, "diff base.mission.json base.mission.json --yaw-tolerance-deg -1").exit_code,
      2);
}

TEST(ShowSystemTest, GoldenShowOfEachMission) {
  const RunResult base = RunStdout(kReview, "show base.mission.json");
  EXPECT_EQ(base.exit_code, 0);
  EXPECT_EQ(base.output, ReadFileToString(kReview + "/golden/base.show.txt"));
  for (const char* e : kEdits) {
    const RunResult r = RunStdout(kReview, std::string("show ") + e + ".mission.json");
    EXPECT_EQ(r.exit_code, 0) << e;
    EXPECT_EQ(r.output, ReadFileToString(kReview + "/golden/" + e + ".show.txt")) << e;
  }
  const fs::path dir = TempDir("show");
  WriteFileAtomically((dir / "junk.mission.json").string(), "{\"format\": 3}\n");
  EXPECT_EQ(RunIn(dir.string(), "show junk.mission.json").exit_code, 2);
  const RunResult raw = RunStdout(dir.string(), "show --fallback-raw junk.mission.json");
  EXPECT_EQ(raw.exit_code, 0);
  EXPECT_EQ(raw.output,
            "# vantage show: not a valid version 1 mission (format: must be \"vantage.mission\"; "
            "this is not a Vantage mission); its text follows\n{\"format\": 3}\n");
  fs::remove_all(dir);
}

// Every text, JSON and SVG output of the review commands is byte-identical across runs. Plan is
// checked by PlanSystemTest; the text of show and diff by the golden tests above, which compare
// with fixed bytes.
TEST(ReviewDeterminismTest, OutputsAreByteIdenticalAcrossRuns) {
  const fs::path dir = TempDir("determinism");
  const std::string out = dir.string();
  const std::vector<std::string> commands = {
      "diff base.mission.json added_segment.mission.json --json",
      "validate leg_through_wall.mission.json --map room.ply --json",
  };
  for (const auto& c : commands) {
    const RunResult a = RunStdout(kReview, c), b = RunStdout(kReview, c);
    EXPECT_FALSE(a.output.empty()) << c;
    EXPECT_TRUE(a.output == b.output) << c;
  }
  for (int run = 0; run < 2; ++run) {
    const RunResult r = RunIn(kReview,
                              "render added_segment.mission.json --diff base.mission.json "
                              "--map room.ply -o " +
                                  out + "/d" + std::to_string(run) + ".svg");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const RunResult p = RunIn(kReview,
                              "render added_segment.mission.json --diff base.mission.json "
                              "--map room.ply -o " +
                                  out + "/d" + std::to_string(run) + ".png");
    ASSERT_EQ(p.exit_code, 0) << p.output;
  }
  EXPECT_TRUE(ReadFileToString(out + "/d0.svg") == ReadFileToString(out + "/d1.svg"));
  EXPECT_TRUE(ReadFileToString(out + "/d0.png") == ReadFileToString(out + "/d1.png"));
  fs::remove_all(dir);
}

struct Decoded {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

Decoded DecodePng(const std::string& bytes) {
  Decoded d;
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size())) return d;
  image.format = PNG_FORMAT_RGB;
  d.rgb.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, d.rgb.data(), 0, nullptr)) return Decoded();
  d.width = static_cast<int>(image.width);
  d.height = static_cast<int>(image.height);
  return d;
}

TEST(RenderDiffSystemTest, PngShowsAddedRemovedAndMovedViewpoints) {
  const fs::path dir = TempDir("render_diff");
  // The new mission: the added segment's mission without viewpoint 18 (viewpoints[10]) and with
  // viewpoint 6 moved, so that the picture has every kind of change.
  Mission m = MissionFromJson(ReadFileToString(kReview + "/added_segment.mission.json"), "m");
  m.viewpoints.erase(m.viewpoints.begin() + 10);
  m.legs.erase(m.legs.begin() + 10);
  m.legs[10].from = m.viewpoints[9].id;
  m.legs[10].path_W.front() = m.viewpoints[9].p_W;
  m.viewpoints[5].p_W.x() += 1.0;
  WriteFileAtomically((dir / "new.mission.json").string(), MissionToJson(m));
  if (schema_test::AjvUnavailableReason().empty()) {  // (mission_schema_test fails in CI without)
    const std::string f = (dir / "new.mission.json").string();
    const auto ajv = schema_test::AjvValidate(kSource + "/docs/mission.schema.json", {f});
    EXPECT_TRUE(ajv.valid.count(f) && ajv.valid.at(f)) << ajv.output;
  }
  const std::string png = (dir / "diff.png").string();
  const RunResult r = RunIn(kReview, "render " + (dir / "new.mission.json").string() +
                                         " --diff base.mission.json --map room.ply -o " + png);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Decoded img = DecodePng(ReadFileToString(png));
  // The room with its 1 m margin is 10 x 7 m at 40 px/m, plus the 300 px legend; the legend sets
  // the minimum height (36 px title + 420 px).
  EXPECT_EQ(img.width, 700);
  EXPECT_EQ(img.height, 456);
  size_t added = 0, removed = 0, moved = 0, grey = 0, non_white = 0;
  for (size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
    const int rr = img.rgb[i], g = img.rgb[i + 1], b = img.rgb[i + 2];
    if (rr == 0 && g == 170 && b == 80) ++added;
    if (rr == 215 && g == 25 && b == 28) ++removed;
    if (rr == 245 && g == 130 && b == 0) ++moved;
    if (rr == 150 && g == 150 && b == 150) ++grey;
    if (rr != 255 || g != 255 || b != 255) ++non_white;
  }
  EXPECT_GT(added, 50u);  // one viewpoint and its legend sample
  EXPECT_GT(removed, 50u);
  EXPECT_GT(moved, 50u);
  EXPECT_GT(grey, 500u);  // 42 unchanged viewpoints
  EXPECT_GT(non_white, img.rgb.size() / 3 / 10) << "the picture is nearly blank";
  // The SVG names each layer.
  const std::string svg = (dir / "diff.svg").string();
  ASSERT_EQ(RunIn(kReview, "render " + (dir / "new.mission.json").string() +
                               " --diff base.mission.json --map room.ply -o " + svg)
                .exit_code,
            0);
  const std::string s = ReadFileToString(svg);
  for (const char* id : {"unchanged_viewpoints", "removed_viewpoints", "added_viewpoints",
                         "moved_viewpoints", "old_path"})
    EXPECT_NE(s.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  EXPECT_NE(s.find("+1 ADDED -1 REMOVED"), std::string::npos);
  // Without --map: the missions alone, no map layer drawn.
  const RunResult bare = RunIn(kReview, "render " + (dir / "new.mission.json").string() +
                                            " --diff base.mission.json -o " + svg);
  ASSERT_EQ(bare.exit_code, 0) << bare.output;
  const std::string b = ReadFileToString(svg);
  EXPECT_EQ(b.find("<polygon points", b.find("<g id=\"map\"")),
            b.find("<polygon points", b.find("<g id=\"static_obstacles\"")))
      << "map triangles drawn without a map";
  EXPECT_NE(b.find("id=\"added_viewpoints\""), std::string::npos);
  fs::remove_all(dir);
}

// ---- git integration, exactly as the README sets it up. ----

class GitIntegrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::system("git --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "git not installed";
    dir_ = TempDir("git");
    // A private HOME: the user's git config must not change what the test sees.
    env_ = "cd '" + dir_.string() + "' && HOME='" + dir_.string() +
           "' GIT_CONFIG_NOSYSTEM=1 GIT_AUTHOR_NAME=t GIT_AUTHOR_EMAIL=t@t GIT_COMMITTER_NAME=t "
           "GIT_COMMITTER_EMAIL=t@t PATH='" +
           fs::path(kVantage).parent_path().string() + "':\"$PATH\" ";
    Git("init -q -b main .");
    WriteFileAtomically((dir_ / ".gitattributes").string(), "*.mission.json diff=vantage\n");
    Git("config diff.vantage.textconv 'vantage show --fallback-raw'");
    Git("config diff.vantage.command 'vantage diff --git'");
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  RunResult Git(const std::string& args) { return system_test::RunBinary(env_ + "git", args); }
  void Commit(const std::string& from, const std::string& to, const std::string& message) {
    fs::copy_file(kReview + "/" + from, dir_ / to, fs::copy_options::overwrite_existing);
    ASSERT_EQ(Git("add -A").exit_code, 0);
    const RunResult r = Git("commit -q -m '" + message + "'");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }

  fs::path dir_;
  std::string env_;
};

TEST_F(GitIntegrationTest, TextconvShowsOneLinePerChangedViewpoint) {
  Commit("base.mission.json", "room.mission.json", "plan");
  Commit("moved_one.mission.json", "room.mission.json", "move one viewpoint");
  // textconv (no external diff): git's own line diff of `vantage show`.
  const RunResult r = Git("diff --no-ext-diff HEAD~1 HEAD");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(
      r.output.find(
          "-viewpoint 6: segment 0 at [0.7500, 1.3000, 0.6500] yaw -1.57080 rad (-90.00 deg)\n"
          "+viewpoint 6: segment 0 at [1.0500, 1.3000, 0.6500] yaw -1.57080 rad (-90.00 deg)\n"),
      std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("+stats.path_length = 52.243 m\n"), std::string::npos) << r.output;
  // Only the real changes: the viewpoint, its two legs and two stats, each as -/+.
  size_t minus = 0, plus = 0;
  for (size_t at = 0; (at = r.output.find('\n', at)) != std::string::npos; ++at) {
    if (r.output.compare(at + 1, 1, "-") == 0 && r.output.compare(at + 1, 3, "---") != 0) ++minus;
    if (r.output.compare(at + 1, 1, "+") == 0 && r.output.compare(at + 1, 3, "+++") != 0) ++plus;
  }
  EXPECT_EQ(minus, 5u) << r.output;
  EXPECT_EQ(plus, 5u) << r.output;
  // git log -p uses the textconv too.
  const RunResult log = Git("log -p -1 --format=%s");
  EXPECT_NE(log.output.find("+viewpoint 6: segment 0 at [1.0500"), std::string::npos) << log.output;
}

TEST_F(GitIntegrationTest, ExternalDiffGetsGitsSevenArguments) {
  Commit("base.mission.json", "room.mission.json", "plan");
  Commit("block_to_end.mission.json", "room.mission.json", "fly the doorway last");
  const RunResult r = Git("diff HEAD~1 HEAD");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("diff --vantage a/room.mission.json b/room.mission.json\n"
                           "--- a/room.mission.json\n+++ b/room.mission.json\n",
                           0),
            0u)
      << r.output;
  EXPECT_NE(r.output.find("> viewpoints 41, 40, 43, 42, 31 (5) moved from #20 to #39, now after "
                          "viewpoint 35\n"),
            std::string::npos)
      << r.output;
  // A new mission file: git passes /dev/null as the old side.
  Commit("changed_option.mission.json", "second.mission.json", "another mission");
  const RunResult added = Git("diff HEAD~1 HEAD");
  ASSERT_EQ(added.exit_code, 0) << added.output;
  EXPECT_NE(added.output.find("diff --vantage /dev/null b/second.mission.json\n"),
            std::string::npos)
      << added.output;
  EXPECT_NE(added.output.find("| 44 added, 0 removed"), std::string::npos) << added.output;
}

}  // namespace
}  // namespace vantage
