#include "formats/octomap_writer.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <octomap/OcTree.h>

#include "core/common/errors.h"

namespace vantage {
namespace {

std::string FormatNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

bool InOpenUnitInterval(double p) { return p > 0.0 && p < 1.0; }

}  // namespace

Status OctomapWriteOptions::Validate() const {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    return Status::InvalidArgument("resolution_m must be positive and finite, got " +
                                   FormatNumber(resolution_m));
  }
  if (!(prob_hit > 0.5 && prob_hit < 1.0)) {
    return Status::InvalidArgument("prob_hit must be in (0.5, 1), got " + FormatNumber(prob_hit));
  }
  if (!(prob_miss > 0.0 && prob_miss < 0.5)) {
    return Status::InvalidArgument("prob_miss must be in (0, 0.5), got " + FormatNumber(prob_miss));
  }
  if (!InOpenUnitInterval(clamp_min)) {
    return Status::InvalidArgument("clamp_min must be in (0, 1), got " + FormatNumber(clamp_min));
  }
  if (!InOpenUnitInterval(clamp_max) || !(clamp_max > clamp_min)) {
    return Status::InvalidArgument("clamp_max must be in (clamp_min, 1), got " +
                                   FormatNumber(clamp_max));
  }
  if (!(occupancy_threshold > 0.0 && occupancy_threshold < clamp_max)) {
    return Status::InvalidArgument("occupancy_threshold must be in (0, clamp_max), got " +
                                   FormatNumber(occupancy_threshold));
  }
  for (size_t i = 0; i < planes.size(); ++i) {
    const Plane& plane = planes[i];
    const std::string name = "planes[" + std::to_string(i) + "]";
    if (!std::isfinite(plane.z_m) || !plane.min_xy_W.allFinite() || !plane.max_xy_W.allFinite())
      return Status::InvalidArgument(name + " must be finite");
    if (!(plane.min_xy_W.array() <= plane.max_xy_W.array()).all())
      return Status::InvalidArgument(name + ".min_xy_W must not exceed max_xy_W");
    if (((plane.max_xy_W - plane.min_xy_W) / resolution_m).maxCoeff() > 20000.0)
      return Status::InvalidArgument(name + " spans more than 20000 voxels on a side");
  }
  return Status::Ok();
}

int64_t WriteOccupancyOctomap(const std::vector<Eigen::Vector3d>& occupied_points_W,
                              const std::string& path, const OctomapWriteOptions& options) {
  const Status valid = options.Validate();
  if (!valid.ok()) throw InputError(path, "invalid OctoMap write options: " + valid.message());

  octomap::OcTree tree(options.resolution_m);
  tree.setProbHit(options.prob_hit);
  tree.setProbMiss(options.prob_miss);
  tree.setClampingThresMin(options.clamp_min);
  tree.setClampingThresMax(options.clamp_max);
  tree.setOccupancyThres(options.occupancy_threshold);
  const float occupied_log_odds = tree.getClampingThresMaxLog();

  for (size_t i = 0; i < occupied_points_W.size(); ++i) {
    const Eigen::Vector3d& p = occupied_points_W[i];
    if (!p.allFinite()) {
      throw InputError(path, "point " + std::to_string(i) +
                                 " to write into the OctoMap has a NaN or infinite coordinate");
    }
    octomap::OcTreeKey key;
    if (!tree.coordToKeyChecked(p.x(), p.y(), p.z(), key)) {
      throw InputError(path, "point " + std::to_string(i) +
                                 " lies outside the OctoMap key range at resolution " +
                                 FormatNumber(options.resolution_m) +
                                 " m; use a coarser resolution or recentre the map");
    }
    tree.setNodeValue(key, occupied_log_odds, /*lazy_eval=*/true);
  }
  for (const OctomapWriteOptions::Plane& plane : options.planes) {
    // The voxel layers holding z_m - res/2 and z_m + res/2 (for a plane on a voxel boundary,
    // the layers just below and just above it); the corners' keys bound the rectangle.
    const double half = 0.5 * options.resolution_m;
    octomap::OcTreeKey lo, hi;
    if (!tree.coordToKeyChecked(plane.min_xy_W.x(), plane.min_xy_W.y(), plane.z_m - half, lo) ||
        !tree.coordToKeyChecked(plane.max_xy_W.x(), plane.max_xy_W.y(), plane.z_m + half, hi)) {
      throw InputError(path, "a plane at z = " + FormatNumber(plane.z_m) +
                                 " m lies outside the OctoMap key range");
    }
    for (unsigned x = lo[0]; x <= hi[0]; ++x) {
      for (unsigned y = lo[1]; y <= hi[1]; ++y) {
        for (unsigned z : {static_cast<unsigned>(lo[2]), static_cast<unsigned>(hi[2])}) {
          tree.setNodeValue(octomap::OcTreeKey(static_cast<octomap::key_type>(x),
                                               static_cast<octomap::key_type>(y),
                                               static_cast<octomap::key_type>(z)),
                            occupied_log_odds, /*lazy_eval=*/true);
        }
      }
    }
  }
  tree.updateInnerOccupancy();

  // Count the distinct voxels before pruning merges them into coarse leaves.
  int64_t voxel_count = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (tree.isNodeOccupied(*it)) ++voxel_count;
  }

  // What OcTree::writeBinary does, minus its unconditional debug line on stderr: maximum
  // likelihood values, pruning, the standard header, then the two-bits-per-child node stream.
  tree.toMaxLikelihood();
  tree.prune();
  std::ostringstream header;
  header << "# Octomap OcTree binary file\n"
         << "# (feel free to add / change comments, but leave the first line as it is!)\n#\n"
         << "id " << tree.getTreeType() << "\n"
         << "size " << tree.size() << "\n"
         << "res " << tree.getResolution() << "\n"
         << "data\n";

  const std::string temp_path = path + ".tmp";
  {
    std::ofstream out(temp_path, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw InputError(path, "cannot create \"" + temp_path +
                                 "\"; check that the directory exists and is writable");
    }
    out << header.str();
    if (tree.getRoot() != nullptr) tree.writeBinaryNode(out, tree.getRoot());
    out.flush();
    if (!out) {
      out.close();
      std::error_code ignored;
      std::filesystem::remove(temp_path, ignored);
      throw InputError(path, "writing the OctoMap failed (disk full or I/O error)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(temp_path, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temp_path, ignored);
    throw InputError(path, "cannot move the finished OctoMap into place: " + ec.message());
  }
  return voxel_count;
}

}  // namespace vantage
