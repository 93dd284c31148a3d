#include "formats/options_json.h"

#include <functional>
#include <vector>

#include "core/common/errors.h"
#include "formats/internal/json_util.h"

namespace vantage {
namespace {

using internal::Json;
using internal::Round;

// One table describes every numeric option once, for both directions.
struct NumberField {
  const char* group;  // "" for top level
  const char* key;
  std::function<double*(PlannerOptions&)> ref;
  int decimals;
};
struct IntField {
  const char* group;
  const char* key;
  std::function<int*(PlannerOptions&)> ref;
};
struct BoolField {
  const char* key;
  std::function<bool*(PlannerOptions&)> ref;
};
struct OptionalField {
  const char* key;
  std::function<std::optional<double>*(PlannerOptions&)> ref;
};

const std::vector<NumberField>& Numbers() {
  static const std::vector<NumberField> f = {
      {"camera", "horizontal_fov_rad",
       [](PlannerOptions& o) { return &o.camera.horizontal_fov_rad; }, 6},
      {"camera", "vertical_fov_rad", [](PlannerOptions& o) { return &o.camera.vertical_fov_rad; },
       6},
      {"camera", "min_range_m", [](PlannerOptions& o) { return &o.camera.min_range_m; }, 4},
      {"camera", "max_range_m", [](PlannerOptions& o) { return &o.camera.max_range_m; }, 4},
      {"camera", "pitch_rad", [](PlannerOptions& o) { return &o.camera.pitch_rad; }, 6},
      {"camera", "max_incidence_rad", [](PlannerOptions& o) { return &o.camera.max_incidence_rad; },
       6},
      {"camera", "frame_rate_hz", [](PlannerOptions& o) { return &o.camera.frame_rate_hz; }, 4},
      {"limits", "drone_radius_m", [](PlannerOptions& o) { return &o.limits.drone_radius_m; }, 4},
      {"limits", "safety_margin_m", [](PlannerOptions& o) { return &o.limits.safety_margin_m; }, 4},
      {"limits", "max_speed_mps", [](PlannerOptions& o) { return &o.limits.max_speed_mps; }, 4},
      {"limits", "max_accel_mps2", [](PlannerOptions& o) { return &o.limits.max_accel_mps2; }, 4},
      {"limits", "max_yaw_rate_radps",
       [](PlannerOptions& o) { return &o.limits.max_yaw_rate_radps; }, 6},
      {"segmentation", "smoothness_rad",
       [](PlannerOptions& o) { return &o.segmentation.smoothness_rad; }, 6},
      {"segmentation", "mesh_smoothness_rad",
       [](PlannerOptions& o) { return &o.segmentation.mesh_smoothness_rad; }, 6},
      {"segmentation", "curvature_threshold",
       [](PlannerOptions& o) { return &o.segmentation.curvature_threshold; }, 6},
      {"", "sample_spacing_m", [](PlannerOptions& o) { return &o.sample_spacing_m; }, 4},
      {"", "grid_resolution_m", [](PlannerOptions& o) { return &o.grid_resolution_m; }, 4},
      {"", "vertical_tolerance_rad", [](PlannerOptions& o) { return &o.vertical_tolerance_rad; },
       6},
      {"", "standoff_m", [](PlannerOptions& o) { return &o.standoff_m; }, 4},
      {"", "overlap", [](PlannerOptions& o) { return &o.overlap; }, 4},
      {"", "floor_clearance_m", [](PlannerOptions& o) { return &o.floor_clearance_m; }, 4},
      {"", "bounds_margin_m", [](PlannerOptions& o) { return &o.bounds_margin_m; }, 4},
      {"", "start_yaw_rad", [](PlannerOptions& o) { return &o.start_yaw_rad; }, 6},
      {"", "capture_hold_s", [](PlannerOptions& o) { return &o.capture_hold_s; }, 4},
      {"", "merge_max_distance_m", [](PlannerOptions& o) { return &o.merge_max_distance_m; }, 4},
  };
  return f;
}

const std::vector<IntField>& Ints() {
  static const std::vector<IntField> f = {
      {"segmentation", "normal_neighbours",
       [](PlannerOptions& o) { return &o.segmentation.normal_neighbours; }},
      {"segmentation", "growth_neighbours",
       [](PlannerOptions& o) { return &o.segmentation.growth_neighbours; }},
      {"segmentation", "min_segment_samples",
       [](PlannerOptions& o) { return &o.segmentation.min_segment_samples; }},
      {"", "cost_neighbours", [](PlannerOptions& o) { return &o.cost_neighbours; }},
      {"", "tsp_trials", [](PlannerOptions& o) { return &o.tsp_trials; }},
      {"", "merge_tau_initial", [](PlannerOptions& o) { return &o.merge_tau_initial; }},
      {"", "merge_tau_max", [](PlannerOptions& o) { return &o.merge_tau_max; }},
  };
  return f;
}

const std::vector<BoolField>& Bools() {
  static const std::vector<BoolField> f = {
      {"return_to_start", [](PlannerOptions& o) { return &o.return_to_start; }},
      {"tsp_baseline", [](PlannerOptions& o) { return &o.tsp_baseline; }},
      {"local_reorder", [](PlannerOptions& o) { return &o.local_reorder; }},
      {"coverage_repair", [](PlannerOptions& o) { return &o.coverage_repair; }},
      {"both_sides", [](PlannerOptions& o) { return &o.both_sides; }},
  };
  return f;
}

const std::vector<OptionalField>& Optionals() {
  static const std::vector<OptionalField> f = {
      {"altitude_min_m", [](PlannerOptions& o) { return &o.altitude_min_m; }},
      {"altitude_max_m", [](PlannerOptions& o) { return &o.altitude_max_m; }},
      {"floor_z_m", [](PlannerOptions& o) { return &o.floor_z_m; }},
      {"ceiling_z_m", [](PlannerOptions& o) { return &o.ceiling_z_m; }},
      {"fixed_step_horizontal_m", [](PlannerOptions& o) { return &o.fixed_step_horizontal_m; }},
      {"fixed_step_vertical_m", [](PlannerOptions& o) { return &o.fixed_step_vertical_m; }},
  };
  return f;
}

Json& Slot(Json& root, const char* group) {
  if (group[0] == '\0') return root;
  return root[group];
}

}  // namespace

std::string PlannerOptionsToJson(const PlannerOptions& in) {
  PlannerOptions o = in;  // the field table takes non-const references
  Json j = Json::object();
  j["camera"] = Json::object();
  j["limits"] = Json::object();
  j["segmentation"] = Json::object();
  for (const auto& f : Numbers()) Slot(j, f.group)[f.key] = Round(*f.ref(o), f.decimals);
  for (const auto& f : Ints()) Slot(j, f.group)[f.key] = *f.ref(o);
  j["targets"] = TargetSurfacesName(o.targets);
  j["cost_model"] = CostModelName(o.cost_model);
  j["tsp_seed"] = o.tsp_seed;
  for (const auto& f : Bools()) j[f.key] = *f.ref(o);
  for (const auto& f : Optionals()) {
    const auto& v = *f.ref(o);
    j[f.key] = v ? Json(Round(*v, 4)) : Json(nullptr);
  }
  j["start"] = o.start_p_W ? internal::Vec(*o.start_p_W) : Json(nullptr);
  return j.dump();
}

void ApplyPlannerOptionsJson(const std::string& json_text, const std::string& file,
                             PlannerOptions* options) {
  Json j;
  try {
    j = Json::parse(json_text);
  } catch (const std::exception& e) {
    throw InputError(file, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(file, "the config must be a JSON object");
  auto number = [&](const Json& v, const std::string& key) {
    if (!v.is_number()) throw InputError(file, "\"" + key + "\" must be a number");
    return v.get<double>();
  };
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = it.key();
    const Json& v = it.value();
    bool known = false;
    if (key == "camera" || key == "limits" || key == "segmentation") {
      if (!v.is_object()) throw InputError(file, "\"" + key + "\" must be an object");
      for (auto sub = v.begin(); sub != v.end(); ++sub) {
        bool sub_known = false;
        for (const auto& f : Numbers())
          if (key == f.group && sub.key() == f.key) {
            *f.ref(*options) = number(sub.value(), key + "." + sub.key());
            sub_known = true;
          }
        for (const auto& f : Ints())
          if (key == f.group && sub.key() == f.key) {
            if (!sub.value().is_number_integer())
              throw InputError(file, "\"" + key + "." + sub.key() + "\" must be an integer");
            *f.ref(*options) = sub.value().get<int>();
            sub_known = true;
          }
        if (!sub_known) throw InputError(file, "unknown option \"" + key + "." + sub.key() + "\"");
      }
      continue;
    }
    for (const auto& f : Numbers())
      if (f.group[0] == '\0' && key == f.key) {
        *f.ref(*options) = number(v, key);
        known = true;
      }
    for (const auto& f : Ints())
      if (f.group[0] == '\0' && key == f.key) {
        if (!v.is_number_integer()) throw InputError(file, "\"" + key + "\" must be an integer");
        *f.ref(*options) = v.get<int>();
        known = true;
      }
    for (const auto& f : Bools())
      if (key == f.key) {
        if (!v.is_boolean()) throw InputError(file, "\"" + key + "\" must be true or false");
        *f.ref(*options) = v.get<bool>();
        known = true;
      }
    for (const auto& f : Optionals())
      if (key == f.key) {
        *f.ref(*options) = v.is_null() ? std::nullopt : std::optional<double>(number(v, key));
        known = true;
      }
    if (key == "targets") {
      const std::string s = v.is_string() ? v.get<std::string>() : "";
      if (!ParseTargetSurfaces(s, &options->targets))
        throw InputError(file, "\"targets\" must be \"vertical\" or \"all\"");
      known = true;
    } else if (key == "cost_model") {
      const std::string s = v.is_string() ? v.get<std::string>() : "";
      if (!ParseCostModel(s, &options->cost_model))
        throw InputError(file, "\"cost_model\" must be \"geodesic\" or \"straight_line\"");
      known = true;
    } else if (key == "tsp_seed") {
      if (!v.is_number_unsigned())
        throw InputError(file, "\"tsp_seed\" must be a non-negative integer");
      options->tsp_seed = v.get<uint64_t>();
      known = true;
    } else if (key == "start") {
      options->start_p_W =
          v.is_null() ? std::nullopt
                      : std::optional<Eigen::Vector3d>(internal::ReadVec3(v, "start", file));
      known = true;
    }
    if (!known) throw InputError(file, "unknown option \"" + key + "\"; see vantage plan --help");
  }
}

}  // namespace vantage
