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

#include "core/flight/internal/occupancy_map_impl.h"

namespace vantage {

using occupancy_internal::AnyKeyInCube;
using occupancy_internal::KeyLess;
using occupancy_internal::ToEigen;
using occupancy_internal::ToOcto;

namespace {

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
