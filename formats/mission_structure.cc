// The structural rules of a version 1 mission, one function per object of
// docs/mission.schema.json. Keep the two in step: tests/schema feeds one corpus to both.
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <set>
#include <string>

#include "core/common/angles.h"
#include "core/planning/planner_options.h"
#include "formats/internal/json_util.h"
#include "formats/mission_json.h"
#include "formats/mission_problem.h"

namespace vantage {
namespace {

using internal::Json;

// Every coordinate and length must lie within +-1000 km: catches overflowed numbers (1e999
// parses as infinity) and unit slips, and matches the schema's "minimum"/"maximum".
constexpr double kMaxCoordinate = 1e6;
constexpr double kMaxCount = 2147483647.0;
// Yaw angles are written in (-pi, pi] rounded to 1e-5 rad.
constexpr double kMaxYaw = 3.1416;

std::string Fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

std::string TypeName(const Json& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "an array";
  return "an object";
}

bool IsIntegral(const Json& j) {
  if (j.is_number_integer()) return true;
  if (!j.is_number_float()) return false;
  const double d = j.get<double>();
  return std::isfinite(d) && d == std::floor(d);
}

class Checker {
 public:
  explicit Checker(std::vector<MissionProblem>* problems) : problems_(problems) {}

  void Add(const std::string& path, const std::string& message) {
    problems_->push_back({path, message});
  }

  // An object with exactly these keys (all required). Returns false when `j` is no object.
  bool Object(const Json& j, const std::string& path, std::initializer_list<const char*> required,
              std::initializer_list<const char*> optional = {}) {
    if (!j.is_object()) {
      Add(path, "must be an object, not " + TypeName(j));
      return false;
    }
    for (const char* k : required) {
      if (!j.contains(k)) Add(path, std::string("missing \"") + k + "\"");
    }
    std::set<std::string> known;
    for (const char* k : required) known.insert(k);
    for (const char* k : optional) known.insert(k);
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!known.count(it.key())) {
        Add(Join(path, it.key()), "unknown key (a typo, or a field of another version?)");
      }
    }
    return true;
  }

  // Calls `f(value, path)` when `key` is present (its absence was reported by Object).
  template <typename F>
  void Field(const Json& j, const std::string& path, const char* key, F f) {
    if (j.is_object() && j.contains(key)) f(j.at(key), Join(path, key));
  }

  void Number(const Json& j, const std::string& path, double lo, double hi, bool lo_open = false,
              bool hi_open = false, const char* unit = "") {
    if (!j.is_number()) {
      Add(path, "must be a number, not " + TypeName(j));
      return;
    }
    const double d = j.get<double>();
    if (!std::isfinite(d)) {
      Add(path, "must be finite");
      return;
    }
    const std::string u = unit[0] ? std::string(" ") + unit : "";
    if (lo_open ? !(d > lo) : !(d >= lo)) {
      Add(path, Fmt(d) + u + " is below the allowed " + (lo_open ? "(" : "[") + Fmt(lo) + ", " +
                    Fmt(hi) + (hi_open ? ")" : "]"));
    } else if (hi_open ? !(d < hi) : !(d <= hi)) {
      Add(path, Fmt(d) + u + " is above the allowed " + (lo_open ? "(" : "[") + Fmt(lo) + ", " +
                    Fmt(hi) + (hi_open ? ")" : "]"));
    }
  }
  void Coordinate(const Json& j, const std::string& path) {
    Number(j, path, -kMaxCoordinate, kMaxCoordinate, false, false, "m");
  }
  void Length(const Json& j, const std::string& path) {
    Number(j, path, 0.0, kMaxCoordinate, false, false, "m");
  }
  void Positive(const Json& j, const std::string& path, const char* unit) {
    Number(j, path, 0.0, kMaxCoordinate, true, false, unit);
  }
  void Yaw(const Json& j, const std::string& path) {
    Number(j, path, -kMaxYaw, kMaxYaw, false, false, "rad");
  }
  void Ratio(const Json& j, const std::string& path) { Number(j, path, 0.0, 1.0); }

  void Integer(const Json& j, const std::string& path, double lo = 0.0, double hi = kMaxCount) {
    if (!IsIntegral(j)) {
      Add(path, "must be an integer, not " + (j.is_number() ? "a fraction" : TypeName(j)));
      return;
    }
    const double d = j.get<double>();
    if (d < lo || d > hi) Add(path, Fmt(d) + " is outside [" + Fmt(lo) + ", " + Fmt(hi) + "]");
  }
  void Bool(const Json& j, const std::string& path) {
    if (!j.is_boolean()) Add(path, "must be true or false, not " + TypeName(j));
  }
  void String(const Json& j, const std::string& path, bool non_empty = false) {
    if (!j.is_string()) {
      Add(path, "must be a string, not " + TypeName(j));
    } else if (non_empty && j.get<std::string>().empty()) {
      Add(path, "must not be empty");
    }
  }
  // Object members in any order: JSON objects are unordered, and a mission edited by jq or
  // Python may come back with its keys sorted (an ordered_json compares them in order).
  void Const(const Json& j, const std::string& path, const Json& value) {
    if (nlohmann::json(j) != nlohmann::json(value)) {
      Add(path, "must be " + value.dump() + ", not " + j.dump());
    }
  }
  // 64 lower-case hex digits; `allow_empty` for "unknown".
  void Sha256(const Json& j, const std::string& path, bool allow_empty) {
    if (!j.is_string()) {
      Add(path, "must be a string, not " + TypeName(j));
      return;
    }
    const std::string s = j.get<std::string>();
    if (allow_empty && s.empty()) return;
    bool ok = s.size() == 64;
    for (char c : s) ok = ok && ((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'));
    if (!ok) Add(path, "must be a SHA-256: 64 lower-case hex digits");
  }
  // [x, y, z]; each element checked by `element`.
  template <typename F>
  void Vec3(const Json& j, const std::string& path, F element) {
    if (!j.is_array()) {
      Add(path, "must be an array [x, y, z], not " + TypeName(j));
      return;
    }
    if (j.size() != 3) {
      Add(path, "must hold 3 numbers [x, y, z], not " + std::to_string(j.size()));
      return;
    }
    for (size_t i = 0; i < 3; ++i) element(j[i], Index(path, i));
  }
  void Position(const Json& j, const std::string& path) {
    Vec3(j, path, [this](const Json& e, const std::string& p) { Coordinate(e, p); });
  }
  void Direction(const Json& j, const std::string& path) {
    Vec3(j, path, [this](const Json& e, const std::string& p) { Number(e, p, -1.0, 1.0); });
  }
  template <typename F>
  void Array(const Json& j, const std::string& path, size_t min_items, F element) {
    if (!j.is_array()) {
      Add(path, "must be an array, not " + TypeName(j));
      return;
    }
    if (j.size() < min_items) {
      Add(path, "must hold at least " + std::to_string(min_items) + " items");
    }
    for (size_t i = 0; i < j.size(); ++i) element(j[i], Index(path, i));
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string Index(const std::string& path, size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }

 private:
  std::vector<MissionProblem>* problems_;
};

void CheckCamera(Checker& c, const Json& j, const std::string& path) {
  if (!c.Object(j, path,
                {"horizontal_fov_rad", "vertical_fov_rad", "min_range_m", "max_range_m",
                 "pitch_rad", "max_incidence_rad", "frame_rate_hz"}))
    return;
  auto fov = [&c](const Json& v, const std::string& p) {
    c.Number(v, p, 0, kPi, true, true, "rad");
  };
  c.Field(j, path, "horizontal_fov_rad", fov);
  c.Field(j, path, "vertical_fov_rad", fov);
  c.Field(j, path, "min_range_m", [&c](const Json& v, const std::string& p) { c.Length(v, p); });
  c.Field(j, path, "max_range_m",
          [&c](const Json& v, const std::string& p) { c.Positive(v, p, "m"); });
  c.Field(j, path, "pitch_rad", [&c](const Json& v, const std::string& p) {
    c.Number(v, p, -kPi / 2, kPi / 2, true, true, "rad");
  });
  c.Field(j, path, "max_incidence_rad", [&c](const Json& v, const std::string& p) {
    c.Number(v, p, 0, kPi / 2, true, false, "rad");
  });
  c.Field(j, path, "frame_rate_hz", [&c](const Json& v, const std::string& p) {
    c.Number(v, p, 0, 1000, true, false, "Hz");
  });
}

void CheckLimits(Checker& c, const Json& j, const std::string& path) {
  if (!c.Object(j, path,
                {"drone_radius_m", "safety_margin_m", "max_speed_mps", "max_accel_mps2",
                 "max_yaw_rate_radps"}))
    return;
  c.Field(j, path, "drone_radius_m",
          [&c](const Json& v, const std::string& p) { c.Positive(v, p, "m"); });
  c.Field(j, path, "safety_margin_m",
          [&c](const Json& v, const std::string& p) { c.Length(v, p); });
  c.Field(j, path, "max_speed_mps",
          [&c](const Json& v, const std::string& p) { c.Positive(v, p, "m/s"); });
  c.Field(j, path, "max_accel_mps2",
          [&c](const Json& v, const std::string& p) { c.Positive(v, p, "m/s^2"); });
  c.Field(j, path, "max_yaw_rate_radps",
          [&c](const Json& v, const std::string& p) { c.Positive(v, p, "rad/s"); });
}

// planner_options: any subset of the options `vantage plan --config` accepts (the mission
// echoes all of them). Numbers within +-1e6; ranges are the planner's business.
void CheckPlannerOptions(Checker& c, const Json& j, const std::string& path) {
  static const char* const kCamera[] = {
      "horizontal_fov_rad", "vertical_fov_rad",  "min_range_m",  "max_range_m",
      "pitch_rad",          "max_incidence_rad", "frame_rate_hz"};
  static const char* const kLimits[] = {"drone_radius_m", "safety_margin_m", "max_speed_mps",
                                        "max_accel_mps2", "max_yaw_rate_radps"};
  static const char* const kSegNumbers[] = {"smoothness_rad", "mesh_smoothness_rad",
                                            "curvature_threshold"};
  static const char* const kSegInts[] = {"normal_neighbours", "growth_neighbours",
                                         "min_segment_samples"};
  static const char* const kNumbers[] = {
      "sample_spacing_m", "grid_resolution_m",   "vertical_tolerance_rad", "standoff_m",
      "overlap",          "floor_clearance_m",   "bounds_margin_m",        "start_yaw_rad",
      "capture_hold_s",   "merge_max_distance_m"};
  static const char* const kInts[] = {"cost_neighbours", "tsp_trials", "merge_tau_initial",
                                      "merge_tau_max"};
  static const char* const kBools[] = {"return_to_start", "tsp_baseline", "local_reorder",
                                       "coverage_repair", "both_sides"};
  static const char* const kOptionals[] = {
      "altitude_min_m", "altitude_max_m",          "floor_z_m",
      "ceiling_z_m",    "fixed_step_horizontal_m", "fixed_step_vertical_m"};
  if (!j.is_object()) {
    c.Add(path, "must be an object, not " + TypeName(j));
    return;
  }
  auto in = [](const std::string& k, const auto& list) {
    for (const char* s : list)
      if (k == s) return true;
    return false;
  };
  auto number = [&c](const Json& v, const std::string& p) {
    c.Number(v, p, -kMaxCoordinate, kMaxCoordinate);
  };
  auto group = [&](const Json& g, const std::string& p, const auto& numbers, const auto* ints) {
    if (!g.is_object()) {
      c.Add(p, "must be an object, not " + TypeName(g));
      return;
    }
    for (auto it = g.begin(); it != g.end(); ++it) {
      const std::string sp = Checker::Join(p, it.key());
      if (in(it.key(), numbers)) {
        number(it.value(), sp);
      } else if (ints && in(it.key(), *ints)) {
        c.Integer(it.value(), sp);
      } else {
        c.Add(sp, "unknown planner option (see vantage plan --help)");
      }
    }
  };
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const Json& v = it.value();
    const std::string p = Checker::Join(path, k);
    if (k == "camera") {
      group(v, p, kCamera, static_cast<const decltype(kSegInts)*>(nullptr));
    } else if (k == "limits") {
      group(v, p, kLimits, static_cast<const decltype(kSegInts)*>(nullptr));
    } else if (k == "segmentation") {
      group(v, p, kSegNumbers, &kSegInts);
    } else if (in(k, kNumbers)) {
      number(v, p);
    } else if (in(k, kInts)) {
      c.Integer(v, p);
    } else if (in(k, kBools)) {
      c.Bool(v, p);
    } else if (in(k, kOptionals)) {
      if (!v.is_null()) number(v, p);
    } else if (k == "targets") {
      TargetSurfaces targets;
      if (!v.is_string() || !ParseTargetSurfaces(v.get<std::string>(), &targets))
        c.Add(p, "must be \"vertical\" or \"all\"");
    } else if (k == "cost_model") {
      CostModel model;
      if (!v.is_string() || !ParseCostModel(v.get<std::string>(), &model))
        c.Add(p, "must be \"geodesic\" or \"straight_line\"");
    } else if (k == "tsp_seed") {
      c.Integer(v, p, 0, 9007199254740991.0);
    } else if (k == "start") {
      if (!v.is_null()) c.Position(v, p);
    } else {
      c.Add(p, "unknown planner option (see vantage plan --help)");
    }
  }
}

void CheckStats(Checker& c, const Json& j, const std::string& path) {
  if (!c.Object(
          j, path,
          {"viewpoints", "segments", "path_length", "flight_time_estimate", "predicted_coverage",
           "target_samples", "covered_samples", "unreachable_samples", "viewpoints_moved",
           "viewpoints_repair", "legs_through_walls", "dropped", "uncovered"}))
    return;
  auto count = [&c](const Json& v, const std::string& p) { c.Integer(v, p); };
  for (const char* k : {"viewpoints", "segments"}) c.Field(j, path, k, count);
  c.Field(j, path, "path_length", [&c](const Json& v, const std::string& p) { c.Length(v, p); });
  c.Field(j, path, "flight_time_estimate",
          [&c](const Json& v, const std::string& p) { c.Number(v, p, 0, 1e9, false, false, "s"); });
  c.Field(j, path, "predicted_coverage",
          [&c](const Json& v, const std::string& p) { c.Ratio(v, p); });
  for (const char* k : {"target_samples", "covered_samples", "unreachable_samples",
                        "viewpoints_moved", "viewpoints_repair", "legs_through_walls"})
    c.Field(j, path, k, count);
  c.Field(j, path, "dropped", [&c](const Json& v, const std::string& p) {
    c.Array(v, p, 0, [&c](const Json& d, const std::string& dp) {
      if (!c.Object(d, dp, {"segment", "position", "yaw", "reason"})) return;
      c.Field(d, dp, "segment", [&c](const Json& x, const std::string& xp) { c.Integer(x, xp); });
      c.Field(d, dp, "position", [&c](const Json& x, const std::string& xp) { c.Position(x, xp); });
      c.Field(d, dp, "yaw", [&c](const Json& x, const std::string& xp) { c.Yaw(x, xp); });
      c.Field(d, dp, "reason", [&c](const Json& x, const std::string& xp) { c.String(x, xp); });
    });
  });
  c.Field(j, path, "uncovered", [&c](const Json& v, const std::string& p) {
    c.Array(v, p, 0, [&c](const Json& u, const std::string& up) {
      if (!c.Object(u, up, {"center", "samples", "area"})) return;
      c.Field(u, up, "center", [&c](const Json& x, const std::string& xp) { c.Position(x, xp); });
      c.Field(u, up, "samples", [&c](const Json& x, const std::string& xp) { c.Integer(x, xp); });
      c.Field(u, up, "area", [&c](const Json& x, const std::string& xp) {
        c.Number(x, xp, 0, 1e12, false, false, "m^2");
      });
    });
  });
}

void CheckSegment(Checker& c, const Json& j, const std::string& path) {
  if (!c.Object(j, path,
                {"id", "center", "axes", "extent", "normal", "area", "samples",
                 "reachable_fraction", "inspected_side", "opposite"}))
    return;
  c.Field(j, path, "id", [&c](const Json& v, const std::string& p) { c.Integer(v, p); });
  c.Field(j, path, "center", [&c](const Json& v, const std::string& p) { c.Position(v, p); });
  c.Field(j, path, "axes", [&c](const Json& v, const std::string& p) {
    if (v.is_array() && v.size() != 3) {
      c.Add(p, "must hold 3 unit vectors, not " + std::to_string(v.size()));
      return;
    }
    c.Array(v, p, 3, [&c](const Json& a, const std::string& ap) { c.Direction(a, ap); });
  });
  c.Field(j, path, "extent", [&c](const Json& v, const std::string& p) {
    c.Vec3(v, p, [&c](const Json& e, const std::string& ep) { c.Length(e, ep); });
  });
  c.Field(j, path, "normal", [&c](const Json& v, const std::string& p) { c.Direction(v, p); });
  c.Field(j, path, "area", [&c](const Json& v, const std::string& p) {
    c.Number(v, p, 0, 1e12, false, false, "m^2");
  });
  c.Field(j, path, "samples", [&c](const Json& v, const std::string& p) { c.Integer(v, p); });
  c.Field(j, path, "reachable_fraction",
          [&c](const Json& v, const std::string& p) { c.Ratio(v, p); });
  c.Field(j, path, "inspected_side",
          [&c](const Json& v, const std::string& p) { c.Const(v, p, Json("normal")); });
  c.Field(j, path, "opposite", [&c](const Json& v, const std::string& p) {
    if (!v.is_null()) c.Integer(v, p);
  });
}

void CheckViewpoint(Checker& c, const Json& j, const std::string& path) {
  if (!c.Object(j, path, {"id", "segment", "cluster", "position", "yaw", "repair"})) return;
  for (const char* k : {"id", "segment"})
    c.Field(j, path, k, [&c](const Json& v, const std::string& p) { c.Integer(v, p); });
  c.Field(j, path, "cluster", [&c](const Json& v, const std::string& p) {
    if (!v.is_null()) c.Integer(v, p);
  });
  c.Field(j, path, "position", [&c](const Json& v, const std::string& p) { c.Position(v, p); });
  c.Field(j, path, "yaw", [&c](const Json& v, const std::string& p) { c.Yaw(v, p); });
  c.Field(j, path, "repair", [&c](const Json& v, const std::string& p) { c.Bool(v, p); });
}

void CheckLeg(Checker& c, const Json& j, const std::string& path) {
  if (!c.Object(j, path, {"from", "to", "length", "path"})) return;
  auto end = [&c](const Json& v, const std::string& p) {
    if (v.is_string()) {
      if (v != "start") c.Add(p, "must be a viewpoint id or \"start\", not " + v.dump());
    } else {
      c.Integer(v, p);
    }
  };
  c.Field(j, path, "from", end);
  c.Field(j, path, "to", end);
  c.Field(j, path, "length", [&c](const Json& v, const std::string& p) { c.Length(v, p); });
  c.Field(j, path, "path", [&c](const Json& v, const std::string& p) {
    c.Array(v, p, 2, [&c](const Json& q, const std::string& qp) { c.Position(q, qp); });
  });
}

}  // namespace

std::vector<MissionProblem> CheckMissionStructure(const std::string& json_text) {
  std::vector<MissionProblem> problems;
  Json j;
  try {
    j = Json::parse(json_text);
  } catch (const std::exception& e) {
    problems.push_back({"", std::string("not valid JSON: ") + e.what()});
    return problems;
  }
  Checker c(&problems);
  if (!j.is_object()) {
    c.Add("", "a mission must be a JSON object");
    return problems;
  }
  // A foreign file or another version: say so and stop, the rest would be noise.
  if (!j.contains("format") || j["format"] != kMissionFormat) {
    c.Add("format", "must be \"vantage.mission\"; this is not a Vantage mission");
    return problems;
  }
  if (!j.contains("version") || j["version"] != kMissionVersion) {
    c.Add("version", "unsupported mission version " +
                         (j.contains("version") ? j["version"].dump() : std::string("(none)")) +
                         "; this tool reads version 1");
    return problems;
  }
  c.Object(j, "",
           {"format", "version", "frame", "units", "provenance", "camera", "limits",
            "planner_options", "start", "return_to_start", "bounds", "reference_octomap", "stats",
            "segments", "viewpoints", "legs"});
  c.Field(j, "", "frame", [&c](const Json& v, const std::string& p) { c.Const(v, p, "ENU"); });
  c.Field(j, "", "units", [&c](const Json& v, const std::string& p) {
    c.Const(v, p, Json{{"length", "m"}, {"angle", "rad"}, {"time", "s"}, {"speed", "m/s"}});
  });
  c.Field(j, "", "provenance", [&c](const Json& v, const std::string& p) {
    if (!c.Object(v, p, {"input_file", "input_sha256", "tool_version"})) return;
    c.Field(v, p, "input_file", [&c](const Json& x, const std::string& xp) { c.String(x, xp); });
    c.Field(v, p, "input_sha256",
            [&c](const Json& x, const std::string& xp) { c.Sha256(x, xp, true); });
    c.Field(v, p, "tool_version", [&c](const Json& x, const std::string& xp) { c.String(x, xp); });
  });
  c.Field(j, "", "camera", [&c](const Json& v, const std::string& p) { CheckCamera(c, v, p); });
  c.Field(j, "", "limits", [&c](const Json& v, const std::string& p) { CheckLimits(c, v, p); });
  c.Field(j, "", "planner_options",
          [&c](const Json& v, const std::string& p) { CheckPlannerOptions(c, v, p); });
  c.Field(j, "", "start", [&c](const Json& v, const std::string& p) {
    if (!c.Object(v, p, {"position", "yaw"})) return;
    c.Field(v, p, "position", [&c](const Json& x, const std::string& xp) { c.Position(x, xp); });
    c.Field(v, p, "yaw", [&c](const Json& x, const std::string& xp) { c.Yaw(x, xp); });
  });
  c.Field(j, "", "return_to_start", [&c](const Json& v, const std::string& p) { c.Bool(v, p); });
  c.Field(j, "", "bounds", [&c](const Json& v, const std::string& p) {
    if (!c.Object(v, p, {"min", "max"})) return;
    c.Field(v, p, "min", [&c](const Json& x, const std::string& xp) { c.Position(x, xp); });
    c.Field(v, p, "max", [&c](const Json& x, const std::string& xp) { c.Position(x, xp); });
  });
  c.Field(j, "", "reference_octomap", [&c](const Json& v, const std::string& p) {
    if (v.is_null()) return;
    if (!c.Object(v, p, {"file", "sha256", "resolution"})) return;
    c.Field(v, p, "file", [&c](const Json& x, const std::string& xp) { c.String(x, xp, true); });
    c.Field(v, p, "sha256", [&c](const Json& x, const std::string& xp) { c.Sha256(x, xp, false); });
    c.Field(v, p, "resolution",
            [&c](const Json& x, const std::string& xp) { c.Positive(x, xp, "m"); });
  });
  c.Field(j, "", "stats", [&c](const Json& v, const std::string& p) { CheckStats(c, v, p); });
  c.Field(j, "", "segments", [&c](const Json& v, const std::string& p) {
    c.Array(v, p, 0, [&c](const Json& s, const std::string& sp) { CheckSegment(c, s, sp); });
  });
  c.Field(j, "", "viewpoints", [&c](const Json& v, const std::string& p) {
    c.Array(v, p, 0, [&c](const Json& s, const std::string& sp) { CheckViewpoint(c, s, sp); });
  });
  c.Field(j, "", "legs", [&c](const Json& v, const std::string& p) {
    c.Array(v, p, 0, [&c](const Json& s, const std::string& sp) { CheckLeg(c, s, sp); });
  });
  return problems;
}

}  // namespace vantage
