#include "core/sim/world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_set>

namespace vantage {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kLeafSize = 4;

// Length of each leg of the path (w_i -> w_i+1, and w_n -> w_0 when looping).
std::vector<double> LegLengths(const MovingBox& box) {
  std::vector<double> lengths;
  const size_t n = box.waypoints_W.size();
  for (size_t i = 0; i + 1 < n; ++i) {
    lengths.push_back((box.waypoints_W[i + 1] - box.waypoints_W[i]).norm());
  }
  if (box.loop && n >= 2) lengths.push_back((box.waypoints_W[0] - box.waypoints_W[n - 1]).norm());
  return lengths;
}

// Position along the path and the leg direction (unit, or zero) at arc length s from w0, where
// the path is traversed forward only (the ping-pong is folded in by the caller).
void PointAlong(const MovingBox& box, const std::vector<double>& lengths, double s,
                Eigen::Vector3d* p, Eigen::Vector3d* dir) {
  const size_t n = box.waypoints_W.size();
  for (size_t i = 0; i < lengths.size(); ++i) {
    const Eigen::Vector3d& a = box.waypoints_W[i];
    const Eigen::Vector3d& b = box.waypoints_W[(i + 1) % n];
    if (s <= lengths[i] || i + 1 == lengths.size()) {
      if (lengths[i] <= 0.0) {
        *p = a;
        *dir = Eigen::Vector3d::Zero();
      } else {
        const double f = std::clamp(s / lengths[i], 0.0, 1.0);
        *p = a + f * (b - a);
        *dir = (b - a) / lengths[i];
      }
      return;
    }
    s -= lengths[i];
  }
  *p = box.waypoints_W.empty() ? Eigen::Vector3d::Zero() : box.waypoints_W[0];
  *dir = Eigen::Vector3d::Zero();
}

void MovingState(const MovingBox& box, double t_s, Eigen::Vector3d* p, Eigen::Vector3d* v) {
  *v = Eigen::Vector3d::Zero();
  if (box.waypoints_W.empty()) {
    *p = Eigen::Vector3d::Zero();
    return;
  }
  const std::vector<double> lengths = LegLengths(box);
  double total = 0.0;
  for (double l : lengths) total += l;
  if (total <= 0.0 || box.speed_mps <= 0.0 || t_s <= 0.0) {
    *p = box.waypoints_W[0];
    if (total > 0.0 && box.speed_mps > 0.0) {
      Eigen::Vector3d dir;
      PointAlong(box, lengths, 0.0, p, &dir);
      *v = dir * box.speed_mps;
    }
    return;
  }
  const double s = box.speed_mps * t_s;
  Eigen::Vector3d dir;
  if (box.loop) {
    PointAlong(box, lengths, std::fmod(s, total), p, &dir);
    *v = dir * box.speed_mps;
    return;
  }
  // Ping-pong: a period of 2 * total, forward then backward.
  const double phase = std::fmod(s, 2.0 * total);
  if (phase <= total) {
    PointAlong(box, lengths, phase, p, &dir);
    *v = dir * box.speed_mps;
  } else {
    PointAlong(box, lengths, 2.0 * total - phase, p, &dir);
    *v = -dir * box.speed_mps;
  }
}

// Slab test of a ray against an axis-aligned box; returns the entry distance or +inf.
inline double RayAabb(const Eigen::Vector3d& o, const Eigen::Vector3d& inv_d,
                      const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double s_max) {
  double t0 = 0.0, t1 = s_max;
  for (int k = 0; k < 3; ++k) {
    const double a = (lo[k] - o[k]) * inv_d[k];
    const double b = (hi[k] - o[k]) * inv_d[k];
    // NaN (0 * inf) comparisons are false and leave t0/t1 unchanged: a ray in the slab plane.
    const double near = a < b ? a : b;
    const double far = a < b ? b : a;
    if (near > t0) t0 = near;
    if (far < t1) t1 = far;
  }
  return t0 <= t1 ? t0 : kInf;
}

// Moller-Trumbore, both faces, for the triangle a, a + e1, a + e2. Returns the distance or +inf.
inline double RayTriangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                          const Eigen::Vector3d& a, const Eigen::Vector3d& e1,
                          const Eigen::Vector3d& e2) {
  const Eigen::Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-14) return kInf;
  const double inv = 1.0 / det;
  const Eigen::Vector3d t = o - a;
  const double u = t.dot(p) * inv;
  if (u < 0.0 || u > 1.0) return kInf;
  const Eigen::Vector3d q = t.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < 0.0 || u + v > 1.0) return kInf;
  const double s = e2.dot(q) * inv;
  return s > 0.0 ? s : kInf;
}

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

inline double AabbDistanceSq(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                             const Eigen::Vector3d& hi) {
  const Eigen::Vector3d q = p.cwiseMax(lo).cwiseMin(hi);
  return (p - q).squaredNorm();
}

// Box frame helpers: world point/direction into the box frame (origin at the centre).
inline Eigen::Vector3d ToBox(const OrientedBox& box, const Eigen::Vector3d& p_W) {
  const double c = std::cos(box.yaw_rad), s = std::sin(box.yaw_rad);
  const Eigen::Vector3d d = p_W - box.center_W;
  return Eigen::Vector3d(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
}
inline Eigen::Vector3d DirToBox(const OrientedBox& box, const Eigen::Vector3d& d_W) {
  const double c = std::cos(box.yaw_rad), s = std::sin(box.yaw_rad);
  return Eigen::Vector3d(c * d_W.x() + s * d_W.y(), -s * d_W.x() + c * d_W.y(), d_W.z());
}

double RayBox(const OrientedBox& box, const Eigen::Vector3d& o_W, const Eigen::Vector3d& d_W,
              double s_max) {
  const Eigen::Vector3d o = ToBox(box, o_W);
  const Eigen::Vector3d d = DirToBox(box, d_W);
  const Eigen::Vector3d half = 0.5 * box.size_m;
  const Eigen::Vector3d inv(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
  // A ray starting inside the box hits it at once.
  if ((o.array().abs() <= half.array()).all()) return 0.0;
  const double s = RayAabb(o, inv, -half, half, s_max);
  return s > 0.0 ? s : kInf;
}

OrientedBox MovingAsBox(const MovingBox& m, double t_s) {
  OrientedBox b;
  b.center_W = MovingBoxCenterAt(m, t_s);
  b.size_m = m.size_m;
  return b;
}

}  // namespace

Eigen::Vector3d MovingBoxBaseAt(const MovingBox& box, double t_s) {
  Eigen::Vector3d p, v;
  MovingState(box, t_s, &p, &v);
  return p;
}

Eigen::Vector3d MovingBoxVelocityAt(const MovingBox& box, double t_s) {
  Eigen::Vector3d p, v;
  MovingState(box, t_s, &p, &v);
  return v;
}

Eigen::Vector3d MovingBoxCenterAt(const MovingBox& box, double t_s) {
  return MovingBoxBaseAt(box, t_s) + Eigen::Vector3d(0.0, 0.0, 0.5 * box.size_m.z());
}

double DistanceToBox(const OrientedBox& box, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d q = ToBox(box, p_W).cwiseAbs() - 0.5 * box.size_m;
  return q.cwiseMax(0.0).norm();
}

const char* WorldObjectName(WorldObject object) {
  switch (object) {
    case WorldObject::kNone:
      return "none";
    case WorldObject::kReferenceMap:
      return "reference_map";
    case WorldObject::kStaticBox:
      return "static_box";
    case WorldObject::kMovingBox:
      return "moving_box";
    case WorldObject::kFloor:
      return "floor";
    case WorldObject::kCeiling:
      return "ceiling";
  }
  return "none";
}

Status WorldDescription::Validate() const {
  for (size_t i = 0; i < vertices_W.size(); ++i) {
    if (!vertices_W[i].allFinite()) {
      return Status::InvalidArgument("vertices_W[" + std::to_string(i) + "] is not finite");
    }
  }
  const int nv = static_cast<int>(vertices_W.size());
  for (size_t i = 0; i < triangles.size(); ++i) {
    if ((triangles[i].array() < 0).any() || (triangles[i].array() >= nv).any()) {
      return Status::InvalidArgument("triangles[" + std::to_string(i) +
                                     "] names a vertex out of range");
    }
  }
  if (!voxel_centers_W.empty() && !(voxel_size_m > 0.0 && std::isfinite(voxel_size_m))) {
    return Status::InvalidArgument("voxel_size_m must be positive when voxels are given");
  }
  for (size_t i = 0; i < voxel_centers_W.size(); ++i) {
    if (!voxel_centers_W[i].allFinite()) {
      return Status::InvalidArgument("voxel_centers_W[" + std::to_string(i) + "] is not finite");
    }
  }
  for (size_t i = 0; i < static_boxes.size(); ++i) {
    const OrientedBox& b = static_boxes[i];
    if (!b.center_W.allFinite() || !b.size_m.allFinite() || !std::isfinite(b.yaw_rad) ||
        (b.size_m.array() <= 0.0).any()) {
      return Status::InvalidArgument("static_boxes[" + std::to_string(i) +
                                     "] needs a finite centre and yaw and positive sizes");
    }
  }
  for (size_t i = 0; i < moving_boxes.size(); ++i) {
    const MovingBox& m = moving_boxes[i];
    const std::string name = "moving_boxes[" + std::to_string(i) + "]";
    if (!m.size_m.allFinite() || (m.size_m.array() <= 0.0).any()) {
      return Status::InvalidArgument(name + ".size_m must be positive");
    }
    if (!(m.speed_mps >= 0.0) || !std::isfinite(m.speed_mps)) {
      return Status::InvalidArgument(name + ".speed_mps must be finite and >= 0");
    }
    if (m.waypoints_W.empty()) return Status::InvalidArgument(name + ".waypoints_W is empty");
    for (const auto& w : m.waypoints_W) {
      if (!w.allFinite()) return Status::InvalidArgument(name + ".waypoints_W is not finite");
    }
  }
  if (ceiling_z_m && !std::isfinite(*ceiling_z_m)) {
    return Status::InvalidArgument("ceiling_z_m must be finite");
  }
  return Status::Ok();
}

Status World::Build(const WorldDescription& d, World* world) {
  Status status = d.Validate();
  if (!status.ok()) return status;
  World w;
  w.vertices_W_ = d.vertices_W;
  w.triangles_ = d.triangles;
  // Voxels: emit only faces without an occupied neighbour, outward normals (CCW from outside).
  if (!d.voxel_centers_W.empty()) {
    const double h = d.voxel_size_m;
    auto key = [h](const Eigen::Vector3d& c) {
      const int64_t x = static_cast<int64_t>(std::floor(c.x() / h + 0.5)) + (1 << 20);
      const int64_t y = static_cast<int64_t>(std::floor(c.y() / h + 0.5)) + (1 << 20);
      const int64_t z = static_cast<int64_t>(std::floor(c.z() / h + 0.5)) + (1 << 20);
      return (x << 42) | (y << 21) | z;
    };
    std::unordered_set<int64_t> occupied;
    for (const auto& c : d.voxel_centers_W) occupied.insert(key(c));
    for (const auto& c : d.voxel_centers_W) {
      for (int axis = 0; axis < 3; ++axis) {
        for (int sign = -1; sign <= 1; sign += 2) {
          Eigen::Vector3d n = Eigen::Vector3d::Zero();
          n[axis] = sign;
          if (occupied.count(key(c + h * n))) continue;
          const Eigen::Vector3d u = Eigen::Vector3d::Unit((axis + 1) % 3) * (0.5 * h);
          const Eigen::Vector3d v = Eigen::Vector3d::Unit((axis + 2) % 3) * (0.5 * h);
          const Eigen::Vector3d f = c + 0.5 * h * n;
          const int base = static_cast<int>(w.vertices_W_.size());
          w.vertices_W_.push_back(f - u - v);
          w.vertices_W_.push_back(f + u - v);
          w.vertices_W_.push_back(f + u + v);
          w.vertices_W_.push_back(f - u + v);
          // u x v = +axis; flip the winding for the negative face.
          if (sign > 0) {
            w.triangles_.emplace_back(base, base + 1, base + 2);
            w.triangles_.emplace_back(base, base + 2, base + 3);
          } else {
            w.triangles_.emplace_back(base, base + 2, base + 1);
            w.triangles_.emplace_back(base, base + 3, base + 2);
          }
        }
      }
    }
  }
  w.static_boxes_ = d.static_boxes;
  w.moving_boxes_ = d.moving_boxes;
  w.floor_ = d.floor;
  if (!w.vertices_W_.empty()) {
    w.map_min_W_ = w.vertices_W_[0];
    w.map_max_W_ = w.vertices_W_[0];
    for (const auto& v : w.vertices_W_) {
      w.map_min_W_ = w.map_min_W_.cwiseMin(v);
      w.map_max_W_ = w.map_max_W_.cwiseMax(v);
    }
  }
  if (!d.open_sky) {
    w.ceiling_z_m_ = d.ceiling_z_m ? *d.ceiling_z_m : w.map_max_W_.z();
  }
  const int n = static_cast<int>(w.triangles_.size());
  w.order_.resize(n);
  std::vector<Eigen::Vector3d> centroids(n);
  for (int i = 0; i < n; ++i) {
    w.order_[i] = i;
    const Eigen::Vector3i& t = w.triangles_[i];
    centroids[i] = (w.vertices_W_[t[0]] + w.vertices_W_[t[1]] + w.vertices_W_[t[2]]) / 3.0;
  }
  if (n > 0) {
    w.nodes_.reserve(2 * n / kLeafSize + 2);
    w.BuildNode(0, n, centroids);
  }
  w.packed_.resize(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3i& t = w.triangles_[w.order_[i]];
    const Eigen::Vector3d& a = w.vertices_W_[t[0]];
    w.packed_[i] = {a, w.vertices_W_[t[1]] - a, w.vertices_W_[t[2]] - a};
  }
  *world = std::move(w);
  return Status::Ok();
}

int World::BuildNode(int begin, int end, std::vector<Eigen::Vector3d>& centroids) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(Node());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = Eigen::Vector3d::Constant(-kInf);
  Eigen::Vector3d clo = lo, chi = hi;
  for (int i = begin; i < end; ++i) {
    const Eigen::Vector3i& t = triangles_[order_[i]];
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(vertices_W_[t[k]]);
      hi = hi.cwiseMax(vertices_W_[t[k]]);
    }
    clo = clo.cwiseMin(centroids[order_[i]]);
    chi = chi.cwiseMax(centroids[order_[i]]);
  }
  nodes_[index].lo = lo;
  nodes_[index].hi = hi;
  if (end - begin <= kLeafSize) {
    nodes_[index].first = begin;
    nodes_[index].count = end - begin;
    return index;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  // Median split; ties broken by triangle index so that the tree is deterministic.
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) {
                     const double ca = centroids[a][axis], cb = centroids[b][axis];
                     return ca < cb || (ca == cb && a < b);
                   });
  BuildNode(begin, mid, centroids);
  const int right = BuildNode(mid, end, centroids);
  nodes_[index].first = right;
  nodes_[index].count = 0;
  return index;
}

void World::RayMap(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* best_s,
                   int* best_tri) const {
  if (nodes_.empty()) return;
  const Eigen::Vector3d inv(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
  int stack[128];
  int top = 0;
  if (RayAabb(o, inv, nodes_[0].lo, nodes_[0].hi, *best_s) == kInf) return;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const PackedTriangle& t = packed_[i];
        const double s = RayTriangle(o, d, t.a, t.e1, t.e2);
        if (s < *best_s) {
          *best_s = s;
          *best_tri = order_[i];
        }
      }
      continue;
    }
    const int left = static_cast<int>(&node - nodes_.data()) + 1;
    const int right = node.first;
    const double sl = RayAabb(o, inv, nodes_[left].lo, nodes_[left].hi, *best_s);
    const double sr = RayAabb(o, inv, nodes_[right].lo, nodes_[right].hi, *best_s);
    // Push the farther child first so that the nearer one is visited first.
    if (sl <= sr) {
      if (sr != kInf) stack[top++] = right;
      if (sl != kInf) stack[top++] = left;
    } else {
      if (sl != kInf) stack[top++] = left;
      if (sr != kInf) stack[top++] = right;
    }
  }
}

void World::NearestMap(const Eigen::Vector3d& p, double* best_sq, int* best_tri) const {
  if (nodes_.empty()) return;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (AabbDistanceSq(p, node.lo, node.hi) >= *best_sq) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const Eigen::Vector3i& t = triangles_[order_[i]];
        const Eigen::Vector3d q =
            ClosestOnTriangle(p, vertices_W_[t[0]], vertices_W_[t[1]], vertices_W_[t[2]]);
        const double sq = (p - q).squaredNorm();
        if (sq < *best_sq) {
          *best_sq = sq;
          *best_tri = order_[i];
        }
      }
      continue;
    }
    const int left = static_cast<int>(&node - nodes_.data()) + 1;
    const int right = node.first;
    const double dl = AabbDistanceSq(p, nodes_[left].lo, nodes_[left].hi);
    const double dr = AabbDistanceSq(p, nodes_[right].lo, nodes_[right].hi);
    if (dl <= dr) {
      if (dr < *best_sq) stack[top++] = right;
      if (dl < *best_sq) stack[top++] = left;
    } else {
      if (dl < *best_sq) stack[top++] = left;
      if (dr < *best_sq) stack[top++] = right;
    }
  }
}

std::optional<WorldRayHit> World::CastRay(const Eigen::Vector3d& origin_W,
                                          const Eigen::Vector3d& direction_W, double max_range_m,
                                          double t_s, unsigned layers) const {
  const double norm = direction_W.norm();
  if (!(norm > 0.0) || !(max_range_m > 0.0)) return std::nullopt;
  const Eigen::Vector3d d = direction_W / norm;
  WorldRayHit best;
  double best_s = max_range_m;
  bool found = false;
  if (layers & kLayerReferenceMap) {
    int tri = -1;
    double s = best_s;
    RayMap(origin_W, d, &s, &tri);
    if (tri >= 0) {
      best_s = s;
      best = {s, WorldObject::kReferenceMap, tri};
      found = true;
    }
  }
  if (layers & kLayerStaticBoxes) {
    for (size_t i = 0; i < static_boxes_.size(); ++i) {
      const double s = RayBox(static_boxes_[i], origin_W, d, best_s);
      if (s <= best_s && s != kInf) {
        best_s = s;
        best = {s, WorldObject::kStaticBox, static_cast<int>(i)};
        found = true;
      }
    }
  }
  if (layers & kLayerMovingBoxes) {
    for (size_t i = 0; i < moving_boxes_.size(); ++i) {
      const double s = RayBox(MovingAsBox(moving_boxes_[i], t_s), origin_W, d, best_s);
      if (s <= best_s && s != kInf) {
        best_s = s;
        best = {s, WorldObject::kMovingBox, static_cast<int>(i)};
        found = true;
      }
    }
  }
  if (layers & kLayerFloorCeiling) {
    if (floor_ && d.z() < 0.0) {
      const double s = -origin_W.z() / d.z();
      if (s > 0.0 && s <= best_s) {
        best_s = s;
        best = {s, WorldObject::kFloor, -1};
        found = true;
      }
    }
    if (ceiling_z_m_ && d.z() > 0.0) {
      const double s = (*ceiling_z_m_ - origin_W.z()) / d.z();
      if (s > 0.0 && s <= best_s) {
        best_s = s;
        best = {s, WorldObject::kCeiling, -1};
        found = true;
      }
    }
  }
  if (!found) return std::nullopt;
  return best;
}

bool World::SegmentIsFree(const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W, double t_s,
                          unsigned layers, double end_tolerance_m) const {
  const Eigen::Vector3d ab = b_W - a_W;
  const double length = ab.norm();
  if (length <= 2.0 * end_tolerance_m) return true;
  const Eigen::Vector3d d = ab / length;
  return !CastRay(a_W + end_tolerance_m * d, d, length - 2.0 * end_tolerance_m, t_s, layers);
}

WorldDistance World::Distance(const Eigen::Vector3d& p_W, double t_s, unsigned layers) const {
  WorldDistance best{kInf, WorldObject::kNone, -1};
  if (layers & kLayerReferenceMap) {
    double sq = kInf;
    int tri = -1;
    NearestMap(p_W, &sq, &tri);
    if (tri >= 0) best = {std::sqrt(sq), WorldObject::kReferenceMap, tri};
  }
  if (layers & kLayerStaticBoxes) {
    for (size_t i = 0; i < static_boxes_.size(); ++i) {
      const double dist = DistanceToBox(static_boxes_[i], p_W);
      if (dist < best.distance_m) best = {dist, WorldObject::kStaticBox, static_cast<int>(i)};
    }
  }
  if (layers & kLayerMovingBoxes) {
    for (size_t i = 0; i < moving_boxes_.size(); ++i) {
      const double dist = DistanceToBox(MovingAsBox(moving_boxes_[i], t_s), p_W);
      if (dist < best.distance_m) best = {dist, WorldObject::kMovingBox, static_cast<int>(i)};
    }
  }
  if (layers & kLayerFloorCeiling) {
    if (floor_) {
      const double dist = std::max(0.0, p_W.z());
      if (dist < best.distance_m) best = {dist, WorldObject::kFloor, -1};
    }
    if (ceiling_z_m_) {
      const double dist = std::max(0.0, *ceiling_z_m_ - p_W.z());
      if (dist < best.distance_m) best = {dist, WorldObject::kCeiling, -1};
    }
  }
  return best;
}

}  // namespace vantage
