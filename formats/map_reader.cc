#include "formats/map_reader.h"
#include "formats/mesh_header.h"
#include "formats/pcd_header.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <utility>

#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/STL.h>
#include <CGAL/Simple_cartesian.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/PolygonMesh.h>
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/io/ply_io.h>

#include "core/common/errors.h"
#include "formats/internal/raw_map.h"

namespace vantage {
namespace {

using map_internal::RawMap;
using map_internal::ReadOctomap;

using CgalKernel = CGAL::Simple_cartesian<double>;

std::string ToLower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::string FormatNumber(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

/// Silences PCL's console output for its lifetime and restores the previous level after.
class PclQuiet {
 public:
  PclQuiet() : previous_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~PclQuiet() { pcl::console::setVerbosityLevel(previous_); }
  PclQuiet(const PclQuiet&) = delete;
  PclQuiet& operator=(const PclQuiet&) = delete;

 private:
  pcl::console::VERBOSITY_LEVEL previous_;
};

// ---------------------------------------------------------------------------------------------
// PCL point-cloud blobs (PCD and PLY)

/// Reads the first element of `field` in the point record starting at `byte_offset` of the
/// blob, as a double, for any PCL datatype.
double ReadFieldValue(const pcl::PCLPointCloud2& cloud, const pcl::PCLPointField& field,
                      size_t byte_offset) {
  const uint8_t* at = cloud.data.data() + byte_offset + field.offset;
  auto load = [at](auto value) {
    std::memcpy(&value, at, sizeof(value));
    return static_cast<double>(value);
  };
  switch (field.datatype) {
    case pcl::PCLPointField::INT8:
      return load(int8_t{});
    case pcl::PCLPointField::UINT8:
      return load(uint8_t{});
    case pcl::PCLPointField::INT16:
      return load(int16_t{});
    case pcl::PCLPointField::UINT16:
      return load(uint16_t{});
    case pcl::PCLPointField::INT32:
      return load(int32_t{});
    case pcl::PCLPointField::UINT32:
      return load(uint32_t{});
    case pcl::PCLPointField::FLOAT32:
      return load(float{});
    case pcl::PCLPointField::FLOAT64:
      return load(double{});
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

const pcl::PCLPointField* FindField(const pcl::PCLPointCloud2& cloud,
                                    std::initializer_list<const char*> names) {
  for (const char* name : names) {
    for (const pcl::PCLPointField& field : cloud.fields) {
      if (field.name == name) return &field;
    }
  }
  return nullptr;
}

/// Copies x/y/z (and normals when all three normal fields exist) out of a PCL blob.
void ExtractPointsAndNormals(const std::string& path, const pcl::PCLPointCloud2& cloud,
                             RawMap* raw) {
  const pcl::PCLPointField* fx = FindField(cloud, {"x"});
  const pcl::PCLPointField* fy = FindField(cloud, {"y"});
  const pcl::PCLPointField* fz = FindField(cloud, {"z"});
  if (fx == nullptr || fy == nullptr || fz == nullptr) {
    throw InputError(path,
                     "the point data has no x, y and z fields; store the coordinates as "
                     "fields named x, y and z");
  }
  const pcl::PCLPointField* fnx = FindField(cloud, {"normal_x", "nx"});
  const pcl::PCLPointField* fny = FindField(cloud, {"normal_y", "ny"});
  const pcl::PCLPointField* fnz = FindField(cloud, {"normal_z", "nz"});
  const bool has_normals = fnx != nullptr && fny != nullptr && fnz != nullptr;

  for (const pcl::PCLPointField* field : {fx, fy, fz, fnx, fny, fnz}) {
    if (field == nullptr) continue;
    const size_t size = pcl::getFieldSize(field->datatype);
    if (size == 0 || field->offset + size > cloud.point_step) {
      throw InputError(path, "field \"" + field->name +
                                 "\" has an unsupported type or lies outside the point record; "
                                 "store coordinates and normals as numbers (TYPE F, I or U)");
    }
  }
  const size_t count = static_cast<size_t>(cloud.width) * cloud.height;
  const size_t needed = cloud.height == 0 ? 0
                                          : static_cast<size_t>(cloud.height - 1) * cloud.row_step +
                                                static_cast<size_t>(cloud.width) * cloud.point_step;
  if (cloud.data.size() < needed) {
    throw InputError(path,
                     "the point data is shorter than its header says; the file is "
                     "truncated or corrupt, export it again");
  }
  raw->points.reserve(count);
  if (has_normals) raw->normals.reserve(count);
  for (uint32_t row = 0; row < cloud.height; ++row) {
    for (uint32_t col = 0; col < cloud.width; ++col) {
      const size_t base =
          static_cast<size_t>(row) * cloud.row_step + static_cast<size_t>(col) * cloud.point_step;
      raw->points.emplace_back(ReadFieldValue(cloud, *fx, base), ReadFieldValue(cloud, *fy, base),
                               ReadFieldValue(cloud, *fz, base));
      if (has_normals) {
        raw->normals.emplace_back(ReadFieldValue(cloud, *fnx, base),
                                  ReadFieldValue(cloud, *fny, base),
                                  ReadFieldValue(cloud, *fnz, base));
      }
    }
  }
}

RawMap ReadPcd(const std::string& path, int64_t max_points) {
  // Our own PCD reader (formats/pcd_header.h): PCL 1.13's crashes on some malformed files.
  // Its records go into a PCL blob so that the field handling is shared with PLY.
  PcdData pcd = ReadPcdFile(path, max_points);
  const PcdHeader& h = pcd.header;
  pcl::PCLPointCloud2 cloud;
  uint32_t offset = 0;
  for (size_t i = 0; i < h.fields.size(); ++i) {
    pcl::PCLPointField field;
    field.name = h.fields[i];
    field.offset = offset;
    field.count = static_cast<uint32_t>(h.counts[i]);
    const int size = h.sizes[i];
    switch (h.types[i]) {
      case 'F':
        field.datatype = size == 8 ? pcl::PCLPointField::FLOAT64 : pcl::PCLPointField::FLOAT32;
        if (size != 4 && size != 8) field.datatype = 0;
        break;
      case 'I':
        field.datatype = size == 1   ? pcl::PCLPointField::INT8
                         : size == 2 ? pcl::PCLPointField::INT16
                         : size == 4 ? pcl::PCLPointField::INT32
                                     : 0;  // 8-byte integers: no PCL type.
        break;
      default:
        field.datatype = size == 1   ? pcl::PCLPointField::UINT8
                         : size == 2 ? pcl::PCLPointField::UINT16
                         : size == 4 ? pcl::PCLPointField::UINT32
                                     : 0;
        break;
    }
    offset += static_cast<uint32_t>(size * h.counts[i]);
    cloud.fields.push_back(field);
  }
  cloud.point_step = static_cast<uint32_t>(h.point_bytes);
  cloud.width = static_cast<uint32_t>(h.points);
  cloud.height = h.points > 0 ? 1 : 0;
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.data = std::move(pcd.records);
  RawMap raw;
  raw.kind = MapKind::kPointCloud;
  ExtractPointsAndNormals(path, cloud, &raw);
  return raw;
}

RawMap ReadPly(const std::string& path, int64_t max_points) {
  // PCL 1.13 terminates the process on element counts it cannot allocate.
  CheckPlyHeader(path, max_points);
  PclQuiet quiet;
  pcl::PolygonMesh mesh;
  if (pcl::io::loadPLYFile(path, mesh) != 0) {
    throw InputError(path,
                     "PCL could not read this PLY file: its header is malformed or the data is "
                     "truncated; export it again (ascii or binary little/big endian)");
  }
  RawMap raw;
  ExtractPointsAndNormals(path, mesh.cloud, &raw);
  raw.kind = mesh.polygons.empty() ? MapKind::kPointCloud : MapKind::kMesh;
  raw.polygons.reserve(mesh.polygons.size());
  for (const pcl::Vertices& polygon : mesh.polygons) {
    // PCL stores indices as uint32; a negative int32 in the file shows up as a huge value
    // and is caught by the range check.
    raw.polygons.emplace_back(polygon.vertices.begin(), polygon.vertices.end());
  }
  return raw;
}

// ---------------------------------------------------------------------------------------------
// CGAL meshes (OBJ, STL, OFF)

RawMap ReadCgalMesh(const std::string& path, const std::string& extension, int64_t max_points) {
  std::vector<CgalKernel::Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
  const auto quiet = CGAL::parameters::verbose(false);
  bool ok = false;
  if (extension == ".obj") {
    ok = CGAL::IO::read_OBJ(path, points, polygons, quiet);
  } else if (extension == ".stl") {
    ok = CGAL::IO::read_STL(path, points, polygons, quiet);
  } else {
    // Our own OFF reader: CGAL's converts counts through floating point and allocates them.
    OffMesh off = ReadOffFile(path, max_points);
    points.reserve(off.points.size());
    for (const auto& p : off.points) points.emplace_back(p[0], p[1], p[2]);
    polygons.reserve(off.faces.size());
    for (const auto& face : off.faces) polygons.emplace_back(face.begin(), face.end());
    ok = true;
  }
  // CGAL reports every failure as `false`. Name the common causes when they can be seen.
  for (const auto& polygon : polygons) {
    for (std::size_t index : polygon) {
      if (index >= points.size()) {
        throw InputError(path, "a face refers to vertex " +
                                   std::to_string(static_cast<int64_t>(index)) +
                                   " but the file has " + std::to_string(points.size()) +
                                   " vertices; fix the face indices (the file is corrupt)");
      }
    }
  }
  if (!ok || polygons.empty()) {
    if (!points.empty() && polygons.empty()) {
      throw InputError(path,
                       "the file has vertices but no faces; a mesh needs triangles. Save "
                       "a point cloud as PCD, PLY (vertices only) or XYZ instead");
    }
    throw InputError(path, "CGAL could not read this " + extension.substr(1) +
                               " file: it is malformed or truncated; export it again");
  }
  RawMap raw;
  raw.kind = MapKind::kMesh;
  raw.points.reserve(points.size());
  for (const auto& p : points) raw.points.emplace_back(p.x(), p.y(), p.z());
  raw.polygons.reserve(polygons.size());
  for (const auto& polygon : polygons) {
    std::vector<int64_t> corners;
    corners.reserve(polygon.size());
    for (std::size_t index : polygon) corners.push_back(static_cast<int64_t>(index));
    raw.polygons.push_back(std::move(corners));
  }
  return raw;
}

// ---------------------------------------------------------------------------------------------
// XYZ text

RawMap ReadXyz(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open the file; check that it is readable");
  RawMap raw;
  raw.kind = MapKind::kPointCloud;
  std::vector<Eigen::Vector3d> extra;  // columns 4..6 when every line has exactly six
  size_t columns = 0;
  bool six_everywhere = true;
  std::string line;
  int64_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::replace(line.begin(), line.end(), '\t', ' ');
    std::replace(line.begin(), line.end(), '\r', ' ');
    std::vector<double> values;
    const char* cursor = line.data();
    const char* end = line.data() + line.size();
    while (cursor < end) {
      while (cursor < end && *cursor == ' ') ++cursor;
      if (cursor == end) break;
      if (*cursor == '+') ++cursor;  // from_chars does not take a leading '+'
      double value = 0.0;
      const auto [next, error] = std::from_chars(cursor, end, value);
      if (error != std::errc() || (next < end && *next != ' ')) {
        throw InputError(path, "line " + std::to_string(line_number) +
                                   ": expected numbers \"x y z\" (optionally \"nx ny nz\") "
                                   "separated by blanks or commas, got \"" +
                                   line + "\"");
      }
      values.push_back(value);
      cursor = next;
    }
    if (values.empty()) continue;
    if (values.size() < 3) {
      throw InputError(path, "line " + std::to_string(line_number) + ": has " +
                                 std::to_string(values.size()) +
                                 " numbers; every point needs at least x, y and z");
    }
    columns = std::max(columns, values.size());
    six_everywhere = six_everywhere && values.size() == 6;
    raw.points.emplace_back(values[0], values[1], values[2]);
    if (values.size() >= 6) extra.emplace_back(values[3], values[4], values[5]);
  }
  if (in.bad()) throw InputError(path, "a read error occurred; check the file");
  if (!raw.points.empty() && six_everywhere) {
    // Six columns are normals when they are unit vectors, otherwise (e.g. colours) ignored.
    const bool unit = std::all_of(extra.begin(), extra.end(), [](const Eigen::Vector3d& n) {
      return std::abs(n.norm() - 1.0) < 1e-3;
    });
    if (unit) {
      raw.normals = std::move(extra);
    } else {
      raw.warnings.push_back("columns 4-6 are not unit normals; they were ignored");
    }
  } else if (columns > 3) {
    raw.warnings.push_back(
        "columns after x y z were ignored (normals need exactly six columns "
        "on every line)");
  }
  return raw;
}

// ---------------------------------------------------------------------------------------------
// Common checks

/// True when the triangle has no area at float precision relative to its longest edge.
bool IsDegenerate(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double longest_sq =
      std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  const double twice_area = (b - a).cross(c - a).norm();
  return longest_sq == 0.0 || twice_area <= 1e-12 * longest_sq;
}

SurfaceMap Finish(const std::string& path, RawMap raw, const MapReadOptions& options) {
  SurfaceMap map;
  map.kind = raw.kind;
  map.voxel_size_m = raw.voxel_size_m * options.scale_to_m;
  map.warnings = std::move(raw.warnings);
  map.points_W = std::move(raw.points);

  if (map.points_W.empty()) {
    throw InputError(path, "the map has no points or vertices; it is empty, export it again");
  }
  if (static_cast<int64_t>(map.points_W.size()) > options.max_points) {
    throw InputError(path,
                     "the map has " + std::to_string(map.points_W.size()) +
                         " points, more than max_points = " + std::to_string(options.max_points) +
                         "; downsample it or raise the limit");
  }
  for (size_t i = 0; i < map.points_W.size(); ++i) {
    if (!map.points_W[i].allFinite()) {
      throw InputError(path, "point " + std::to_string(i) +
                                 " has a NaN or infinite coordinate; remove invalid points "
                                 "(e.g. with pcl::removeNaNFromPointCloud) and save again");
    }
  }
  if (options.scale_to_m != 1.0) {
    for (Eigen::Vector3d& p : map.points_W) p *= options.scale_to_m;
  }

  // Faces: range check, fan triangulation, zero-area triangles dropped.
  const int64_t vertex_count = static_cast<int64_t>(map.points_W.size());
  int64_t dropped = 0;
  for (size_t f = 0; f < raw.polygons.size(); ++f) {
    const std::vector<int64_t>& polygon = raw.polygons[f];
    for (int64_t index : polygon) {
      if (index < 0 || index >= vertex_count) {
        throw InputError(path, "face " + std::to_string(f) + " refers to vertex " +
                                   std::to_string(index) + " but the file has " +
                                   std::to_string(vertex_count) + " vertices (valid: 0.." +
                                   std::to_string(vertex_count - 1) +
                                   "); the face list is corrupt, export the mesh again");
      }
    }
    if (polygon.size() < 3) {
      ++dropped;
      continue;
    }
    for (size_t k = 1; k + 1 < polygon.size(); ++k) {
      const Eigen::Vector3i tri(static_cast<int>(polygon[0]), static_cast<int>(polygon[k]),
                                static_cast<int>(polygon[k + 1]));
      if (IsDegenerate(map.points_W[tri[0]], map.points_W[tri[1]], map.points_W[tri[2]])) {
        ++dropped;
      } else {
        map.triangles.push_back(tri);
      }
    }
  }
  if (map.kind == MapKind::kMesh && map.triangles.empty()) {
    throw InputError(path, "every face of the mesh has zero area (" + std::to_string(dropped) +
                               " faces); the mesh is degenerate, check the export");
  }
  if (dropped > 0) {
    map.warnings.push_back(std::to_string(dropped) +
                           " degenerate faces (zero area or fewer than 3 corners) were dropped");
  }

  // Normals: one unit vector per point, or none at all.
  if (!raw.normals.empty()) {
    size_t bad = 0;
    for (Eigen::Vector3d& n : raw.normals) {
      const double length = n.norm();
      if (!std::isfinite(length) || length < 1e-9) {
        ++bad;
      } else {
        n /= length;
      }
    }
    if (bad == 0 && raw.normals.size() == map.points_W.size()) {
      map.normals_W = std::move(raw.normals);
    } else {
      map.warnings.push_back("normals ignored: " + std::to_string(bad) + " of " +
                             std::to_string(raw.normals.size()) + " are zero or not finite");
    }
  }

  map.min_W = map.points_W.front();
  map.max_W = map.points_W.front();
  bool all_integral = true;
  for (const Eigen::Vector3d& p : map.points_W) {
    map.min_W = map.min_W.cwiseMin(p);
    map.max_W = map.max_W.cwiseMax(p);
    all_integral = all_integral && p.x() == std::floor(p.x()) && p.y() == std::floor(p.y()) &&
                   p.z() == std::floor(p.z());
  }
  const double extent_m = (map.max_W - map.min_W).maxCoeff();
  if (extent_m > options.max_extent_m) {
    throw InputError(path, "the map is " + FormatNumber(extent_m) +
                               " m across (largest bounding-box side), more than max_extent_m = " +
                               FormatNumber(options.max_extent_m) +
                               " m. If the file is in millimetres, scale it to metres (vantage "
                               "plan --map-scale 0.001); otherwise remove stray far-away points");
  }
  if (all_integral && extent_m > options.integral_warn_extent_m) {
    map.warnings.push_back("the map is " + FormatNumber(extent_m) +
                           " m across and every coordinate is an integer: it is probably in "
                           "millimetres; scale it by 0.001 (vantage plan --map-scale 0.001)");
  } else if (extent_m > options.warn_extent_m) {
    map.warnings.push_back("the map is " + FormatNumber(extent_m) +
                           " m across; check that it is in metres and has no stray points");
  }
  return map;
}

}  // namespace

const char* MapKindName(MapKind kind) {
  switch (kind) {
    case MapKind::kMesh:
      return "mesh";
    case MapKind::kPointCloud:
      return "point cloud";
    case MapKind::kOccupancy:
      return "occupancy";
  }
  return "unknown";
}

Status MapReadOptions::Validate() const {
  if (!(max_extent_m > 0.0) || !std::isfinite(max_extent_m)) {
    return Status::InvalidArgument("max_extent_m must be positive and finite, got " +
                                   FormatNumber(max_extent_m));
  }
  if (!(warn_extent_m > 0.0) || !std::isfinite(warn_extent_m)) {
    return Status::InvalidArgument("warn_extent_m must be positive and finite, got " +
                                   FormatNumber(warn_extent_m));
  }
  if (!(integral_warn_extent_m > 0.0) || !std::isfinite(integral_warn_extent_m)) {
    return Status::InvalidArgument("integral_warn_extent_m must be positive and finite, got " +
                                   FormatNumber(integral_warn_extent_m));
  }
  if (!(scale_to_m > 0.0) || !std::isfinite(scale_to_m)) {
    return Status::InvalidArgument("scale_to_m must be positive and finite, got " +
                                   FormatNumber(scale_to_m));
  }
  if (max_points <= 0) {
    return Status::InvalidArgument("max_points must be positive, got " +
                                   std::to_string(max_points));
  }
  return Status::Ok();
}

std::vector<std::string> SupportedMapExtensions() {
  return {".ply", ".obj", ".stl", ".off", ".pcd", ".xyz", ".bt", ".ot"};
}

SurfaceMap ReadSurfaceMap(const std::string& path, const MapReadOptions& options) {
  const Status valid = options.Validate();
  if (!valid.ok()) throw InputError(path, "invalid map read options: " + valid.message());

  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) {
    throw InputError(path, "the map file does not exist; check the path");
  }
  if (!fs::is_regular_file(status)) {
    throw InputError(path, "the map path is not a regular file; pass the map file itself");
  }
  const std::string extension = ToLower(fs::path(path).extension().string());
  const std::vector<std::string> supported = SupportedMapExtensions();
  if (std::find(supported.begin(), supported.end(), extension) == supported.end()) {
    std::string list;
    for (const std::string& e : supported) list += (list.empty() ? "" : " ") + e;
    throw InputError(path, "unknown map extension \"" + extension + "\"; supported: " + list);
  }
  const uintmax_t bytes = fs::file_size(path, ec);
  if (ec || bytes == 0) {
    throw InputError(path, "the map file is empty; export the map again");
  }

  RawMap raw;
  if (extension == ".ply") {
    raw = ReadPly(path, options.max_points);
  } else if (extension == ".pcd") {
    raw = ReadPcd(path, options.max_points);
  } else if (extension == ".xyz") {
    raw = ReadXyz(path);
  } else if (extension == ".bt" || extension == ".ot") {
    raw = ReadOctomap(path, extension, options.max_points);
  } else {
    raw = ReadCgalMesh(path, extension, options.max_points);
  }
  return Finish(path, std::move(raw), options);
}

}  // namespace vantage
