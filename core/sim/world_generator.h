#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/common/status.h"
#include "core/geometry/triangle_mesh.h"
#include "core/sim/scenario.h"

namespace vantage {

/// What `vantage scenario generate` draws (docs/world-generator.md).
enum class WorldKind {
  kOffice,  ///< Rooms on one or both sides of one or two corridors, doors, closed boxes as walls.
  kTunnel,  ///< A straight or curved tunnel, closed at both ends, inner surface only.
  kHall,    ///< A walled hall with rows of square or round columns.
};

/// "office", "tunnel" or "hall".
const char* WorldKindName(WorldKind kind);
/// The kind named `name` (as WorldKindName), or nullopt.
std::optional<WorldKind> WorldKindFromName(const std::string& name);

/// Settings of the world generator. The drawn ranges themselves are fixed and documented in
/// docs/world-generator.md; these options pick the case and override a few draws.
struct WorldGeneratorOptions {
  WorldKind kind = WorldKind::kOffice;
  /// The case: the same (kind, seed, overrides) gives the same world, byte for byte. Default 1.
  uint64_t seed = 1;
  /// Number of unforeseen boxes, 0..8; unset (default) draws it uniformly from 0..8.
  std::optional<int> boxes;
  /// Number of people, 0..10; unset (default) draws it uniformly from 0..10.
  std::optional<int> people;
  /// The main size [m]: the office's length along x (15..40), the tunnel's axis length (15..60)
  /// or the hall's length along x (12..40). Unset (default) draws it.
  std::optional<double> size_m;
  /// Draws tried before giving up: each failed sanity check redraws the whole case from the
  /// next sub-seed. Default 64.
  int max_attempts = 64;
  /// Radius of the drone's body [m] for the sanity checks. Default 0.3 m (VehicleLimits).
  double drone_radius_m = 0.3;
  /// Clearance beyond the drone's radius from every wall and box at the start [m]. Default 0.3.
  double start_wall_margin_m = 0.3;
  /// Clearance beyond the drone's radius between the start and every person's box, at all
  /// times [m]. Default 0.7 m.
  double start_person_margin_m = 0.7;
  /// Clearance the drone keeps from walls to reach a place (radius 0.3 m + safety margin
  /// 0.2 m, the planner's default): every region must stay reachable at it with the boxes in
  /// place, and a box in the doorway of a room with one door leaves twice this. Default 0.5 m.
  double reach_clearance_m = 0.5;
  /// Narrowest passage a box may leave in a corridor, a tunnel or a hall [m]. Default 1.2 m.
  double min_passage_m = 1.2;
  /// Spacing of the samples along every person's path, checked against walls and boxes [m].
  /// Default 0.025 m.
  double path_step_m = 0.025;
  /// Cell of the 2-D flood fill that checks that the drone reaches every region [m]. Default 0.1.
  double grid_cell_m = 0.1;

  /// OK, or names the first broken field.
  Status Validate() const;
};

/// One drawn parameter of a generated world, for world.json and the mesh header: a name and a
/// value, both as text (numbers with fixed decimals).
struct WorldParameter {
  std::string name;
  std::string value;
};

/// The horizontal layout of a generated world at person and drone height, which the sanity
/// checks use: every wall and column is a vertical solid from the floor to above 2 m.
struct FloorPlan {
  /// A rectangle turned by yaw_rad about +z: centre [m, W] and half side lengths [m].
  struct Rect {
    Eigen::Vector2d center_W = Eigen::Vector2d::Zero();
    Eigen::Vector2d half_m = Eigen::Vector2d::Zero();
    double yaw_rad = 0.0;
  };
  struct Circle {
    Eigen::Vector2d center_W = Eigen::Vector2d::Zero();
    double radius_m = 0.0;
  };
  /// An area the drone must reach (a room, a corridor, the tunnel, the hall): an axis-aligned
  /// rectangle, and the narrowest passage boxes may leave inside it [m] (0: only reachability).
  struct Region {
    std::string name;
    Eigen::Vector2d min_W = Eigen::Vector2d::Zero();
    Eigen::Vector2d max_W = Eigen::Vector2d::Zero();
    double min_passage_m = 0.0;
  };
  /// Walls and square columns.
  std::vector<Rect> walls;
  /// Round columns.
  std::vector<Circle> columns;
  /// A tunnel: the free space is within tunnel_half_width_m of this polyline (floor level,
  /// [m, W]), between its end points. Empty for offices and halls.
  std::vector<Eigen::Vector2d> tunnel_axis_W;
  double tunnel_half_width_m = 0.0;
  std::vector<Region> regions;
  /// Bounds of the layout [m, W].
  Eigen::Vector2d min_W = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_W = Eigen::Vector2d::Zero();
};

/// A generated case: the reference mesh, the scenario (its reference_map is "map.ply") and a
/// description of what was drawn.
struct GeneratedWorld {
  WorldKind kind = WorldKind::kOffice;
  uint64_t seed = 1;
  /// Sub-seed draws used: 1 when the first draw passed every sanity check.
  int attempts = 0;
  TriangleMesh mesh;
  /// Comment lines for the mesh file header.
  std::vector<std::string> mesh_comments;
  Scenario scenario;
  FloorPlan plan;
  /// What was drawn, in a fixed order (kind-specific sizes, counts, per-person behaviours).
  std::vector<WorldParameter> parameters;
  /// Bounding box of the mesh [m, W].
  Eigen::Vector3d min_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_W = Eigen::Vector3d::Zero();
};

/// What the sanity checks measured on a generated world (also used by the tests).
struct WorldSanity {
  /// Smallest distance from the start to a wall or box, and to any person's box at any time
  /// (sampled along the paths), horizontally [m].
  double start_wall_clearance_m = 0.0;
  double start_person_clearance_m = 0.0;
  /// Smallest horizontal clearance between a person's footprint (the circle around its square)
  /// and a wall or box along all paths [m]; negative means a person walks into something.
  double person_clearance_m = 0.0;
  /// Smallest distance between a box and a wall [m]; negative means they overlap.
  double box_wall_clearance_m = 0.0;
  /// Regions (rooms, corridors, the tunnel, the hall) the drone cannot reach from the start
  /// with the boxes in place, and free area cut off from the start by boxes [m^2].
  int unreachable_regions = 0;
  double cut_off_area_m2 = 0.0;
  /// Regions in total.
  int regions = 0;
  /// Empty when every check passes, else the first failed check.
  std::string failure;
};

/// Draws the case of `options` and checks it (WorldSanity); redraws from the next sub-seed when a
/// check fails. Returns InvalidArgument for broken options, or FailedPrecondition naming the last
/// failed check after max_attempts draws.
Status GenerateWorld(const WorldGeneratorOptions& options, GeneratedWorld* world);

/// The sanity checks of GenerateWorld on a finished world (exposed for the tests).
WorldSanity CheckGeneratedWorld(const GeneratedWorld& world, const WorldGeneratorOptions& options);

/// The same world without unforeseen boxes and people (the static baseline flight): name gets
/// the suffix "-static".
Scenario StaticScenario(const Scenario& scenario);

}  // namespace vantage
