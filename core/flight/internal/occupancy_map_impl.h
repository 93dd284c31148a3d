#pragma once

// The occupancy map's private parts, shared by its source files (occupancy_map.cc, and
// occupancy_map_scan.cc, which inserts scans): the OctoMap and dynamicEDT3D state behind
// OccupancyMap, and small key helpers. Not part of the library's interface (the public header
// exposes std and Eigen types only).

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <dynamicEDT3D/dynamicEDT3D.h>
#include <octomap/OcTree.h>

#include "core/common/worker_thread.h"
#include "core/flight/occupancy_map.h"

namespace vantage {
namespace occupancy_internal {

inline octomap::point3d ToOcto(const Eigen::Vector3d& p) {
  return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(p.z()));
}

inline Eigen::Vector3d ToEigen(const octomap::point3d& p) {
  return Eigen::Vector3d(p.x(), p.y(), p.z());
}

// A scan is split between two walkers only when each gets at least this many rays (a thread
// start costs tens of microseconds, a ray about a tenth of one).
inline constexpr int kMinRaysPerWalker = 1000;

inline bool KeyLess(const octomap::OcTreeKey& a, const octomap::OcTreeKey& b) {
  if (a[0] != b[0]) return a[0] < b[0];
  if (a[1] != b[1]) return a[1] < b[1];
  return a[2] < b[2];
}

// Whether `pred` holds for some key in the cube of half-width k keys around `center` (keys
// outside the octree's key range are skipped).
template <typename Pred>
bool AnyKeyInCube(const octomap::OcTreeKey& center, int k, Pred pred) {
  for (int dx = -k; dx <= k; ++dx) {
    for (int dy = -k; dy <= k; ++dy) {
      for (int dz = -k; dz <= k; ++dz) {
        const int x = center[0] + dx, y = center[1] + dy, z = center[2] + dz;
        if (x < 0 || y < 0 || z < 0 || x > 0xFFFF || y > 0xFFFF || z > 0xFFFF) continue;
        if (pred(octomap::OcTreeKey(static_cast<octomap::key_type>(x),
                                    static_cast<octomap::key_type>(y),
                                    static_cast<octomap::key_type>(z)))) {
          return true;
        }
      }
    }
  }
  return false;
}

inline bool InBox(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
}

// One bit per voxel of the distance-field volume.
class VoxelBits {
 public:
  void Resize(size_t n) { words_.assign((n + 63) / 64, 0); }
  bool Test(int64_t i) const { return (words_[i >> 6] >> (i & 63)) & 1u; }
  // Sets bit i and returns its previous value.
  bool TestAndSet(int64_t i) {
    uint64_t& word = words_[i >> 6];
    const uint64_t mask = uint64_t{1} << (i & 63);
    const bool was = (word & mask) != 0;
    word |= mask;
    return was;
  }
  void Reset(int64_t i) { words_[i >> 6] &= ~(uint64_t{1} << (i & 63)); }

 private:
  std::vector<uint64_t> words_;
};

}  // namespace occupancy_internal

struct OccupancyMap::Impl {
  std::unique_ptr<octomap::OcTree> tree;
  std::unique_ptr<DynamicEDT3D> edt;  // Cells are the volume's voxels.
  octomap::KeySet reference_keys;
  octomap::KeySet new_keys;
  // Distance-field volume as keys (inclusive) and its size in voxels.
  octomap::OcTreeKey edt_min_key;
  octomap::OcTreeKey edt_max_key;
  std::array<int, 3> edt_size{{0, 0, 0}};
  Eigen::Vector3d edt_origin_W = Eigen::Vector3d::Zero();  // Centre of the min-key voxel.
  // Outer faces of the volume's voxels, world frame.
  Eigen::Vector3d volume_lo_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d volume_hi_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d ref_min_W = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d ref_max_W = Eigen::Vector3d::Constant(std::numeric_limits<double>::lowest());

  // Per-voxel caches over the distance-field volume, indexed by VolumeIndex(): the log-odds
  // of the octree leaf (0 for unknown), and one bit each for "traced by the scan being
  // inserted" and "hit by it". The bits are set while a scan is traced and cleared from the
  // scan's own voxel lists at its end, so they are all zero between scans; at one bit a voxel
  // they stay in cache while a ray walks across the volume (a ray touches a new cache line at
  // almost every step along y or z).
  std::vector<float> log_odds;
  occupancy_internal::VoxelBits traced;
  occupancy_internal::VoxelBits hit;
  // The second walker's bookkeeping (see OccupancyMapOptions::threads).
  occupancy_internal::VoxelBits second_traced;
  std::vector<int64_t> second_list;
  WorkerThread walker;  // Walks the second half; created at the first split scan.
  // Per-voxel flags over the volume: a shadow (unknown, assumed occupied), occupied in the
  // distance field (occupied or a shadow), in the reference.
  static constexpr uint8_t kShadow = 1;
  static constexpr uint8_t kInField = 2;
  static constexpr uint8_t kReference = 4;
  // Flags that keep a voxel in the distance field whatever its occupancy: kReference with
  // OccupancyMapOptions::keep_reference_in_field, else none.
  uint8_t sticky_flags = 0;
  std::vector<uint8_t> flags;
  int shadow_count = 0;
  double resolution = 0.1;
  octomap::KeyRay key_ray;

  // Index of `key` in the volume arrays, or -1 outside the volume.
  int64_t VolumeIndex(const octomap::OcTreeKey& key) const {
    const int x = key[0] - edt_min_key[0];
    const int y = key[1] - edt_min_key[1];
    const int z = key[2] - edt_min_key[2];
    if (x < 0 || y < 0 || z < 0 || x >= edt_size[0] || y >= edt_size[1] || z >= edt_size[2]) {
      return -1;
    }
    return x + static_cast<int64_t>(edt_size[0]) * (y + static_cast<int64_t>(edt_size[1]) * z);
  }

  // Inverse of VolumeIndex() for an index inside the volume.
  octomap::OcTreeKey VolumeKey(int64_t i) const {
    const int64_t sx = edt_size[0];
    const int64_t sxy = sx * edt_size[1];
    const int64_t z = i / sxy;
    const int64_t y = (i - z * sxy) / sx;
    const int64_t x = i - z * sxy - y * sx;
    return octomap::OcTreeKey(static_cast<octomap::key_type>(edt_min_key[0] + x),
                              static_cast<octomap::key_type>(edt_min_key[1] + y),
                              static_cast<octomap::key_type>(edt_min_key[2] + z));
  }

  // Copies the octree's leaf values in the volume into `log_odds`.
  void InitVolumeCache() {
    const size_t n = static_cast<size_t>(edt_size[0]) * edt_size[1] * edt_size[2];
    log_odds.assign(n, 0.0f);
    traced.Resize(n);
    hit.Resize(n);
    second_traced.Resize(n);
    flags.assign(n, 0);
    const unsigned max_depth = tree->getTreeDepth();
    const octomap::point3d lo = tree->keyToCoord(edt_min_key);
    const octomap::point3d hi = tree->keyToCoord(edt_max_key);
    for (auto it = tree->begin_leafs_bbx(lo, hi), end = tree->end_leafs_bbx(); it != end; ++it) {
      const int cube = 1 << (max_depth - it.getDepth());
      const octomap::OcTreeKey base = cube == 1 ? it.getKey() : it.getIndexKey();
      // The part of the leaf's cube inside the volume, as volume coordinates.
      int lo_v[3];
      int hi_v[3];
      for (int a = 0; a < 3; ++a) {
        lo_v[a] = std::max(0, static_cast<int>(base[a]) - static_cast<int>(edt_min_key[a]));
        hi_v[a] = std::min(edt_size[a] - 1,
                           static_cast<int>(base[a]) + cube - 1 - static_cast<int>(edt_min_key[a]));
      }
      const float value = it->getLogOdds();
      for (int z = lo_v[2]; z <= hi_v[2]; ++z)
        for (int y = lo_v[1]; y <= hi_v[1]; ++y)
          for (int x = lo_v[0]; x <= hi_v[0]; ++x)
            log_odds[x + static_cast<int64_t>(edt_size[0]) *
                             (y + static_cast<int64_t>(edt_size[1]) * z)] = value;
    }
  }

  void AddReferenceKey(const octomap::OcTreeKey& key) {
    reference_keys.insert(key);
    const Eigen::Vector3d c = occupancy_internal::ToEigen(tree->keyToCoord(key));
    ref_min_W = ref_min_W.cwiseMin(c);
    ref_max_W = ref_max_W.cwiseMax(c);
  }

  // Distance at volume index (i, j, k), metres, capped.
  double CellDistance(int i, int j, int k, double cap) const {
    const double d = edt->getDistance(i, j, k) * resolution;
    return std::isfinite(d) ? std::min(std::max(d, 0.0), cap) : cap;
  }

  // Makes the distance field hold volume voxel i as occupied or free (no-op when it does).
  void SetInField(int64_t i, bool occupied) {
    if (((flags[i] & kInField) != 0) == occupied) return;
    const octomap::OcTreeKey key = VolumeKey(i);
    const int x = key[0] - edt_min_key[0];
    const int y = key[1] - edt_min_key[1];
    const int z = key[2] - edt_min_key[2];
    if (occupied) {
      flags[i] |= kInField;
      edt->occupyCell(x, y, z);
    } else {
      flags[i] &= static_cast<uint8_t>(~kInField);
      edt->clearCell(x, y, z);
    }
  }

  // Records that a voxel's thresholded state flipped: the set of new voxels and, inside the
  // volume (index i >= 0), the distance field follow.
  void OnStateChange(const octomap::OcTreeKey& key, int64_t i, bool occupied) {
    if (occupied && reference_keys.count(key) == 0) {
      new_keys.insert(key);
    } else if (!occupied) {
      new_keys.erase(key);
    }
    if (i < 0) return;
    SetInField(i, occupied || (flags[i] & (kShadow | sticky_flags)) != 0);
  }

  // A voxel was observed: it is no longer a shadow (the caller updates the field).
  bool ClearShadow(int64_t i) {
    if ((flags[i] & kShadow) == 0) return false;
    flags[i] &= static_cast<uint8_t>(~kShadow);
    --shadow_count;
    return true;
  }

  bool KeyOccupied(const octomap::OcTreeKey& key) const {
    const octomap::OcTreeNode* node = tree->search(key);
    return node != nullptr && tree->isNodeOccupied(node);
  }
};

}  // namespace vantage
