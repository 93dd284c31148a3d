// The simulated world: box frames and the queries (rays, distances, free segments). Built
// in world_build.cc; the moving boxes move in world_motion.cc.
#include "core/sim/world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_set>

#include <embree3/rtcore.h>
#include <tbb/task_arena.h>

#include "core/sim/internal/world_parts.h"

namespace vantage {

using world_internal::AabbDistanceSq;
using world_internal::ClosestOnTriangle;
using world_internal::DirToBoxFrame;
using world_internal::EmbreeFar;
using world_internal::kInf;
using world_internal::RayAabb;
using world_internal::RayTriangle;
using world_internal::ToBoxFrame;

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
