#pragma once

// What the map readers share, private to formats/: a format reader's raw result before the
// common checks of map_reader.cc, and the readers kept in files of their own.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "formats/map_reader.h"

namespace vantage {
namespace map_internal {

/// What a format reader produces before the common checks. Polygon corners are kept as
/// 64-bit integers so that negative or huge indices survive until the range check.
struct RawMap {
  MapKind kind = MapKind::kPointCloud;
  std::vector<Eigen::Vector3d> points;
  std::vector<std::vector<int64_t>> polygons;
  std::vector<Eigen::Vector3d> normals;
  double voxel_size_m = 0.0;
  std::vector<std::string> warnings;
};

// Reads a .bt or .ot OctoMap (`extension`, lower case): the centres of its occupied voxels at
// the finest resolution, at most `max_points` of them (map_reader_octomap.cc). Throws
// InputError.
RawMap ReadOctomap(const std::string& path, const std::string& extension, int64_t max_points);

}  // namespace map_internal
}  // namespace vantage
