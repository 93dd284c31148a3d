#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/camera.h"
#include "core/common/typed_id.h"

namespace vantage {

/// Limits of the vehicle that the planner assumed. The onboard runtime reads them back.
struct VehicleLimits {
  /// Radius of a sphere that encloses the vehicle with propellers, metres. Default 0.3 m.
  double drone_radius_m = 0.3;
  /// Extra clearance kept from every known surface beyond the radius, metres. Default 0.2 m.
  double safety_margin_m = 0.2;
  /// Cruise speed used for time estimates, m/s. Default 1.0 m/s.
  double max_speed_mps = 1.0;
  /// Acceleration limit, m/s^2. Default 1.0 m/s^2.
  double max_accel_mps2 = 1.0;
  /// Yaw rate limit, rad/s. Default 60 deg/s.
  double max_yaw_rate_radps = 1.0471975511965976;

  double clearance_m() const { return drone_radius_m + safety_margin_m; }
};

/// A planar-ish surface patch found by region growing. Axes are columns of `axes_W`:
/// col 0 is the principal (longest) in-surface direction, col 1 the other in-surface
/// direction, col 2 the normal. `normal_W` points from the surface into the free space from
/// which it is inspected.
struct Segment {
  SegmentId id;
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes_W = Eigen::Matrix3d::Identity();
  /// Full extent along each column of axes_W, metres.
  Eigen::Vector3d extent_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitX();
  double area_m2 = 0.0;
  int sample_count = 0;
  /// Fraction of the segment's samples whose inspected side opens onto free space reachable
  /// from the start.
  double reachable_fraction = 0.0;
  /// When both faces of a thin patch (for example a wall sampled as a single cloud layer)
  /// face reachable space, each face is its own segment and names the other here.
  std::optional<SegmentId> opposite;
};

struct Viewpoint {
  ViewpointId id;
  SegmentId segment;
  ClusterId cluster;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  /// Heading of the camera, radians, counter-clockwise from +x (east), in (-pi, pi].
  double yaw_rad = 0.0;
  /// True when this viewpoint was added by the coverage repair pass.
  bool repair = false;
};

/// A collision-free polyline between two consecutive poses of the mission. `from` is invalid
/// for the first leg, which starts at the mission's start pose; `to` is invalid for the
/// final leg home when the mission returns to start.
struct Leg {
  ViewpointId from;
  ViewpointId to;
  std::vector<Eigen::Vector3d> path_W;
  double length_m = 0.0;
};

struct DroppedViewpoint {
  SegmentId segment;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  std::string reason;
};

/// A group of target surface samples that no viewpoint sees.
struct UncoveredRegion {
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  int sample_count = 0;
  double area_m2 = 0.0;
};

struct MissionStats {
  double path_length_m = 0.0;
  double flight_time_s = 0.0;
  double predicted_coverage = 0.0;
  int target_samples = 0;
  int covered_samples = 0;
  int unreachable_samples = 0;
  int viewpoints_moved = 0;
  int viewpoints_repair = 0;
  /// Legs whose straight pieces pass through a reference surface (0 unless the straight-line
  /// baseline cost model is used).
  int legs_through_walls = 0;
  std::vector<DroppedViewpoint> dropped;
  std::vector<UncoveredRegion> uncovered;
};

struct Provenance {
  std::string input_file;    ///< As given on the command line, file name only.
  std::string input_sha256;  ///< Hex SHA-256 of the input's bytes.
  std::string tool_version;  ///< "vantage <semver>".
};

/// The occupancy map of the reference, written beside the mission for the onboard runtime.
struct ReferenceOctomap {
  std::string file;  ///< Relative to the mission file.
  std::string sha256;
  double resolution_m = 0.1;
};

struct Mission {
  Provenance provenance;
  CameraModel camera;
  VehicleLimits limits;
  Eigen::Vector3d start_p_W = Eigen::Vector3d::Zero();
  double start_yaw_rad = 0.0;
  bool return_to_start = false;
  /// Axis-aligned bounds of the flyable volume (the geofence), world frame.
  Eigen::Vector3d bounds_min_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d bounds_max_W = Eigen::Vector3d::Zero();
  std::optional<ReferenceOctomap> reference_octomap;
  /// The planner options in canonical JSON text, echoed for reproducibility.
  std::string planner_options_json = "{}";
  std::vector<Segment> segments;
  /// In flight order.
  std::vector<Viewpoint> viewpoints;
  /// legs[i] ends at viewpoints[i]; one more leg home when return_to_start.
  std::vector<Leg> legs;
  MissionStats stats;
};

}  // namespace vantage
