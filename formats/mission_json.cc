#include "formats/mission_json.h"

#include "core/common/errors.h"
#include "formats/internal/json_util.h"
#include "formats/mission_problem.h"

namespace vantage {

using internal::Json;
using internal::kAngleDecimals;
using internal::kLengthDecimals;
using internal::kRatioDecimals;
using internal::Round;
using internal::Vec;

namespace {

Json CameraJson(const CameraModel& c) {
  Json j = Json::object();
  j["horizontal_fov_rad"] = Round(c.horizontal_fov_rad, 6);
  j["vertical_fov_rad"] = Round(c.vertical_fov_rad, 6);
  j["min_range_m"] = Round(c.min_range_m, kLengthDecimals);
  j["max_range_m"] = Round(c.max_range_m, kLengthDecimals);
  j["pitch_rad"] = Round(c.pitch_rad, 6);
  j["max_incidence_rad"] = Round(c.max_incidence_rad, 6);
  j["frame_rate_hz"] = Round(c.frame_rate_hz, 4);
  return j;
}

Json LimitsJson(const VehicleLimits& l) {
  Json j = Json::object();
  j["drone_radius_m"] = Round(l.drone_radius_m, kLengthDecimals);
  j["safety_margin_m"] = Round(l.safety_margin_m, kLengthDecimals);
  j["max_speed_mps"] = Round(l.max_speed_mps, 4);
  j["max_accel_mps2"] = Round(l.max_accel_mps2, 4);
  j["max_yaw_rate_radps"] = Round(l.max_yaw_rate_radps, 6);
  return j;
}

Json IdOrStart(const ViewpointId& id, const char* none) {
  return id.is_valid() ? Json(id.value()) : Json(none);
}

// Field access with a clear message.
const Json& Need(const Json& j, const char* key, const std::string& where,
                 const std::string& file) {
  if (!j.is_object() || !j.contains(key)) {
    throw InputError(file, "missing \"" + std::string(key) + "\" in " + where);
  }
  return j.at(key);
}
double NeedNumber(const Json& j, const char* key, const std::string& where,
                  const std::string& file) {
  const Json& v = Need(j, key, where, file);
  if (!v.is_number())
    throw InputError(file, "\"" + std::string(key) + "\" in " + where + " must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d))
    throw InputError(file, "\"" + std::string(key) + "\" in " + where + " must be finite");
  return d;
}
int NeedInt(const Json& j, const char* key, const std::string& where, const std::string& file) {
  const Json& v = Need(j, key, where, file);
  if (!v.is_number() || v.get<double>() != std::floor(v.get<double>()))
    throw InputError(file, "\"" + std::string(key) + "\" in " + where + " must be an integer");
  return static_cast<int>(v.get<double>());
}

}  // namespace

std::string MissionToJson(const Mission& m) {
  Json j = Json::object();
  j["format"] = kMissionFormat;
  j["version"] = kMissionVersion;
  j["frame"] = "ENU";
  j["units"] = Json{{"length", "m"}, {"angle", "rad"}, {"time", "s"}, {"speed", "m/s"}};
  j["provenance"] = Json{{"input_file", m.provenance.input_file},
                         {"input_sha256", m.provenance.input_sha256},
                         {"tool_version", m.provenance.tool_version}};
  j["camera"] = CameraJson(m.camera);
  j["limits"] = LimitsJson(m.limits);
  j["planner_options"] = Json::parse(m.planner_options_json);
  j["start"] =
      Json{{"position", Vec(m.start_p_W)}, {"yaw", Round(m.start_yaw_rad, kAngleDecimals)}};
  j["return_to_start"] = m.return_to_start;
  j["bounds"] = Json{{"min", Vec(m.bounds_min_W)}, {"max", Vec(m.bounds_max_W)}};
  if (m.reference_octomap) {
    j["reference_octomap"] =
        Json{{"file", m.reference_octomap->file},
             {"sha256", m.reference_octomap->sha256},
             {"resolution", Round(m.reference_octomap->resolution_m, kLengthDecimals)}};
  } else {
    j["reference_octomap"] = nullptr;
  }
  const MissionStats& s = m.stats;
  Json stats = Json::object();
  stats["viewpoints"] = static_cast<int>(m.viewpoints.size());
  stats["segments"] = static_cast<int>(m.segments.size());
  stats["path_length"] = Round(s.path_length_m, 3);
  stats["flight_time_estimate"] = Round(s.flight_time_s, 2);
  stats["predicted_coverage"] = Round(s.predicted_coverage, kRatioDecimals);
  stats["target_samples"] = s.target_samples;
  stats["covered_samples"] = s.covered_samples;
  stats["unreachable_samples"] = s.unreachable_samples;
  stats["viewpoints_moved"] = s.viewpoints_moved;
  stats["viewpoints_repair"] = s.viewpoints_repair;
  stats["legs_through_walls"] = s.legs_through_walls;
  Json dropped = Json::array();
  for (const auto& d : s.dropped) {
    dropped.push_back(Json{{"segment", d.segment.value()},
                           {"position", Vec(d.p_W)},
                           {"yaw", Round(d.yaw_rad, kAngleDecimals)},
                           {"reason", d.reason}});
  }
  stats["dropped"] = dropped;
  Json uncovered = Json::array();
  for (const auto& u : s.uncovered) {
    uncovered.push_back(Json{{"center", Vec(u.center_W, 2)},
                             {"samples", u.sample_count},
                             {"area", Round(u.area_m2, 3)}});
  }
  stats["uncovered"] = uncovered;
  j["stats"] = stats;
  Json segments = Json::array();
  for (const auto& seg : m.segments) {
    Json js = Json::object();
    js["id"] = seg.id.value();
    js["center"] = Vec(seg.center_W);
    js["axes"] = Json::array(
        {Vec(seg.axes_W.col(0), 6), Vec(seg.axes_W.col(1), 6), Vec(seg.axes_W.col(2), 6)});
    js["extent"] = Vec(seg.extent_m);
    js["normal"] = Vec(seg.normal_W, 6);
    js["area"] = Round(seg.area_m2, 3);
    js["samples"] = seg.sample_count;
    js["reachable_fraction"] = Round(seg.reachable_fraction, 4);
    js["inspected_side"] = "normal";
    js["opposite"] = seg.opposite ? Json(seg.opposite->value()) : Json(nullptr);
    segments.push_back(js);
  }
  j["segments"] = segments;
  Json viewpoints = Json::array();
  for (const auto& v : m.viewpoints) {
    viewpoints.push_back(
        Json{{"id", v.id.value()},
             {"segment", v.segment.value()},
             {"cluster", v.cluster.is_valid() ? Json(v.cluster.value()) : Json(nullptr)},
             {"position", Vec(v.p_W)},
             {"yaw", Round(v.yaw_rad, kAngleDecimals)},
             {"repair", v.repair}});
  }
  j["viewpoints"] = viewpoints;
  Json legs = Json::array();
  for (const auto& l : m.legs) {
    Json path = Json::array();
    for (const auto& p : l.path_W) path.push_back(Vec(p));
    legs.push_back(Json{{"from", IdOrStart(l.from, "start")},
                        {"to", IdOrStart(l.to, "start")},
                        {"length", Round(l.length_m, kLengthDecimals)},
                        {"path", path}});
  }
  j["legs"] = legs;
  return internal::PrettyDump(j);
}

Mission MissionFromJson(const std::string& text, const std::string& file) {
  // The structure first (what docs/mission.schema.json says); the conversion below can then
  // rely on every field being present and of the right type.
  const std::vector<MissionProblem> problems = CheckMissionStructure(text);
  if (!problems.empty()) {
    std::string message = problems.front().ToString();
    if (problems.size() > 1) {
      message += " (and " + std::to_string(problems.size() - 1) +
                 " more problems; 'vantage validate' lists them all)";
    }
    throw InputError(file, message);
  }
  const Json j = Json::parse(text);
  Mission m;
  const Json& prov = Need(j, "provenance", "the mission", file);
  m.provenance.input_file = prov.value("input_file", "");
  m.provenance.input_sha256 = prov.value("input_sha256", "");
  m.provenance.tool_version = prov.value("tool_version", "");
  const Json& cam = Need(j, "camera", "the mission", file);
  m.camera.horizontal_fov_rad = NeedNumber(cam, "horizontal_fov_rad", "camera", file);
  m.camera.vertical_fov_rad = NeedNumber(cam, "vertical_fov_rad", "camera", file);
  m.camera.min_range_m = NeedNumber(cam, "min_range_m", "camera", file);
  m.camera.max_range_m = NeedNumber(cam, "max_range_m", "camera", file);
  m.camera.pitch_rad = NeedNumber(cam, "pitch_rad", "camera", file);
  m.camera.max_incidence_rad = NeedNumber(cam, "max_incidence_rad", "camera", file);
  m.camera.frame_rate_hz = NeedNumber(cam, "frame_rate_hz", "camera", file);
  if (Status s = m.camera.Validate(); !s.ok()) throw InputError(file, s.message());
  const Json& lim = Need(j, "limits", "the mission", file);
  m.limits.drone_radius_m = NeedNumber(lim, "drone_radius_m", "limits", file);
  m.limits.safety_margin_m = NeedNumber(lim, "safety_margin_m", "limits", file);
  m.limits.max_speed_mps = NeedNumber(lim, "max_speed_mps", "limits", file);
  m.limits.max_accel_mps2 = NeedNumber(lim, "max_accel_mps2", "limits", file);
  m.limits.max_yaw_rate_radps = NeedNumber(lim, "max_yaw_rate_radps", "limits", file);
  m.planner_options_json = j.contains("planner_options") ? j["planner_options"].dump() : "{}";
  const Json& start = Need(j, "start", "the mission", file);
  m.start_p_W = internal::ReadVec3(Need(start, "position", "start", file), "start.position", file);
  m.start_yaw_rad = NeedNumber(start, "yaw", "start", file);
  m.return_to_start = j.value("return_to_start", false);
  const Json& bounds = Need(j, "bounds", "the mission", file);
  m.bounds_min_W = internal::ReadVec3(Need(bounds, "min", "bounds", file), "bounds.min", file);
  m.bounds_max_W = internal::ReadVec3(Need(bounds, "max", "bounds", file), "bounds.max", file);
  if (j.contains("reference_octomap") && j["reference_octomap"].is_object()) {
    const Json& o = j["reference_octomap"];
    ReferenceOctomap r;
    r.file = o.value("file", "");
    r.sha256 = o.value("sha256", "");
    r.resolution_m = NeedNumber(o, "resolution", "reference_octomap", file);
    m.reference_octomap = r;
  }
  for (const Json& js : Need(j, "segments", "the mission", file)) {
    Segment s;
    s.id = SegmentId(NeedInt(js, "id", "a segment", file));
    s.center_W = internal::ReadVec3(Need(js, "center", "a segment", file), "center", file);
    const Json& axes = Need(js, "axes", "a segment", file);
    if (!axes.is_array() || axes.size() != 3)
      throw InputError(file, "segment axes must be three vectors");
    for (int c = 0; c < 3; ++c)
      s.axes_W.col(c) = internal::ReadVec3(axes[static_cast<size_t>(c)], "axes", file);
    s.extent_m = internal::ReadVec3(Need(js, "extent", "a segment", file), "extent", file);
    s.normal_W = internal::ReadVec3(Need(js, "normal", "a segment", file), "normal", file);
    s.area_m2 = NeedNumber(js, "area", "a segment", file);
    s.sample_count = NeedInt(js, "samples", "a segment", file);
    s.reachable_fraction = js.value("reachable_fraction", 1.0);
    if (js.contains("opposite") && js["opposite"].is_number())
      s.opposite = SegmentId(static_cast<int>(js["opposite"].get<double>()));
    m.segments.push_back(s);
  }
  for (const Json& jv : Need(j, "viewpoints", "the mission", file)) {
    Viewpoint v;
    v.id = ViewpointId(NeedInt(jv, "id", "a viewpoint", file));
    v.segment = SegmentId(NeedInt(jv, "segment", "a viewpoint", file));
    if (!jv.at("cluster").is_null())
      v.cluster = ClusterId(NeedInt(jv, "cluster", "a viewpoint", file));
    v.p_W = internal::ReadVec3(Need(jv, "position", "a viewpoint", file), "position", file);
    v.yaw_rad = NeedNumber(jv, "yaw", "a viewpoint", file);
    v.repair = jv.value("repair", false);
    m.viewpoints.push_back(v);
  }
  for (const Json& jl : Need(j, "legs", "the mission", file)) {
    Leg l;
    const Json& from = Need(jl, "from", "a leg", file);
    const Json& to = Need(jl, "to", "a leg", file);
    if (from.is_number()) l.from = ViewpointId(static_cast<int>(from.get<double>()));
    if (to.is_number()) l.to = ViewpointId(static_cast<int>(to.get<double>()));
    l.length_m = NeedNumber(jl, "length", "a leg", file);
    for (const Json& p : Need(jl, "path", "a leg", file))
      l.path_W.push_back(internal::ReadVec3(p, "path", file));
    if (l.path_W.size() < 2) throw InputError(file, "a leg's path needs at least two points");
    m.legs.push_back(l);
  }
  const Json& stats = Need(j, "stats", "the mission", file);
  m.stats.path_length_m = stats.value("path_length", 0.0);
  m.stats.flight_time_s = stats.value("flight_time_estimate", 0.0);
  m.stats.predicted_coverage = stats.value("predicted_coverage", 0.0);
  m.stats.target_samples = static_cast<int>(stats.value("target_samples", 0.0));
  m.stats.covered_samples = static_cast<int>(stats.value("covered_samples", 0.0));
  m.stats.unreachable_samples = static_cast<int>(stats.value("unreachable_samples", 0.0));
  m.stats.viewpoints_moved = static_cast<int>(stats.value("viewpoints_moved", 0.0));
  m.stats.viewpoints_repair = static_cast<int>(stats.value("viewpoints_repair", 0.0));
  m.stats.legs_through_walls = static_cast<int>(stats.value("legs_through_walls", 0.0));
  for (const Json& d : stats.at("dropped")) {
    DroppedViewpoint dv;
    dv.segment = SegmentId(static_cast<int>(d.at("segment").get<double>()));
    dv.p_W = internal::ReadVec3(d.at("position"), "stats.dropped.position", file);
    dv.yaw_rad = d.at("yaw").get<double>();
    dv.reason = d.at("reason").get<std::string>();
    m.stats.dropped.push_back(dv);
  }
  for (const Json& u : stats.at("uncovered")) {
    UncoveredRegion r;
    r.center_W = internal::ReadVec3(u.at("center"), "stats.uncovered.center", file);
    r.sample_count = static_cast<int>(u.at("samples").get<double>());
    r.area_m2 = u.at("area").get<double>();
    m.stats.uncovered.push_back(r);
  }
  return m;
}

}  // namespace vantage
