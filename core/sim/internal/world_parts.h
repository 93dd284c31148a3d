#pragma once

// The simulated world's private parts, shared by its source files (world.cc, world_build.cc,
// world_motion.cc): ray and box geometry, the shared Embree device and the Embree scene behind
// World. Not part of the library's interface.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <embree3/rtcore.h>

#include "core/sim/world.h"

namespace vantage {
namespace world_internal {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr int kLeafSize = 4;
// BVH build: centroid bins of the surface area heuristic, and the depth below which it is used
// (deeper nodes are split at the median, which bounds the traversal stacks).
inline constexpr int kSahBins = 16;
inline constexpr int kMaxSahDepth = 48;

inline int SahBin(double c, double lo, double extent) {
  const int b = static_cast<int>((c - lo) / extent * kSahBins);
  return std::clamp(b, 0, kSahBins - 1);
}

inline double HalfArea(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d e = (hi - lo).cwiseMax(0.0);
  return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
}

// Number of legs of the path: w_i -> w_i+1, and w_n -> w_0 when looping.
inline int LegCount(const MovingBox& box) {
  const int n = static_cast<int>(box.waypoints_W.size());
  int legs = n >= 1 ? n - 1 : 0;
  if (box.loop && n >= 2) ++legs;
  return legs;
}

// Length of leg i (see LegCount).
inline double LegLength(const MovingBox& box, int i) {
  const size_t n = box.waypoints_W.size();
  const size_t j = static_cast<size_t>(i);
  return (box.waypoints_W[(j + 1) % n] - box.waypoints_W[j]).norm();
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
inline Eigen::Vector3d ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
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
inline RTCDevice SharedEmbreeDevice() {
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

}  // namespace world_internal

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

  // Distance [m] along ray k of `context` to the plane of triangle `tri`
  // (world_internal::RayTrianglePlane).
  double Distance(const Context& context, unsigned k, unsigned tri) const {
    const PackedTriangle& t = triangles[tri];
    return world_internal::RayTrianglePlane(*context.o_W, context.d_W[k], t.a, t.e1, t.e2);
  }

  static void Filter(const RTCFilterFunctionNArguments* args) {
    const EmbreeScene* self = static_cast<const EmbreeScene*>(args->geometryUserPtr);
    const Context* context = reinterpret_cast<const Context*>(args->context);
    for (unsigned i = 0; i < args->N; ++i) {
      if (args->valid[i] == 0) continue;
      const unsigned k = RTCRayN_id(args->ray, args->N, i);
      const unsigned tri = RTCHitN_primID(args->hit, args->N, i);
      if (self->Distance(*context, k, tri) == world_internal::kInf) args->valid[i] = 0;
    }
  }
};

}  // namespace vantage
