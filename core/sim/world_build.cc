// The simulated world, part: building it (the description's checks, the boxes, the BVH and
// the Embree scene of the map).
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

using world_internal::HalfArea;
using world_internal::kInf;
using world_internal::kLeafSize;
using world_internal::kMaxSahDepth;
using world_internal::kSahBins;
using world_internal::LegCount;
using world_internal::LegLength;
using world_internal::SahBin;
using world_internal::SharedEmbreeDevice;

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

}  // namespace vantage
