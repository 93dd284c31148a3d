// Writes the bundled sample maps of Vantage as binary little-endian PLY meshes:
//   tunnel_bend.ply   a horseshoe tunnel with a 90-degree bend, closed at the far end
//   office_floor.ply  rooms, doors and a corridor; every wall is a closed box
//   column_hall.ply   a hall with perimeter walls and eight columns
//   column_hall_cloud.ply  the hall's inner surfaces as a vertices-only cloud with normals
// World frame ENU, z up, metres; floors at z = 0. The output is deterministic.
//
// Usage: vantage_generate_samples OUTPUT_DIR

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vantage {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// A triangle mesh under construction. Triangles wind counter-clockwise seen from the side
/// their normal (b - a) x (c - a) points to.
struct Mesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<std::string> comments;

  int AddVertex(const Eigen::Vector3d& p) {
    vertices.push_back(p);
    return static_cast<int>(vertices.size()) - 1;
  }

  /// Adds triangle (a, b, c), flipped if needed so that its normal has a positive component
  /// along `facing` (the side the surface is seen from).
  void AddTriangle(int a, int b, int c, const Eigen::Vector3d& facing) {
    const Eigen::Vector3d n = (vertices[b] - vertices[a]).cross(vertices[c] - vertices[a]);
    if (n.dot(facing) >= 0.0) {
      triangles.emplace_back(a, b, c);
    } else {
      triangles.emplace_back(a, c, b);
    }
  }

  /// A closed box with outward normals: 8 vertices, 12 triangles. `yaw_rad` turns it about
  /// the vertical axis through its centre.
  void AddBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& size, double yaw_rad = 0.0) {
    const Eigen::Matrix3d rotation = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).matrix();
    int corner[8];
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d local(((i & 1) ? 0.5 : -0.5) * size.x(),
                                  ((i & 2) ? 0.5 : -0.5) * size.y(),
                                  ((i & 4) ? 0.5 : -0.5) * size.z());
      corner[i] = AddVertex(centre + rotation * local);
    }
    // Each face: four corners in cyclic order and its outward axis.
    const int faces[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4},
                             {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};
    const Eigen::Vector3d outward[6] = {-Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitX(),
                                        -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitY(),
                                        -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()};
    for (int f = 0; f < 6; ++f) {
      const Eigen::Vector3d facing = rotation * outward[f];
      AddTriangle(corner[faces[f][0]], corner[faces[f][1]], corner[faces[f][2]], facing);
      AddTriangle(corner[faces[f][0]], corner[faces[f][2]], corner[faces[f][3]], facing);
    }
  }

  /// A box given by its axis-aligned corners.
  void AddAlignedBox(const Eigen::Vector3d& min_corner, const Eigen::Vector3d& max_corner) {
    AddBox(0.5 * (min_corner + max_corner), max_corner - min_corner);
  }

  /// A closed vertical cylinder (a prism with `sides` faces) standing on z = z0, with caps.
  void AddCylinder(const Eigen::Vector2d& centre_xy, double radius_m, double z0, double z1,
                   int sides) {
    std::vector<int> bottom(sides), top(sides);
    for (int i = 0; i < sides; ++i) {
      const double angle = 2.0 * kPi * i / sides;
      const Eigen::Vector2d p =
          centre_xy + radius_m * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      bottom[i] = AddVertex(Eigen::Vector3d(p.x(), p.y(), z0));
      top[i] = AddVertex(Eigen::Vector3d(p.x(), p.y(), z1));
    }
    const int bottom_centre = AddVertex(Eigen::Vector3d(centre_xy.x(), centre_xy.y(), z0));
    const int top_centre = AddVertex(Eigen::Vector3d(centre_xy.x(), centre_xy.y(), z1));
    for (int i = 0; i < sides; ++i) {
      const int j = (i + 1) % sides;
      const double mid = 2.0 * kPi * (i + 0.5) / sides;
      const Eigen::Vector3d radial(std::cos(mid), std::sin(mid), 0.0);
      AddTriangle(bottom[i], bottom[j], top[j], radial);
      AddTriangle(bottom[i], top[j], top[i], radial);
      AddTriangle(bottom_centre, bottom[j], bottom[i], -Eigen::Vector3d::UnitZ());
      AddTriangle(top_centre, top[i], top[j], Eigen::Vector3d::UnitZ());
    }
  }
};

// ---------------------------------------------------------------------------------------------
// Tunnel with a 90-degree bend

/// A point of the tunnel axis at floor level and its unit direction of travel.
struct AxisSample {
  Eigen::Vector2d p;
  Eigen::Vector2d t;
};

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
  const int ring_size = static_cast<int>(profile.size());
  const Eigen::Vector2d axis_point(0.0, 0.5 * (kWallHeight + kArchRadius));  // inside the loop

  Mesh mesh;
  auto to_world = [](const AxisSample& s, const Eigen::Vector2d& q) {
    const Eigen::Vector2d left(-s.t.y(), s.t.x());
    const Eigen::Vector2d xy = s.p + q.x() * left;
    return Eigen::Vector3d(xy.x(), xy.y(), q.y());
  };
  std::vector<std::vector<int>> rings;
  for (const AxisSample& s : axis) {
    std::vector<int> ring;
    for (const Eigen::Vector2d& q : profile) ring.push_back(mesh.AddVertex(to_world(s, q)));
    rings.push_back(ring);
  }
  // Inner surface: every normal points towards the tunnel axis.
  for (size_t r = 0; r + 1 < rings.size(); ++r) {
    for (int k = 0; k < ring_size; ++k) {
      const int next = (k + 1) % ring_size;
      const int a = rings[r][k], b = rings[r][next], c = rings[r + 1][next], d = rings[r + 1][k];
      const Eigen::Vector3d centroid =
          0.25 * (mesh.vertices[a] + mesh.vertices[b] + mesh.vertices[c] + mesh.vertices[d]);
      const AxisSample mid{0.5 * (axis[r].p + axis[r + 1].p),
                           (axis[r].t + axis[r + 1].t).normalized()};
      const Eigen::Vector3d inward = to_world(mid, axis_point) - centroid;
      mesh.AddTriangle(a, b, c, inward);
      mesh.AddTriangle(a, c, d, inward);
    }
  }
  // End cap at the far end, seen from inside the tunnel (normal against the travel).
  const AxisSample& last = axis.back();
  const int cap_centre = mesh.AddVertex(to_world(last, axis_point));
  const Eigen::Vector3d back(-last.t.x(), -last.t.y(), 0.0);
  for (int k = 0; k < ring_size; ++k) {
    mesh.AddTriangle(cap_centre, rings.back()[k], rings.back()[(k + 1) % ring_size], back);
  }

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
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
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

template <typename T>
void AppendLittleEndian(std::string* bytes, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));  // x86-64 and ARM64 are little-endian
  bytes->append(raw, sizeof(T));
}

/// Rounds to micrometres and turns -0 into 0, so that rounding noise never reaches the file.
float Snap(double value) {
  double snapped = std::round(value * 1e6) / 1e6;
  if (snapped == 0.0) snapped = 0.0;
  return static_cast<float>(snapped);
}

/// The start of a binary PLY header up to the x, y, z vertex properties.
std::string PlyHeaderStart(const std::vector<std::string>& comments, size_t vertex_count) {
  std::string header = "ply\nformat binary_little_endian 1.0\n";
  for (const std::string& comment : comments) header += "comment " + comment + "\n";
  header += "element vertex " + std::to_string(vertex_count) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  return header;
}

bool WriteBytes(const std::string& bytes, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(out);
}

bool WritePly(const Mesh& mesh, const std::string& path) {
  std::string bytes = PlyHeaderStart(mesh.comments, mesh.vertices.size());
  bytes += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  bytes += "property list uchar int vertex_indices\nend_header\n";
  for (const Eigen::Vector3d& v : mesh.vertices) {
    for (int axis = 0; axis < 3; ++axis) AppendLittleEndian(&bytes, Snap(v[axis]));
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    AppendLittleEndian(&bytes, uint8_t{3});
    for (int k = 0; k < 3; ++k) AppendLittleEndian(&bytes, static_cast<int32_t>(t[k]));
  }
  return WriteBytes(bytes, path);
}

bool WriteCloudPly(const Cloud& cloud, const std::string& path) {
  std::string bytes = PlyHeaderStart(cloud.comments, cloud.points.size());
  bytes += "property float nx\nproperty float ny\nproperty float nz\nend_header\n";
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    for (int axis = 0; axis < 3; ++axis) AppendLittleEndian(&bytes, Snap(cloud.points[i][axis]));
    for (int axis = 0; axis < 3; ++axis) AppendLittleEndian(&bytes, Snap(cloud.normals[i][axis]));
  }
  return WriteBytes(bytes, path);
}

void PrintSummary(const std::string& name, const Mesh& mesh) {
  Eigen::Vector3d lo = mesh.vertices.front(), hi = mesh.vertices.front();
  double area = 0.0;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    area += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                      .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]])
                      .norm();
  }
  std::printf(
      "%s: %zu vertices, %zu triangles, area %.2f m^2, box [%.3f %.3f %.3f] .. "
      "[%.3f %.3f %.3f]\n",
      name.c_str(), mesh.vertices.size(), mesh.triangles.size(), area, lo.x(), lo.y(), lo.z(),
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
