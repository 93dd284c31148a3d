// The published schemas (docs/mission.schema.json, docs/scenario.schema.json) against an
// independent validator (ajv-cli) and the C++ readers: every sample is valid, and one corpus of
// broken missions is refused by both or accepted by both (semantic faults, which a schema cannot
// express, are then found by ValidateMissionText).
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/common/errors.h"
#include "formats/atomic_file.h"
#include "formats/mission_check.h"
#include "formats/mission_json.h"
#include "formats/options_json.h"
#include "formats/scenario_json.h"
#include "tests/schema/ajv.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

const std::string kSource = VANTAGE_SOURCE_DIR;
const std::string kShared = VANTAGE_SHARED_DIR;
const std::string kMissionSchema = kSource + "/docs/mission.schema.json";
const std::string kScenarioSchema = kSource + "/docs/scenario.schema.json";
const std::string kReview = kSource + "/tests/data/review";

fs::path TempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("vantage_schema_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// One broken mission: an edit of tests/data/review/base.mission.json.
struct BrokenCase {
  std::string name;
  std::function<void(Json&)> edit;                    // on the document; or
  std::function<std::string(std::string)> edit_text;  // on the text (for what JSON can't hold)
  bool structural;           // true: schema and reader refuse; false: both accept, validate refuses
  std::string problem_path;  // the path the first matching problem names
};

std::vector<BrokenCase> Corpus() {
  auto doc = [](std::string name, std::function<void(Json&)> f, bool structural, std::string path) {
    return BrokenCase{name, f, nullptr, structural, path};
  };
  return {
      doc(
          "missing_field", [](Json& j) { j["camera"].erase("pitch_rad"); }, true, "camera"),
      doc(
          "missing_list", [](Json& j) { j.erase("viewpoints"); }, true, ""),
      doc(
          "wrong_type", [](Json& j) { j["viewpoints"][3]["position"][0] = "1.5"; }, true,
          "viewpoints[3].position[0]"),
      doc(
          "nan_as_string", [](Json& j) { j["viewpoints"][0]["yaw"] = "NaN"; }, true,
          "viewpoints[0].yaw"),
      doc(
          "unknown_top_level_key", [](Json& j) { j["comment"] = "reviewed"; }, true, "comment"),
      doc(
          "unknown_nested_key", [](Json& j) { j["viewpoints"][2]["note"] = "x"; }, true,
          "viewpoints[2].note"),
      doc(
          "unknown_planner_option", [](Json& j) { j["planner_options"]["standof_m"] = 1.5; }, true,
          "planner_options.standof_m"),
      doc(
          "negative_length", [](Json& j) { j["legs"][4]["length"] = -1.2; }, true,
          "legs[4].length"),
      doc(
          "negative_radius", [](Json& j) { j["limits"]["drone_radius_m"] = -0.3; }, true,
          "limits.drone_radius_m"),
      doc(
          "unknown_version", [](Json& j) { j["version"] = 2; }, true, "version"),
      doc(
          "wrong_format", [](Json& j) { j["format"] = "vantage.plan"; }, true, "format"),
      doc(
          "fractional_id", [](Json& j) { j["viewpoints"][1]["id"] = 3.5; }, true,
          "viewpoints[1].id"),
      doc(
          "two_coordinates",
          [](Json& j) {
            j["viewpoints"][5]["position"] = {1.0, 2.0};
          },
          true, "viewpoints[5].position"),
      doc(
          "one_point_leg",
          [](Json& j) { j["legs"][2]["path"] = Json::array({j["legs"][2]["path"][0]}); }, true,
          "legs[2].path"),
      doc(
          "coverage_above_one", [](Json& j) { j["stats"]["predicted_coverage"] = 1.2; }, true,
          "stats.predicted_coverage"),
      doc(
          "bad_sha256", [](Json& j) { j["reference_octomap"]["sha256"] = "xyz"; }, true,
          "reference_octomap.sha256"),
      doc(
          "null_camera", [](Json& j) { j["camera"] = nullptr; }, true, "camera"),
      doc(
          "bool_as_string", [](Json& j) { j["viewpoints"][0]["repair"] = "true"; }, true,
          "viewpoints[0].repair"),
      doc(
          "bad_leg_end", [](Json& j) { j["legs"][0]["from"] = "begin"; }, true, "legs[0].from"),
      doc(
          "yaw_out_of_range", [](Json& j) { j["viewpoints"][0]["yaw"] = 7.0; }, true,
          "viewpoints[0].yaw"),
      doc(
          "wrong_units", [](Json& j) { j["units"]["length"] = "ft"; }, true, "units"),
      BrokenCase{"overflow_to_infinity", nullptr,
                 [](std::string t) {
                   const std::string key = "\"path_length\":";
                   const size_t at = t.find(key) + key.size();
                   return t.substr(0, at) + "1e999" + t.substr(t.find(',', at));
                 },
                 true, ""},
      // Semantic faults: well-formed, wrong.
      doc(
          "duplicate_viewpoint_id",
          [](Json& j) { j["viewpoints"][7]["id"] = j["viewpoints"][6]["id"]; }, false,
          "viewpoints[7].id"),
      doc(
          "duplicate_segment_id", [](Json& j) { j["segments"][3]["id"] = 2; }, false,
          "segments[3].id"),
      doc(
          "leg_to_unknown_viewpoint", [](Json& j) { j["legs"][3]["to"] = 99; }, false,
          "legs[3].to"),
      doc(
          "leg_missing", [](Json& j) { j["legs"].erase(j["legs"].size() - 1); }, false, "legs"),
      doc(
          "above_altitude_band", [](Json& j) { j["viewpoints"][12]["position"][2] = 2.3; }, false,
          "viewpoints[12].position[2]"),
      doc(
          "outside_bounds", [](Json& j) { j["viewpoints"][4]["position"][0] = 9.0; }, false,
          "viewpoints[4].position[0]"),
      doc(
          "leg_not_at_its_viewpoint", [](Json& j) { j["legs"][9]["path"][1][1] = 2.0; }, false,
          "legs[9].path[1]"),
      doc(
          "octomap_sha_mismatch",
          [](Json& j) { j["reference_octomap"]["sha256"] = std::string(64, '0'); }, false,
          "reference_octomap.sha256"),
      doc(
          "octomap_missing", [](Json& j) { j["reference_octomap"]["file"] = "gone.bt"; }, false,
          "reference_octomap.file"),
      doc(
          "stats_count_wrong", [](Json& j) { j["stats"]["viewpoints"] = 40; }, false,
          "stats.viewpoints"),
      doc(
          "segment_of_viewpoint_missing", [](Json& j) { j["viewpoints"][0]["segment"] = 77; },
          false, "viewpoints[0].segment"),
  };
}

// Writes every corpus case beside a copy of the base mission's reference OctoMap.
std::vector<std::string> WriteCorpus(const fs::path& dir) {
  const std::string base = ReadFileToString(kReview + "/base.mission.json");
  fs::copy_file(kReview + "/base.mission.reference.bt", dir / "base.mission.reference.bt");
  std::vector<std::string> files;
  for (const BrokenCase& c : Corpus()) {
    std::string text;
    if (c.edit) {
      Json j = Json::parse(base);
      c.edit(j);
      text = j.dump(1);
    } else {
      text = c.edit_text(base);
    }
    const std::string f = (dir / (c.name + ".mission.json")).string();
    WriteFileAtomically(f, text);
    files.push_back(f);
  }
  return files;
}

bool ReaderAccepts(const std::string& file) {
  try {
    MissionFromJson(ReadFileToString(file), file);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

TEST(MissionSchemaTest, CorpusHasEveryKindOfFault) {
  const auto corpus = Corpus();
  EXPECT_GE(corpus.size(), 15u);
  std::set<std::string> names;
  for (const auto& c : corpus) EXPECT_TRUE(names.insert(c.name).second) << c.name;
}

TEST(MissionSchemaTest, SchemaAndReaderAgreeOnTheBrokenCorpus) {
  VANTAGE_REQUIRE_AJV();
  const fs::path dir = TempDir("corpus");
  const std::vector<std::string> files = WriteCorpus(dir);
  const schema_test::AjvResult ajv = schema_test::AjvValidate(kMissionSchema, files);
  const auto corpus = Corpus();
  for (size_t i = 0; i < corpus.size(); ++i) {
    const BrokenCase& c = corpus[i];
    ASSERT_TRUE(ajv.valid.count(files[i])) << c.name << ": ajv said nothing\n" << ajv.output;
    const bool schema_ok = ajv.valid.at(files[i]);
    const bool reader_ok = ReaderAccepts(files[i]);
    EXPECT_EQ(schema_ok, reader_ok)
        << c.name << ": the schema " << (schema_ok ? "accepts" : "refuses") << " it, the reader "
        << (reader_ok ? "accepts" : "refuses") << " it";
    EXPECT_EQ(schema_ok, !c.structural) << c.name;
    // Whatever the stage, validate names the field.
    const MissionValidation v = ValidateMissionText(ReadFileToString(files[i]), files[i], nullptr);
    EXPECT_FALSE(v.ok()) << c.name << " passed validation";
    EXPECT_EQ(v.structure_ok, !c.structural) << c.name;
    bool named = false;
    for (const auto& p : v.problems) named = named || p.path == c.problem_path;
    EXPECT_TRUE(named) << c.name << ": no problem at " << c.problem_path
                       << "; first: " << (v.problems.empty() ? "" : v.problems[0].ToString());
  }
  fs::remove_all(dir);
}

TEST(MissionSchemaTest, EverySampleAndTestMissionIsValid) {
  VANTAGE_REQUIRE_AJV();
  std::vector<std::string> files;
  for (const char* dir : {"/samples/missions", "/tests/data/review"}) {
    for (const auto& e : fs::directory_iterator(kSource + dir)) {
      const std::string f = e.path().string();
      if (f.size() > 13 && f.substr(f.size() - 13) == ".mission.json") files.push_back(f);
    }
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 11u);
  const schema_test::AjvResult ajv = schema_test::AjvValidate(kMissionSchema, files);
  EXPECT_EQ(ajv.exit_code, 0) << ajv.output;
  for (const auto& f : files) {
    EXPECT_TRUE(ajv.valid.count(f) && ajv.valid.at(f)) << f << "\n" << ajv.output;
    EXPECT_TRUE(ReaderAccepts(f)) << f;
  }
}

TEST(MissionSchemaTest, EveryScenarioIsValidAndBrokenOnesAreRefusedByBoth) {
  VANTAGE_REQUIRE_AJV();
  std::vector<std::string> files;
  for (const std::string& dir : {kSource + "/samples/scenarios", kShared + "/scenarios"}) {
    if (!fs::exists(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".json") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 4u);
  const size_t good = files.size();
  // Broken copies of the first sample scenario.
  const fs::path dir = TempDir("scenarios");
  const Json base =
      Json::parse(ReadFileToString(kSource + "/samples/scenarios/office_floor_people.json"));
  const std::vector<std::pair<std::string, std::function<void(Json&)>>> broken = {
      {"unknown_key", [](Json& j) { j["note"] = 1; }},
      {"missing_start", [](Json& j) { j.erase("start"); }},
      {"negative_speed", [](Json& j) { j["dynamic_obstacles"][0]["speed"] = -1.0; }},
      {"zero_size", [](Json& j) { j["static_obstacles"][0]["size"][1] = 0.0; }},
      {"unknown_lidar_option",
       [](Json& j) {
         j["lidar"] = Json{{"beams", 8}};
       }},
      {"wrong_version", [](Json& j) { j["version"] = 3; }},
  };
  for (const auto& [name, edit] : broken) {
    Json j = base;
    edit(j);
    // The map path stays valid: relative to samples/scenarios.
    j["reference_map"] = kSource + "/samples/office_floor.ply";
    const std::string f = (dir / (name + ".json")).string();
    WriteFileAtomically(f, j.dump(1));
    files.push_back(f);
  }
  const schema_test::AjvResult ajv = schema_test::AjvValidate(kScenarioSchema, files);
  for (size_t i = 0; i < files.size(); ++i) {
    ASSERT_TRUE(ajv.valid.count(files[i])) << files[i] << "\n" << ajv.output;
    bool reader_ok = true;
    try {
      ReadScenario(files[i]);
    } catch (const InputError&) {
      reader_ok = false;
    }
    EXPECT_EQ(ajv.valid.at(files[i]), i < good) << files[i];
    EXPECT_EQ(reader_ok, i < good) << files[i];
  }
  fs::remove_all(dir);
}

// The schema lists every planner option the planner writes, and no other.
TEST(MissionSchemaTest, SchemaNamesEveryPlannerOption) {
  const Json schema = Json::parse(ReadFileToString(kMissionSchema));
  const Json& props = schema["properties"]["planner_options"]["properties"];
  const Json options = Json::parse(PlannerOptionsToJson(PlannerOptions()));
  std::set<std::string> in_schema, written;
  for (auto it = props.begin(); it != props.end(); ++it) {
    if (it.value().contains("properties")) {
      for (auto s = it.value()["properties"].begin(); s != it.value()["properties"].end(); ++s)
        in_schema.insert(it.key() + "." + s.key());
    } else {
      in_schema.insert(it.key());
    }
  }
  for (auto it = options.begin(); it != options.end(); ++it) {
    if (it.value().is_object()) {
      for (auto s = it.value().begin(); s != it.value().end(); ++s)
        written.insert(it.key() + "." + s.key());
    } else {
      written.insert(it.key());
    }
  }
  EXPECT_EQ(in_schema, written);
  // Every field of the schema says its unit (or that it has none).
  std::function<void(const Json&, const std::string&)> walk = [&](const Json& j,
                                                                  const std::string& at) {
    if (!j.is_object()) return;
    if (j.contains("properties")) {
      for (auto it = j["properties"].begin(); it != j["properties"].end(); ++it) {
        EXPECT_TRUE(it.value().contains("description"))
            << at << "." << it.key() << " has no description";
        walk(it.value(), at + "." + it.key());
      }
    }
    if (j.contains("items")) walk(j["items"], at + "[]");
  };
  walk(schema, "");
}

}  // namespace
}  // namespace vantage
