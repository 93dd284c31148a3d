#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/status.h"

namespace vantage {

/// Settings of the reference OctoMap writer. The probabilities are stored in the OcTree's
/// sensor model; a binary .bt file keeps only occupied / free / unknown per leaf.
struct OctomapWriteOptions {
  /// Edge of a voxel [m]. Default 0.1 m. Must be positive; the map must fit in the OctoMap key
  /// range of +-32768 voxels around the origin.
  double resolution_m = 0.1;
  /// Sensor model: probability of a hit (> 0.5) and of a miss (< 0.5). OctoMap defaults.
  double prob_hit = 0.70;
  double prob_miss = 0.35;
  /// Clamping of the occupancy probability, 0 < clamp_min < clamp_max < 1. OctoMap defaults.
  double clamp_min = 0.12;
  double clamp_max = 0.97;
  /// A node with a larger occupancy probability is occupied; in (0, clamp_max). Default 0.8.
  double occupancy_threshold = 0.80;

  /// A horizontal plane to write as occupied besides the points: the voxel layers holding
  /// z_m - resolution/2 and z_m + resolution/2 (for a plane on a voxel boundary, the layer
  /// below it and the layer above it), over the x-y rectangle
  /// [min_xy_W, max_xy_W] grown to whole voxels. `vantage plan` writes the floor and the
  /// ceiling of the geofence this way, which floor-plan meshes do not contain.
  struct Plane {
    double z_m = 0.0;
    Eigen::Vector2d min_xy_W = Eigen::Vector2d::Zero();
    Eigen::Vector2d max_xy_W = Eigen::Vector2d::Zero();
  };
  /// Planes to fill. Default none. Each must be finite with min_xy_W <= max_xy_W and span at
  /// most 20,000 voxels on a side.
  std::vector<Plane> planes;

  /// OK, or InvalidArgument naming the first field out of range.
  Status Validate() const;
};

/// Writes a binary OctoMap (.bt, an `OcTree`) whose occupied leaves are the voxels containing
/// the given surface points [m, W], plus the voxels of `options.planes`. For meshes the caller
/// passes dense surface samples. Every occupied voxel is set to clamp_max (above
/// occupancy_threshold); all other space is unknown. Eight occupied siblings are pruned into one
/// coarse leaf, as OctoMap always does.
///
/// The file is written to "<path>.tmp" in the same directory and renamed onto `path`, so a
/// failure never leaves partial output. The bytes depend only on the set of voxels and the
/// resolution (not on the order of the points): the same input gives an identical file.
///
/// Returns the number of distinct occupied resolution-sized voxels, which equals the number
/// of points ReadSurfaceMap returns for the written file. An empty input writes a valid, empty
/// tree and returns 0.
/// Throws InputError(path, ...) for invalid options, a non-finite point, a point outside the
/// OctoMap key range, or a file that cannot be written.
int64_t WriteOccupancyOctomap(const std::vector<Eigen::Vector3d>& occupied_points_W,
                              const std::string& path, const OctomapWriteOptions& options);

}  // namespace vantage
