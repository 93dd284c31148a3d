// OccupancyMap::InsertScan, in its steps (docs/flight-map.md): the returns are classified into
// rays to clear and voxels hit, the rays are walked (split between two walkers for a large
// scan), the octree and its caches are updated, the shadows behind new obstacles are cast, and
// the distance field is brought up to date.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "core/flight/internal/occupancy_map_impl.h"
#include "core/flight/occupancy_map.h"

namespace vantage {
namespace occupancy_internal {

// One scan's insertion. The voxels to update are kept in the order first met (deterministic
// for a given scan): inside the cached volume as volume indices deduplicated by the voxel bits,
// outside it as keys in hash sets.
class ScanInsertion {
 public:
  ScanInsertion(const OccupancyMapOptions& options, OccupancyMap::Impl* im,
                const Eigen::Vector3d& origin_W, const octomap::OcTreeKey& origin_key,
                ScanInsertSummary* summary)
      : options_(options),
        im_(*im),
        tree_(*im->tree),
        origin_W_(origin_W),
        origin_(ToOcto(origin_W)),
        origin_key_(origin_key),
        origin_inside_(im->VolumeIndex(origin_key) >= 0),
        map_outside_(options.map_outside_volume),
        occupied_log_odds_(im->tree->getOccupancyThresLog()),
        summary_(*summary) {}

  // Grown boxes of the dynamic obstacles: returns inside them are not burned in.
  void SetDynamicObstacles(const std::vector<DynamicObstacleTrack>& dynamic_obstacles);
  // Sorts each return into the voxel it hits and the ray that clears the way to it.
  void Classify(const std::vector<Eigen::Vector3d>& points_S, const Eigen::Isometry3d& T_WS);
  // Walks the rays into the free-voxel lists.
  void WalkRays();
  // Updates the octree and the caches: a voxel hit in this scan is not also cleared by it.
  void Integrate();
  // The unknown voxels straight behind each new obstacle become shadows.
  void CastShadows();
  // Clears this scan's voxel bits (all zero between scans).
  void ResetBits();

 private:
  // Clears the voxels of a ray from the origin to `to_key` (holding `to_W`), and `to_key`
  // itself when `include_end`.
  struct Ray {
    octomap::OcTreeKey to_key;
    Eigen::Vector3d to_W;
    bool include_end;
  };
  // A return on a voxel outside the reference, which may cast a shadow: hit voxel, return point.
  struct ShadowRay {
    int64_t hit_index;
    Eigen::Vector3d p_W;
  };

  bool InDynamic(const Eigen::Vector3d& p) const;
  void AddFree(const octomap::OcTreeKey& key);
  void Trace(const octomap::OcTreeKey& from_key, const octomap::OcTreeKey& to_key,
             const Eigen::Vector3d& to_W, VoxelBits& bits, std::vector<int64_t>& list) const;
  void WalkInside(const Ray& ray, VoxelBits& bits, std::vector<int64_t>& list) const;
  void ClearRay(const Ray& ray);
  void UpdateInside(int64_t i, const octomap::OcTreeKey& key, bool hit);
  void UpdateOutside(const octomap::OcTreeKey& key, bool hit);

  const OccupancyMapOptions& options_;
  OccupancyMap::Impl& im_;
  octomap::OcTree& tree_;
  const Eigen::Vector3d origin_W_;
  const octomap::point3d origin_;
  const octomap::OcTreeKey origin_key_;
  // Inside the volume a ray is walked by Trace(), up to the voxel where it leaves the volume;
  // the part outside is OctoMap's own walk, and only with map_outside_volume (so the voxels
  // cleared inside are the same with the option or without).
  const bool origin_inside_;
  const bool map_outside_;
  const float occupied_log_odds_;  // A voxel above this log-odds is occupied.
  ScanInsertSummary& summary_;

  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boxes_;
  std::vector<int64_t> free_inside_;
  std::vector<int64_t> hit_inside_;
  octomap::KeySet free_outside_;
  octomap::KeySet hit_outside_;
  std::vector<ShadowRay> shadow_rays_;
  // The rays to clear, in the order of the returns; walked after every return is classified.
  std::vector<Ray> rays_;
};

void ScanInsertion::SetDynamicObstacles(
    const std::vector<DynamicObstacleTrack>& dynamic_obstacles) {
  boxes_.reserve(dynamic_obstacles.size());
  const Eigen::Vector3d grow = Eigen::Vector3d::Constant(options_.dynamic_obstacle_margin_m);
  for (const DynamicObstacleTrack& track : dynamic_obstacles) {
    if (!track.center_W.allFinite() || !track.half_size_m.allFinite()) continue;
    const Eigen::Vector3d half = track.half_size_m.cwiseAbs() + grow;
    boxes_.emplace_back(track.center_W - half, track.center_W + half);
  }
}

bool ScanInsertion::InDynamic(const Eigen::Vector3d& p) const {
  for (const auto& box : boxes_) {
    if (InBox(p, box.first, box.second)) return true;
  }
  return false;
}

void ScanInsertion::AddFree(const octomap::OcTreeKey& key) {
  const int64_t i = im_.VolumeIndex(key);
  if (i < 0) {
    free_outside_.insert(key);
  } else if (!im_.traced.TestAndSet(i)) {
    free_inside_.push_back(i);
  }
}

// Clears the voxels from the one holding `from` up to, not including, the one holding `to`,
// both inside the volume, along the ray from the origin towards `to_W`. The voxels go to
// `list` unless already in `bits` (one walker's bookkeeping).
void ScanInsertion::Trace(const octomap::OcTreeKey& from_key, const octomap::OcTreeKey& to_key,
                          const Eigen::Vector3d& to_W, VoxelBits& bits,
                          std::vector<int64_t>& list) const {
  const int64_t i0 = im_.VolumeIndex(from_key);
  // Amanatides-Woo in volume-index space; every step moves to a face neighbour, and the
  // number of steps is the Manhattan distance between the two voxels.
  const double res = im_.resolution;
  const Eigen::Vector3d delta = to_W - origin_W_;
  const int64_t stride[3] = {1, im_.edt_size[0],
                             static_cast<int64_t>(im_.edt_size[0]) * im_.edt_size[1]};
  int remaining[3];
  int step[3];
  double t_max[3];
  double t_delta[3];
  int steps = 0;
  for (int a = 0; a < 3; ++a) {
    const int diff = static_cast<int>(to_key[a]) - static_cast<int>(from_key[a]);
    remaining[a] = std::abs(diff);
    step[a] = diff > 0 ? 1 : (diff < 0 ? -1 : 0);
    steps += remaining[a];
    if (step[a] != 0 && delta[a] != 0.0) {
      const double border = tree_.keyToCoord(from_key[a]) + 0.5 * step[a] * res;
      t_max[a] = (border - origin_W_[a]) / delta[a];
      t_delta[a] = res / std::abs(delta[a]);
    } else {
      t_max[a] = std::numeric_limits<double>::infinity();
      t_delta[a] = std::numeric_limits<double>::infinity();
    }
  }
  int64_t i = i0;
  for (int k = 0; k < steps; ++k) {
    if (!bits.TestAndSet(i)) list.push_back(i);
    int a = -1;
    for (int b = 0; b < 3; ++b) {
      if (remaining[b] > 0 && (a < 0 || t_max[b] < t_max[a])) a = b;
    }
    --remaining[a];
    t_max[a] += t_delta[a];
    i += step[a] * stride[a];
  }
}

// The part of a ray inside the volume, for a sensor inside it.
void ScanInsertion::WalkInside(const Ray& ray, VoxelBits& bits, std::vector<int64_t>& list) const {
  const int64_t end = im_.VolumeIndex(ray.to_key);
  if (end >= 0) {
    Trace(origin_key_, ray.to_key, ray.to_W, bits, list);
    if (ray.include_end && !bits.TestAndSet(end)) list.push_back(end);
    return;
  }
  // The voxel where the ray crosses the volume's faces, the last one inside.
  const Eigen::Vector3d d = ray.to_W - origin_W_;
  double t_exit = 1.0;
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 0.0) t_exit = std::min(t_exit, (im_.volume_hi_W[a] - origin_W_[a]) / d[a]);
    if (d[a] < 0.0) t_exit = std::min(t_exit, (im_.volume_lo_W[a] - origin_W_[a]) / d[a]);
  }
  const Eigen::Vector3d exit_W = origin_W_ + std::max(0.0, t_exit) * d;
  octomap::OcTreeKey exit_key;
  for (int a = 0; a < 3; ++a) {
    const int k = static_cast<int>(std::floor((exit_W[a] - im_.volume_lo_W[a]) / im_.resolution));
    exit_key[a] =
        static_cast<octomap::key_type>(im_.edt_min_key[a] + std::clamp(k, 0, im_.edt_size[a] - 1));
  }
  Trace(origin_key_, exit_key, exit_W, bits, list);
  const int64_t exit_index = im_.VolumeIndex(exit_key);
  if (!bits.TestAndSet(exit_index)) list.push_back(exit_index);
}

void ScanInsertion::ClearRay(const Ray& ray) {
  if (origin_inside_) {
    WalkInside(ray, im_.traced, free_inside_);
    if (!map_outside_ || im_.VolumeIndex(ray.to_key) >= 0) return;
  }
  // From outside the volume (a drone off its geofence) all of OctoMap's walk is used;
  // from inside, its part outside the volume.
  if (tree_.computeRayKeys(origin_, ToOcto(ray.to_W), im_.key_ray)) {
    for (const octomap::OcTreeKey& key : im_.key_ray) {
      const int64_t i = im_.VolumeIndex(key);
      if (i < 0 ? map_outside_ : !origin_inside_) AddFree(key);
    }
  }
  const bool end_inside = im_.VolumeIndex(ray.to_key) >= 0;
  if (ray.include_end && !(origin_inside_ && end_inside) && (end_inside || map_outside_)) {
    AddFree(ray.to_key);
  }
}

void ScanInsertion::Classify(const std::vector<Eigen::Vector3d>& points_S,
                             const Eigen::Isometry3d& T_WS) {
  const double max_range = options_.max_range_m;
  const double max_range_sq = max_range * max_range;
  const double min_range_sq = options_.min_range_m * options_.min_range_m;
  free_inside_.reserve(points_S.size() * 8);
  hit_inside_.reserve(points_S.size());
  rays_.reserve(points_S.size());
  octomap::OcTreeKey end_key;
  octomap::OcTreeKey free_end_key;
  for (const Eigen::Vector3d& p_S : points_S) {
    if (!p_S.allFinite()) {
      ++summary_.points_invalid;
      continue;
    }
    Eigen::Vector3d p_W = T_WS * p_S;
    const double range_sq = (p_W - origin_W_).squaredNorm();
    if (range_sq < min_range_sq) {
      ++summary_.points_too_close;
      continue;
    }
    bool mark_hit = true;
    if (range_sq > max_range_sq) {
      // Clip to the sensor range: the clipped ray clears free space only.
      ++summary_.points_beyond_range;
      p_W = origin_W_ + (p_W - origin_W_) * (max_range / std::sqrt(range_sq));
      mark_hit = false;
    } else if (!boxes_.empty() && InDynamic(p_W)) {
      ++summary_.points_dynamic;
      mark_hit = false;
    }
    if (!tree_.coordToKeyChecked(ToOcto(p_W), end_key)) {
      ++summary_.points_invalid;
      continue;
    }
    const int64_t end_index = im_.VolumeIndex(end_key);
    if (mark_hit) {
      if (end_index >= 0) {
        // With discretization, one ray per hit voxel: later returns in it add nothing.
        if (im_.hit.TestAndSet(end_index)) {
          if (options_.discretize_scan) continue;
        } else {
          hit_inside_.push_back(end_index);
        }
        if (options_.shadow_depth_m > 0.0 &&
            (im_.flags[end_index] & OccupancyMap::Impl::kReference) == 0) {
          shadow_rays_.push_back({end_index, p_W});
        }
      } else if (map_outside_) {
        hit_outside_.insert(end_key);
      }
      // Stop clearing free_space_margin_m short of the return, so that rays grazing a
      // surface do not erode the voxels next to the one they hit.
      const double range = std::sqrt(range_sq);
      Eigen::Vector3d free_end_W = p_W;
      if (options_.free_space_margin_m > 0.0 && range > 0.0) {
        free_end_W = origin_W_ + (p_W - origin_W_) *
                                     (std::max(0.0, range - options_.free_space_margin_m) / range);
      }
      if (!tree_.coordToKeyChecked(ToOcto(free_end_W), free_end_key)) continue;
      rays_.push_back({free_end_key, free_end_W, false});
    } else {
      // A clipped or dynamic ray also clears its end voxel.
      rays_.push_back({end_key, p_W, true});
    }
  }
}

void ScanInsertion::WalkRays() {
  // With a sensor inside the volume and nothing mapped outside, the rays are split between
  // `threads` walkers, the first half to this thread. Each walker keeps its own bookkeeping,
  // and the lists are joined in ray order, each dropping the voxels an earlier walker met:
  // the free voxels come out in the very order one walker gives.
  const int walkers =
      origin_inside_ && !map_outside_ && static_cast<int>(rays_.size()) >= kMinRaysPerWalker * 2
          ? std::min(options_.threads, 2)
          : 1;
  if (walkers == 1) {
    for (const Ray& ray : rays_) ClearRay(ray);
    return;
  }
  const size_t half = rays_.size() / 2;
  std::vector<int64_t>& second = im_.second_list;
  second.clear();
  auto walk_second_half = [&] {
    for (size_t k = half; k < rays_.size(); ++k) WalkInside(rays_[k], im_.second_traced, second);
  };
  // The flight loop must not throw: without a helper thread, this one walks both halves.
  const bool started = im_.walker.Start(walk_second_half);
  for (size_t k = 0; k < half; ++k) WalkInside(rays_[k], im_.traced, free_inside_);
  if (started) {
    im_.walker.Wait();
  } else {
    walk_second_half();
  }
  for (const int64_t i : second) {
    im_.second_traced.Reset(i);
    if (!im_.traced.TestAndSet(i)) free_inside_.push_back(i);
  }
}

// Updates a voxel inside the volume and reports a flip of its thresholded state.
void ScanInsertion::UpdateInside(int64_t i, const octomap::OcTreeKey& key, bool hit) {
  const bool was = im_.log_odds[i] > occupied_log_odds_;
  const bool had_shadow = im_.ClearShadow(i);
  im_.log_odds[i] = tree_.updateNode(key, hit, false)->getLogOdds();
  const bool now = im_.log_odds[i] > occupied_log_odds_;
  if (was != now) {
    ++summary_.state_changes;
    im_.OnStateChange(key, i, now);
  } else if (had_shadow) {
    im_.SetInField(i, now);
  }
}

void ScanInsertion::UpdateOutside(const octomap::OcTreeKey& key, bool hit) {
  const octomap::OcTreeNode* before = tree_.search(key);
  const bool was = before != nullptr && tree_.isNodeOccupied(before);
  const bool now = tree_.isNodeOccupied(tree_.updateNode(key, hit, false));
  if (was != now) {
    ++summary_.state_changes;
    im_.OnStateChange(key, -1, now);
  }
}

void ScanInsertion::Integrate() {
  // Voxels whose cached value is already at the clamping bound would not change, so the
  // octree is not touched for them.
  const float clamp_min = tree_.getClampingThresMinLog();
  const float clamp_max = tree_.getClampingThresMaxLog();
  for (const int64_t i : free_inside_) {
    if (im_.hit.Test(i)) continue;
    ++summary_.free_updates;
    if (im_.log_odds[i] <= clamp_min) continue;
    UpdateInside(i, im_.VolumeKey(i), false);
  }
  std::vector<octomap::OcTreeKey> outside(free_outside_.begin(), free_outside_.end());
  std::sort(outside.begin(), outside.end(), KeyLess);
  for (const octomap::OcTreeKey& key : outside) {
    if (hit_outside_.count(key) > 0) continue;
    ++summary_.free_updates;
    UpdateOutside(key, false);
  }
  for (const int64_t i : hit_inside_) {
    const octomap::OcTreeKey key = im_.VolumeKey(i);
    if (!boxes_.empty() && InDynamic(ToEigen(tree_.keyToCoord(key)))) continue;
    ++summary_.occupied_updates;
    if (im_.log_odds[i] >= clamp_max) continue;
    UpdateInside(i, key, true);
  }
  outside.assign(hit_outside_.begin(), hit_outside_.end());
  std::sort(outside.begin(), outside.end(), KeyLess);
  for (const octomap::OcTreeKey& key : outside) {
    if (!boxes_.empty() && InDynamic(ToEigen(tree_.keyToCoord(key)))) continue;
    ++summary_.occupied_updates;
    UpdateOutside(key, true);
  }
}

void ScanInsertion::CastShadows() {
  // From each return on a voxel that is now occupied and not in the reference, the unknown
  // voxels straight behind it, up to shadow_depth_m, through voxels occupied as new obstacles
  // and stopping at a reference or observed voxel or the volume's edge. Sampled at a quarter
  // voxel along the ray (corner-grazing voxels may be missed; shadows are a bound on what the
  // flight stack assumes, not a surface).
  const double shadow_step_m = 0.25 * im_.resolution;
  const int shadow_samples = static_cast<int>(options_.shadow_depth_m / shadow_step_m);
  octomap::OcTreeKey shadow_key;
  for (const ShadowRay& ray : shadow_rays_) {
    if (!(im_.log_odds[ray.hit_index] > occupied_log_odds_)) continue;
    const Eigen::Vector3d dir = (ray.p_W - origin_W_).normalized();
    if (!dir.allFinite()) continue;
    int64_t last = ray.hit_index;
    for (int k = 1; k <= shadow_samples; ++k) {
      const Eigen::Vector3d p = ray.p_W + (k * shadow_step_m) * dir;
      if (!tree_.coordToKeyChecked(ToOcto(p), shadow_key)) break;
      const int64_t i = im_.VolumeIndex(shadow_key);
      if (i < 0 || (im_.flags[i] & OccupancyMap::Impl::kReference) != 0) break;
      if (i == last) continue;
      last = i;
      if (im_.log_odds[i] != 0.0f) {
        if (im_.log_odds[i] > occupied_log_odds_) continue;  // Still inside the new obstacle.
        break;                                               // Observed free (or unsure).
      }
      if ((im_.flags[i] & OccupancyMap::Impl::kShadow) != 0) continue;
      im_.flags[i] |= OccupancyMap::Impl::kShadow;
      ++im_.shadow_count;
      im_.SetInField(i, true);
    }
  }
}

void ScanInsertion::ResetBits() {
  for (const int64_t i : free_inside_) im_.traced.Reset(i);
  for (const int64_t i : hit_inside_) im_.hit.Reset(i);
}

}  // namespace occupancy_internal

ScanInsertSummary OccupancyMap::InsertScan(
    const std::vector<Eigen::Vector3d>& points_S, const Eigen::Isometry3d& T_WS,
    const std::vector<DynamicObstacleTrack>& dynamic_obstacles) {
  ScanInsertSummary summary;
  summary.points = static_cast<int>(points_S.size());
  const Eigen::Vector3d origin_W = T_WS.translation();
  octomap::OcTreeKey origin_key;
  if (!origin_W.allFinite() || !T_WS.linear().allFinite() ||
      !impl_->tree->coordToKeyChecked(occupancy_internal::ToOcto(origin_W), origin_key)) {
    summary.points_invalid = summary.points;
    summary.new_occupied_voxels = NewOccupiedCount();
    return summary;
  }
  occupancy_internal::ScanInsertion scan(options_, impl_.get(), origin_W, origin_key, &summary);
  scan.SetDynamicObstacles(dynamic_obstacles);
  scan.Classify(points_S, T_WS);
  scan.WalkRays();
  scan.Integrate();
  scan.CastShadows();
  scan.ResetBits();
  impl_->edt->update(true);
  summary.new_occupied_voxels = NewOccupiedCount();
  summary.shadow_voxels = impl_->shadow_count;
  return summary;
}

}  // namespace vantage
