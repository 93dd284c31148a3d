#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "core/common/camera.h"
#include "core/common/mission.h"
#include "core/common/status.h"

namespace vantage {

/// Which reference surfaces become inspection targets.
enum class TargetSurfaces {
  kVertical,  ///< Walls: normals within `vertical_tolerance_rad` of horizontal (default).
  kAll,       ///< Every surface, floors and ceilings too (use with a pitched camera).
};

/// How the cost between two viewpoints is computed.
enum class CostModel {
  kGeodesic,      ///< Shortest collision-free path through the inflated free space (default).
  kStraightLine,  ///< Euclidean distance, walls ignored (the paper prototype's baseline).
};

/// The names used by config files, missions and the command line alike: "vertical", "all";
/// "geodesic", "straight_line". The parsers return false for any other name (the CLI also
/// takes "straight", its name before 0.2, for "straight_line").
const char* TargetSurfacesName(TargetSurfaces targets);
bool ParseTargetSurfaces(const std::string& name, TargetSurfaces* targets);
const char* CostModelName(CostModel model);
bool ParseCostModel(const std::string& name, CostModel* model);
/// "geodesic | straight_line", for help texts and error messages.
std::string CostModelNames();
std::string TargetSurfacesNames();

/// Region-growing parameters. Clouds and OctoMaps use PCL RegionGrowing on estimated normals
/// and curvature; meshes grow over exact face normals. See docs/planner.md for the tuning.
struct SegmentationOptions {
  /// Neighbours used to estimate normals of point clouds. Default 30.
  int normal_neighbours = 30;
  /// Neighbours examined while growing a region. Default 16.
  int growth_neighbours = 16;
  /// Clouds: largest angle between neighbouring normals inside one segment, radians.
  /// Default 20 deg (scanned walls carry a few centimetres of noise).
  double smoothness_rad = 0.3490658503988659;
  /// Clouds: curvature above which a point does not seed further growth. Default 1.0 (off:
  /// the curvature of a noisy scan says more about the noise than about the shape).
  double curvature_threshold = 1.0;
  /// Meshes: largest angle between the normals of neighbouring faces inside one segment,
  /// radians. Default 4 deg (keeps walls meeting at a corner, and the facets of a coarse
  /// curved surface, apart).
  double mesh_smoothness_rad = 0.06981317007977318;
  /// Segments with fewer samples are merged into the "small patches" pool, which still gets
  /// coverage repair viewpoints. Default 20.
  int min_segment_samples = 20;
};

/// Everything `vantage plan` can be told. Defaults suit an indoor floor plan.
struct PlannerOptions {
  CameraModel camera;
  VehicleLimits limits;
  SegmentationOptions segmentation;

  /// Spacing of surface samples on meshes and voxel size for clouds, metres. Default 0.1 m.
  double sample_spacing_m = 0.1;
  /// Resolution of the free-space grid used for clearance, paths and costs, metres.
  /// Default 0.2 m.
  double grid_resolution_m = 0.2;
  TargetSurfaces targets = TargetSurfaces::kVertical;
  /// Tolerance for "vertical" surfaces: |normal_z| <= sin(tolerance). Default 30 deg.
  double vertical_tolerance_rad = 0.5235987755982988;

  /// Nominal distance from viewpoint to surface, metres. Default 1.5 m.
  double standoff_m = 1.5;
  /// Fraction of the camera footprint shared by neighbouring viewpoints. Default 0.2.
  double overlap = 0.2;
  /// Altitude band for viewpoints and legs. Unset: floor + `floor_clearance_m` to the top of
  /// the map less the vehicle clearance. The floor is the lowest point of the map unless
  /// `floor_z_m` is set; the ceiling is the highest unless `ceiling_z_m` is set.
  std::optional<double> altitude_min_m;
  std::optional<double> altitude_max_m;
  std::optional<double> floor_z_m;
  std::optional<double> ceiling_z_m;
  /// Horizontal padding of the flight volume around the map's bounding box, metres. 0 for
  /// indoor maps (the outer faces of perimeter walls are then not reachable); set it for
  /// free-standing structures seen from outside. Default 0.
  double bounds_margin_m = 0.0;
  /// Height above the floor below which the vehicle does not fly, metres. Default 0.5 m.
  double floor_clearance_m = 0.5;

  /// Take-off position. Unset: the free cell nearest the centre of the map in the largest
  /// free region.
  std::optional<Eigen::Vector3d> start_p_W;
  double start_yaw_rad = 0.0;
  /// Whether the mission ends with a leg back to the start. Default false (open path).
  bool return_to_start = false;

  CostModel cost_model = CostModel::kGeodesic;
  /// Viewpoints whose path costs are computed exactly from each viewpoint; the rest follow
  /// through the viewpoint graph. Default 10.
  int cost_neighbours = 10;
  /// Time each viewpoint is held for capture, seconds (flight time estimate). Default 1 s.
  double capture_hold_s = 1.0;

  /// TSP: trials of the iterated local search, and its seed. Deterministic. Defaults 200, 1.
  int tsp_trials = 200;
  uint64_t tsp_seed = 1;
  /// Use the plain 2-opt + Or-opt baseline instead of the LK-style solver. Default false.
  bool tsp_baseline = false;

  /// MergeOutlier thresholds (Alg. 1): tau runs from `merge_tau_initial` to `merge_tau_max`.
  /// Defaults 1 and 3.
  int merge_tau_initial = 1;
  int merge_tau_max = 3;
  /// An outlier cluster moves only to a same-segment cluster within this distance, metres.
  /// Default 6 m.
  double merge_max_distance_m = 6.0;
  bool local_reorder = true;

  /// Add viewpoints for target samples that no viewpoint sees. Default true.
  bool coverage_repair = true;
  /// Generate viewpoints for both sides of every segment, ignoring reachability (baseline).
  bool both_sides = false;
  /// Fixed viewpoint steps instead of footprint-derived ones (baseline): horizontal and
  /// vertical step, metres. Unset by default.
  std::optional<double> fixed_step_horizontal_m;
  std::optional<double> fixed_step_vertical_m;

  /// The paper-prototype baseline: straight-line costs, fixed 0.5 m / 2 m steps, both sides,
  /// no repair.
  static PlannerOptions PaperBaseline();

  /// OK, or names the first broken field.
  Status Validate() const;
};

}  // namespace vantage
