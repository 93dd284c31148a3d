#include "core/geometry/triangle_mesh.h"

#include <cmath>

#include <Eigen/Geometry>

#include "core/common/angles.h"

namespace vantage {

int TriangleMesh::AddVertex(const Eigen::Vector3d& p_W) {
  vertices_W.push_back(p_W);
  return static_cast<int>(vertices_W.size()) - 1;
}

void TriangleMesh::AddTriangle(int a, int b, int c, const Eigen::Vector3d& facing) {
  const Eigen::Vector3d n = (vertices_W[b] - vertices_W[a]).cross(vertices_W[c] - vertices_W[a]);
  if (n.dot(facing) >= 0.0) {
    triangles.emplace_back(a, b, c);
  } else {
    triangles.emplace_back(a, c, b);
  }
}

void TriangleMesh::AddBox(const Eigen::Vector3d& center_W, const Eigen::Vector3d& size_m,
                          double yaw_rad) {
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).matrix();
  int corner[8];
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d local(((i & 1) ? 0.5 : -0.5) * size_m.x(),
                                ((i & 2) ? 0.5 : -0.5) * size_m.y(),
                                ((i & 4) ? 0.5 : -0.5) * size_m.z());
    corner[i] = AddVertex(center_W + rotation * local);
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

void TriangleMesh::AddAlignedBox(const Eigen::Vector3d& min_corner_W,
                                 const Eigen::Vector3d& max_corner_W) {
  AddBox(0.5 * (min_corner_W + max_corner_W), max_corner_W - min_corner_W);
}

void TriangleMesh::AddCylinder(const Eigen::Vector2d& center_xy_W, double radius_m, double z0_m,
                               double z1_m, int sides) {
  std::vector<int> bottom(sides), top(sides);
  for (int i = 0; i < sides; ++i) {
    const double angle = 2.0 * kPi * i / sides;
    const Eigen::Vector2d p =
        center_xy_W + radius_m * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    bottom[i] = AddVertex(Eigen::Vector3d(p.x(), p.y(), z0_m));
    top[i] = AddVertex(Eigen::Vector3d(p.x(), p.y(), z1_m));
  }
  const int bottom_centre = AddVertex(Eigen::Vector3d(center_xy_W.x(), center_xy_W.y(), z0_m));
  const int top_centre = AddVertex(Eigen::Vector3d(center_xy_W.x(), center_xy_W.y(), z1_m));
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

Eigen::Vector3d ProfilePointAt(const AxisSample& s, const Eigen::Vector2d& q) {
  const Eigen::Vector2d left(-s.t.y(), s.t.x());
  const Eigen::Vector2d xy = s.p + q.x() * left;
  return Eigen::Vector3d(xy.x(), xy.y(), q.y());
}

std::vector<std::vector<int>> TriangleMesh::AddSweptProfile(
    const std::vector<AxisSample>& axis, const std::vector<Eigen::Vector2d>& profile,
    const Eigen::Vector2d& inner_point) {
  const int ring_size = static_cast<int>(profile.size());
  std::vector<std::vector<int>> rings;
  for (const AxisSample& s : axis) {
    std::vector<int> ring;
    for (const Eigen::Vector2d& q : profile) ring.push_back(AddVertex(ProfilePointAt(s, q)));
    rings.push_back(ring);
  }
  for (size_t r = 0; r + 1 < rings.size(); ++r) {
    for (int k = 0; k < ring_size; ++k) {
      const int next = (k + 1) % ring_size;
      const int a = rings[r][k], b = rings[r][next], c = rings[r + 1][next], d = rings[r + 1][k];
      const Eigen::Vector3d centroid =
          0.25 * (vertices_W[a] + vertices_W[b] + vertices_W[c] + vertices_W[d]);
      const AxisSample mid{0.5 * (axis[r].p + axis[r + 1].p),
                           (axis[r].t + axis[r + 1].t).normalized()};
      const Eigen::Vector3d inward = ProfilePointAt(mid, inner_point) - centroid;
      AddTriangle(a, b, c, inward);
      AddTriangle(a, c, d, inward);
    }
  }
  return rings;
}

void TriangleMesh::AddCap(const std::vector<int>& ring, const Eigen::Vector3d& center_W,
                          const Eigen::Vector3d& facing) {
  const int centre = AddVertex(center_W);
  const size_t n = ring.size();
  for (size_t k = 0; k < n; ++k) AddTriangle(centre, ring[k], ring[(k + 1) % n], facing);
}

double TriangleMesh::Area() const {
  double area = 0.0;
  for (const Eigen::Vector3i& t : triangles) {
    area += 0.5 *
            (vertices_W[t[1]] - vertices_W[t[0]]).cross(vertices_W[t[2]] - vertices_W[t[0]]).norm();
  }
  return area;
}

}  // namespace vantage
