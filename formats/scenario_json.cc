#include "formats/scenario_json.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>
#include <tuple>

#include "core/common/errors.h"
#include "formats/atomic_file.h"
#include "formats/internal/json_util.h"

namespace vantage {
namespace {

// A person runs at up to about 6 m/s and an indoor vehicle drives slower; anything faster is a
// unit mistake (km/h) or a typo, and the flight stack's assumptions (docs/flight-control.md) do
// not cover it.
constexpr double kMaxObstacleSpeedMps = 10.0;

using internal::Json;
using internal::Round;

const Json& Require(const Json& j, const std::string& key, const std::string& where,
                    const std::string& file) {
  const auto it = j.find(key);
  if (it == j.end()) {
    throw InputError(file, where + " is missing the key \"" + key +
                               "\"; see docs/scenario-format.md for the required keys");
  }
  return *it;
}

void RejectUnknownKeys(const Json& j, const std::set<std::string>& allowed,
                       const std::string& where, const std::string& file) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (allowed.count(it.key())) continue;
    std::string list;
    for (const auto& k : allowed) list += (list.empty() ? "" : ", ") + k;
    throw InputError(file, where + " has the unknown key \"" + it.key() +
                               "\" (a typo?); accepted keys: " + list);
  }
}

double Number(const Json& j, const std::string& name, const std::string& file) {
  if (!j.is_number()) throw InputError(file, name + " must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw InputError(file, name + " must be finite");
  return v;
}

double NonNegative(const Json& j, const std::string& name, const std::string& file) {
  const double v = Number(j, name, file);
  if (v < 0.0) throw InputError(file, name + " must be >= 0, got " + std::to_string(v));
  return v;
}

double PositiveNumber(const Json& j, const std::string& name, const std::string& file) {
  const double v = Number(j, name, file);
  if (!(v > 0.0)) throw InputError(file, name + " must be positive, got " + std::to_string(v));
  return v;
}

int PositiveInt(const Json& j, const std::string& name, const std::string& file) {
  if (!j.is_number_integer() || j.get<int64_t>() < 1 || j.get<int64_t>() > 1000000) {
    throw InputError(file, name + " must be an integer between 1 and 1000000");
  }
  return static_cast<int>(j.get<int64_t>());
}

bool Bool(const Json& j, const std::string& name, const std::string& file) {
  if (!j.is_boolean()) throw InputError(file, name + " must be true or false");
  return j.get<bool>();
}

Eigen::Vector3d Size(const Json& j, const std::string& name, const std::string& file) {
  const Eigen::Vector3d s = internal::ReadVec3(j, name, file);
  if ((s.array() <= 0.0).any()) {
    throw InputError(file, name + " must hold three positive side lengths in metres");
  }
  return s;
}

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, Round(v, decimals));
  return buf;
}

// Smallest distance from `p` to the moving box anywhere along its path.
double PathDistance(const MovingBox& m, const Eigen::Vector3d& p) {
  auto at = [&](const Eigen::Vector3d& base) {
    OrientedBox b;
    b.center_W = base + Eigen::Vector3d(0.0, 0.0, 0.5 * m.size_m.z());
    b.size_m = m.size_m;
    return DistanceToBox(b, p);
  };
  double best = at(m.waypoints_W[0]);
  const size_t n = m.waypoints_W.size();
  const size_t legs = m.loop ? n : n - 1;
  for (size_t i = 0; i < legs && n >= 2; ++i) {
    const Eigen::Vector3d& a = m.waypoints_W[i];
    const Eigen::Vector3d& b = m.waypoints_W[(i + 1) % n];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.02)));
    for (int k = 0; k <= steps; ++k) best = std::min(best, at(a + (b - a) * (double(k) / steps)));
  }
  return best;
}

}  // namespace

Scenario ScenarioFromJson(const std::string& json_text, const std::string& file,
                          const ScenarioCheckOptions& options) {
  Json j;
  try {
    j = Json::parse(json_text);
  } catch (const std::exception& e) {
    throw InputError(file, std::string("not valid JSON (") + e.what() + ")");
  }
  if (!j.is_object()) throw InputError(file, "a scenario must be a JSON object");
  RejectUnknownKeys(j,
                    {"format", "version", "name", "reference_map", "start", "static_obstacles",
                     "dynamic_obstacles", "ceiling", "seed", "lidar", "perception", "vehicle"},
                    "the scenario", file);
  const Json& format = Require(j, "format", "the scenario", file);
  if (!format.is_string() || format.get<std::string>() != kScenarioFormat) {
    throw InputError(file, std::string("\"format\" must be \"") + kScenarioFormat +
                               "\"; is this a scenario file?");
  }
  const Json& version = Require(j, "version", "the scenario", file);
  if (!version.is_number_integer() || version.get<int64_t>() != kScenarioVersion) {
    throw InputError(
        file, "unknown scenario \"version\" " + version.dump() + "; this build reads version 1");
  }
  Scenario s;
  const Json& name = Require(j, "name", "the scenario", file);
  if (!name.is_string() || name.get<std::string>().empty()) {
    throw InputError(file, "\"name\" must be a non-empty string");
  }
  s.name = name.get<std::string>();
  const Json& map = Require(j, "reference_map", "the scenario", file);
  if (!map.is_string() || map.get<std::string>().empty()) {
    throw InputError(file, "\"reference_map\" must be a path (relative to the scenario file)");
  }
  s.reference_map = map.get<std::string>();
  const std::filesystem::path map_path(s.reference_map);
  s.reference_map_path = map_path.is_absolute()
                             ? map_path.string()
                             : (std::filesystem::path(file).parent_path() / map_path).string();
  if (options.require_map_file && !std::filesystem::is_regular_file(s.reference_map_path)) {
    throw InputError(file, "\"reference_map\" " + s.reference_map + " does not exist (looked at " +
                               s.reference_map_path + "); paths are relative to the scenario file");
  }
  s.start_W = internal::ReadVec3(Require(j, "start", "the scenario", file), "start", file);
  if (s.start_W.z() < 0.0) throw InputError(file, "\"start\" is below the floor (z < 0)");

  const Json& statics = Require(j, "static_obstacles", "the scenario", file);
  if (!statics.is_array()) throw InputError(file, "\"static_obstacles\" must be an array");
  for (size_t i = 0; i < statics.size(); ++i) {
    const std::string where = "static_obstacles[" + std::to_string(i) + "]";
    const Json& o = statics[i];
    if (!o.is_object()) throw InputError(file, where + " must be an object");
    RejectUnknownKeys(o, {"center", "size", "yaw"}, where, file);
    OrientedBox b;
    b.center_W = internal::ReadVec3(Require(o, "center", where, file), where + ".center", file);
    b.size_m = Size(Require(o, "size", where, file), where + ".size", file);
    b.yaw_rad = Number(Require(o, "yaw", where, file), where + ".yaw", file);
    const double d = DistanceToBox(b, s.start_W);
    if (d < options.drone_radius_m) {
      throw InputError(file, where + " is " + Fixed(d, 3) + " m from the start, closer than the " +
                                 "drone radius " + Fixed(options.drone_radius_m, 3) +
                                 " m; move the box or the start");
    }
    s.static_obstacles.push_back(b);
  }

  const Json& dynamics = Require(j, "dynamic_obstacles", "the scenario", file);
  if (!dynamics.is_array()) throw InputError(file, "\"dynamic_obstacles\" must be an array");
  for (size_t i = 0; i < dynamics.size(); ++i) {
    const std::string where = "dynamic_obstacles[" + std::to_string(i) + "]";
    const Json& o = dynamics[i];
    if (!o.is_object()) throw InputError(file, where + " must be an object");
    RejectUnknownKeys(o, {"size", "speed", "waypoints", "loop", "dwell_s"}, where, file);
    MovingBox m;
    m.size_m = Size(Require(o, "size", where, file), where + ".size", file);
    m.speed_mps = NonNegative(Require(o, "speed", where, file), where + ".speed", file);
    if (m.speed_mps > kMaxObstacleSpeedMps) {
      throw InputError(file, where + ".speed is " + std::to_string(m.speed_mps) +
                                 " m/s; moving obstacles indoors walk or drive at most " +
                                 std::to_string(static_cast<int>(kMaxObstacleSpeedMps)) +
                                 " m/s (speeds are in m/s)");
    }
    const Json& wps = Require(o, "waypoints", where, file);
    if (!wps.is_array() || wps.empty()) {
      throw InputError(file, where + ".waypoints must be a non-empty array of [x, y, z]");
    }
    for (size_t k = 0; k < wps.size(); ++k) {
      m.waypoints_W.push_back(
          internal::ReadVec3(wps[k], where + ".waypoints[" + std::to_string(k) + "]", file));
    }
    m.loop = Bool(Require(o, "loop", where, file), where + ".loop", file);
    if (const auto dwell = o.find("dwell_s"); dwell != o.end()) {
      if (!dwell->is_array() || dwell->size() != wps.size()) {
        throw InputError(file, where + ".dwell_s must be an array with one standing time [s] per " +
                                   "waypoint (" + std::to_string(wps.size()) + " here)");
      }
      for (size_t k = 0; k < dwell->size(); ++k) {
        m.dwell_s.push_back(
            NonNegative((*dwell)[k], where + ".dwell_s[" + std::to_string(k) + "]", file));
      }
    }
    const double d = PathDistance(m, s.start_W);
    if (d < options.drone_radius_m) {
      throw InputError(file, where + " passes " + Fixed(d, 3) + " m from the start, closer than " +
                                 "the drone radius " + Fixed(options.drone_radius_m, 3) +
                                 " m; move its waypoints or the start");
    }
    s.dynamic_obstacles.push_back(m);
  }

  if (const auto it = j.find("ceiling"); it != j.end()) {
    if (it->is_null()) {
      s.ceiling_mode = CeilingMode::kOpenSky;
    } else {
      s.ceiling_mode = CeilingMode::kHeight;
      s.ceiling_z_m = PositiveNumber(*it, "\"ceiling\"", file);
      if (s.ceiling_z_m <= s.start_W.z()) {
        throw InputError(file, "\"ceiling\" must be above the start; use null for an open sky");
      }
    }
  }
  if (const auto it = j.find("seed"); it != j.end()) {
    if (!it->is_number_unsigned()) throw InputError(file, "\"seed\" must be an integer >= 0");
    s.seed = it->get<uint64_t>();
  }
  s.lidar.seed = s.seed;
  s.perception.seed = s.seed + 1;
  s.vehicle.seed = s.seed + 2;
  if (const auto it = j.find("lidar"); it != j.end()) {
    const Json& l = *it;
    if (!l.is_object()) throw InputError(file, "\"lidar\" must be an object");
    RejectUnknownKeys(
        l,
        {"horizontal_beams", "vertical_beams", "min_elevation_rad", "max_elevation_rad",
         "min_range_m", "max_range_m", "rate_hz", "range_noise_m", "threads"},
        "\"lidar\"", file);
    if (l.contains("horizontal_beams"))
      s.lidar.horizontal_beams = PositiveInt(l["horizontal_beams"], "lidar.horizontal_beams", file);
    if (l.contains("vertical_beams"))
      s.lidar.vertical_beams = PositiveInt(l["vertical_beams"], "lidar.vertical_beams", file);
    if (l.contains("min_elevation_rad"))
      s.lidar.min_elevation_rad = Number(l["min_elevation_rad"], "lidar.min_elevation_rad", file);
    if (l.contains("max_elevation_rad"))
      s.lidar.max_elevation_rad = Number(l["max_elevation_rad"], "lidar.max_elevation_rad", file);
    if (l.contains("min_range_m"))
      s.lidar.min_range_m = NonNegative(l["min_range_m"], "lidar.min_range_m", file);
    if (l.contains("max_range_m"))
      s.lidar.max_range_m = PositiveNumber(l["max_range_m"], "lidar.max_range_m", file);
    if (l.contains("rate_hz"))
      s.lidar.rate_hz = PositiveNumber(l["rate_hz"], "lidar.rate_hz", file);
    if (l.contains("range_noise_m"))
      s.lidar.range_noise_m = NonNegative(l["range_noise_m"], "lidar.range_noise_m", file);
    if (l.contains("threads")) s.lidar.threads = PositiveInt(l["threads"], "lidar.threads", file);
    const Status st = s.lidar.Validate();
    if (!st.ok()) throw InputError(file, "\"lidar\": " + st.message());
  }
  if (const auto it = j.find("perception"); it != j.end()) {
    const Json& p = *it;
    if (!p.is_object()) throw InputError(file, "\"perception\" must be an object");
    RejectUnknownKeys(p, {"range_m", "position_noise_m", "velocity_noise_mps", "line_of_sight"},
                      "\"perception\"", file);
    if (p.contains("range_m"))
      s.perception.range_m = PositiveNumber(p["range_m"], "perception.range_m", file);
    if (p.contains("position_noise_m"))
      s.perception.position_noise_m =
          NonNegative(p["position_noise_m"], "perception.position_noise_m", file);
    if (p.contains("velocity_noise_mps"))
      s.perception.velocity_noise_mps =
          NonNegative(p["velocity_noise_mps"], "perception.velocity_noise_mps", file);
    if (p.contains("line_of_sight"))
      s.perception.require_line_of_sight =
          Bool(p["line_of_sight"], "perception.line_of_sight", file);
  }
  if (const auto it = j.find("vehicle"); it != j.end()) {
    const Json& v = *it;
    if (!v.is_object()) throw InputError(file, "\"vehicle\" must be an object");
    RejectUnknownKeys(v,
                      {"lag_s", "max_speed_mps", "max_accel_mps2", "odometry_position_noise_m",
                       "odometry_velocity_noise_mps", "odometry_yaw_noise_rad"},
                      "\"vehicle\"", file);
    if (v.contains("lag_s")) s.vehicle.lag_s = NonNegative(v["lag_s"], "vehicle.lag_s", file);
    if (v.contains("max_speed_mps"))
      s.vehicle.max_speed_mps = PositiveNumber(v["max_speed_mps"], "vehicle.max_speed_mps", file);
    if (v.contains("max_accel_mps2"))
      s.vehicle.max_accel_mps2 =
          PositiveNumber(v["max_accel_mps2"], "vehicle.max_accel_mps2", file);
    if (v.contains("odometry_position_noise_m"))
      s.vehicle.odometry_position_noise_m =
          NonNegative(v["odometry_position_noise_m"], "vehicle.odometry_position_noise_m", file);
    if (v.contains("odometry_velocity_noise_mps"))
      s.vehicle.odometry_velocity_noise_mps = NonNegative(
          v["odometry_velocity_noise_mps"], "vehicle.odometry_velocity_noise_mps", file);
    if (v.contains("odometry_yaw_noise_rad"))
      s.vehicle.odometry_yaw_noise_rad =
          NonNegative(v["odometry_yaw_noise_rad"], "vehicle.odometry_yaw_noise_rad", file);
  }
  return s;
}

Scenario ReadScenario(const std::string& path, const ScenarioCheckOptions& options) {
  return ScenarioFromJson(ReadFileToString(path), path, options);
}

WorldDescription WorldFromMap(const SurfaceMap& map, const Scenario& scenario,
                              double cloud_voxel_m) {
  WorldDescription d;
  if (map.kind == MapKind::kMesh) {
    d.vertices_W = map.points_W;
    d.triangles = map.triangles;
  } else {
    const bool occupancy = map.kind == MapKind::kOccupancy && map.voxel_size_m > 0.0;
    d.voxel_size_m = occupancy ? map.voxel_size_m : cloud_voxel_m;
    if (occupancy) {
      d.voxel_centers_W = map.points_W;
    } else {
      // One voxel per occupied cell, in first-seen order (deterministic).
      std::set<std::tuple<int64_t, int64_t, int64_t>> seen;
      for (const Eigen::Vector3d& p : map.points_W) {
        const Eigen::Vector3d c = (p / d.voxel_size_m).array().floor();
        const auto key = std::make_tuple(static_cast<int64_t>(c.x()), static_cast<int64_t>(c.y()),
                                         static_cast<int64_t>(c.z()));
        if (seen.insert(key).second) {
          d.voxel_centers_W.push_back((c + Eigen::Vector3d::Constant(0.5)) * d.voxel_size_m);
        }
      }
    }
  }
  d.static_boxes = scenario.static_obstacles;
  d.moving_boxes = scenario.dynamic_obstacles;
  d.floor = true;
  d.open_sky = scenario.ceiling_mode == CeilingMode::kOpenSky;
  if (scenario.ceiling_mode == CeilingMode::kHeight) d.ceiling_z_m = scenario.ceiling_z_m;
  return d;
}

std::string ScenarioToJson(const Scenario& s) {
  using internal::Vec;
  Json j;
  j["format"] = kScenarioFormat;
  j["version"] = kScenarioVersion;
  j["name"] = s.name;
  j["reference_map"] = s.reference_map;
  j["start"] = Vec(s.start_W);
  Json statics = Json::array();
  for (const OrientedBox& b : s.static_obstacles) {
    Json o;
    o["center"] = Vec(b.center_W);
    o["size"] = Vec(b.size_m);
    o["yaw"] = Round(b.yaw_rad, internal::kAngleDecimals);
    statics.push_back(o);
  }
  j["static_obstacles"] = statics;
  Json dynamics = Json::array();
  for (const MovingBox& m : s.dynamic_obstacles) {
    Json o;
    o["size"] = Vec(m.size_m);
    o["speed"] = Round(m.speed_mps, internal::kLengthDecimals);
    Json wps = Json::array();
    for (const Eigen::Vector3d& w : m.waypoints_W) wps.push_back(Vec(w));
    o["waypoints"] = wps;
    o["loop"] = m.loop;
    if (!m.dwell_s.empty()) {
      Json dwell = Json::array();
      for (double d : m.dwell_s) dwell.push_back(Round(d, 3));
      o["dwell_s"] = dwell;
    }
    dynamics.push_back(o);
  }
  j["dynamic_obstacles"] = dynamics;
  if (s.ceiling_mode == CeilingMode::kOpenSky) j["ceiling"] = nullptr;
  if (s.ceiling_mode == CeilingMode::kHeight) {
    j["ceiling"] = Round(s.ceiling_z_m, internal::kLengthDecimals);
  }
  if (s.seed != 1) j["seed"] = s.seed;
  // Sensor and vehicle settings: only the keys that differ from the defaults.
  const LidarOptions lidar0;
  Json l = Json::object();
  if (s.lidar.horizontal_beams != lidar0.horizontal_beams)
    l["horizontal_beams"] = s.lidar.horizontal_beams;
  if (s.lidar.vertical_beams != lidar0.vertical_beams) l["vertical_beams"] = s.lidar.vertical_beams;
  if (s.lidar.min_elevation_rad != lidar0.min_elevation_rad)
    l["min_elevation_rad"] = Round(s.lidar.min_elevation_rad, 9);
  if (s.lidar.max_elevation_rad != lidar0.max_elevation_rad)
    l["max_elevation_rad"] = Round(s.lidar.max_elevation_rad, 9);
  if (s.lidar.min_range_m != lidar0.min_range_m) l["min_range_m"] = Round(s.lidar.min_range_m, 6);
  if (s.lidar.max_range_m != lidar0.max_range_m) l["max_range_m"] = Round(s.lidar.max_range_m, 6);
  if (s.lidar.rate_hz != lidar0.rate_hz) l["rate_hz"] = Round(s.lidar.rate_hz, 6);
  if (s.lidar.range_noise_m != lidar0.range_noise_m)
    l["range_noise_m"] = Round(s.lidar.range_noise_m, 6);
  if (s.lidar.threads != lidar0.threads) l["threads"] = s.lidar.threads;
  if (!l.empty()) j["lidar"] = l;
  const PerceptionOptions perception0;
  Json p = Json::object();
  if (s.perception.range_m != perception0.range_m) p["range_m"] = Round(s.perception.range_m, 6);
  if (s.perception.position_noise_m != perception0.position_noise_m)
    p["position_noise_m"] = Round(s.perception.position_noise_m, 6);
  if (s.perception.velocity_noise_mps != perception0.velocity_noise_mps)
    p["velocity_noise_mps"] = Round(s.perception.velocity_noise_mps, 6);
  if (s.perception.require_line_of_sight != perception0.require_line_of_sight)
    p["line_of_sight"] = s.perception.require_line_of_sight;
  if (!p.empty()) j["perception"] = p;
  const VehicleModelOptions vehicle0;
  Json v = Json::object();
  if (s.vehicle.lag_s != vehicle0.lag_s) v["lag_s"] = Round(s.vehicle.lag_s, 6);
  if (s.vehicle.max_speed_mps != vehicle0.max_speed_mps)
    v["max_speed_mps"] = Round(s.vehicle.max_speed_mps, 6);
  if (s.vehicle.max_accel_mps2 != vehicle0.max_accel_mps2)
    v["max_accel_mps2"] = Round(s.vehicle.max_accel_mps2, 6);
  if (s.vehicle.odometry_position_noise_m != vehicle0.odometry_position_noise_m)
    v["odometry_position_noise_m"] = Round(s.vehicle.odometry_position_noise_m, 6);
  if (s.vehicle.odometry_velocity_noise_mps != vehicle0.odometry_velocity_noise_mps)
    v["odometry_velocity_noise_mps"] = Round(s.vehicle.odometry_velocity_noise_mps, 6);
  if (s.vehicle.odometry_yaw_noise_rad != vehicle0.odometry_yaw_noise_rad)
    v["odometry_yaw_noise_rad"] = Round(s.vehicle.odometry_yaw_noise_rad, 6);
  if (!v.empty()) j["vehicle"] = v;
  return internal::PrettyDump(j);
}

std::string GeneratedWorldToJson(const GeneratedWorld& w, const std::string& map_file,
                                 const std::string& scenario_file, const std::string& static_file) {
  using internal::Vec;
  Json j;
  j["format"] = "vantage.generated_world";
  j["version"] = 1;
  j["kind"] = WorldKindName(w.kind);
  j["seed"] = w.seed;
  j["draws"] = w.attempts;
  j["refused_draws"] = w.refused_draws;
  j["files"] = Json{{"map", map_file}, {"scenario", scenario_file}, {"static", static_file}};
  j["start"] = Vec(w.scenario.start_W);
  if (w.scenario.ceiling_mode == CeilingMode::kHeight) {
    j["ceiling"] = Round(w.scenario.ceiling_z_m, internal::kLengthDecimals);
  }
  j["bounds_min"] = Vec(w.min_W);
  j["bounds_max"] = Vec(w.max_W);
  j["mesh"] = Json{{"vertices", w.mesh.vertices_W.size()},
                   {"triangles", w.mesh.triangles.size()},
                   {"area_m2", Round(w.mesh.Area(), 2)}};
  Json params = Json::object();
  for (const WorldParameter& p : w.parameters) params[p.name] = p.value;
  j["parameters"] = params;
  return internal::PrettyDump(j);
}

std::string SimReportToJson(const SimReport& r, const SimRunInfo& info) {
  auto num = [](double v, int decimals) -> Json {
    if (!std::isfinite(v)) return Json(nullptr);
    return Json(Round(v, decimals));
  };
  Json j;
  j["format"] = "vantage.sim_report";
  j["version"] = 1;
  j["tool_version"] = info.tool_version;
  j["mission_file"] = info.mission_file;
  j["scenario"] = info.scenario_name;
  j["seed"] = info.seed;
  j["coverage"] = num(r.coverage, internal::kRatioDecimals);
  j["coverage_target_samples"] = r.coverage_target_samples;
  j["coverage_excluded_samples"] = r.coverage_excluded_samples;
  j["coverage_covered_samples"] = r.coverage_covered_samples;
  j["zbuffer_coverage"] = num(r.zbuffer_coverage, internal::kRatioDecimals);
  j["outcome"] = SimOutcomeName(r.outcome);
  j["timed_out"] = r.timed_out;
  j["collisions"] = r.collisions;
  Json by_kind;
  by_kind["person"] = r.collisions_person;
  by_kind["box"] = r.collisions_box;
  by_kind["wall"] = r.collisions_wall;
  j["collisions_by_kind"] = by_kind;
  j["min_clearance_m"] = num(r.min_clearance_m, internal::kLengthDecimals);
  j["min_clearance_person_m"] = num(r.min_clearance_by_kind.person_m, internal::kLengthDecimals);
  j["min_clearance_box_m"] = num(r.min_clearance_by_kind.box_m, internal::kLengthDecimals);
  j["min_clearance_wall_m"] = num(r.min_clearance_by_kind.wall_m, internal::kLengthDecimals);
  j["flight_time_s"] = num(r.flight_time_s, 3);
  j["path_length_m"] = num(r.path_length_m, internal::kLengthDecimals);
  j["mean_abs_yaw_change_rad"] = num(r.mean_abs_yaw_change_rad, internal::kAngleDecimals);
  j["viewpoints_visited"] = r.viewpoints_visited;
  j["viewpoints_blocked"] = r.viewpoints_blocked;
  j["viewpoints_skipped"] = r.viewpoints_skipped;
  Json skipped = Json::array();
  for (const SkippedViewpoint& v : r.skipped) {
    Json e;
    e["id"] = v.id.value();
    e["reason"] = v.reason;
    skipped.push_back(e);
  }
  j["skipped"] = skipped;
  j["give_ways"] = r.give_ways;
  j["give_way_s"] = num(r.give_way_s, 3);
  Json t;
  t["cycles"] = r.planner_timing.count;
  t["p50_ms"] = num(r.planner_timing.p50_ms, 3);
  t["p90_ms"] = num(r.planner_timing.p90_ms, 3);
  t["p99_ms"] = num(r.planner_timing.p99_ms, 3);
  t["max_ms"] = num(r.planner_timing.max_ms, 3);
  j["planner_timing"] = t;
  j["real_time_factor"] = num(r.real_time_factor, 2);
  if (!info.faults.empty()) {
    Json faults = Json::array();
    for (const SimFaultInfo& f : info.faults) {
      Json e;
      e["fault"] = f.fault;
      e["started"] = f.started;
      e["detail"] = f.detail;
      faults.push_back(e);
    }
    j["faults"] = faults;
  }
  return internal::PrettyDump(j);
}

std::string TrajectoryToCsv(const std::vector<CameraFrame>& frames) {
  std::ostringstream out;
  out << "t,x,y,z,yaw\n";
  for (const CameraFrame& f : frames) {
    out << Fixed(f.t_s, 4) << ',' << Fixed(f.p_W.x(), 4) << ',' << Fixed(f.p_W.y(), 4) << ','
        << Fixed(f.p_W.z(), 4) << ',' << Fixed(f.yaw_rad, 5) << '\n';
  }
  return out.str();
}

void WriteSimReportJson(const std::string& path, const SimReport& report, const SimRunInfo& info) {
  WriteFileAtomically(path, SimReportToJson(report, info));
}

void WriteTrajectoryCsv(const std::string& path, const std::vector<CameraFrame>& frames) {
  WriteFileAtomically(path, TrajectoryToCsv(frames));
}

}  // namespace vantage
