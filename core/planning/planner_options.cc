#include "core/planning/planner_options.h"

#include <cmath>
#include <cstddef>
#include <string>

#include "core/common/angles.h"
#include "core/common/enum_names.h"

namespace vantage {

namespace {

constexpr TargetSurfaces kAllTargetSurfaces[] = {TargetSurfaces::kVertical, TargetSurfaces::kAll};
constexpr CostModel kAllCostModels[] = {CostModel::kGeodesic, CostModel::kStraightLine};

}  // namespace

const char* TargetSurfacesName(TargetSurfaces targets) {
  return targets == TargetSurfaces::kAll ? "all" : "vertical";
}

bool ParseTargetSurfaces(const std::string& name, TargetSurfaces* targets) {
  return ParseByName(name, kAllTargetSurfaces, TargetSurfacesName, targets);
}

std::string TargetSurfacesNames() { return JoinNames(kAllTargetSurfaces, TargetSurfacesName); }

const char* CostModelName(CostModel model) {
  return model == CostModel::kStraightLine ? "straight_line" : "geodesic";
}

bool ParseCostModel(const std::string& name, CostModel* model) {
  return ParseByName(name, kAllCostModels, CostModelName, model);
}

std::string CostModelNames() { return JoinNames(kAllCostModels, CostModelName); }

PlannerOptions PlannerOptions::PaperBaseline() {
  PlannerOptions o;
  o.cost_model = CostModel::kStraightLine;
  o.fixed_step_horizontal_m = 0.5;
  o.fixed_step_vertical_m = 2.0;
  o.both_sides = true;
  o.coverage_repair = false;
  o.segmentation.normal_neighbours = 30;
  o.segmentation.growth_neighbours = 100;
  o.segmentation.smoothness_rad = 2.0 * kPi / 180.0;
  o.segmentation.curvature_threshold = 1.0;
  o.segmentation.mesh_smoothness_rad = 2.0 * kPi / 180.0;
  return o;
}

Status PlannerOptions::Validate() const {
  if (Status s = camera.Validate(); !s.ok()) return s;
  auto bad = [](const std::string& field, const std::string& rule) {
    return Status::InvalidArgument(field + " " + rule);
  };
  auto finite = [](double v) { return std::isfinite(v); };
  if (!(limits.drone_radius_m > 0 && finite(limits.drone_radius_m)))
    return bad("limits.drone_radius_m", "must be > 0");
  if (!(limits.safety_margin_m >= 0 && finite(limits.safety_margin_m)))
    return bad("limits.safety_margin_m", "must be >= 0");
  if (!(limits.max_speed_mps > 0)) return bad("limits.max_speed_mps", "must be > 0");
  if (!(limits.max_accel_mps2 > 0)) return bad("limits.max_accel_mps2", "must be > 0");
  if (!(limits.max_yaw_rate_radps > 0)) return bad("limits.max_yaw_rate_radps", "must be > 0");
  if (!(sample_spacing_m >= 0.005 && sample_spacing_m <= 2.0))
    return bad("sample_spacing_m", "must be in [0.005, 2] m");
  if (!(grid_resolution_m >= 0.02 && grid_resolution_m <= 2.0))
    return bad("grid_resolution_m", "must be in [0.02, 2] m");
  if (!(vertical_tolerance_rad > 0 && vertical_tolerance_rad < 1.5707963267948966))
    return bad("vertical_tolerance_rad", "must be in (0, pi/2)");
  if (!(standoff_m > 0 && finite(standoff_m))) return bad("standoff_m", "must be > 0");
  if (standoff_m < camera.min_range_m || standoff_m > camera.max_range_m)
    return bad("standoff_m", "must lie between camera.min_range_m and camera.max_range_m");
  if (!(overlap >= 0 && overlap < 0.95)) return bad("overlap", "must be in [0, 0.95)");
  if (altitude_min_m && altitude_max_m && !(*altitude_min_m < *altitude_max_m))
    return bad("altitude_min_m", "must be below altitude_max_m");
  if (floor_z_m && ceiling_z_m && !(*floor_z_m < *ceiling_z_m))
    return bad("floor_z_m", "must be below ceiling_z_m");
  // Upper bounds keep a config typo from asking for hours of work or gigabytes of grid.
  if (!(bounds_margin_m >= 0 && bounds_margin_m <= 100))
    return bad("bounds_margin_m", "must be in [0, 100] m");
  if (!(floor_clearance_m >= 0)) return bad("floor_clearance_m", "must be >= 0");
  if (start_p_W && !start_p_W->allFinite()) return bad("start", "must be finite");
  if (!finite(start_yaw_rad)) return bad("start_yaw_rad", "must be finite (--start-yaw-deg)");
  if (!(cost_neighbours >= 2 && cost_neighbours <= 1000))
    return bad("cost_neighbours", "must be in [2, 1000]");
  if (!(capture_hold_s >= 0 && capture_hold_s <= 3600))
    return bad("capture_hold_s", "must be in [0, 3600] s");
  if (!(tsp_trials >= 1 && tsp_trials <= 100000))
    return bad("tsp_trials", "must be in [1, 100000]");
  if (!(merge_tau_initial >= 1)) return bad("merge_tau_initial", "must be >= 1");
  if (!(merge_tau_max >= merge_tau_initial && merge_tau_max <= 1000))
    return bad("merge_tau_max", "must be in [merge_tau_initial, 1000]");
  if (!(merge_max_distance_m > 0 && merge_max_distance_m <= 1000))
    return bad("merge_max_distance_m", "must be in (0, 1000] m");
  if (fixed_step_horizontal_m && !(*fixed_step_horizontal_m > 0))
    return bad("fixed_step_horizontal_m", "must be > 0");
  if (fixed_step_vertical_m && !(*fixed_step_vertical_m > 0))
    return bad("fixed_step_vertical_m", "must be > 0");
  if (!(segmentation.normal_neighbours >= 3 && segmentation.normal_neighbours <= 1000))
    return bad("segmentation.normal_neighbours", "must be in [3, 1000]");
  if (!(segmentation.growth_neighbours >= 3 && segmentation.growth_neighbours <= 1000))
    return bad("segmentation.growth_neighbours", "must be in [3, 1000]");
  if (!(segmentation.smoothness_rad > 0)) return bad("segmentation.smoothness_rad", "must be > 0");
  if (!(segmentation.mesh_smoothness_rad > 0))
    return bad("segmentation.mesh_smoothness_rad", "must be > 0");
  if (!(segmentation.curvature_threshold > 0))
    return bad("segmentation.curvature_threshold", "must be > 0");
  if (!(segmentation.min_segment_samples >= 1))
    return bad("segmentation.min_segment_samples", "must be >= 1");
  return Status::Ok();
}

}  // namespace vantage
