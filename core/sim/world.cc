#include "core/sim/world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_set>

#include <embree3/rtcore.h>
#include <tbb/task_arena.h>

namespace vantage {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kLeafSize = 4;
// BVH build: centroid bins of the surface area heuristic, and the depth below which it is used
// (deeper nodes are split at the median, which bounds the traversal stacks).
constexpr int kSahBins = 16;
constexpr int kMaxSahDepth = 48;

inline int SahBin(double c, double lo, double extent) {
  const int b = static_cast<int>((c - lo) / extent * kSahBins);
  return std::clamp(b, 0, kSahBins - 1);
}

inline double HalfArea(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d e = (hi - lo).cwiseMax(0.0);
  return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
}

// Number of legs of the path: w_i -> w_i+1, and w_n -> w_0 when looping.
int LegCount(const MovingBox& box) {
  const int n = static_cast<int>(box.waypoints_W.size());
  int legs = n >= 1 ? n - 1 : 0;
  if (box.loop && n >= 2) ++legs;
  return legs;
}

// Length of leg i (see LegCount).
double LegLength(const MovingBox& box, int i) {
  const size_t n = box.waypoints_W.size();
  const size_t j = static_cast<size_t>(i);
  return (box.waypoints_W[(j + 1) % n] - box.waypoints_W[j]).norm();
}

// Position along the path and the leg direction (unit, or zero) at arc length s from w0, where
// the path is traversed forward only (the ping-pong is folded in by the caller). length_of(i)
// gives the length of leg i of `legs`.
template <typename LengthOf>
void PointAlong(const MovingBox& box, int legs, const LengthOf& length_of, double s,
                Eigen::Vector3d* p, Eigen::Vector3d* dir) {
  const size_t n = box.waypoints_W.size();
  for (int i = 0; i < legs; ++i) {
    const size_t j = static_cast<size_t>(i);
    const Eigen::Vector3d& a = box.waypoints_W[j];
    const Eigen::Vector3d& b = box.waypoints_W[(j + 1) % n];
    const double length = length_of(i);
    if (s <= length || i + 1 == legs) {
      if (length <= 0.0) {
        *p = a;
        *dir = Eigen::Vector3d::Zero();
      } else {
        const double f = std::clamp(s / length, 0.0, 1.0);
        *p = a + f * (b - a);
        *dir = (b - a) / length;
      }
      return;
    }
    s -= length;
  }
  *p = box.waypoints_W.empty() ? Eigen::Vector3d::Zero() : box.waypoints_W[0];
  *dir = Eigen::Vector3d::Zero();
}

// MovingState for a box with stops (MovingBoxDwells): walks the visits of one period, standing
// dwell_s[k] at each. Ping-pong visits w0, w1, ..., wn, w(n-1), ..., w1; a loop visits w0 ... wn.
// Requires total > 0 and speed > 0. Allocates nothing.
template <typename LengthOf>
void DwellState(const MovingBox& box, const LengthOf& length_of, double t_s, Eigen::Vector3d* p,
                Eigen::Vector3d* v) {
  const int n = static_cast<int>(box.waypoints_W.size());
  const int visits = box.loop ? n : 2 * (n - 1);
  *p = box.waypoints_W[0];
  *v = Eigen::Vector3d::Zero();
  // Visit j: its waypoint, the next waypoint and the leg between them.
  auto visit = [&](int j, int* at, int* to, double* length) {
    if (box.loop) {
      *at = j;
      *to = (j + 1) % n;
      *length = length_of(j);
    } else if (j < n - 1) {
      *at = j;
      *to = j + 1;
      *length = length_of(j);
    } else {
      *at = 2 * (n - 1) - j;
      *to = *at - 1;
      *length = length_of(*to);
    }
  };
  double period = 0.0;
  for (int j = 0; j < visits; ++j) {
    int at, to;
    double length;
    visit(j, &at, &to, &length);
    period += box.dwell_s[static_cast<size_t>(at)] + length / box.speed_mps;
  }
  double phase = t_s > 0.0 ? std::fmod(t_s, period) : 0.0;
  for (int j = 0; j < visits; ++j) {
    int at, to;
    double length;
    visit(j, &at, &to, &length);
    const Eigen::Vector3d& a = box.waypoints_W[static_cast<size_t>(at)];
    const Eigen::Vector3d& b = box.waypoints_W[static_cast<size_t>(to)];
    const double dwell = box.dwell_s[static_cast<size_t>(at)];
    if (phase < dwell || (t_s <= 0.0 && dwell > 0.0)) {
      *p = a;
      *v = Eigen::Vector3d::Zero();
      return;
    }
    phase -= dwell;
    const double walk_s = length / box.speed_mps;
    if (phase < walk_s || j + 1 == visits) {
      if (length <= 0.0) {
        *p = a;
        *v = Eigen::Vector3d::Zero();
      } else {
        const double f = std::clamp(phase / walk_s, 0.0, 1.0);
        *p = a + f * (b - a);
        *v = (b - a) / length * box.speed_mps;
      }
      return;
    }
    phase -= walk_s;
  }
}

// Base centre and velocity of `box` at t_s; `total` is the sum of the leg lengths in leg order.
// Allocates nothing.
template <typename LengthOf>
void MovingState(const MovingBox& box, int legs, const LengthOf& length_of, double total,
                 double t_s, Eigen::Vector3d* p, Eigen::Vector3d* v) {
  *v = Eigen::Vector3d::Zero();
  if (box.waypoints_W.empty()) {
    *p = Eigen::Vector3d::Zero();
    return;
  }
  if (total > 0.0 && box.speed_mps > 0.0 && MovingBoxDwells(box)) {
    DwellState(box, length_of, t_s, p, v);
    return;
  }
  if (total <= 0.0 || box.speed_mps <= 0.0 || t_s <= 0.0) {
    *p = box.waypoints_W[0];
    if (total > 0.0 && box.speed_mps > 0.0) {
      Eigen::Vector3d dir;
      PointAlong(box, legs, length_of, 0.0, p, &dir);
      *v = dir * box.speed_mps;
    }
    return;
  }
  const double s = box.speed_mps * t_s;
  Eigen::Vector3d dir;
  if (box.loop) {
    PointAlong(box, legs, length_of, std::fmod(s, total), p, &dir);
    *v = dir * box.speed_mps;
    return;
  }
  // Ping-pong: a period of 2 * total, forward then backward.
  const double phase = std::fmod(s, 2.0 * total);
  if (phase <= total) {
    PointAlong(box, legs, length_of, phase, p, &dir);
    *v = dir * box.speed_mps;
  } else {
    PointAlong(box, legs, length_of, 2.0 * total - phase, p, &dir);
    *v = -dir * box.speed_mps;
  }
}

// MovingState computing the leg lengths on the fly.
void MovingState(const MovingBox& box, double t_s, Eigen::Vector3d* p, Eigen::Vector3d* v) {
  const int legs = LegCount(box);
  auto length_of = [&box](int i) { return LegLength(box, i); };
  double total = 0.0;
  for (int i = 0; i < legs; ++i) total += length_of(i);
  MovingState(box, legs, length_of, total, t_s, p, v);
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

// The distance RayTriangle computes, without its inside test: where the ray meets the plane of
// the triangle a, a + e1, a + e2 (the same operations, so the same bits for a ray that hits);
// +inf when the ray is parallel to the plane or meets it at s <= 0.
inline double RayTrianglePlane(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                               const Eigen::Vector3d& a, const Eigen::Vector3d& e1,
                               const Eigen::Vector3d& e2) {
  const Eigen::Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-14) return kInf;
  const double inv = 1.0 / det;
  const Eigen::Vector3d q = (o - a).cross(e1);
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

// Box frame helpers: world point/direction into the box frame (origin at the centre), with the
// cos/sin of the yaw given.
inline Eigen::Vector3d ToBoxFrame(const Eigen::Vector3d& center_W, double c, double s,
                                  const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d d = p_W - center_W;
  return Eigen::Vector3d(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
}
inline Eigen::Vector3d DirToBoxFrame(double c, double s, const Eigen::Vector3d& d_W) {
  return Eigen::Vector3d(c * d_W.x() + s * d_W.y(), -s * d_W.x() + c * d_W.y(), d_W.z());
}

// One Embree device for the process, made on first use; null if Embree refused (the error is
// then reported by World::Build).
RTCDevice SharedEmbreeDevice() {
  struct Holder {
    RTCDevice device = rtcNewDevice("verbose=0");
    ~Holder() {
      if (device) rtcReleaseDevice(device);
    }
  };
  static Holder holder;
  return holder.device;
}

// Widened far end of an Embree query whose double-precision bound is s [m] from origin o: Embree
// computes in single precision, so a triangle nearer than s in double precision may come out a
// few float roundings beyond s (about 1e-7 relative to the coordinates and the distance). The
// margin is 100 times that; candidates beyond s are then dropped in double precision.
inline float EmbreeFar(const Eigen::Vector3d& o, double s) {
  return static_cast<float>(s + 1e-5 * (1.0 + s + o.cwiseAbs().maxCoeff()));
}

}  // namespace

// The map triangles in an Embree scene, and the same triangles in double precision (first corner
// and the two edges from it, exactly as the reference caster stores them) by triangle index.
// Embree finds the nearest triangle in single precision with its watertight test; the distance
// reported is then the reference caster's double-precision distance to that triangle's plane. An
// intersection filter drops a candidate whose plane the double-precision ray meets at s <= 0 (a
// ray starting on the surface, which Embree's float origin may put a little behind it), so that
// Embree searches on behind it, as the reference caster does.
struct World::EmbreeScene {
  RTCScene scene = nullptr;
  std::vector<PackedTriangle> triangles;

  EmbreeScene() = default;
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;
  ~EmbreeScene() {
    if (scene) rtcReleaseScene(scene);
  }

  // The double-precision rays of one Embree call, found from the filter through the context
  // (which must be the first member). Ray k of the call has ray.id = k: origin o_W, direction
  // d_W[k] (unit).
  struct Context {
    RTCIntersectContext embree;
    const Eigen::Vector3d* o_W = nullptr;
    const Eigen::Vector3d* d_W = nullptr;
  };

  // Distance [m] along ray k of `context` to the plane of triangle `tri` (RayTrianglePlane).
  double Distance(const Context& context, unsigned k, unsigned tri) const {
    const PackedTriangle& t = triangles[tri];
    return RayTrianglePlane(*context.o_W, context.d_W[k], t.a, t.e1, t.e2);
  }

  static void Filter(const RTCFilterFunctionNArguments* args) {
    const EmbreeScene* self = static_cast<const EmbreeScene*>(args->geometryUserPtr);
    const Context* context = reinterpret_cast<const Context*>(args->context);
    for (unsigned i = 0; i < args->N; ++i) {
      if (args->valid[i] == 0) continue;
      const unsigned k = RTCRayN_id(args->ray, args->N, i);
      const unsigned tri = RTCHitN_primID(args->hit, args->N, i);
      if (self->Distance(*context, k, tri) == kInf) args->valid[i] = 0;
    }
  }
};

bool MovingBoxDwells(const MovingBox& box) {
  for (double d : box.dwell_s) {
    if (d > 0.0) return true;
  }
  return false;
}

World::BoxFrame World::FrameOf(const OrientedBox& box) {
  BoxFrame f;
  f.center_W = box.center_W;
  f.half_m = 0.5 * box.size_m;
  f.cos_yaw = std::cos(box.yaw_rad);
  f.sin_yaw = std::sin(box.yaw_rad);
  return f;
}

World::BoxOrigin World::OriginInBox(const BoxFrame& box, const Eigen::Vector3d& p_W) {
  BoxOrigin origin;
  origin.o = ToBoxFrame(box.center_W, box.cos_yaw, box.sin_yaw, p_W);
  origin.inside = (origin.o.array().abs() <= box.half_m.array()).all();
  origin.to_center_W = box.center_W - p_W;
  origin.to_center_sq = origin.to_center_W.squaredNorm();
  // The half diagonal, widened far beyond any rounding of the slab test below.
  const double r = box.half_m.norm() * (1.0 + 1e-6) + 1e-6;
  origin.radius_sq = r * r;
  return origin;
}

double World::RayBox(const BoxFrame& box, const BoxOrigin& origin, const Eigen::Vector3d& d_W,
                     double s_max) {
  // A ray starting inside the box hits it at once.
  if (origin.inside) return 0.0;
  // A ray that misses the sphere around the box (from outside it: pointing away, or passing
  // farther than the radius from the centre) misses the box.
  if (origin.to_center_sq > origin.radius_sq) {
    const double along = origin.to_center_W.dot(d_W);
    if (along <= 0.0 || origin.to_center_sq - along * along > origin.radius_sq) return kInf;
  }
  const Eigen::Vector3d d = DirToBoxFrame(box.cos_yaw, box.sin_yaw, d_W);
  const Eigen::Vector3d inv(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
  const double s = RayAabb(origin.o, inv, -box.half_m, box.half_m, s_max);
  return s > 0.0 ? s : kInf;
}

double World::DistanceToFrame(const BoxFrame& box, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d q =
      ToBoxFrame(box.center_W, box.cos_yaw, box.sin_yaw, p_W).cwiseAbs() - box.half_m;
  return q.cwiseMax(0.0).norm();
}

World::BoxFrame World::MovingFrameAt(int i, double t_s) const {
  const MovingBox& m = moving_boxes_[i];
  const std::vector<double>& lengths = moving_leg_lengths_m_[i];
  Eigen::Vector3d p, v;
  MovingState(
      m, static_cast<int>(lengths.size()), [&lengths](int k) { return lengths[k]; },
      moving_path_length_m_[i], t_s, &p, &v);
  // As MovingBoxCenterAt; the moving boxes stay axis-aligned (yaw 0: cos 1, sin 0 exactly).
  BoxFrame f;
  f.center_W = p + Eigen::Vector3d(0.0, 0.0, 0.5 * m.size_m.z());
  f.half_m = 0.5 * m.size_m;
  f.cos_yaw = 1.0;
  f.sin_yaw = 0.0;
  return f;
}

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
  const Eigen::Vector3d q =
      ToBoxFrame(box.center_W, std::cos(box.yaw_rad), std::sin(box.yaw_rad), p_W).cwiseAbs() -
      0.5 * box.size_m;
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
    if (!m.dwell_s.empty() && m.dwell_s.size() != m.waypoints_W.size()) {
      return Status::InvalidArgument(name +
                                     ".dwell_s must be empty or hold one entry per waypoint");
    }
    for (double dwell : m.dwell_s) {
      if (!(dwell >= 0.0) || !std::isfinite(dwell)) {
        return Status::InvalidArgument(name + ".dwell_s entries must be finite and >= 0");
      }
    }
  }
  if (ceiling_z_m && !std::isfinite(*ceiling_z_m)) {
    return Status::InvalidArgument("ceiling_z_m must be finite");
  }
  return Status::Ok();
}

void World::AppendStaticBox(const OrientedBox& box) {
  static_boxes_.push_back(box);
  static_frames_.push_back(FrameOf(box));
}

void World::AppendMovingBox(const MovingBox& box) {
  std::vector<double> lengths;
  double total = 0.0;
  for (int i = 0; i < LegCount(box); ++i) {
    lengths.push_back(LegLength(box, i));
    total += lengths.back();
  }
  moving_boxes_.push_back(box);
  moving_leg_lengths_m_.push_back(std::move(lengths));
  moving_path_length_m_.push_back(total);
}

Status World::AddStaticBox(const OrientedBox& box) {
  WorldDescription d;
  d.static_boxes.push_back(box);
  if (Status s = d.Validate(); !s.ok()) return s;
  AppendStaticBox(box);
  return Status::Ok();
}

Status World::AddMovingBox(const MovingBox& box) {
  WorldDescription d;
  d.moving_boxes.push_back(box);
  if (Status s = d.Validate(); !s.ok()) return s;
  AppendMovingBox(box);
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
  for (const OrientedBox& b : d.static_boxes) w.AppendStaticBox(b);
  for (const MovingBox& m : d.moving_boxes) w.AppendMovingBox(m);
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
    w.BuildNode(0, n, centroids, 0);
  }
  w.packed_.resize(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3i& t = w.triangles_[w.order_[i]];
    const Eigen::Vector3d& a = w.vertices_W_[t[0]];
    w.packed_[i] = {a, w.vertices_W_[t[1]] - a, w.vertices_W_[t[2]] - a};
  }
  if (n > 0) {
    status = w.BuildEmbree();
    if (!status.ok()) return status;
  }
  *world = std::move(w);
  return Status::Ok();
}

Status World::BuildEmbree() {
  RTCDevice device = SharedEmbreeDevice();
  if (!device) {
    return Status(StatusCode::kInternal, "Embree could not create a device (RTCError " +
                                             std::to_string(rtcGetDeviceError(nullptr)) + ")");
  }
  auto embree = std::make_shared<EmbreeScene>();
  const size_t n = triangles_.size();
  embree->triangles.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3i& t = triangles_[i];
    const Eigen::Vector3d& a = vertices_W_[t[0]];
    embree->triangles[i] = {a, vertices_W_[t[1]] - a, vertices_W_[t[2]] - a};
  }
  embree->scene = rtcNewScene(device);
  // Robust: no traversal shortcuts that trade accuracy for speed.
  rtcSetSceneFlags(embree->scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  float* v = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                         RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                         vertices_W_.size()));
  unsigned* index = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
  if (v && index) {
    for (size_t i = 0; i < vertices_W_.size(); ++i) {
      for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(vertices_W_[i][k]);
    }
    for (size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) index[3 * i + k] = static_cast<unsigned>(triangles_[i][k]);
    }
  }
  rtcSetGeometryUserData(geometry, embree.get());
  rtcSetGeometryIntersectFilterFunction(geometry, &EmbreeScene::Filter);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(embree->scene, geometry);
  rtcReleaseGeometry(geometry);
  // Built on one thread, so that the BVH, and with it which of two equally near triangles a ray
  // reports, does not depend on thread scheduling (the TBB arena keeps this local; Embree's own
  // "threads" setting would limit every TBB user of the process).
  tbb::task_arena arena(1);
  arena.execute([&] { rtcCommitScene(embree->scene); });
  const RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE) {
    return Status(StatusCode::kInternal,
                  "Embree could not build the map scene (RTCError " + std::to_string(error) + ")");
  }
  embree_ = std::move(embree);
  return Status::Ok();
}

int World::BuildNode(int begin, int end, std::vector<Eigen::Vector3d>& centroids, int depth) {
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
  // Binned surface area heuristic: the split plane between centroid bins that minimises
  // area(left) * count(left) + area(right) * count(right); ties go to the lower axis and plane.
  const Eigen::Vector3d extent = chi - clo;
  int best_axis = -1, best_plane = 0;
  double best_cost = kInf;
  if (depth < kMaxSahDepth) {
    for (int axis = 0; axis < 3; ++axis) {
      if (!(extent[axis] > 0.0)) continue;
      Eigen::Vector3d bin_lo[kSahBins], bin_hi[kSahBins];
      int bin_count[kSahBins] = {};
      for (int b = 0; b < kSahBins; ++b) {
        bin_lo[b] = Eigen::Vector3d::Constant(kInf);
        bin_hi[b] = Eigen::Vector3d::Constant(-kInf);
      }
      for (int i = begin; i < end; ++i) {
        const int b = SahBin(centroids[order_[i]][axis], clo[axis], extent[axis]);
        ++bin_count[b];
        const Eigen::Vector3i& t = triangles_[order_[i]];
        for (int k = 0; k < 3; ++k) {
          bin_lo[b] = bin_lo[b].cwiseMin(vertices_W_[t[k]]);
          bin_hi[b] = bin_hi[b].cwiseMax(vertices_W_[t[k]]);
        }
      }
      // Right-hand sweep, then the left-hand one evaluating each plane (after bin p).
      double right_area[kSahBins];
      int right_count[kSahBins];
      Eigen::Vector3d rlo = Eigen::Vector3d::Constant(kInf), rhi = -rlo;
      int rc = 0;
      for (int b = kSahBins - 1; b > 0; --b) {
        rlo = rlo.cwiseMin(bin_lo[b]);
        rhi = rhi.cwiseMax(bin_hi[b]);
        rc += bin_count[b];
        right_area[b] = rc > 0 ? HalfArea(rlo, rhi) : 0.0;
        right_count[b] = rc;
      }
      Eigen::Vector3d llo = Eigen::Vector3d::Constant(kInf), lhi = -llo;
      int lc = 0;
      for (int p = 0; p + 1 < kSahBins; ++p) {
        llo = llo.cwiseMin(bin_lo[p]);
        lhi = lhi.cwiseMax(bin_hi[p]);
        lc += bin_count[p];
        if (lc == 0 || right_count[p + 1] == 0) continue;
        const double cost = HalfArea(llo, lhi) * lc + right_area[p + 1] * right_count[p + 1];
        if (cost < best_cost) {
          best_cost = cost;
          best_axis = axis;
          best_plane = p;
        }
      }
    }
  }
  int mid = begin;
  if (best_axis >= 0) {
    // Stable, so that the triangle order within the leaves is deterministic.
    mid = static_cast<int>(std::stable_partition(order_.begin() + begin, order_.begin() + end,
                                                 [&](int tri) {
                                                   return SahBin(centroids[tri][best_axis],
                                                                 clo[best_axis],
                                                                 extent[best_axis]) <= best_plane;
                                                 }) -
                           order_.begin());
  }
  if (mid == begin || mid == end) {
    mid = begin + (end - begin) / 2;
    int axis = 0;
    extent.maxCoeff(&axis);
    // Median split; ties broken by triangle index so that the tree is deterministic.
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                     [&](int a, int b) {
                       const double ca = centroids[a][axis], cb = centroids[b][axis];
                       return ca < cb || (ca == cb && a < b);
                     });
  }
  BuildNode(begin, mid, centroids, depth + 1);
  const int right = BuildNode(mid, end, centroids, depth + 1);
  nodes_[index].first = right;
  nodes_[index].count = 0;
  return index;
}

void World::RayMap(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double prune_s,
                   double* best_s, int* best_tri) const {
  if (nodes_.empty()) return;
  const Eigen::Vector3d inv(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
  int stack[128];
  int top = 0;
  // Bound of the node tests: prune_s until a triangle is accepted, then its distance.
  double bound = prune_s;
  if (RayAabb(o, inv, nodes_[0].lo, nodes_[0].hi, bound) == kInf) return;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const PackedTriangle& t = packed_[i];
        const double s = RayTriangle(o, d, t.a, t.e1, t.e2);
        if (s < *best_s) {
          *best_s = s;
          bound = s;
          *best_tri = order_[i];
        }
      }
      continue;
    }
    const int left = static_cast<int>(&node - nodes_.data()) + 1;
    const int right = node.first;
    const double sl = RayAabb(o, inv, nodes_[left].lo, nodes_[left].hi, bound);
    const double sr = RayAabb(o, inv, nodes_[right].lo, nodes_[right].hi, bound);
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

bool World::CastUnitRayAnalytic(const Eigen::Vector3d& o, const Eigen::Vector3d& d, unsigned layers,
                                const RaySetup& setup, double* best_s, WorldRayHit* hit) const {
  bool found = false;
  // Boxes, floor and ceiling first, in this order, each taking over on a tie (`<=`); the map
  // last, taking over only when strictly nearer. This is the same result as testing the map
  // first (bound max_range_m, `<`) and then the rest with `<=`, but the map traversal starts with
  // the tight bound.
  if (layers & kLayerStaticBoxes) {
    for (size_t i = 0; i < static_frames_.size(); ++i) {
      const BoxFrame& f = static_frames_[i];
      const double s =
          RayBox(f, setup.static_origins ? setup.static_origins[i] : OriginInBox(f, o), d, *best_s);
      if (s <= *best_s && s != kInf) {
        *best_s = s;
        *hit = {s, WorldObject::kStaticBox, static_cast<int>(i)};
        found = true;
      }
    }
  }
  if (layers & kLayerMovingBoxes) {
    for (size_t i = 0; i < moving_boxes_.size(); ++i) {
      double s;
      if (setup.moving_frames) {
        s = RayBox(setup.moving_frames[i], setup.moving_origins[i], d, *best_s);
      } else {
        const BoxFrame f = MovingFrameAt(static_cast<int>(i), setup.t_s);
        s = RayBox(f, OriginInBox(f, o), d, *best_s);
      }
      if (s <= *best_s && s != kInf) {
        *best_s = s;
        *hit = {s, WorldObject::kMovingBox, static_cast<int>(i)};
        found = true;
      }
    }
  }
  if (layers & kLayerFloorCeiling) {
    if (floor_ && d.z() < 0.0) {
      const double s = -o.z() / d.z();
      if (s > 0.0 && s <= *best_s) {
        *best_s = s;
        *hit = {s, WorldObject::kFloor, -1};
        found = true;
      }
    }
    if (ceiling_z_m_ && d.z() > 0.0) {
      const double s = (*ceiling_z_m_ - o.z()) / d.z();
      if (s > 0.0 && s <= *best_s) {
        *best_s = s;
        *hit = {s, WorldObject::kCeiling, -1};
        found = true;
      }
    }
  }
  return found;
}

bool World::ReferenceMapHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double best_s,
                            bool found, WorldRayHit* hit) const {
  // Node tests use a slightly wider bound than the acceptance bound while nothing of the map is
  // accepted, so that a triangle on the floor plane (or a box face) is not lost to a rounding
  // difference between its box's entry distance and its own distance.
  const double prune_s = found ? best_s + 1e-9 * (1.0 + best_s) : best_s;
  int tri = -1;
  double s = best_s;
  RayMap(o, d, prune_s, &s, &tri);
  if (tri < 0) return false;
  *hit = {s, WorldObject::kReferenceMap, tri};
  return true;
}

namespace {

// An Embree ray for the unit ray o + s d, 0 <= s <= far_s, with id k (see EmbreeScene::Context).
inline void SetEmbreeRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double far_s,
                         unsigned k, RTCRayHit* r) {
  r->ray.org_x = static_cast<float>(o.x());
  r->ray.org_y = static_cast<float>(o.y());
  r->ray.org_z = static_cast<float>(o.z());
  r->ray.tnear = 0.0f;
  r->ray.dir_x = static_cast<float>(d.x());
  r->ray.dir_y = static_cast<float>(d.y());
  r->ray.dir_z = static_cast<float>(d.z());
  r->ray.time = 0.0f;
  r->ray.tfar = EmbreeFar(o, far_s);
  r->ray.mask = 0xFFFFFFFFu;
  r->ray.id = k;
  r->ray.flags = 0;
  r->hit.geomID = RTC_INVALID_GEOMETRY_ID;
  r->hit.primID = RTC_INVALID_GEOMETRY_ID;
}

}  // namespace

bool World::CastUnitRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range_m,
                        unsigned layers, const RaySetup& setup, WorldRayHit* hit) const {
  double best_s = max_range_m;
  bool found = CastUnitRayAnalytic(o, d, layers, setup, &best_s, hit);
  if (!(layers & kLayerReferenceMap) || !(best_s > 0.0)) return found;
  if (setup.reference || !embree_) return ReferenceMapHit(o, d, best_s, found, hit) || found;
  EmbreeScene::Context context;
  rtcInitIntersectContext(&context.embree);
  context.o_W = &o;
  context.d_W = &d;
  RTCRayHit r;
  SetEmbreeRay(o, d, best_s, 0, &r);
  rtcIntersect1(embree_->scene, &context.embree, &r);
  if (r.hit.geomID == RTC_INVALID_GEOMETRY_ID) return found;
  // The filter accepted the triangle, so its double-precision distance is finite; the map wins
  // only when strictly nearer than the analytic hit (or the range), as in the reference caster.
  const double s = embree_->Distance(context, 0, r.hit.primID);
  if (!(s < best_s)) return found;
  *hit = {s, WorldObject::kReferenceMap, static_cast<int>(r.hit.primID)};
  return true;
}

std::optional<WorldRayHit> World::CastRay(const Eigen::Vector3d& origin_W,
                                          const Eigen::Vector3d& direction_W, double max_range_m,
                                          double t_s, unsigned layers) const {
  const double norm = direction_W.norm();
  if (!(norm > 0.0) || !(max_range_m > 0.0)) return std::nullopt;
  RaySetup setup;
  setup.t_s = t_s;
  WorldRayHit hit;
  if (!CastUnitRay(origin_W, direction_W / norm, max_range_m, layers, setup, &hit)) {
    return std::nullopt;
  }
  return hit;
}

void World::PrepareRays(const Eigen::Vector3d& origin_W, unsigned layers, RaySetup* setup,
                        std::vector<BoxOrigin>* static_origins,
                        std::vector<BoxFrame>* moving_frames,
                        std::vector<BoxOrigin>* moving_origins) const {
  if ((layers & kLayerStaticBoxes) && !static_frames_.empty()) {
    for (const BoxFrame& f : static_frames_) static_origins->push_back(OriginInBox(f, origin_W));
    setup->static_origins = static_origins->data();
  }
  if ((layers & kLayerMovingBoxes) && !moving_boxes_.empty()) {
    for (size_t i = 0; i < moving_boxes_.size(); ++i) {
      moving_frames->push_back(MovingFrameAt(static_cast<int>(i), setup->t_s));
      moving_origins->push_back(OriginInBox(moving_frames->back(), origin_W));
    }
    setup->moving_frames = moving_frames->data();
    setup->moving_origins = moving_origins->data();
  }
}

void World::CastRaysWith(const Eigen::Vector3d& origin_W, const Eigen::Vector3d* directions_W,
                         int count, double max_range_m, unsigned layers, const RaySetup& setup,
                         std::optional<WorldRayHit>* hits) const {
  // One rtcIntersect1 per ray: Embree's stream call (rtcIntersect1M, coherent or not) was not
  // measurably faster for a scan's beams (docs/benchmarks.md), and a single-ray query does not
  // depend on which other rays share the call.
  for (int k = 0; k < count; ++k) {
    hits[k].reset();
    const double norm = directions_W[k].norm();
    if (!(norm > 0.0) || !(max_range_m > 0.0)) continue;
    WorldRayHit hit;
    if (CastUnitRay(origin_W, directions_W[k] / norm, max_range_m, layers, setup, &hit)) {
      hits[k] = hit;
    }
  }
}

void World::CastRays(const Eigen::Vector3d& origin_W, const Eigen::Vector3d* directions_W,
                     int count, double max_range_m, double t_s, unsigned layers,
                     std::optional<WorldRayHit>* hits) const {
  RaySetup setup;
  setup.t_s = t_s;
  std::vector<BoxOrigin> static_origins;
  std::vector<BoxFrame> moving_frames;
  std::vector<BoxOrigin> moving_origins;
  PrepareRays(origin_W, layers, &setup, &static_origins, &moving_frames, &moving_origins);
  CastRaysWith(origin_W, directions_W, count, max_range_m, layers, setup, hits);
}

void World::CastRaysReference(const Eigen::Vector3d& origin_W, const Eigen::Vector3d* directions_W,
                              int count, double max_range_m, double t_s, unsigned layers,
                              std::optional<WorldRayHit>* hits) const {
  RaySetup setup;
  setup.t_s = t_s;
  setup.reference = true;
  std::vector<BoxOrigin> static_origins;
  std::vector<BoxFrame> moving_frames;
  std::vector<BoxOrigin> moving_origins;
  PrepareRays(origin_W, layers, &setup, &static_origins, &moving_frames, &moving_origins);
  CastRaysWith(origin_W, directions_W, count, max_range_m, layers, setup, hits);
}

void World::CastRays(const Eigen::Vector3d& origin_W,
                     const std::vector<Eigen::Vector3d>& directions_W, double max_range_m,
                     double t_s, unsigned layers,
                     std::vector<std::optional<WorldRayHit>>* hits) const {
  hits->resize(directions_W.size());
  CastRays(origin_W, directions_W.data(), static_cast<int>(directions_W.size()), max_range_m, t_s,
           layers, hits->data());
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
    for (size_t i = 0; i < static_frames_.size(); ++i) {
      const double dist = DistanceToFrame(static_frames_[i], p_W);
      if (dist < best.distance_m) best = {dist, WorldObject::kStaticBox, static_cast<int>(i)};
    }
  }
  if (layers & kLayerMovingBoxes) {
    for (size_t i = 0; i < moving_boxes_.size(); ++i) {
      const double dist = DistanceToFrame(MovingFrameAt(static_cast<int>(i), t_s), p_W);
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
