// The bad-input table of issue 15: every command (plan, render, sim, validate, diff,
// vantage-fly) given a broken input must exit with its documented code (2: unreadable or
// refused; validate: 1 for a readable but invalid mission), print "<tool>: error: <file>: <what
// is wrong and how to fix it>", create no output and leave an output that was already there
// byte for byte as it was. Each case runs twice: once with no output present, once over an
// existing one (where that makes sense).
//
// With VANTAGE_BAD_INPUT_TABLE=FILE the binary also writes the table of docs/reliability.md
// (scripts/bad_input_table.sh puts it there): one row per case, with the message it printed.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/system/box_world.h"
#include "tests/system/run_binary.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using system_test::Box;
using system_test::BoxesPly;
using system_test::ReadText;
using system_test::RunResult;
using system_test::WriteText;

const std::string kBin = VANTAGE_BINARY_DIR;

// What a case prepares in its own copy of the base folder (room.ply, room.mission.json, its
// reference OctoMap, room.scenario.json, config.json).
using Prepare = std::function<void(const fs::path& dir)>;

struct BadCase {
  std::string id;      // test name
  std::string tool;    // "plan", "render", "sim", "validate", "diff" or "vantage-fly"
  std::string input;   // what is wrong, for the table
  Prepare prepare;     // may be null
  std::string args;    // after the tool; "{d}" is the case's folder
  std::string output;  // what the command would write, relative to {d} ("" = nothing)
  std::string names;   // the file the message must name, relative to {d} ("" = none)
  std::string fix;     // part of the message that says what to do
  int exit_code = 2;
  bool over_existing = true;  // also run over an existing output
};

// gtest prints a case by its id.
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.id; }

fs::path* base_dir = nullptr;

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
  return s;
}

Json ReadJson(const fs::path& p) { return Json::parse(ReadText(p)); }
void WriteJson(const fs::path& p, const Json& j) { WriteText(p, j.dump(2)); }

// Edits the mission in place.
Prepare EditMission(std::function<void(Json&)> edit) {
  return [edit](const fs::path& d) {
    Json m = ReadJson(d / "room.mission.json");
    edit(m);
    WriteJson(d / "room.mission.json", m);
  };
}

Prepare EditScenario(std::function<void(Json&)> edit) {
  return [edit](const fs::path& d) {
    Json s = ReadJson(d / "room.scenario.json");
    edit(s);
    WriteJson(d / "room.scenario.json", s);
  };
}

Prepare WriteFile(const std::string& name, const std::string& text) {
  return [name, text](const fs::path& d) { WriteText(d / name, text); };
}

// Replaces the first occurrence of `from` in the file.
Prepare Substitute(const std::string& name, const std::string& from, const std::string& to) {
  return [name, from, to](const fs::path& d) {
    std::string text = ReadText(d / name);
    const size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from << " not in " << name;
    text.replace(at, from.size(), to);
    WriteText(d / name, text);
  };
}

// Puts [1e999, 1, 1] (an infinite coordinate; JSON has no literal for it) at `pointer`.
Prepare Infinite(const std::string& name, const std::string& pointer) {
  return [name, pointer](const fs::path& d) {
    Json j = ReadJson(d / name);
    j[Json::json_pointer(pointer)] = "INFINITE";
    WriteText(d / name, Replace(j.dump(2), "\"INFINITE\"", "[1e999, 1, 1]"));
  };
}

Prepare Truncate(const std::string& name) {
  return [name](const fs::path& d) {
    const std::string text = ReadText(d / name);
    WriteText(d / name, text.substr(0, text.size() / 2));
  };
}

const char* kPlyHead =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
    "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n";

std::vector<BadCase> Cases() {
  const std::string plan = "{d}/room.ply -q -o {d}/out.json";
  const std::string mission = "{d}/room.mission.json";
  const std::string sim = mission + " --scenario {d}/room.scenario.json -q --max-time 5 -o {d}/out";
  const std::string fly = mission + " --dry-run --quiet --max-time-s 5 --log {d}/out.jsonl";
  const std::string render = mission + " --map {d}/room.ply -o {d}/out.png";
  std::vector<BadCase> c = {
      // ---- plan ----
      {"PlanMissingMap", "plan", "map file missing",
       [](const fs::path& d) { fs::remove(d / "room.ply"); }, plan, "out.json", "room.ply",
       "does not exist"},
      {"PlanEmptyMap", "plan", "empty PLY", WriteFile("room.ply", ""), plan, "out.json", "room.ply",
       ""},
      {"PlanMapIsAFolder", "plan", "map is a folder",
       [](const fs::path& d) {
         fs::remove(d / "room.ply");
         fs::create_directory(d / "room.ply");
       },
       plan, "out.json", "room.ply", ""},
      {"PlanTruncatedPly", "plan", "PLY cut in half", Truncate("room.ply"), plan, "out.json",
       "room.ply", ""},
      {"PlanLyingPlyHeader", "plan", "PLY header claims more vertices than the data holds",
       Substitute("room.ply", "element vertex 32", "element vertex 3200"), plan, "out.json",
       "room.ply", ""},
      {"PlanNanVertex", "plan", "a vertex coordinate is NaN",
       WriteFile("room.ply",
                 std::string(kPlyHead) + "0 0 0\n1 0 0\n1 nan 0\n0 1 3\n3 0 1 2\n3 0 2 3\n"),
       plan, "out.json", "room.ply", ""},
      {"PlanInfVertex", "plan", "a vertex coordinate is infinite",
       WriteFile("room.ply",
                 std::string(kPlyHead) + "0 0 0\n1 0 0\n1 inf 0\n0 1 3\n3 0 1 2\n3 0 2 3\n"),
       plan, "out.json", "room.ply", ""},
      {"PlanFaceIndexOutOfRange", "plan", "a face refers to vertex 9 of 4",
       WriteFile("room.ply",
                 std::string(kPlyHead) + "0 0 0\n4 0 0\n4 0 3\n0 0 3\n3 0 1 2\n3 0 2 9\n"),
       plan, "out.json", "room.ply", ""},
      {"PlanZeroFaces", "plan", "a mesh header with zero faces (and two vertices)",
       WriteFile("room.ply",
                 "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                 "property float z\nelement face 0\nproperty list uchar int vertex_indices\n"
                 "end_header\n0 0 0\n1 1 1\n"),
       plan, "out.json", "room.ply", "no faces"},
      {"PlanDegenerateFacesOnly", "plan", "every face is degenerate (collinear vertices)",
       WriteFile("room.ply",
                 std::string(kPlyHead) + "0 0 0\n1 0 0\n2 0 0\n3 0 0\n3 0 1 2\n3 1 2 3\n"),
       plan, "out.json", "room.ply", ""},
      {"PlanMillimetreMap", "plan", "a map in millimetres (a 6 km room)",
       [](const fs::path& d) {
         WriteText(d / "room.ply", BoxesPly({{-200, -200, 0, 8200, 0, 2500},
                                             {-200, 6000, 0, 8200, 6200, 2500},
                                             {-200, 0, 0, 0, 6000, 2500},
                                             {8000, 0, 0, 8200, 6000, 2500}}));
       },
       plan, "out.json", "room.ply", ""},
      {"PlanGridTooLarge", "plan", "a 1.5 km hall: its planning grid would need about 60 GB",
       [](const fs::path& d) {
         WriteText(d / "room.ply", BoxesPly({{-0.2, -0.2, 0, 1500.2, 0, 3},
                                             {-0.2, 1500, 0, 1500.2, 1500.2, 3},
                                             {-0.2, 0, 0, 0, 1500, 3},
                                             {1500, 0, 0, 1500.2, 1500, 3}}));
       },
       plan, "out.json", "room.ply", "grid_resolution_m"},
      {"PlanUnknownExtension", "plan", "a map with an unknown extension (.dwg)",
       WriteFile("room.dwg", "AC1032"), "{d}/room.dwg -q -o {d}/out.json", "out.json", "room.dwg",
       ""},
      {"PlanOneBytePcd", "plan", "a one-byte PCD", WriteFile("room.pcd", "x"),
       "{d}/room.pcd -q -o {d}/out.json", "out.json", "room.pcd", "not a PCD file"},
      {"PlanConfigUnknownKey", "plan", "config with an unknown key",
       WriteFile("config.json", "{\"standof_m\": 1.5}"), plan + " --config {d}/config.json",
       "out.json", "config.json", "standof_m"},
      {"PlanConfigWrongType", "plan", "config value of the wrong type",
       WriteFile("config.json", "{\"tsp_trials\": \"many\"}"), plan + " --config {d}/config.json",
       "out.json", "config.json", "tsp_trials"},
      {"PlanConfigOutOfRange", "plan", "config value out of range (tsp_trials 2e9)",
       WriteFile("config.json", "{\"tsp_trials\": 2000000000}"), plan + " --config {d}/config.json",
       "out.json", "", "tsp_trials"},
      {"PlanConfigIsAFolder", "plan", "config is a folder",
       [](const fs::path& d) {
         fs::remove(d / "config.json");
         fs::create_directory(d / "config.json");
       },
       plan + " --config {d}/config.json", "out.json", "config.json", ""},
      {"PlanNanStart", "plan", "--start with a NaN", nullptr, plan + " --start 4 nan 1", "out.json",
       "", "start"},
      {"PlanUnknownCostModel", "plan", "--cost with an unknown model", nullptr,
       plan + " --cost shortest", "out.json", "", "geodesic | straight_line"},
      {"PlanOutputFolderMissing", "plan", "-o into a folder that does not exist", nullptr,
       "{d}/room.ply -q -o {d}/missing/out.json", "missing", "missing/out.json", "does not exist",
       2, false},
      {"PlanOutputIsTheInput", "plan", "-o names the map itself", nullptr,
       "{d}/room.ply -q -o {d}/room.ply", "", "room.ply", "is also an input", 2, false},
      // ---- render ----
      {"RenderMissingMission", "render", "mission file missing",
       [](const fs::path& d) { fs::remove(d / "room.mission.json"); }, render, "out.png",
       "room.mission.json", ""},
      {"RenderEmptyMission", "render", "empty mission file", WriteFile("room.mission.json", ""),
       render, "out.png", "room.mission.json", ""},
      {"RenderTruncatedMission", "render", "mission JSON cut in half",
       Truncate("room.mission.json"), render, "out.png", "room.mission.json", ""},
      {"RenderWrongVersion", "render", "mission of version 99",
       EditMission([](Json& m) { m["version"] = 99; }), render, "out.png", "room.mission.json",
       "version"},
      {"RenderWrongFormat", "render", "a scenario given as the mission",
       [](const fs::path& d) {
         fs::copy_file(d / "room.scenario.json", d / "room.mission.json",
                       fs::copy_options::overwrite_existing);
       },
       render, "out.png", "room.mission.json", "format"},
      {"RenderInfinitePosition", "render", "a viewpoint position of 1e999 (infinite)",
       Infinite("room.mission.json", "/viewpoints/0/position"), render, "out.png",
       "room.mission.json", ""},
      {"RenderHugeMission", "render", "a 600 MB mission file (10^7 viewpoints would be 3 GB)",
       [](const fs::path& d) {
         // Sparse: the size is what is refused, before a byte is read.
         std::filesystem::resize_file(d / "room.mission.json", uintmax_t{600} << 20);
       },
       render, "out.png", "room.mission.json", "at most 512 MB"},
      {"RenderUnknownExtension", "render", "-o with an unknown picture type (.gif)", nullptr,
       mission + " -o {d}/out.gif", "out.gif", "", "png"},
      {"RenderOutputIsTheInput", "render", "-o names the mission itself", nullptr,
       mission + " -o {d}/room.mission.json", "", "room.mission.json", "is also an input", 2,
       false},
      {"RenderOutputFolderMissing", "render", "-o into a folder that does not exist", nullptr,
       mission + " -o {d}/missing/out.png", "missing", "missing/out.png", "does not exist", 2,
       false},
      // ---- validate (exit 1: readable but invalid; 2: unreadable) ----
      {"ValidateFolder", "validate", "a folder given as the mission", nullptr, "{d}", "", "",
       "is a folder", 2, false},
      {"ValidateTruncated", "validate", "mission JSON cut in half", Truncate("room.mission.json"),
       mission, "", "room.mission.json", "not valid JSON", 1, false},
      {"ValidateDuplicateIds", "validate", "two viewpoints with the same id",
       EditMission([](Json& m) { m["viewpoints"][1]["id"] = m["viewpoints"][0]["id"]; }), mission,
       "", "", "", 1, false},
      {"ValidateTamperedOctomap", "validate", "the reference OctoMap changed after planning",
       [](const fs::path& d) {
         std::string bt = ReadText(d / "room.mission.reference.bt");
         bt[bt.size() / 2] = static_cast<char>(bt[bt.size() / 2] ^ 0x5a);
         WriteText(d / "room.mission.reference.bt", bt);
       },
       mission, "", "", "SHA-256", 1, false},
      // ---- diff ----
      {"DiffMissingNew", "diff", "the new mission is missing", nullptr,
       mission + " {d}/missing.json", "", "missing.json", "", 2, false},
      {"DiffOldWrongVersion", "diff", "the old mission is of version 99",
       [](const fs::path& d) {
         Json m = ReadJson(d / "room.mission.json");
         m["version"] = 99;
         WriteJson(d / "old.json", m);
       },
       "{d}/old.json " + mission, "", "old.json", "version", 2, false},
      // ---- sim ----
      {"SimMissingScenario", "sim", "scenario file missing",
       [](const fs::path& d) { fs::remove(d / "room.scenario.json"); }, sim, "out",
       "room.scenario.json", ""},
      {"SimScenarioUnknownKey", "sim", "scenario with an unknown key",
       EditScenario([](Json& s) { s["peoples"] = Json::array(); }), sim, "out",
       "room.scenario.json", "peoples"},
      {"SimScenarioWrongVersion", "sim", "scenario of version 2",
       EditScenario([](Json& s) { s["version"] = 2; }), sim, "out", "room.scenario.json",
       "version"},
      {"SimScenarioInfiniteStart", "sim", "scenario start of 1e999 (infinite)",
       Infinite("room.scenario.json", "/start"), sim, "out", "room.scenario.json", ""},
      {"SimPersonTooFast", "sim", "a person walking at 10^9 m/s", EditScenario([](Json& s) {
         s["dynamic_obstacles"] = Json::parse(
             "[{\"size\": [0.5, 0.5, 1.8], \"speed\": 1e9, \"waypoints\": [[1, 1, 0], [5, 1, 0]],"
             " \"loop\": false}]");
       }),
       sim, "out", "room.scenario.json", "speed"},
      {"SimTamperedOctomap", "sim", "the mission's reference OctoMap changed after planning",
       [](const fs::path& d) {
         std::string bt = ReadText(d / "room.mission.reference.bt");
         bt[bt.size() / 2] = static_cast<char>(bt[bt.size() / 2] ^ 0x5a);
         WriteText(d / "room.mission.reference.bt", bt);
       },
       sim, "out", "", "SHA-256"},
      {"SimScenarioOnAnotherMap", "sim", "a scenario on another map than the mission's",
       [](const fs::path& d) {
         WriteText(d / "other.ply", BoxesPly({{0, 0, 0, 3, 3, 2}}));
         Json s = ReadJson(d / "room.scenario.json");
         s["reference_map"] = "other.ply";
         WriteJson(d / "room.scenario.json", s);
       },
       sim, "out", "room.scenario.json", "not the map the mission was planned on"},
      {"SimLegToMissingViewpoint", "sim", "a leg to a viewpoint that does not exist",
       EditMission([](Json& m) { m["legs"][1]["to"] = 99999; }), sim, "out", "room.mission.json",
       "validate"},
      {"SimBrokenFault", "sim", "--fault with an unknown kind", nullptr,
       sim + " --fault gps-loss@3:1", "out", "", "KIND@T[:ARG]"},
      {"SimOutputIsAUserFolder", "sim", "-o names a folder of other files (not a sim output)",
       [](const fs::path& d) {
         fs::create_directory(d / "notes");
         WriteText(d / "notes" / "todo.txt", "keep me\n");
       },
       mission + " --scenario {d}/room.scenario.json -q --max-time 5 -o {d}/notes", "notes",
       "notes", "choose another -o", 2, false},
      // ---- vantage-fly ----
      {"FlyTruncatedMission", "vantage-fly", "mission JSON cut in half",
       Truncate("room.mission.json"), fly, "out.jsonl", "room.mission.json", ""},
      {"FlyTamperedOctomap", "vantage-fly", "the reference OctoMap changed after planning",
       [](const fs::path& d) {
         std::string bt = ReadText(d / "room.mission.reference.bt");
         bt[bt.size() / 2] = static_cast<char>(bt[bt.size() / 2] ^ 0x5a);
         WriteText(d / "room.mission.reference.bt", bt);
       },
       fly, "out.jsonl", "", "SHA-256"},
      {"FlyAllViewpointsOutsideFence", "vantage-fly", "every viewpoint outside the geofence",
       EditMission([](Json& m) {
         for (Json& v : m["viewpoints"]) v["position"][0] = 500.0;
       }),
       fly, "out.jsonl", "room.mission.json", "validate"},
      {"FlyCameraRateTooHigh", "vantage-fly", "a camera frame rate of 10^9 Hz",
       EditMission([](Json& m) { m["camera"]["frame_rate_hz"] = 1e9; }), fly, "out.jsonl",
       "room.mission.json", "frame_rate_hz"},
      {"FlyLogIsTheMission", "vantage-fly", "--log names the mission itself", nullptr,
       mission + " --dry-run --quiet --log " + mission, "", "room.mission.json", "is also an input",
       2, false},
      {"FlyLogFolderMissing", "vantage-fly", "--log into a folder that does not exist", nullptr,
       mission + " --dry-run --quiet --max-time-s 5 --log {d}/missing/out.jsonl", "missing",
       "missing/out.jsonl", "does not exist", 2, false},
      {"FlyNegativeMaxTime", "vantage-fly", "--max-time-s -5", nullptr,
       mission + " --dry-run --quiet --max-time-s -5 --log {d}/out.jsonl", "out.jsonl", "",
       "max-time"},
      {"FlyNoVehicle", "vantage-fly", "neither --dry-run nor --connect", nullptr,
       mission + " --quiet --log {d}/out.jsonl", "out.jsonl", "", "--connect URL"},
      {"FlyBadConnectUrl", "vantage-fly", "--connect tcp://host:5760 (no such scheme)", nullptr,
       mission + " --connect tcp://host:5760 --quiet --log {d}/out.jsonl", "out.jsonl", "",
       "udpin://:PORT"},
      {"FlyTlogIsTheMission", "vantage-fly", "--tlog names the mission itself", nullptr,
       mission + " --connect udpin://:47999 --quiet --tlog " + mission, "", "room.mission.json",
       "is also an input", 2, false},
      {"FlyNoAutopilot", "vantage-fly", "--connect to a port where no autopilot answers", nullptr,
       mission + " --connect udp://127.0.0.1:9 --prearm-timeout-s 1 --quiet --log {d}/out.jsonl "
                 "--tlog {d}/out.tlog",
       "out.jsonl", "", "no autopilot heartbeat"},
  };
  return c;
}

// Rows of the generated table, by case id.
std::map<std::string, std::string>* table_rows = nullptr;

class BadInputTableTest : public ::testing::TestWithParam<BadCase> {
 protected:
  static void SetUpTestSuite() {
    base_dir = new fs::path(fs::temp_directory_path() /
                            ("vantage_bad_input_" + std::to_string(::getpid())));
    fs::remove_all(*base_dir);
    fs::create_directories(*base_dir);
    const std::vector<Box> room = {{-0.2, -0.2, 0.0, 8.2, 0.0, 2.5},
                                   {-0.2, 6.0, 0.0, 8.2, 6.2, 2.5},
                                   {-0.2, 0.0, 0.0, 0.0, 6.0, 2.5},
                                   {8.0, 0.0, 0.0, 8.2, 6.0, 2.5}};
    WriteText(*base_dir / "room.ply", BoxesPly(room));
    const RunResult planned = system_test::RunBinary(
        kBin + "/cli/vantage", "plan " + (*base_dir / "room.ply").string() + " -o " +
                                   (*base_dir / "room.mission.json").string() +
                                   " --start 4 4 1 --quiet");
    ASSERT_EQ(planned.exit_code, 0) << planned.output;
    WriteText(*base_dir / "room.scenario.json",
              "{\"format\": \"vantage.scenario\", \"version\": 1, \"name\": \"room\", "
              "\"reference_map\": \"room.ply\", \"start\": [4.0, 4.0, 1.0], "
              "\"static_obstacles\": [], \"dynamic_obstacles\": []}");
    WriteText(*base_dir / "config.json", "{}");
    table_rows = new std::map<std::string, std::string>();
  }

  static void TearDownTestSuite() {
    if (const char* path = std::getenv("VANTAGE_BAD_INPUT_TABLE")) {
      std::ofstream out(path);
      out << "| # | command | bad input | exit | output | what it printed |\n"
          << "|---:|---|---|---:|---|---|\n";
      int n = 0;
      for (const BadCase& c : Cases()) {
        auto it = table_rows->find(c.id);
        if (it != table_rows->end()) out << "| " << ++n << " " << it->second << "\n";
      }
    }
    fs::remove_all(*base_dir);
    delete base_dir;
    delete table_rows;
  }
};

std::string Binary(const std::string& tool) {
  return tool == "vantage-fly" ? kBin + "/runtime/vantage-fly" : kBin + "/cli/vantage " + tool;
}

// A listing of every file under `dir` with its bytes, to compare before and after.
// (Sizes and hashes, so that a failure prints a short listing.)
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    if (!e.is_regular_file()) {
      files[rel] = "<folder>";
      continue;
    }
    if (e.file_size() > (uintmax_t{16} << 20)) {  // The huge (sparse) input: size and time.
      files[rel] = std::to_string(e.file_size()) + " bytes, written " +
                   std::to_string(e.last_write_time().time_since_epoch().count());
      continue;
    }
    const std::string bytes = ReadText(e.path());
    files[rel] = std::to_string(bytes.size()) + " bytes, hash " +
                 std::to_string(std::hash<std::string>()(bytes));
  }
  return files;
}

std::string FirstLine(const std::string& text, const std::string& prefix) {
  const size_t at = text.find(prefix);
  const std::string from = at == std::string::npos ? text : text.substr(at);
  return from.substr(0, from.find('\n'));
}

TEST_P(BadInputTableTest, ExitsWithItsCodeNamesTheFileAndWritesNothing) {
  const BadCase& c = GetParam();
  std::string printed;
  for (const bool existing : {false, true}) {
    if (existing && (!c.over_existing || c.output.empty())) continue;
    SCOPED_TRACE(existing ? "over an existing output" : "without an output");
    const fs::path d = *base_dir / (c.id + (existing ? "_existing" : ""));
    fs::remove_all(d);
    fs::create_directories(d);
    for (const char* f : {"room.ply", "room.mission.json", "room.mission.reference.bt",
                          "room.scenario.json", "config.json"}) {
      fs::copy_file(*base_dir / f, d / f);
    }
    if (c.prepare) c.prepare(d);
    if (existing) {
      const fs::path out = d / c.output;
      if (c.tool == "sim") {
        // An earlier sim output: a folder with a report.
        fs::create_directories(out);
        WriteText(out / "report.json", "{\"earlier\": true}\n");
      } else {
        WriteText(out, "an earlier output\n");
      }
    }
    const std::map<std::string, std::string> before = Snapshot(d);
    const RunResult r = system_test::RunBinary(Binary(c.tool), Replace(c.args, "{d}", d.string()));
    const std::string prefix = (c.tool == "vantage-fly" ? "vantage-fly" : "vantage");
    EXPECT_EQ(r.exit_code, c.exit_code) << r.output;
    if (c.exit_code == 2) {
      EXPECT_NE(r.output.find(prefix + ": error: "), std::string::npos) << r.output;
    }
    EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
    if (!c.names.empty()) {
      // By its path as given or, for the mission readers, by its name.
      const size_t at = r.output.find(": error: ");
      const std::string message = at == std::string::npos ? r.output : r.output.substr(at);
      EXPECT_NE(message.find(fs::path(c.names).filename().string()), std::string::npos)
          << "the message does not name " << c.names << ": " << r.output;
    }
    if (!c.fix.empty()) {
      EXPECT_NE(r.output.find(c.fix), std::string::npos) << r.output;
    }
    // Nothing created, nothing changed, nothing staged.
    EXPECT_EQ(Snapshot(d), before) << r.output;
    printed = r.output;
    if (!existing) {
      std::string line = FirstLine(r.output, c.exit_code == 2 ? prefix + ": error: " : "");
      line = Replace(line, d.string() + "/", "");
      line = Replace(line, d.string(), ".");
      line = Replace(line, "|", "/");
      if (line.size() > 240) line = line.substr(0, 237) + "...";
      const std::string output = c.output.empty() ? "–" : "`" + c.output + "`: not created";
      (*table_rows)[c.id] = "| `" + c.tool + "` | " + c.input + " | " +
                            std::to_string(r.exit_code) + " | " + output +
                            (c.over_existing && !c.output.empty() ? ", an earlier one kept" : "") +
                            " | " + line + " |";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Table, BadInputTableTest, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<BadCase>& p) { return p.param.id; });

}  // namespace
}  // namespace vantage
