#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace vantage {

/// Binary little-endian PLY text of a triangle mesh: `float x, y, z` vertices and
/// `list uchar int vertex_indices` faces, one "comment" header line per entry of `comments`.
/// Coordinates are rounded to micrometres (and -0 written as 0) so that rounding noise of the
/// computation never reaches the file: the same mesh gives the same bytes. ReadSurfaceMap
/// (formats/map_reader.h) reads it back.
std::string MeshToBinaryPly(const std::vector<Eigen::Vector3d>& vertices_W,
                            const std::vector<Eigen::Vector3i>& triangles,
                            const std::vector<std::string>& comments);

/// The same for a point cloud with unit normals (`float nx, ny, nz` after x, y, z), no faces.
/// `normals` has one entry per point.
std::string CloudToBinaryPly(const std::vector<Eigen::Vector3d>& points_W,
                             const std::vector<Eigen::Vector3d>& normals,
                             const std::vector<std::string>& comments);

}  // namespace vantage
