#pragma once

#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/common/status.h"

namespace vantage {

/// A box that may be rotated about +z. World frame, metres, radians.
struct OrientedBox {
  /// Centre of the box [m, W]. A box standing on the floor has center_W.z() = size_m.z() / 2.
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  /// Full side lengths along the box's own x, y, z axes [m].
  Eigen::Vector3d size_m = Eigen::Vector3d::Ones();
  /// Rotation of the box frame about +z, counter-clockwise from +x [rad].
  double yaw_rad = 0.0;
};

/// A box standing with its base centre on a waypoint path, walking at constant speed. It starts
/// at waypoints_W[0] at t = 0. With `loop` false it walks back and forth (w0 -> ... -> wn ->
/// ... -> w0 -> ...); with `loop` true it cycles (w0 -> ... -> wn -> w0 -> ...). The box stays
/// axis-aligned (the simulated persons are square in plan, so their heading does not matter).
/// With `dwell_s` it stops at the waypoints: at t = 0 it stands at w0 for dwell_s[0], and on
/// every arrival at w_k (in either direction) it stands for dwell_s[k] before walking on.
struct MovingBox {
  /// Full side lengths [m].
  Eigen::Vector3d size_m = Eigen::Vector3d(0.5, 0.5, 1.8);
  /// Walking speed along the path [m/s]. Must be >= 0.
  double speed_mps = 0.5;
  /// Base-centre waypoints [m, W]; at least one.
  std::vector<Eigen::Vector3d> waypoints_W;
  bool loop = false;
  /// Standing time at each waypoint [s]: empty (default) for no stops, else one entry >= 0 per
  /// waypoint. With fewer than two distinct waypoints or zero speed the box stands at w0 anyway.
  std::vector<double> dwell_s;
};

/// Whether `box` stops anywhere (a positive dwell_s entry).
bool MovingBoxDwells(const MovingBox& box);

/// Base centre [m, W] of `box` at time `t_s`; with fewer than two distinct waypoints or zero speed
/// the box stands still at waypoints_W[0].
Eigen::Vector3d MovingBoxBaseAt(const MovingBox& box, double t_s);
/// Velocity [m/s, W] of `box` at time `t_s` (the velocity of the leg it is on; zero while it
/// stands at a waypoint).
Eigen::Vector3d MovingBoxVelocityAt(const MovingBox& box, double t_s);
/// Centre of the box volume (base centre raised by half the height) [m, W].
Eigen::Vector3d MovingBoxCenterAt(const MovingBox& box, double t_s);

/// What a ray or a distance query found.
enum class WorldObject {
  kNone,
  kReferenceMap,  ///< A triangle of the reference map (or of a voxel of a cloud / octomap).
  kStaticBox,     ///< An unforeseen static obstacle.
  kMovingBox,     ///< A moving obstacle.
  kFloor,         ///< The plane z = 0.
  kCeiling,       ///< The plane z = ceiling.
};

/// "none", "reference_map", "static_box", "moving_box", "floor" or "ceiling".
const char* WorldObjectName(WorldObject object);

/// Which parts of the world a query looks at. Bit flags.
enum WorldLayer : unsigned {
  kLayerReferenceMap = 1u << 0,
  kLayerStaticBoxes = 1u << 1,
  kLayerMovingBoxes = 1u << 2,
  kLayerFloorCeiling = 1u << 3,
  kLayerAll = 0xFu,
  /// What the planner knew: the reference map, the floor and the ceiling.
  kLayerReference = kLayerReferenceMap | kLayerFloorCeiling,
};

struct WorldRayHit {
  /// Distance along the (unit) ray direction to the first hit [m].
  double distance_m = 0.0;
  WorldObject object = WorldObject::kNone;
  /// Triangle index (reference map), box index (static or moving), or -1 (floor, ceiling).
  int index = -1;
};

struct WorldDistance {
  /// Euclidean distance to the nearest surface [m]; 0 inside a static or moving box or below the
  /// floor / above the ceiling.
  double distance_m = 0.0;
  WorldObject object = WorldObject::kNone;
  int index = -1;
};

/// Everything the simulated world is made of.
struct WorldDescription {
  /// Reference map triangles: vertices [m, W] and vertex indices.
  std::vector<Eigen::Vector3d> vertices_W;
  std::vector<Eigen::Vector3i> triangles;
  /// For clouds and occupancy maps: centres [m, W] of occupied voxels of edge voxel_size_m. Each
  /// becomes a small box; only faces not shared with a neighbouring voxel become triangles.
  std::vector<Eigen::Vector3d> voxel_centers_W;
  /// Edge of the voxels above [m]; must be > 0 when voxel_centers_W is not empty. Default 0.1 m.
  double voxel_size_m = 0.1;
  std::vector<OrientedBox> static_boxes;
  std::vector<MovingBox> moving_boxes;
  /// Floor plane z = 0 present. Default true.
  bool floor = true;
  /// Ceiling height [m]. nullopt (default) puts it at the top of the reference map; use
  /// `open_sky` for none.
  std::optional<double> ceiling_z_m;
  /// No ceiling at all. Default false.
  bool open_sky = false;

  /// OK, or names the first broken field (indices out of range, non-finite numbers, negative
  /// sizes, a moving box without waypoints, ...).
  Status Validate() const;
};

/// The simulator's world: reference map triangles, a few boxes tested one by one, a floor and a
/// ceiling. Rays against the map triangles are cast with Embree (single-precision traversal; every
/// candidate triangle is confirmed and its distance computed in double precision, see
/// docs/simulator.md); distance queries and the reference caster use a bounding volume hierarchy
/// that this class builds itself (Eigen only). Read-only after Build (but for the Add functions),
/// so queries may run concurrently.
class World {
 public:
  World() = default;

  /// Builds the world; returns the description's validation error when it is broken.
  static Status Build(const WorldDescription& description, World* world);

  /// Adds an obstacle to a built world, checked as Build checks it (the simulator's fault
  /// injection puts a door or a person into its own copy of the world mid-flight). The new
  /// box gets the next index of its kind. Not safe while another thread queries this world.
  Status AddStaticBox(const OrientedBox& box);
  Status AddMovingBox(const MovingBox& box);

  /// First hit of the ray origin_W + s * direction_W, 0 < s <= max_range_m, at time t_s, on the
  /// selected layers. `direction_W` need not be unit length (it is normalised).
  std::optional<WorldRayHit> CastRay(const Eigen::Vector3d& origin_W,
                                     const Eigen::Vector3d& direction_W, double max_range_m,
                                     double t_s, unsigned layers = kLayerAll) const;

  /// CastRay for `count` rays from one origin at one time: hits[i] is exactly
  /// CastRay(origin_W, directions_W[i], max_range_m, t_s, layers). Faster than single calls: the
  /// moving boxes are placed once and the origin is moved into every box frame once per call.
  /// Both arrays hold `count` entries.
  void CastRays(const Eigen::Vector3d& origin_W, const Eigen::Vector3d* directions_W, int count,
                double max_range_m, double t_s, unsigned layers,
                std::optional<WorldRayHit>* hits) const;
  /// The same for a whole vector; `hits` is resized to directions_W.size().
  void CastRays(const Eigen::Vector3d& origin_W, const std::vector<Eigen::Vector3d>& directions_W,
                double max_range_m, double t_s, unsigned layers,
                std::vector<std::optional<WorldRayHit>>* hits) const;
  /// CastRays with the reference caster: the map triangles through this class's own
  /// double-precision BVH instead of Embree. Kept to check the Embree caster against (its hits
  /// agree within float rounding, docs/simulator.md); the simulator does not use it.
  void CastRaysReference(const Eigen::Vector3d& origin_W, const Eigen::Vector3d* directions_W,
                         int count, double max_range_m, double t_s, unsigned layers,
                         std::optional<WorldRayHit>* hits) const;

  /// True when nothing on the selected layers lies strictly between a_W and b_W, leaving out
  /// `end_tolerance_m` at both ends (so that a surface point itself does not block its ray).
  bool SegmentIsFree(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W, double t_s,
                     unsigned layers = kLayerAll, double end_tolerance_m = 1e-3) const;

  /// Distance from p_W to the nearest surface of the selected layers at time t_s.
  WorldDistance Distance(const Eigen::Vector3d& p_W, double t_s, unsigned layers = kLayerAll) const;

  /// Triangles of the reference map (voxels already expanded to faces).
  const std::vector<Eigen::Vector3d>& vertices_W() const { return vertices_W_; }
  const std::vector<Eigen::Vector3i>& triangles() const { return triangles_; }
  const std::vector<OrientedBox>& static_boxes() const { return static_boxes_; }
  const std::vector<MovingBox>& moving_boxes() const { return moving_boxes_; }
  /// Axis-aligned bounds of the reference map [m, W].
  const Eigen::Vector3d& map_min_W() const { return map_min_W_; }
  const Eigen::Vector3d& map_max_W() const { return map_max_W_; }
  bool has_floor() const { return floor_; }
  /// The ceiling height [m], or nullopt for an open sky.
  std::optional<double> ceiling_z_m() const { return ceiling_z_m_; }
  int bvh_node_count() const { return static_cast<int>(nodes_.size()); }

 private:
  struct Node {
    Eigen::Vector3d lo = Eigen::Vector3d::Zero();
    Eigen::Vector3d hi = Eigen::Vector3d::Zero();
    int first = 0;  ///< Leaf: first index into order_; inner: index of the right child.
    int count = 0;  ///< Leaf: number of triangles; 0 for an inner node (left child is next).
  };
  /// A box with its rotation evaluated: centre [m, W], half sizes [m], cos and sin of the yaw.
  struct BoxFrame {
    Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
    Eigen::Vector3d half_m = Eigen::Vector3d::Zero();
    double cos_yaw = 1.0;
    double sin_yaw = 0.0;
  };
  /// A ray origin in a box frame, and whether it lies inside the box; and, for a quick miss
  /// test, the vector from the origin to the box centre [m, W], its squared length and the
  /// squared radius of a sphere safely around the box.
  struct BoxOrigin {
    Eigen::Vector3d o = Eigen::Vector3d::Zero();
    bool inside = false;
    Eigen::Vector3d to_center_W = Eigen::Vector3d::Zero();
    double to_center_sq = 0.0;
    double radius_sq = 0.0;
  };
  /// Where the moving boxes are at one time, and a ray origin in every box frame. Arrays may be
  /// null: the ray caster then evaluates them per ray. `reference` selects the own BVH for the
  /// map instead of Embree.
  struct RaySetup {
    double t_s = 0.0;
    bool reference = false;
    const BoxOrigin* static_origins = nullptr;
    const BoxFrame* moving_frames = nullptr;
    const BoxOrigin* moving_origins = nullptr;
  };
  void AppendStaticBox(const OrientedBox& box);
  void AppendMovingBox(const MovingBox& box);
  int BuildNode(int begin, int end, std::vector<Eigen::Vector3d>& centroids, int depth);
  /// Puts the map triangles into embree_ (after the own BVH is built).
  Status BuildEmbree();
  /// Map triangles nearer than *best_s; `prune_s` (>= *best_s) bounds the box tests until the
  /// first triangle is accepted.
  void RayMap(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double prune_s, double* best_s,
              int* best_tri) const;
  /// CastRay after the normalisation, for a unit direction d.
  bool CastUnitRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range_m,
                   unsigned layers, const RaySetup& setup, WorldRayHit* hit) const;
  /// The boxes, floor and ceiling part of CastUnitRay: *best_s starts at the range and ends at
  /// the nearest of their hits, which goes to *hit; returns whether there was one.
  bool CastUnitRayAnalytic(const Eigen::Vector3d& o, const Eigen::Vector3d& d, unsigned layers,
                           const RaySetup& setup, double* best_s, WorldRayHit* hit) const;
  /// The map part of CastUnitRay with the own BVH: replaces *hit with a map triangle strictly
  /// nearer than best_s; `found` tells whether *hit holds an analytic hit.
  bool ReferenceMapHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double best_s,
                       bool found, WorldRayHit* hit) const;
  /// CastRays after the set-up, with the map through Embree or (setup.reference) the own BVH.
  void CastRaysWith(const Eigen::Vector3d& origin_W, const Eigen::Vector3d* directions_W, int count,
                    double max_range_m, unsigned layers, const RaySetup& setup,
                    std::optional<WorldRayHit>* hits) const;
  /// Places the moving boxes at setup->t_s and moves origin_W into every box frame; the arrays
  /// hold what setup points to.
  void PrepareRays(const Eigen::Vector3d& origin_W, unsigned layers, RaySetup* setup,
                   std::vector<BoxOrigin>* static_origins, std::vector<BoxFrame>* moving_frames,
                   std::vector<BoxOrigin>* moving_origins) const;
  BoxFrame MovingFrameAt(int i, double t_s) const;
  static BoxFrame FrameOf(const OrientedBox& box);
  static BoxOrigin OriginInBox(const BoxFrame& box, const Eigen::Vector3d& p_W);
  /// Entry distance of the unit ray into the box, 0 from inside, +inf for a miss or beyond s_max.
  static double RayBox(const BoxFrame& box, const BoxOrigin& origin, const Eigen::Vector3d& d_W,
                       double s_max);
  static double DistanceToFrame(const BoxFrame& box, const Eigen::Vector3d& p_W);
  void NearestMap(const Eigen::Vector3d& p, double* best_sq, int* best_tri) const;

  std::vector<Eigen::Vector3d> vertices_W_;
  std::vector<Eigen::Vector3i> triangles_;
  std::vector<int> order_;
  /// Per triangle in BVH order (leaf-contiguous): first corner and the two edges from it.
  struct PackedTriangle {
    Eigen::Vector3d a, e1, e2;
  };
  std::vector<PackedTriangle> packed_;
  std::vector<Node> nodes_;
  std::vector<OrientedBox> static_boxes_;
  std::vector<BoxFrame> static_frames_;
  std::vector<MovingBox> moving_boxes_;
  /// Per moving box: its leg lengths (see MovingBoxBaseAt) and their sum [m].
  std::vector<std::vector<double>> moving_leg_lengths_m_;
  std::vector<double> moving_path_length_m_;
  Eigen::Vector3d map_min_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d map_max_W_ = Eigen::Vector3d::Zero();
  bool floor_ = true;
  std::optional<double> ceiling_z_m_;
  /// The map triangles in an Embree scene (defined in world.cc; null without triangles). Shared
  /// by copies of the world: it is immutable after Build.
  struct EmbreeScene;
  std::shared_ptr<const EmbreeScene> embree_;
};

/// Distance from p_W to the box surface, 0 inside [m].
double DistanceToBox(const OrientedBox& box, const Eigen::Vector3d& p_W);

}  // namespace vantage
