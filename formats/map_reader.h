#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/status.h"
#include "formats/surface_map.h"

namespace vantage {

/// "mesh", "point cloud" or "occupancy".
const char* MapKindName(MapKind kind);

struct MapReadOptions {
  /// A map whose largest bounding-box side exceeds this is rejected with an InputError
  /// (almost always a file in millimetres or with stray far-away points). Default 2000 m.
  double max_extent_m = 2000.0;
  /// A larger side than this (but below max_extent_m) only adds a warning. Default 1000 m.
  double warn_extent_m = 1000.0;
  /// When every coordinate is an integer and the largest side exceeds this, a warning says
  /// the file is probably in millimetres. Default 200 m.
  double integral_warn_extent_m = 200.0;
  /// Multiplies every coordinate (e.g. 0.001 for a file in millimetres) before any check.
  /// Must be positive. Default 1 (the file is in metres).
  double scale_to_m = 1.0;
  /// Upper bound on points_W, including voxel centres from expanded OctoMap leaves; a larger
  /// map is rejected with an InputError instead of exhausting memory. Default 50 million.
  int64_t max_points = 50'000'000;

  /// OK, or InvalidArgument naming the first field out of range.
  Status Validate() const;
};

/// The file extensions ReadSurfaceMap accepts, lower case with the dot:
/// .ply .obj .stl .off .pcd .xyz .bt .ot
std::vector<std::string> SupportedMapExtensions();

/// Reads a surface map. The format follows the extension (case-insensitive):
///  - .ply: ascii or binary; with faces it is a mesh, without faces a point cloud (PCL reader)
///  - .obj, .stl (ascii or binary), .off: meshes (CGAL readers)
///  - .pcd: ascii, binary or binary_compressed point clouds, any field layout (PCL reader)
///  - .xyz: text, one point a line, "x y z" or "x y z nx ny nz", separated by blanks or
///    commas; '#' starts a comment
///  - .bt, .ot: OctoMap; the occupied leaves, expanded to resolution-sized voxel centres
/// Throws InputError(path, message) for a missing, empty, truncated or malformed file, an
/// unknown extension, non-finite coordinates, face indices out of range, a mesh whose
/// triangles all have zero area, a map with no points, a map larger than
/// options.max_extent_m or with more than options.max_points points, or invalid options.
/// Deterministic: the same file gives the same SurfaceMap. Not for concurrent use from
/// several threads: while reading, PCL's global console level is lowered and std::cerr is
/// captured (OctoMap reports there), then both are restored.
SurfaceMap ReadSurfaceMap(const std::string& path, const MapReadOptions& options = {});

}  // namespace vantage
