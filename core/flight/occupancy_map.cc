#include "core/flight/occupancy_map.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <utility>

#include <dynamicEDT3D/dynamicEDT3D.h>
#include <octomap/OcTree.h>

#include "core/common/worker_thread.h"

namespace vantage {
namespace {

octomap::point3d ToOcto(const Eigen::Vector3d& p) {
  return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(p.z()));
}

Eigen::Vector3d ToEigen(const octomap::point3d& p) { return Eigen::Vector3d(p.x(), p.y(), p.z()); }

// A scan is split between two walkers only when each gets at least this many rays (a thread
// start costs tens of microseconds, a ray about a tenth of one).
constexpr int kMinRaysPerWalker = 1000;

bool KeyLess(const octomap::OcTreeKey& a, const octomap::OcTreeKey& b) {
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

bool InBox(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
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

Status Bad(const char* field, const char* rule) {
  return Status::InvalidArgument(std::string("occupancy_map.") + field + " " + rule);
}

}  // namespace

Status OccupancyMapOptions::Validate() const {
  if (!(resolution_m > 0.0 && resolution_m <= 1.0)) return Bad("resolution_m", "must be in (0, 1]");
  if (!(prob_hit > 0.5 && prob_hit < 1.0)) return Bad("prob_hit", "must be in (0.5, 1)");
  if (!(prob_miss > 0.0 && prob_miss < 0.5)) return Bad("prob_miss", "must be in (0, 0.5)");
  if (!(clamping_min > 0.0 && clamping_min < 0.5))
    return Bad("clamping_min", "must be in (0, 0.5)");
  if (!(clamping_max > 0.5 && clamping_max < 1.0))
    return Bad("clamping_max", "must be in (0.5, 1)");
  if (!(occupancy_threshold > clamping_min && occupancy_threshold < clamping_max))
    return Bad("occupancy_threshold", "must be between clamping_min and clamping_max");
  if (!(max_range_m > 0.0)) return Bad("max_range_m", "must be > 0");
  if (!(min_range_m >= 0.0 && min_range_m < max_range_m))
    return Bad("min_range_m", "must be >= 0 and below max_range_m");
  if (!(max_distance_m >= 2.0 * resolution_m))
    return Bad("max_distance_m", "must be at least two voxels (2 * resolution_m)");
  if (!bounds_min_W.allFinite()) return Bad("bounds_min_W", "must be finite");
  if (!bounds_max_W.allFinite()) return Bad("bounds_max_W", "must be finite");
  if (!(bounds_margin_m >= 0.0)) return Bad("bounds_margin_m", "must be >= 0");
  if (!(dynamic_obstacle_margin_m >= 0.0)) return Bad("dynamic_obstacle_margin_m", "must be >= 0");
  if (!(free_space_margin_m >= 0.0)) return Bad("free_space_margin_m", "must be >= 0");
  if (!(max_distance_field_voxels >= 8.0)) return Bad("max_distance_field_voxels", "must be >= 8");
  if (threads < 1) return Bad("threads", "must be >= 1");
  if (!(shadow_depth_m >= 0.0 && shadow_depth_m <= 100.0))
    return Bad("shadow_depth_m", "must be in [0, 100]");
  return Status::Ok();
}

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
  VoxelBits traced;
  VoxelBits hit;
  // The second walker's bookkeeping (see OccupancyMapOptions::threads).
  VoxelBits second_traced;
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
    const Eigen::Vector3d c = ToEigen(tree->keyToCoord(key));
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

OccupancyMap::OccupancyMap(const OccupancyMapOptions& options, std::unique_ptr<Impl> impl)
    : options_(options), impl_(std::move(impl)) {}

OccupancyMap::~OccupancyMap() = default;

namespace {

std::unique_ptr<octomap::OcTree> MakeTree(const OccupancyMapOptions& options) {
  auto tree = std::make_unique<octomap::OcTree>(options.resolution_m);
  tree->setProbHit(options.prob_hit);
  tree->setProbMiss(options.prob_miss);
  tree->setClampingThresMin(options.clamping_min);
  tree->setClampingThresMax(options.clamping_max);
  tree->setOccupancyThres(options.occupancy_threshold);
  return tree;
}

}  // namespace

Status OccupancyMap::CreateFromOctomapFile(const OccupancyMapOptions& options,
                                           const std::string& bt_path,
                                           std::unique_ptr<OccupancyMap>* map) {
  Status status = options.Validate();
  if (!status.ok()) return status;
  {
    std::ifstream probe(bt_path, std::ios::binary);
    if (!probe) return Status::NotFound("cannot open the reference OctoMap file " + bt_path);
  }
  auto impl = std::make_unique<Impl>();
  impl->tree = MakeTree(options);
  // readBinary() gives occupied voxels the tree's clamping_max and free ones clamping_min. It
  // also announces every file on std::cerr; that line is kept off the console (a failure is
  // reported through the Status below).
  bool read_ok = false;
  {
    std::ostringstream octomap_chatter;
    std::streambuf* const cerr_buffer = std::cerr.rdbuf(octomap_chatter.rdbuf());
    read_ok = impl->tree->readBinary(bt_path);
    std::cerr.rdbuf(cerr_buffer);
  }
  if (!read_ok) {
    return Status::InvalidArgument(bt_path +
                                   " is not an OctoMap binary (.bt) OcTree file; write it with "
                                   "`vantage plan` or octomap's writeBinary()");
  }
  if (std::abs(impl->tree->getResolution() - options.resolution_m) > 1e-9) {
    return Status::InvalidArgument(
        bt_path + " has resolution " + std::to_string(impl->tree->getResolution()) +
        " m but occupancy_map.resolution_m is " + std::to_string(options.resolution_m) +
        "; set the option to the file's resolution or regenerate the file");
  }
  // The binary reader does not restore our thresholds when it resets the resolution.
  impl->tree->setOccupancyThres(options.occupancy_threshold);
  const unsigned max_depth = impl->tree->getTreeDepth();
  for (auto it = impl->tree->begin_leafs(), end = impl->tree->end_leafs(); it != end; ++it) {
    if (!impl->tree->isNodeOccupied(*it)) continue;
    const unsigned depth = it.getDepth();
    if (depth == max_depth) {
      impl->AddReferenceKey(it.getKey());
      continue;
    }
    const int cube = 1 << (max_depth - depth);
    const octomap::OcTreeKey base = it.getIndexKey();
    for (int dx = 0; dx < cube; ++dx)
      for (int dy = 0; dy < cube; ++dy)
        for (int dz = 0; dz < cube; ++dz)
          impl->AddReferenceKey(octomap::OcTreeKey(static_cast<octomap::key_type>(base[0] + dx),
                                                   static_cast<octomap::key_type>(base[1] + dy),
                                                   static_cast<octomap::key_type>(base[2] + dz)));
  }
  return Finish(options, std::move(impl), map);
}

Status OccupancyMap::CreateFromPoints(const OccupancyMapOptions& options,
                                      const std::vector<Eigen::Vector3d>& occupied_W,
                                      std::unique_ptr<OccupancyMap>* map) {
  Status status = options.Validate();
  if (!status.ok()) return status;
  auto impl = std::make_unique<Impl>();
  impl->tree = MakeTree(options);
  const float occupied_log_odds = octomap::logodds(options.clamping_max);
  for (const Eigen::Vector3d& p : occupied_W) {
    octomap::OcTreeKey key;
    if (!p.allFinite() || !impl->tree->coordToKeyChecked(ToOcto(p), key)) {
      return Status::InvalidArgument(
          "occupancy_map reference point is not finite or outside the octree's key range");
    }
    impl->tree->setNodeValue(key, occupied_log_odds);
    impl->AddReferenceKey(key);
  }
  return Finish(options, std::move(impl), map);
}

Status OccupancyMap::Finish(const OccupancyMapOptions& options, std::unique_ptr<Impl> impl,
                            std::unique_ptr<OccupancyMap>* map) {
  Eigen::Vector3d lo = options.bounds_min_W;
  Eigen::Vector3d hi = options.bounds_max_W;
  if (!(lo.array() < hi.array()).all()) {
    if (impl->reference_keys.empty()) {
      return Status::InvalidArgument(
          "occupancy_map.bounds_min_W/bounds_max_W must be set when the reference is empty");
    }
    lo = impl->ref_min_W - Eigen::Vector3d::Constant(options.bounds_margin_m);
    hi = impl->ref_max_W + Eigen::Vector3d::Constant(options.bounds_margin_m);
  }
  octomap::OcTree& tree = *impl->tree;
  if (!tree.coordToKeyChecked(ToOcto(lo), impl->edt_min_key) ||
      !tree.coordToKeyChecked(ToOcto(hi), impl->edt_max_key)) {
    return Bad("bounds_min_W", "and bounds_max_W must lie within the octree's key range");
  }
  double voxels = 1.0;
  for (int a = 0; a < 3; ++a) {
    impl->edt_size[a] = impl->edt_max_key[a] - impl->edt_min_key[a] + 1;
    if (impl->edt_size[a] < 2)
      return Bad("bounds_max_W", "must be at least two voxels above bounds_min_W");
    voxels *= impl->edt_size[a];
  }
  if (voxels > options.max_distance_field_voxels) {
    return Status::InvalidArgument(
        "occupancy_map distance-field volume has " + std::to_string(static_cast<long>(voxels)) +
        " voxels, more than occupancy_map.max_distance_field_voxels; set bounds_min_W/"
        "bounds_max_W to the flyable volume or raise the limit");
  }
  impl->edt_origin_W = ToEigen(tree.keyToCoord(impl->edt_min_key));
  impl->resolution = tree.getResolution();
  impl->volume_lo_W = impl->edt_origin_W - Eigen::Vector3d::Constant(0.5 * impl->resolution);
  impl->volume_hi_W = ToEigen(tree.keyToCoord(impl->edt_max_key)) +
                      Eigen::Vector3d::Constant(0.5 * impl->resolution);
  impl->sticky_flags = options.keep_reference_in_field ? Impl::kReference : 0;
  impl->InitVolumeCache();
  for (const octomap::OcTreeKey& key : impl->reference_keys) {
    const int64_t i = impl->VolumeIndex(key);
    if (i >= 0) impl->flags[i] |= Impl::kReference;
  }
  // dynamicEDT3D on the volume's voxels (with its own occupancy grid, 1 byte a voxel), fed
  // from the cache; unknown space counts as free, so that the field is usable before the
  // first scan. The cap is given in squared cells, as DynamicEDTOctomap does.
  const int cap_cells = static_cast<int>(options.max_distance_m / impl->resolution + 1.0);
  impl->edt = std::make_unique<DynamicEDT3D>(cap_cells * cap_cells);
  impl->edt->initializeEmpty(impl->edt_size[0], impl->edt_size[1], impl->edt_size[2], true);
  const float occupied_log_odds = tree.getOccupancyThresLog();
  for (int z = 0; z < impl->edt_size[2]; ++z)
    for (int y = 0; y < impl->edt_size[1]; ++y)
      for (int x = 0; x < impl->edt_size[0]; ++x) {
        const int64_t i = x + static_cast<int64_t>(impl->edt_size[0]) *
                                  (y + static_cast<int64_t>(impl->edt_size[1]) * z);
        if (impl->log_odds[i] > occupied_log_odds) {
          impl->flags[i] |= Impl::kInField;
          impl->edt->occupyCell(x, y, z);
        }
      }
  impl->edt->update(true);
  map->reset(new OccupancyMap(options, std::move(impl)));
  return Status::Ok();
}

ScanInsertSummary OccupancyMap::InsertScan(
    const std::vector<Eigen::Vector3d>& points_S, const Eigen::Isometry3d& T_WS,
    const std::vector<DynamicObstacleTrack>& dynamic_obstacles) {
  ScanInsertSummary summary;
  summary.points = static_cast<int>(points_S.size());
  octomap::OcTree& tree = *impl_->tree;
  const Eigen::Vector3d origin_W = T_WS.translation();
  if (!origin_W.allFinite() || !T_WS.linear().allFinite()) {
    summary.points_invalid = summary.points;
    summary.new_occupied_voxels = NewOccupiedCount();
    return summary;
  }

  // Grown boxes of the dynamic obstacles.
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> boxes;
  boxes.reserve(dynamic_obstacles.size());
  const Eigen::Vector3d grow = Eigen::Vector3d::Constant(options_.dynamic_obstacle_margin_m);
  for (const DynamicObstacleTrack& track : dynamic_obstacles) {
    if (!track.center_W.allFinite() || !track.half_size_m.allFinite()) continue;
    const Eigen::Vector3d half = track.half_size_m.cwiseAbs() + grow;
    boxes.emplace_back(track.center_W - half, track.center_W + half);
  }
  auto in_dynamic = [&boxes](const Eigen::Vector3d& p) {
    for (const auto& box : boxes) {
      if (InBox(p, box.first, box.second)) return true;
    }
    return false;
  };

  const double max_range = options_.max_range_m;
  const double max_range_sq = max_range * max_range;
  const double min_range_sq = options_.min_range_m * options_.min_range_m;
  const octomap::point3d origin = ToOcto(origin_W);
  Impl& im = *impl_;
  // Voxels to update, in the order first met (deterministic for a given scan): inside the
  // cached volume as volume indices deduplicated by the voxel bits, outside it as keys in hash
  // sets.
  std::vector<int64_t> free_inside;
  std::vector<int64_t> hit_inside;
  octomap::KeySet free_outside;
  octomap::KeySet hit_outside;
  free_inside.reserve(points_S.size() * 8);
  hit_inside.reserve(points_S.size());
  // Returns on voxels outside the reference, which may cast shadows: hit voxel, return point.
  struct ShadowRay {
    int64_t hit_index;
    Eigen::Vector3d p_W;
  };
  std::vector<ShadowRay> shadow_rays;

  auto add_free = [&](const octomap::OcTreeKey& key) {
    const int64_t i = im.VolumeIndex(key);
    if (i < 0) {
      free_outside.insert(key);
    } else if (!im.traced.TestAndSet(i)) {
      free_inside.push_back(i);
    }
  };
  // Clears the voxels from the one holding `from` up to, not including, the one holding `to`,
  // both inside the volume, along the ray from the origin towards `to_W`.
  // The voxels go to `list` unless already in `bits` (one walker's bookkeeping).
  auto trace = [&](const octomap::OcTreeKey& from_key, const octomap::OcTreeKey& to_key,
                   const Eigen::Vector3d& to_W, VoxelBits& bits, std::vector<int64_t>& list) {
    const int64_t i0 = im.VolumeIndex(from_key);
    // Amanatides-Woo in volume-index space; every step moves to a face neighbour, and the
    // number of steps is the Manhattan distance between the two voxels.
    const double res = im.resolution;
    const Eigen::Vector3d delta = to_W - origin_W;
    const int64_t stride[3] = {1, im.edt_size[0],
                               static_cast<int64_t>(im.edt_size[0]) * im.edt_size[1]};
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
        const double border = tree.keyToCoord(from_key[a]) + 0.5 * step[a] * res;
        t_max[a] = (border - origin_W[a]) / delta[a];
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
  };

  octomap::OcTreeKey origin_key;
  if (!tree.coordToKeyChecked(origin, origin_key)) {
    summary.points_invalid = summary.points;
    summary.new_occupied_voxels = NewOccupiedCount();
    return summary;
  }
  // Clears the voxels of the ray from the origin to `to_key` (holding `to_W`), and `to_key`
  // itself when `include_end`. Inside the volume a ray is walked by trace(), up to the voxel
  // where it leaves the volume; the part outside is OctoMap's own walk, and only with
  // map_outside_volume (so the voxels cleared inside are the same with the option or without).
  const bool map_outside = options_.map_outside_volume;
  const bool origin_inside = im.VolumeIndex(origin_key) >= 0;
  struct Ray {
    octomap::OcTreeKey to_key;
    Eigen::Vector3d to_W;
    bool include_end;
  };
  // The part of a ray inside the volume, for a sensor inside it.
  auto walk_inside = [&](const Ray& ray, VoxelBits& bits, std::vector<int64_t>& list) {
    const int64_t end = im.VolumeIndex(ray.to_key);
    if (end >= 0) {
      trace(origin_key, ray.to_key, ray.to_W, bits, list);
      if (ray.include_end && !bits.TestAndSet(end)) list.push_back(end);
      return;
    }
    // The voxel where the ray crosses the volume's faces, the last one inside.
    const Eigen::Vector3d d = ray.to_W - origin_W;
    double t_exit = 1.0;
    for (int a = 0; a < 3; ++a) {
      if (d[a] > 0.0) t_exit = std::min(t_exit, (im.volume_hi_W[a] - origin_W[a]) / d[a]);
      if (d[a] < 0.0) t_exit = std::min(t_exit, (im.volume_lo_W[a] - origin_W[a]) / d[a]);
    }
    const Eigen::Vector3d exit_W = origin_W + std::max(0.0, t_exit) * d;
    octomap::OcTreeKey exit_key;
    for (int a = 0; a < 3; ++a) {
      const int k = static_cast<int>(std::floor((exit_W[a] - im.volume_lo_W[a]) / im.resolution));
      exit_key[a] =
          static_cast<octomap::key_type>(im.edt_min_key[a] + std::clamp(k, 0, im.edt_size[a] - 1));
    }
    trace(origin_key, exit_key, exit_W, bits, list);
    const int64_t exit_index = im.VolumeIndex(exit_key);
    if (!bits.TestAndSet(exit_index)) list.push_back(exit_index);
  };
  auto clear_ray = [&](const Ray& ray) {
    if (origin_inside) {
      walk_inside(ray, im.traced, free_inside);
      if (!map_outside || im.VolumeIndex(ray.to_key) >= 0) return;
    }
    // From outside the volume (a drone off its geofence) all of OctoMap's walk is used;
    // from inside, its part outside the volume.
    if (tree.computeRayKeys(origin, ToOcto(ray.to_W), im.key_ray)) {
      for (const octomap::OcTreeKey& key : im.key_ray) {
        const int64_t i = im.VolumeIndex(key);
        if (i < 0 ? map_outside : !origin_inside) add_free(key);
      }
    }
    const bool end_inside = im.VolumeIndex(ray.to_key) >= 0;
    if (ray.include_end && !(origin_inside && end_inside) && (end_inside || map_outside)) {
      add_free(ray.to_key);
    }
  };
  // The rays to clear, in the order of the returns; walked after every return is classified.
  std::vector<Ray> rays;
  rays.reserve(points_S.size());
  octomap::OcTreeKey end_key;
  octomap::OcTreeKey free_end_key;
  for (const Eigen::Vector3d& p_S : points_S) {
    if (!p_S.allFinite()) {
      ++summary.points_invalid;
      continue;
    }
    Eigen::Vector3d p_W = T_WS * p_S;
    const double range_sq = (p_W - origin_W).squaredNorm();
    if (range_sq < min_range_sq) {
      ++summary.points_too_close;
      continue;
    }
    bool mark_hit = true;
    if (range_sq > max_range_sq) {
      // Clip to the sensor range: the clipped ray clears free space only.
      ++summary.points_beyond_range;
      p_W = origin_W + (p_W - origin_W) * (max_range / std::sqrt(range_sq));
      mark_hit = false;
    } else if (!boxes.empty() && in_dynamic(p_W)) {
      ++summary.points_dynamic;
      mark_hit = false;
    }
    if (!tree.coordToKeyChecked(ToOcto(p_W), end_key)) {
      ++summary.points_invalid;
      continue;
    }
    const int64_t end_index = im.VolumeIndex(end_key);
    if (mark_hit) {
      if (end_index >= 0) {
        // With discretization, one ray per hit voxel: later returns in it add nothing.
        if (im.hit.TestAndSet(end_index)) {
          if (options_.discretize_scan) continue;
        } else {
          hit_inside.push_back(end_index);
        }
        if (options_.shadow_depth_m > 0.0 && (im.flags[end_index] & Impl::kReference) == 0) {
          shadow_rays.push_back({end_index, p_W});
        }
      } else if (map_outside) {
        hit_outside.insert(end_key);
      }
      // Stop clearing free_space_margin_m short of the return, so that rays grazing a
      // surface do not erode the voxels next to the one they hit.
      const double range = std::sqrt(range_sq);
      Eigen::Vector3d free_end_W = p_W;
      if (options_.free_space_margin_m > 0.0 && range > 0.0) {
        free_end_W = origin_W + (p_W - origin_W) *
                                    (std::max(0.0, range - options_.free_space_margin_m) / range);
      }
      if (!tree.coordToKeyChecked(ToOcto(free_end_W), free_end_key)) continue;
      rays.push_back({free_end_key, free_end_W, false});
    } else {
      // A clipped or dynamic ray also clears its end voxel.
      rays.push_back({end_key, p_W, true});
    }
  }
  // With a sensor inside the volume and nothing mapped outside, the rays are split between
  // `threads` walkers, the first half to this thread. Each walker keeps its own bookkeeping,
  // and the lists are joined in ray order, each dropping the voxels an earlier walker met:
  // the free voxels come out in the very order one walker gives.
  const int walkers =
      origin_inside && !map_outside && static_cast<int>(rays.size()) >= kMinRaysPerWalker * 2
          ? std::min(options_.threads, 2)
          : 1;
  if (walkers == 1) {
    for (const Ray& ray : rays) clear_ray(ray);
  } else {
    const size_t half = rays.size() / 2;
    std::vector<int64_t>& second = im.second_list;
    second.clear();
    auto walk_second_half = [&] {
      for (size_t k = half; k < rays.size(); ++k) walk_inside(rays[k], im.second_traced, second);
    };
    // The flight loop must not throw: without a helper thread, this one walks both halves.
    const bool started = im.walker.Start(walk_second_half);
    for (size_t k = 0; k < half; ++k) walk_inside(rays[k], im.traced, free_inside);
    if (started) {
      im.walker.Wait();
    } else {
      walk_second_half();
    }
    for (const int64_t i : second) {
      im.second_traced.Reset(i);
      if (!im.traced.TestAndSet(i)) free_inside.push_back(i);
    }
  }

  // Integrate: a voxel hit in this scan is not also cleared by it. Voxels whose cached value
  // is already at the clamping bound would not change, so the octree is not touched for them.
  const float clamp_min = tree.getClampingThresMinLog();
  const float clamp_max = tree.getClampingThresMaxLog();
  const float occupied_log_odds = tree.getOccupancyThresLog();
  // Updates a voxel inside the volume and reports a flip of its thresholded state.
  auto update_inside = [&](int64_t i, const octomap::OcTreeKey& key, bool hit) {
    const bool was = im.log_odds[i] > occupied_log_odds;
    const bool had_shadow = im.ClearShadow(i);
    im.log_odds[i] = tree.updateNode(key, hit, false)->getLogOdds();
    const bool now = im.log_odds[i] > occupied_log_odds;
    if (was != now) {
      ++summary.state_changes;
      im.OnStateChange(key, i, now);
    } else if (had_shadow) {
      im.SetInField(i, now);
    }
  };
  auto update_outside = [&](const octomap::OcTreeKey& key, bool hit) {
    const octomap::OcTreeNode* before = tree.search(key);
    const bool was = before != nullptr && tree.isNodeOccupied(before);
    const bool now = tree.isNodeOccupied(tree.updateNode(key, hit, false));
    if (was != now) {
      ++summary.state_changes;
      im.OnStateChange(key, -1, now);
    }
  };
  for (const int64_t i : free_inside) {
    if (im.hit.Test(i)) continue;
    ++summary.free_updates;
    if (im.log_odds[i] <= clamp_min) continue;
    update_inside(i, im.VolumeKey(i), false);
  }
  std::vector<octomap::OcTreeKey> outside(free_outside.begin(), free_outside.end());
  std::sort(outside.begin(), outside.end(), KeyLess);
  for (const octomap::OcTreeKey& key : outside) {
    if (hit_outside.count(key) > 0) continue;
    ++summary.free_updates;
    update_outside(key, false);
  }
  for (const int64_t i : hit_inside) {
    const octomap::OcTreeKey key = im.VolumeKey(i);
    if (!boxes.empty() && in_dynamic(ToEigen(tree.keyToCoord(key)))) continue;
    ++summary.occupied_updates;
    if (im.log_odds[i] >= clamp_max) continue;
    update_inside(i, key, true);
  }
  outside.assign(hit_outside.begin(), hit_outside.end());
  std::sort(outside.begin(), outside.end(), KeyLess);
  for (const octomap::OcTreeKey& key : outside) {
    if (!boxes.empty() && in_dynamic(ToEigen(tree.keyToCoord(key)))) continue;
    ++summary.occupied_updates;
    update_outside(key, true);
  }
  // Shadows: from each return on a voxel that is now occupied and not in the reference, the
  // unknown voxels straight behind it, up to shadow_depth_m, through voxels occupied as new
  // obstacles and stopping at a reference or observed voxel or the volume's edge. Sampled at
  // a quarter voxel along the ray (corner-grazing voxels may be missed; shadows are a bound on
  // what the flight stack assumes, not a surface).
  const double shadow_step_m = 0.25 * im.resolution;
  const int shadow_samples = static_cast<int>(options_.shadow_depth_m / shadow_step_m);
  octomap::OcTreeKey shadow_key;
  for (const ShadowRay& ray : shadow_rays) {
    if (!(im.log_odds[ray.hit_index] > occupied_log_odds)) continue;
    const Eigen::Vector3d dir = (ray.p_W - origin_W).normalized();
    if (!dir.allFinite()) continue;
    int64_t last = ray.hit_index;
    for (int k = 1; k <= shadow_samples; ++k) {
      const Eigen::Vector3d p = ray.p_W + (k * shadow_step_m) * dir;
      if (!tree.coordToKeyChecked(ToOcto(p), shadow_key)) break;
      const int64_t i = im.VolumeIndex(shadow_key);
      if (i < 0 || (im.flags[i] & Impl::kReference) != 0) break;
      if (i == last) continue;
      last = i;
      if (im.log_odds[i] != 0.0f) {
        if (im.log_odds[i] > occupied_log_odds) continue;  // Still inside the new obstacle.
        break;                                             // Observed free (or unsure).
      }
      if ((im.flags[i] & Impl::kShadow) != 0) continue;
      im.flags[i] |= Impl::kShadow;
      ++im.shadow_count;
      im.SetInField(i, true);
    }
  }
  for (const int64_t i : free_inside) im.traced.Reset(i);
  for (const int64_t i : hit_inside) im.hit.Reset(i);
  im.edt->update(true);
  summary.new_occupied_voxels = NewOccupiedCount();
  summary.shadow_voxels = im.shadow_count;
  return summary;
}

VoxelState OccupancyMap::State(const Eigen::Vector3d& p_W) const {
  octomap::OcTreeKey key;
  if (!p_W.allFinite() || !impl_->tree->coordToKeyChecked(ToOcto(p_W), key)) {
    return VoxelState::kUnknown;
  }
  const octomap::OcTreeNode* node = impl_->tree->search(key);
  if (node == nullptr) return VoxelState::kUnknown;
  return impl_->tree->isNodeOccupied(node) ? VoxelState::kOccupied : VoxelState::kFree;
}

double OccupancyMap::Distance(const Eigen::Vector3d& p_W, Eigen::Vector3d* grad_W) const {
  if (grad_W != nullptr) grad_W->setZero();
  // Not a position: report contact, which no optimizer will mistake for clearance.
  if (!p_W.allFinite()) return 0.0;
  const double cap = options_.max_distance_m;
  const double res = impl_->tree->getResolution();
  // Continuous index of p_W in the lattice of voxel centres.
  std::array<int, 3> i0{};
  std::array<double, 3> t{};
  std::array<bool, 3> flat{};
  // Outside the volume (the boxes of its outer voxels): solid, minus the distance to it.
  Eigen::Vector3d outside = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a) {
    const double lo = impl_->edt_origin_W[a] - 0.5 * res;
    const double hi = impl_->edt_origin_W[a] + (impl_->edt_size[a] - 0.5) * res;
    outside[a] = p_W[a] < lo ? p_W[a] - lo : (p_W[a] > hi ? p_W[a] - hi : 0.0);
  }
  if (!outside.isZero()) {
    const double out_m = outside.norm();
    if (grad_W != nullptr) *grad_W = -outside / out_m;
    return -out_m;
  }
  for (int a = 0; a < 3; ++a) {
    const double u =
        std::clamp((p_W[a] - impl_->edt_origin_W[a]) / res, -0.5, impl_->edt_size[a] - 0.5);
    const int n = impl_->edt_size[a];
    flat[a] = false;
    if (u <= 0.0) {
      i0[a] = 0;
      t[a] = 0.0;
      flat[a] = true;
    } else if (u >= n - 1) {
      i0[a] = n - 2;
      t[a] = 1.0;
      flat[a] = true;
    } else {
      i0[a] = std::min(static_cast<int>(std::floor(u)), n - 2);
      t[a] = u - i0[a];
    }
  }
  double c[2][2][2];
  for (int dx = 0; dx < 2; ++dx)
    for (int dy = 0; dy < 2; ++dy)
      for (int dz = 0; dz < 2; ++dz)
        c[dx][dy][dz] = impl_->CellDistance(i0[0] + dx, i0[1] + dy, i0[2] + dz, cap);
  const double tx = t[0], ty = t[1], tz = t[2];
  // Interpolate along z, then y, then x.
  double cz[2][2];
  for (int dx = 0; dx < 2; ++dx)
    for (int dy = 0; dy < 2; ++dy) cz[dx][dy] = c[dx][dy][0] * (1 - tz) + c[dx][dy][1] * tz;
  const double cy0 = cz[0][0] * (1 - ty) + cz[0][1] * ty;
  const double cy1 = cz[1][0] * (1 - ty) + cz[1][1] * ty;
  const double d = cy0 * (1 - tx) + cy1 * tx;
  if (grad_W != nullptr) {
    const double gx = (cy1 - cy0) / res;
    const double gy = ((cz[0][1] - cz[0][0]) * (1 - tx) + (cz[1][1] - cz[1][0]) * tx) / res;
    double dz0[2][2];
    for (int dx = 0; dx < 2; ++dx)
      for (int dy = 0; dy < 2; ++dy) dz0[dx][dy] = c[dx][dy][1] - c[dx][dy][0];
    const double gz = ((dz0[0][0] * (1 - ty) + dz0[0][1] * ty) * (1 - tx) +
                       (dz0[1][0] * (1 - ty) + dz0[1][1] * ty) * tx) /
                      res;
    *grad_W = Eigen::Vector3d(flat[0] ? 0.0 : gx, flat[1] ? 0.0 : gy, flat[2] ? 0.0 : gz);
  }
  return std::min(std::max(d, 0.0), cap);
}

RayHit OccupancyMap::CastRay(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W,
                             RayBlockers blockers) const {
  RayHit result;
  const octomap::OcTree& tree = *impl_->tree;
  octomap::OcTreeKey key;
  octomap::OcTreeKey end_key;
  if (!from_W.allFinite() || !to_W.allFinite() || !tree.coordToKeyChecked(ToOcto(from_W), key) ||
      !tree.coordToKeyChecked(ToOcto(to_W), end_key)) {
    return result;
  }
  const double res = tree.getResolution();
  const Eigen::Vector3d delta = to_W - from_W;
  const double length = delta.norm();
  const Eigen::Vector3d dir =
      length > 0.0 ? Eigen::Vector3d(delta / length) : Eigen::Vector3d::Zero();
  // Amanatides-Woo traversal of every voxel the segment touches, start and end included.
  std::array<int, 3> step{};
  std::array<double, 3> t_max{};
  std::array<double, 3> t_delta{};
  for (int a = 0; a < 3; ++a) {
    if (dir[a] > 0.0) {
      step[a] = 1;
    } else if (dir[a] < 0.0) {
      step[a] = -1;
    }
    if (step[a] != 0) {
      const double border = tree.keyToCoord(key[a]) + 0.5 * step[a] * res;
      t_max[a] = (border - from_W[a]) / dir[a];
      t_delta[a] = res / std::abs(dir[a]);
    } else {
      t_max[a] = std::numeric_limits<double>::infinity();
      t_delta[a] = std::numeric_limits<double>::infinity();
    }
  }
  double t_enter = 0.0;
  // A segment touches at most this many voxels; the bound guards against rounding.
  const int max_steps = static_cast<int>(3.0 * (length / res + 2.0));
  const bool shadows_block = blockers == RayBlockers::kOccupiedOrShadow;
  for (int i = 0; i <= max_steps; ++i) {
    const bool occupied = impl_->KeyOccupied(key);
    bool shadow = false;
    if (!occupied && shadows_block) {
      const int64_t v = impl_->VolumeIndex(key);
      shadow = v >= 0 && (impl_->flags[v] & Impl::kShadow) != 0;
    }
    if (occupied || shadow) {
      result.hit = true;
      result.p_W = ToEigen(tree.keyToCoord(key));
      result.distance_m = std::min(t_enter, length);
      result.in_reference = occupied && impl_->reference_keys.count(key) > 0;
      result.shadow = shadow;
      return result;
    }
    if (key == end_key) break;
    int a = 0;
    if (t_max[1] < t_max[a]) a = 1;
    if (t_max[2] < t_max[a]) a = 2;
    if (t_max[a] > length) break;
    t_enter = t_max[a];
    key[a] = static_cast<octomap::key_type>(key[a] + step[a]);
    t_max[a] += t_delta[a];
  }
  return result;
}

bool OccupancyMap::InReference(const Eigen::Vector3d& p_W) const {
  octomap::OcTreeKey key;
  if (!p_W.allFinite() || !impl_->tree->coordToKeyChecked(ToOcto(p_W), key)) return false;
  return impl_->reference_keys.count(key) > 0;
}

bool OccupancyMap::ReferenceWithin(const Eigen::Vector3d& p_W, double radius_m) const {
  if (!p_W.allFinite() || !(radius_m > 0.0) || !std::isfinite(radius_m)) return false;
  const octomap::OcTree& tree = *impl_->tree;
  octomap::OcTreeKey center;
  if (!tree.coordToKeyChecked(ToOcto(p_W), center)) return false;
  const double r_sq = radius_m * radius_m;
  const int k = static_cast<int>(std::ceil(radius_m / tree.getResolution()));
  return AnyKeyInCube(center, k, [&](const octomap::OcTreeKey& key) {
    return impl_->reference_keys.count(key) != 0 &&
           (ToEigen(tree.keyToCoord(key)) - p_W).squaredNorm() <= r_sq;
  });
}

std::vector<Eigen::Vector3d> OccupancyMap::NewOccupiedVoxels() const {
  std::vector<octomap::OcTreeKey> keys(impl_->new_keys.begin(), impl_->new_keys.end());
  std::sort(keys.begin(), keys.end(), KeyLess);
  std::vector<Eigen::Vector3d> centres;
  centres.reserve(keys.size());
  for (const octomap::OcTreeKey& key : keys)
    centres.push_back(ToEigen(impl_->tree->keyToCoord(key)));
  return centres;
}

int OccupancyMap::NewOccupiedCount() const { return static_cast<int>(impl_->new_keys.size()); }

double OccupancyMap::DistanceToNewOccupied(const Eigen::Vector3d& p_W) const {
  double best_sq = std::numeric_limits<double>::infinity();
  for (const octomap::OcTreeKey& key : impl_->new_keys) {
    best_sq = std::min(best_sq, (ToEigen(impl_->tree->keyToCoord(key)) - p_W).squaredNorm());
  }
  return std::sqrt(best_sq);
}

bool OccupancyMap::NewOccupiedWithin(const Eigen::Vector3d& p_W, double radius_m) const {
  if (!p_W.allFinite() || !(radius_m > 0.0) || impl_->new_keys.empty()) return false;
  const octomap::OcTree& tree = *impl_->tree;
  const double r_sq = radius_m * radius_m;
  auto near = [&](const octomap::OcTreeKey& key) {
    return (ToEigen(tree.keyToCoord(key)) - p_W).squaredNorm() < r_sq;
  };
  // One voxel of margin on every side of the cube, against rounding at its faces.
  const double reach = std::ceil(radius_m / tree.getResolution()) + 1.0;
  const double cube = std::pow(2.0 * reach + 1.0, 3.0);
  octomap::OcTreeKey center;
  if (static_cast<double>(impl_->new_keys.size()) <= cube ||
      !tree.coordToKeyChecked(ToOcto(p_W), center)) {
    for (const octomap::OcTreeKey& key : impl_->new_keys) {
      if (near(key)) return true;
    }
    return false;
  }
  return AnyKeyInCube(center, static_cast<int>(reach), [&](const octomap::OcTreeKey& key) {
    return impl_->new_keys.count(key) != 0 && near(key);
  });
}

bool OccupancyMap::InShadow(const Eigen::Vector3d& p_W) const {
  octomap::OcTreeKey key;
  if (!p_W.allFinite() || !impl_->tree->coordToKeyChecked(ToOcto(p_W), key)) return false;
  const int64_t i = impl_->VolumeIndex(key);
  return i >= 0 && (impl_->flags[i] & Impl::kShadow) != 0;
}

int OccupancyMap::ShadowCount() const { return impl_->shadow_count; }

int OccupancyMap::ReferenceOccupiedCount() const {
  return static_cast<int>(impl_->reference_keys.size());
}

Eigen::Vector3d OccupancyMap::distance_bounds_min_W() const { return impl_->edt_origin_W; }

Eigen::Vector3d OccupancyMap::distance_bounds_max_W() const {
  return ToEigen(impl_->tree->keyToCoord(impl_->edt_max_key));
}

}  // namespace vantage
