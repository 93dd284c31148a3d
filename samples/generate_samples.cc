// Writes the bundled sample maps of Vantage as binary little-endian PLY meshes:
//   tunnel_bend.ply   a horseshoe tunnel with a 90-degree bend, closed at the far end
//   office_floor.ply  rooms, doors and a corridor; every wall is a closed box
//   column_hall.ply   a hall with perimeter walls and eight columns
//   column_hall_cloud.ply  the hall's inner surfaces as a vertices-only cloud with normals
// World frame ENU, z up, metres; floors at z = 0. The output is deterministic.
//
// Usage: vantage_generate_samples OUTPUT_DIR

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/geometry/triangle_mesh.h"
#include "formats/ply_writer.h"

namespace vantage {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// A mesh and the comment lines of its PLY header.
struct Mesh : TriangleMesh {
  std::vector<std::string> comments;
};

// ---------------------------------------------------------------------------------------------
// Tunnel with a 90-degree bend

Mesh MakeTunnelBend() {
  constexpr double kHalfWidth = 2.0;    // 4.0 m wide
  constexpr double kWallHeight = 1.75;  // vertical side walls
  constexpr double kArchRadius = 2.0;   // half circle on top: apex at 3.75 m
  constexpr double kStraightIn = 8.0;   // along +x from the open entrance at x = 0
  constexpr double kBendRadius = 6.0;   // axis radius of the left-hand bend
  constexpr double kStraightOut = 8.0;  // along +y to the closed end
  constexpr int kArchSegments = 16;
  constexpr int kBendSegments = 24;      // 3.75 degrees each
  constexpr double kStraightStep = 1.0;  // ring spacing on the straights

  // Axis: (0,0) -> (8,0), quarter circle about (8,6) to (14,6), then (14,6) -> (14,14).
  std::vector<AxisSample> axis;
  const int in_rings = static_cast<int>(std::round(kStraightIn / kStraightStep));
  for (int i = 0; i < in_rings; ++i) {
    axis.push_back({Eigen::Vector2d(i * kStraightStep, 0.0), Eigen::Vector2d(1.0, 0.0)});
  }
  const Eigen::Vector2d bend_centre(kStraightIn, kBendRadius);
  for (int i = 0; i <= kBendSegments; ++i) {
    const double angle = -0.5 * kPi + 0.5 * kPi * i / kBendSegments;
    axis.push_back({bend_centre + kBendRadius * Eigen::Vector2d(std::cos(angle), std::sin(angle)),
                    Eigen::Vector2d(-std::sin(angle), std::cos(angle))});
  }
  const int out_rings = static_cast<int>(std::round(kStraightOut / kStraightStep));
  for (int i = 1; i <= out_rings; ++i) {
    axis.push_back({Eigen::Vector2d(kStraightIn + kBendRadius, kBendRadius + i * kStraightStep),
                    Eigen::Vector2d(0.0, 1.0)});
  }

  // Cross-section (lateral offset to the left of travel, height), a closed convex loop:
  // floor from right to left, left wall up, arch over the top, right wall down.
  std::vector<Eigen::Vector2d> profile;
  profile.emplace_back(-kHalfWidth, 0.0);
  profile.emplace_back(0.0, 0.0);
  profile.emplace_back(kHalfWidth, 0.0);
  for (int k = 0; k <= kArchSegments; ++k) {
    const double angle = kPi * k / kArchSegments;  // 0 = left springing, pi = right
    profile.emplace_back(kArchRadius * std::cos(angle),
                         kWallHeight + kArchRadius * std::sin(angle));
  }
  const Eigen::Vector2d axis_point(0.0, 0.5 * (kWallHeight + kArchRadius));  // inside the loop

  Mesh mesh;
  // Inner surface: every normal points towards the tunnel axis.
  const std::vector<std::vector<int>> rings = mesh.AddSweptProfile(axis, profile, axis_point);
  // End cap at the far end, seen from inside the tunnel (normal against the travel).
  const AxisSample& last = axis.back();
  mesh.AddCap(rings.back(), ProfilePointAt(last, axis_point),
              Eigen::Vector3d(-last.t.x(), -last.t.y(), 0.0));

  mesh.comments = {
      "vantage sample tunnel_bend: horseshoe tunnel 4.0 m wide, 3.75 m high",
      "axis (0,0) -> (8,0), 90 deg left bend radius 6 m, (14,6) -> (14,14); length 25.4 m",
      "inner surface and floor only, normals into the tunnel; open at x = 0, closed at y = 14",
      "units metres, ENU, z up, floor z = 0; made by samples/generate_samples.cc"};
  return mesh;
}

// ---------------------------------------------------------------------------------------------
// Office floor

Mesh MakeOfficeFloor() {
  constexpr double kT = 0.15;  // wall thickness
  constexpr double kH = 2.6;   // wall height
  constexpr double kLengthX = 15.0;
  constexpr double kLengthY = 10.0;
  constexpr double kCorridorSouth = 4.0;  // outer face of the south corridor wall
  constexpr double kCorridorNorth = 6.0;  // outer face of the north corridor wall
  Mesh mesh;
  auto wall = [&](double x0, double y0, double x1, double y1) {
    mesh.AddAlignedBox(Eigen::Vector3d(x0, y0, 0.0), Eigen::Vector3d(x1, y1, kH));
  };
  // Perimeter.
  wall(0.0, 0.0, kLengthX, kT);
  wall(0.0, kLengthY - kT, kLengthX, kLengthY);
  wall(0.0, kT, kT, kLengthY - kT);
  wall(kLengthX - kT, kT, kLengthX, kLengthY - kT);
  // Corridor walls (y 4.0..4.15 and 5.85..6.0); the gaps are 1.6 m double doors, full
  // height: a 0.3 m drone keeping a 0.2 m margin needs at least 1.0 m.
  const double south_y0 = kCorridorSouth, south_y1 = kCorridorSouth + kT;
  wall(kT, south_y0, 1.7, south_y1);
  wall(3.3, south_y0, 6.7, south_y1);
  wall(8.3, south_y0, 11.7, south_y1);
  wall(13.3, south_y0, kLengthX - kT, south_y1);
  const double north_y0 = kCorridorNorth - kT, north_y1 = kCorridorNorth;
  wall(kT, north_y0, 2.95, north_y1);
  wall(4.55, north_y0, 10.45, north_y1);
  wall(12.05, north_y0, kLengthX - kT, north_y1);
  // Partitions: three rooms on the south side, two on the north side.
  wall(5.0 - 0.5 * kT, kT, 5.0 + 0.5 * kT, kCorridorSouth);
  wall(10.0 - 0.5 * kT, kT, 10.0 + 0.5 * kT, kCorridorSouth);
  wall(7.5 - 0.5 * kT, kCorridorNorth, 7.5 + 0.5 * kT, kLengthY - kT);

  mesh.comments = {
      "vantage sample office_floor: 15 x 10 m, 14 walls 0.15 m thick and 2.6 m high",
      "corridor y 4.15..5.85 along x; 3 rooms south, 2 rooms north, one 1.6 m door each",
      "every wall a closed box with outward normals; no floor or ceiling",
      "units metres, ENU, z up, floor z = 0; made by samples/generate_samples.cc"};
  return mesh;
}

// ---------------------------------------------------------------------------------------------
// Hall with columns

Mesh MakeColumnHall() {
  constexpr double kT = 0.2;  // perimeter wall thickness
  constexpr double kH = 3.0;
  constexpr double kLengthX = 16.0;
  constexpr double kLengthY = 10.0;
  Mesh mesh;
  mesh.AddAlignedBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(kLengthX, kT, kH));
  mesh.AddAlignedBox(Eigen::Vector3d(0, kLengthY - kT, 0), Eigen::Vector3d(kLengthX, kLengthY, kH));
  mesh.AddAlignedBox(Eigen::Vector3d(0, kT, 0), Eigen::Vector3d(kT, kLengthY - kT, kH));
  mesh.AddAlignedBox(Eigen::Vector3d(kLengthX - kT, kT, 0),
                     Eigen::Vector3d(kLengthX, kLengthY - kT, kH));
  // Two rows of four columns: square 0.5 m on the south row, round (radius 0.25 m, 16
  // sides) on the north row, 3.2 m apart along x.
  for (int i = 0; i < 4; ++i) {
    const double x = 3.2 * (i + 1);
    mesh.AddBox(Eigen::Vector3d(x, 3.5, 0.5 * kH), Eigen::Vector3d(0.5, 0.5, kH));
    mesh.AddCylinder(Eigen::Vector2d(x, 6.5), 0.25, 0.0, kH, 16);
  }
  mesh.comments = {
      "vantage sample column_hall: 16 x 10 m, perimeter walls 0.2 m thick and 3.0 m high",
      "4 square columns 0.5 m at y = 3.5 and 4 round columns r 0.25 m at y = 6.5, x = 3.2..12.8",
      "closed solids with outward normals; no floor or ceiling",
      "units metres, ENU, z up, floor z = 0; made by samples/generate_samples.cc"};
  return mesh;
}

// ---------------------------------------------------------------------------------------------
// Point-cloud version of the hall

struct Cloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;
  std::vector<std::string> comments;
};

/// Uniform random samples, `density_per_m2` on average, on the faces of the hall that can be
/// seen from inside below the wall tops: no bottom faces (on the floor), no top faces, no
/// outer faces of the perimeter and no wall ends pressed against another wall.
/// The generator is std::mt19937 with a fixed seed and a hand-made conversion to [0, 1), so
/// the output is the same with every standard library.
Cloud SampleHallInterior(const Mesh& mesh, double density_per_m2, const Eigen::Vector3d& hall_max) {
  std::mt19937 rng(20261214u);
  auto uniform = [&rng]() { return (rng() >> 8) * (1.0 / 16777216.0); };
  Cloud cloud;
  constexpr double kEps = 1e-6;
  constexpr double kWall = 0.2;  // perimeter wall thickness of MakeColumnHall
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices_W[t[0]];
    const Eigen::Vector3d& b = mesh.vertices_W[t[1]];
    const Eigen::Vector3d& c = mesh.vertices_W[t[2]];
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const Eigen::Vector3d n = cross.normalized();
    const Eigen::Vector3d centroid = (a + b + c) / 3.0;
    const bool bottom = n.z() < -0.9 && centroid.z() < kEps;
    const bool outside = (n.x() < -0.9 && centroid.x() < kEps) ||
                         (n.y() < -0.9 && centroid.y() < kEps) ||
                         (n.x() > 0.9 && centroid.x() > hall_max.x() - kEps) ||
                         (n.y() > 0.9 && centroid.y() > hall_max.y() - kEps);
    // The end faces of the west and east walls lie flat against the south and north walls.
    const bool against_wall = std::abs(n.y()) > 0.9 && (centroid.x() < kWall + kEps ||
                                                        centroid.x() > hall_max.x() - kWall - kEps);
    const bool top = n.z() > 0.9 && centroid.z() > hall_max.z() - kEps;
    if (bottom || outside || against_wall || top) continue;
    const double expected = 0.5 * cross.norm() * density_per_m2;
    int count = static_cast<int>(std::floor(expected));
    if (uniform() < expected - count) ++count;
    for (int k = 0; k < count; ++k) {
      const double r1 = std::sqrt(uniform());
      const double r2 = uniform();
      cloud.points.push_back((1.0 - r1) * a + r1 * (1.0 - r2) * b + r1 * r2 * c);
      cloud.normals.push_back(n);
    }
  }
  cloud.comments = {
      "vantage sample column_hall_cloud: column_hall.ply as a point cloud with unit normals",
      "uniform random samples, 40 per m^2, on the faces seen from inside below z = 3 m",
      "units metres, ENU, z up, floor z = 0; made by samples/generate_samples.cc"};
  return cloud;
}

// ---------------------------------------------------------------------------------------------

bool WriteBytes(const std::string& bytes, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(out);
}

bool WritePly(const Mesh& mesh, const std::string& path) {
  return WriteBytes(MeshToBinaryPly(mesh.vertices_W, mesh.triangles, mesh.comments), path);
}

bool WriteCloudPly(const Cloud& cloud, const std::string& path) {
  return WriteBytes(CloudToBinaryPly(cloud.points, cloud.normals, cloud.comments), path);
}

void PrintSummary(const std::string& name, const Mesh& mesh) {
  Eigen::Vector3d lo = mesh.vertices_W.front(), hi = mesh.vertices_W.front();
  double area = 0.0;
  for (const Eigen::Vector3d& v : mesh.vertices_W) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    area += 0.5 * (mesh.vertices_W[t[1]] - mesh.vertices_W[t[0]])
                      .cross(mesh.vertices_W[t[2]] - mesh.vertices_W[t[0]])
                      .norm();
  }
  std::printf(
      "%s: %zu vertices, %zu triangles, area %.2f m^2, box [%.3f %.3f %.3f] .. "
      "[%.3f %.3f %.3f]\n",
      name.c_str(), mesh.vertices_W.size(), mesh.triangles.size(), area, lo.x(), lo.y(), lo.z(),
      hi.x(), hi.y(), hi.z());
}

}  // namespace
}  // namespace vantage

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: vantage_generate_samples OUTPUT_DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  const std::pair<const char*, vantage::Mesh> samples[] = {
      {"tunnel_bend.ply", vantage::MakeTunnelBend()},
      {"office_floor.ply", vantage::MakeOfficeFloor()},
      {"column_hall.ply", vantage::MakeColumnHall()},
  };
  for (const auto& [name, mesh] : samples) {
    const std::string path = dir + "/" + name;
    if (!vantage::WritePly(mesh, path)) {
      std::cerr << "vantage_generate_samples: cannot write " << path << "\n";
      return 1;
    }
    vantage::PrintSummary(name, mesh);
  }
  const vantage::Cloud cloud = vantage::SampleHallInterior(vantage::MakeColumnHall(), 40.0,
                                                           Eigen::Vector3d(16.0, 10.0, 3.0));
  const std::string cloud_path = dir + "/column_hall_cloud.ply";
  if (!vantage::WriteCloudPly(cloud, cloud_path)) {
    std::cerr << "vantage_generate_samples: cannot write " << cloud_path << "\n";
    return 1;
  }
  std::printf("column_hall_cloud.ply: %zu points with normals\n", cloud.points.size());
  return 0;
}
